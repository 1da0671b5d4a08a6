#pragma once
// Private to hitch_control: what every Ipopt user in the library shares (the OCP backend, the
// estimator's reference): the one process-wide lock and the mapping of Ipopt's return codes.

#include <IpReturnCodes.hpp>
#include <mutex>

#include "hitch/control/solvers/solve_status.hpp"

namespace hitch::control::detail {

/// Ipopt 3.11 with MUMPS as packaged by Debian crashes when used from two threads at once: every
/// Ipopt call in the process (OCP backend, estimator reference, tests' reference QPs) holds this
/// mutex.
std::mutex& ipopt_mutex();

/// Ipopt's application status as a SolveStatus (anything unexpected is a numerical failure).
SolveStatus map_ipopt_status(Ipopt::ApplicationReturnStatus s) noexcept;

}  // namespace hitch::control::detail
