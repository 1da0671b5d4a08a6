#pragma once
// The synthetic run rows of the store and API benchmarks: every field set, two agents, true
// poses (a simulated distributed run at 10 Hz).

#include <cmath>
#include <cstdint>

#include "hitch/db/rows.hpp"

namespace hitch::bench {

using hitch::db::SampleRow;

inline hitch::db::RunStart start() {
  hitch::db::RunStart s;
  s.controller = "distributed";
  s.trajectory_id = "traj-1";
  s.scenario_or_transport = "bench";
  s.started_unix_ms = 1'700'000'000'000;
  return s;
}

// A realistic sample: every field set, two agents, true poses (a simulated run).
inline SampleRow sample(std::int64_t run, std::int64_t i) {
  const double d = static_cast<double>(i);
  SampleRow r;
  r.run_id = run;
  r.index = i;
  r.t_s = 0.1 * d;
  r.wall_unix_ns = 1'700'000'000'000'000'000 + i * 100'000'000;
  r.mode = 3;
  r.state = 2;
  r.steering = true;
  r.x_t_m = 20.0 * std::cos(d * 0.01);
  r.y_t_m = 10.0 * std::sin(d * 0.02);
  r.psi_t_rad = d * 0.001;
  r.x_i_m = r.x_t_m - 2.0;
  r.y_i_m = r.y_t_m - 0.5;
  r.psi_i_rad = r.psi_t_rad - 0.01;
  r.mu = 0.95;
  r.kappa = 0.03;
  r.eta = 0.9;
  r.ref_tractor_x_m = r.x_t_m + 0.01;
  r.ref_tractor_y_m = r.y_t_m + 0.02;
  r.ref_trailer_x_m = r.x_i_m + 0.01;
  r.ref_trailer_y_m = r.y_i_m + 0.02;
  r.tractor_error_m = 0.05;
  r.trailer_error_m = 0.07;
  r.cmd_tractor_rad = 0.1 * std::sin(d * 0.05);
  r.cmd_trailer_rad = -0.05 * std::sin(d * 0.05);
  r.meas_tractor_rad = r.cmd_tractor_rad * 0.98;
  r.meas_trailer_rad = r.cmd_trailer_rad * 0.98;
  r.lateness_s = 2.1e-5;
  r.gnss_to_command_s = 0.0123;
  r.progress_m = 0.3 * d;
  r.agent_count = 2;
  r.agents[0] = {3, 0, false, 1.2e-4, 3.4e-4};
  r.agents[1] = {4, 0, false, 1.1e-4, 3.1e-4};
  r.estimator_preparation_s = 2e-4;
  r.estimator_feedback_s = 1e-4;
  r.has_truth = true;
  r.true_x_t_m = r.x_t_m + 0.003;
  r.true_y_t_m = r.y_t_m - 0.002;
  r.true_x_i_m = r.x_i_m + 0.004;
  r.true_y_i_m = r.y_i_m - 0.001;
  return r;
}

}  // namespace hitch::bench
