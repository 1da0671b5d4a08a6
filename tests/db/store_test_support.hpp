#pragma once
// Shared by the store tests: a temporary folder, rows with every field set, and a field-by-field
// comparison written out here (independently of db/src/sample_codec.cpp).

#include <gtest/gtest.h>
#include <stdlib.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <thread>

#include "hitch/db/rows.hpp"
#include "support/temp_dir.hpp"

namespace hitch::db::testing {

using hitch::testing::TempDir;

inline RunStart make_start(std::string controller = "distributed", std::int64_t started_ms = 0,
                           std::string trajectory = "traj-1") {
  RunStart s;
  s.controller = std::move(controller);
  s.trajectory_id = std::move(trajectory);
  s.scenario_or_transport = "wet-grass";
  s.started_unix_ms = started_ms != 0 ? started_ms : 1'700'000'000'000;
  s.config_json = R"({"loop":{"period_s":0.1},"name":"h\u00e9 \"quoted\""})";
  return s;
}

/// A sample of run `run_id` with every field set to a value depending on `i` (t_s = 0.1 i).
inline SampleRow make_sample(std::int64_t run_id, std::int64_t i) {
  const double d = static_cast<double>(i);
  SampleRow r;
  r.run_id = run_id;
  r.index = i;
  r.t_s = 0.1 * d;
  r.wall_unix_ns = 1'700'000'000'000'000'000 + i * 100'000'000;
  r.mode = static_cast<std::uint8_t>(i % 4);
  r.state = static_cast<std::uint8_t>(2 + i % 2);
  r.faults = 0xF0000001u ^ static_cast<std::uint32_t>(i);
  r.steering = i % 3 != 0;
  r.x_t_m = 10.0 + d / 3.0;
  r.y_t_m = -5.0 - d / 7.0;
  r.psi_t_rad = 0.001 * d - 3.1;
  r.x_i_m = 8.5 + d / 11.0;
  r.y_i_m = -6.25 - d / 13.0;
  r.psi_i_rad = 1e-9 * d;
  r.mu = 0.9 + d * 1e-6;
  r.kappa = 0.05 - d * 1e-7;
  r.eta = 1.0 / (3.0 + d);
  r.ref_tractor_x_m = 10.1 + d / 3.0;
  r.ref_tractor_y_m = -5.1 - d / 7.0;
  r.ref_trailer_x_m = 8.6 + d / 11.0;
  r.ref_trailer_y_m = -6.35 - d / 13.0;
  r.tractor_error_m = 0.01 + d * 1e-5;
  r.trailer_error_m = 0.02 + d * 2e-5;
  r.tractor_on_curve = i % 2 == 0;
  r.trailer_on_curve = i % 5 == 0;
  r.cmd_tractor_rad = 0.3 * std::sin(d);
  r.cmd_trailer_rad = -0.2 * std::cos(d);
  r.meas_tractor_rad = 0.29 * std::sin(d);
  r.meas_trailer_rad = -0.19 * std::cos(d);
  r.lateness_s = 1.25e-5 + d * 1e-9;
  r.gnss_to_command_s = i == 0 ? -1.0 : 0.0123 + d * 1e-8;
  r.progress_m = 0.35 * d;
  r.agent_count = 2;
  r.agents[0] = {3, 1, true, 1.5e-4 + d * 1e-9, 2.5e-4};
  r.agents[1] = {4, 2, false, 1.7e-4, 2.7e-4 + d * 1e-9};
  r.estimator_preparation_s = 3.3e-4;
  r.estimator_feedback_s = 4.4e-4 + d * 1e-10;
  r.estimator_status = 5;
  r.has_truth = true;
  r.true_x_t_m = 10.0 + d / 3.0 + 0.01;
  r.true_y_t_m = -5.0 - d / 7.0 + 0.02;
  r.true_x_i_m = 8.5 + d / 11.0 - 0.01;
  r.true_y_i_m = -6.25 - d / 13.0 - 0.02;
  r.path_done_m = 5.0 + 0.1 * d;
  r.path_remaining_m = i % 7 == 3 ? std::numeric_limits<double>::quiet_NaN() : 230.0 - 0.1 * d;
  r.time_to_go_s = i % 7 == 3 ? std::numeric_limits<double>::quiet_NaN() : 250.0 - 0.11 * d;
  return r;
}

