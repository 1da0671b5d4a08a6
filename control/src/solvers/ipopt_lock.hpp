#pragma once
// Private to hitch_control: the one lock every call into Ipopt takes.

#include <mutex>

namespace hitch::control::detail {

/// Ipopt 3.11 + MUMPS crash when used from two threads at once (NOTES.md): every Ipopt call in
/// the process (OCP backend, estimator reference, tests' reference QPs) holds this mutex.
std::mutex& ipopt_mutex();

}  // namespace hitch::control::detail
