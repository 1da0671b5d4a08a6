#pragma once
/// \file
/// The simulated plant's true poses, for the live stream and the run store: only the embedded
/// virtual vehicle knows them (on a real vehicle there is no truth, only the estimate).

#include <functional>
#include <optional>

namespace hitch::app {

/// Field frame, m and rad.
struct TruePoses {
  double x_t_m = 0.0, y_t_m = 0.0, psi_t_rad = 0.0;
  double x_i_m = 0.0, y_i_m = 0.0, psi_i_rad = 0.0;
};

/// The latest true poses; empty function or nullopt: unknown. Thread-safe, quick.
using TruthSource = std::function<std::optional<TruePoses>()>;

}  // namespace hitch::app