/// Exact equality, NaN equal to NaN.
inline bool same_double(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

#define HITCH_EXPECT_FIELD(f) EXPECT_EQ(a.f, b.f) << #f << " of sample " << b.index
#define HITCH_EXPECT_REAL(f) \
  EXPECT_TRUE(same_double(a.f, b.f)) << #f << ": " << a.f << " vs " << b.f << " (" << b.index << ")"

/// Every field of `a` equals the one of `b` (the expected row).
inline void expect_same_sample(const SampleRow& a, const SampleRow& b) {
  HITCH_EXPECT_FIELD(run_id);
  HITCH_EXPECT_FIELD(index);
  HITCH_EXPECT_REAL(t_s);
  HITCH_EXPECT_FIELD(wall_unix_ns);
  HITCH_EXPECT_FIELD(mode);
  HITCH_EXPECT_FIELD(state);
  HITCH_EXPECT_FIELD(faults);
  HITCH_EXPECT_FIELD(steering);
  HITCH_EXPECT_REAL(x_t_m);
  HITCH_EXPECT_REAL(y_t_m);
  HITCH_EXPECT_REAL(psi_t_rad);
  HITCH_EXPECT_REAL(x_i_m);
  HITCH_EXPECT_REAL(y_i_m);
  HITCH_EXPECT_REAL(psi_i_rad);
  HITCH_EXPECT_REAL(mu);
  HITCH_EXPECT_REAL(kappa);
  HITCH_EXPECT_REAL(eta);
  HITCH_EXPECT_REAL(ref_tractor_x_m);
  HITCH_EXPECT_REAL(ref_tractor_y_m);
  HITCH_EXPECT_REAL(ref_trailer_x_m);
  HITCH_EXPECT_REAL(ref_trailer_y_m);
  HITCH_EXPECT_REAL(tractor_error_m);
  HITCH_EXPECT_REAL(trailer_error_m);
  HITCH_EXPECT_FIELD(tractor_on_curve);
  HITCH_EXPECT_FIELD(trailer_on_curve);
  HITCH_EXPECT_REAL(cmd_tractor_rad);
  HITCH_EXPECT_REAL(cmd_trailer_rad);
  HITCH_EXPECT_REAL(meas_tractor_rad);
  HITCH_EXPECT_REAL(meas_trailer_rad);
  HITCH_EXPECT_REAL(lateness_s);
  HITCH_EXPECT_REAL(gnss_to_command_s);
  HITCH_EXPECT_REAL(progress_m);
  HITCH_EXPECT_FIELD(agent_count);
  for (int k = 0; k < 2; ++k) {
    HITCH_EXPECT_FIELD(agents[k].agent_id);
    HITCH_EXPECT_FIELD(agents[k].status);
    HITCH_EXPECT_FIELD(agents[k].fallback);
    HITCH_EXPECT_REAL(agents[k].preparation_s);
    HITCH_EXPECT_REAL(agents[k].feedback_s);
  }
  HITCH_EXPECT_REAL(estimator_preparation_s);
  HITCH_EXPECT_REAL(estimator_feedback_s);
  HITCH_EXPECT_FIELD(estimator_status);
  HITCH_EXPECT_FIELD(has_truth);
  HITCH_EXPECT_REAL(true_x_t_m);
  HITCH_EXPECT_REAL(true_y_t_m);
  HITCH_EXPECT_REAL(true_x_i_m);
  HITCH_EXPECT_REAL(true_y_i_m);
  HITCH_EXPECT_REAL(path_done_m);
  HITCH_EXPECT_REAL(path_remaining_m);
  HITCH_EXPECT_REAL(time_to_go_s);
}

#undef HITCH_EXPECT_FIELD
#undef HITCH_EXPECT_REAL

/// Polls `done` every 5 ms until it holds or `timeout` passes; returns its last value.
inline bool wait_until(const std::function<bool()>& done,
                       std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return done();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

}  // namespace hitch::db::testing
