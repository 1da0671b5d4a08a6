// Paths from engagement to their end, and the off-path supervision, with the control loop and
// the virtual vehicle in lockstep (lockstep_rig.hpp): engagements refused outside the
// acquisition window with the figures, the heading-aware projection at engagement, the off-path
// fault, and a field pattern driven to its end on wet grass (path complete, the vehicle stops).
// The vehicle is placed off a path by giving it another one: it starts on its own path (and
// measures its true errors against it), the loop follows the one under test.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "hitch/control/path/figure_eight.hpp"
#include "hitch/control/path/headland_pattern.hpp"
#include "hitch/vio/j1939.hpp"
#include "hitch/vio/position.hpp"
#include "hitch/vio/proprietary.hpp"
#include "runtime/lockstep_rig.hpp"
#include "support/count_allocations.hpp"
#include "support/invalid_argument.hpp"

namespace hitch::runtime {
namespace {

using testing::Direction;
using testing::LockstepRig;
using testing::rig_options;

constexpr double kDegRad = control::kPi / 180.0;

std::shared_ptr<const control::Path> share(control::Path path) {
  return std::make_shared<const control::Path>(std::move(path));
}

/// A straight open path from `from` to `to`, m.
std::shared_ptr<const control::Path> line(Eigen::Vector2d from, Eigen::Vector2d to) {
  return share(control::Path::from_segments({control::LineSegment{from, to}}, false));
}

/// A field pattern: `passes` passes of 40 m, 3 m apart, the first heading east from the origin,
/// working to the north, joined by bulb turns of radius 4 m: turn away from the next pass by
/// alpha, round by pi + 2 alpha, turn back in by alpha, with cos alpha = (d + 2 r) / (4 r) so that
/// the turn ends on the next pass (the middle arc's centre is then d / 2 from both passes).
control::Path field_pattern(int passes) {
  const double r = 4.0, d = 3.0;
  const double alpha = std::acos((d + 2.0 * r) / (4.0 * r));
  control::PathBuilder b(control::Pose2{0.0, 0.0, 0.0});
  double side = 1.0;  // + : the next pass is on the left
  for (int pass = 0; pass < passes; ++pass) {
    b.line(40.0);
    if (pass + 1 == passes) break;
    b.arc(r, -side * alpha).arc(r, side * (control::kPi + 2.0 * alpha)).arc(r, -side * alpha);
    side = -side;
  }
  return b.build(false);
}

/// The loop follows `followed`; the vehicle starts on `start_on` at 5 m (default: the same).
LockstepRig make_rig(std::shared_ptr<const control::Path> followed, bool engage_at_start,
                     std::shared_ptr<const control::Path> start_on = nullptr,
                     Mode mode = Mode::kCentralized) {
  RuntimeOptions o = rig_options(mode);
  o.engage_at_start = engage_at_start;
  o.path = followed;
  vehicle::VirtualVehicleOptions v;
  v.path = start_on ? start_on : followed;
  return LockstepRig(o, v);
}

bool standby(const SampleTelemetry& t) { return t.state == SupervisorState::kStandby; }
bool engaged(const SampleTelemetry& t) { return t.state == SupervisorState::kEngaged; }

/// The last event of `kind`, or null.
const RuntimeEvent* last_event(const LockstepRig& rig, EventKind kind) {
  for (auto it = rig.events.rbegin(); it != rig.events.rend(); ++it) {
    if (it->kind == kind) return &*it;
  }
  return nullptr;
}

/// The heartbeat among the frames the loop sent in `r`.
vio::ControllerHeartbeat heartbeat_of(const SampleResult& r) {
  for (int k = 0; k < r.frames.count; ++k) {
    const vio::CanFrame& f = r.frames.frames[static_cast<std::size_t>(k)];
    if (vio::decode_id(f.id).pgn == vio::pgn::kControllerHeartbeat) {
      const auto d = vio::decode_controller_heartbeat(f);
      EXPECT_TRUE(d.ok());
      return d.message;
    }
  }
  ADD_FAILURE() << "no heartbeat sent";
  return {};
}

TEST(OpenPath, TheAcquisitionWindowMustLieInsideTheOffPathLimits) {
  const auto message = [](auto set) {
    RuntimeOptions o;
    set(o);
    return hitch::testing::invalid_argument_message([&] { o.validate(); });
  };
  EXPECT_NE(message([](RuntimeOptions& o) {
              o.acquisition_max_cross_track_m = 1.0;
            }).find("guidance.acquisition_max_cross_track_m"),
            std::string::npos);
  EXPECT_NE(message([](RuntimeOptions& o) {
              o.supervisor.max_heading_error_rad = 0.3;
            }).find("guidance.acquisition_max_heading_deg"),
            std::string::npos);
  EXPECT_NE(message([](RuntimeOptions& o) {
              o.path_end_tolerance_m = -0.1;
            }).find("guidance.path_end_tolerance_m"),
            std::string::npos);
  EXPECT_NE(message([](RuntimeOptions& o) {
              o.supervisor.off_path_confirm_s = 11.0;
            }).find("supervisor.off_path_confirm_s"),
            std::string::npos);
  EXPECT_EQ(message([](RuntimeOptions&) {}), "") << "the defaults are valid";
}

TEST(OpenPath, EngagingEightMetresFromThePathIsRefusedWithTheFigures) {
  // The loop's path runs parallel to the vehicle's, 8 m to the north.
  LockstepRig rig = make_rig(line({0.0, 8.0}, {200.0, 8.0}), false, line({0.0, 0.0}, {200.0, 0.0}));
  ASSERT_TRUE(rig.run_until(standby, 50)) << "never warmed up";
  for (int i = 0; i < 30; ++i) {  // 3 s of asking: refused every time, nothing steered
    rig.context.request = Request::kEngage;
    const SampleResult& r = rig.step();
    SCOPED_TRACE(i);
    ASSERT_EQ(r.refusal, Refusal::kNotOnPath);
    EXPECT_EQ(r.figures.body, Body::kTractor);
    EXPECT_NEAR(r.figures.cross_track_m, 8.0, 0.1);
    EXPECT_LT(std::abs(r.figures.heading_error_rad), 3.0 * kDegRad);
    EXPECT_EQ(r.figures.max_cross_track_m, 0.5);
    EXPECT_NEAR(r.figures.max_heading_rad, 20.0 * kDegRad, 1e-12);
    EXPECT_EQ(rig.telemetry.state, SupervisorState::kStandby);
    EXPECT_FALSE(rig.telemetry.steering);
    EXPECT_FALSE(rig.vehicle.guided());
  }
  const RuntimeEvent* refused = last_event(rig, EventKind::kRequestRefused);
  ASSERT_NE(refused, nullptr);
  EXPECT_EQ(refused->refusal, Refusal::kNotOnPath);
  EXPECT_EQ(refused->figures.body, Body::kTractor);
  EXPECT_NEAR(refused->figures.cross_track_m, 8.0, 0.1);
  EXPECT_EQ(last_event(rig, EventKind::kStateChanged)->to_state, SupervisorState::kStandby);
}

TEST(OpenPath, TheTrailerOutsideTheWindowIsNamedAndEngagementWaitsForIt) {
  // The loop's path starts at x = 10 on the vehicle's line: the tractor reaches it first; the
  // trailer, 2.4 m behind, is still before its start.
  LockstepRig rig =
      make_rig(line({10.0, 0.0}, {200.0, 0.0}), false, line({0.0, 0.0}, {200.0, 0.0}));
  ASSERT_TRUE(rig.run_until(standby, 50));
  ASSERT_TRUE(
      rig.run_until([](const SampleTelemetry& t) { return t.estimate(control::kXt) > 10.8; }, 100));
  rig.context.request = Request::kEngage;
  const SampleResult& r = rig.step();
  ASSERT_EQ(r.refusal, Refusal::kNotOnPath);
  EXPECT_EQ(r.figures.body, Body::kTrailer);
  EXPECT_NEAR(r.figures.cross_track_m, 10.0 - rig.telemetry.estimate(control::kXi), 0.02);
  EXPECT_GT(r.figures.cross_track_m, 0.5);
  int asked = 0;
  while (!engaged(rig.telemetry) && asked < 40) {
    rig.context.request = Request::kEngage;
    rig.step();
    ++asked;
  }
  ASSERT_TRUE(engaged(rig.telemetry)) << "never engaged";
  EXPECT_GE(rig.telemetry.estimate(control::kXi), 9.5 - 0.05) << "the trailer is in the window";
}

TEST(OpenPath, EngagingFacingAgainstThePathIsRefusedWithTheHeadingError) {
  // The figure-8 driven the other way: the vehicle stands on it, facing against its direction.
  const control::Path eight = control::make_figure_eight();
  std::vector<Eigen::Vector2d> reversed;
  for (double s = eight.length_m(); s > 0.0; s -= 0.25) {
    const control::PathPoint p = eight.at(s);
    reversed.emplace_back(p.x_m, p.y_m);
  }
  LockstepRig rig = make_rig(share(control::Path::from_polyline(reversed, true)), false,
                             share(control::make_figure_eight()));
  ASSERT_TRUE(rig.run_until(standby, 50));
  rig.context.request = Request::kEngage;
  const SampleResult& r = rig.step();
  ASSERT_EQ(r.refusal, Refusal::kNotOnPath);
  EXPECT_EQ(r.figures.body, Body::kTractor);
  // The figures are those at the nearest point (under the vehicle), not at the nearest point
  // facing its heading (on the other side of the figure-8).
  EXPECT_LT(r.figures.cross_track_m, 0.1);
  EXPECT_GT(std::abs(r.figures.heading_error_rad), 170.0 * kDegRad);
}

TEST(OpenPath, EngagingNextToAReturnPassProjectsOntoThePassDrivenAlong) {
  // Pass 1 heads east 0.4 m south of the vehicle, the return pass heads west 0.3 m north of it:
  // the nearest point of the path is on the return pass, 35 m before the path's end.
  const auto path = share(control::PathBuilder(control::Pose2{-5.0, -0.4, 0.0})
                              .line(50.0)
                              .arc(0.35, control::kPi)
                              .line(50.0)
                              .build(false));
  EXPECT_GT(path->project(5.0, 0.0).s_m, 50.0) << "the plain nearest point is the return pass";
  LockstepRig rig = make_rig(path, false, line({0.0, 0.0}, {200.0, 0.0}));
  ASSERT_TRUE(rig.run_until(standby, 50));
  rig.context.request = Request::kEngage;
  ASSERT_EQ(rig.step().refusal, Refusal::kNone);
  ASSERT_TRUE(engaged(rig.telemetry));
  const double x_t = rig.telemetry.estimate(control::kXt);
  EXPECT_NEAR(rig.telemetry.tractor_reference.y_m, -0.4, 1e-6) << "on pass 1";
  EXPECT_NEAR(rig.telemetry.tractor_reference.x_m, x_t, 0.1) << "beside the tractor";
  EXPECT_NEAR(rig.telemetry.path_progress.done_m, x_t + 5.0, 0.1);
  EXPECT_NEAR(rig.telemetry.trailer_reference.y_m, -0.4, 1e-6);
  for (int i = 0; i < 150; ++i) {
    rig.step();
    ASSERT_TRUE(engaged(rig.telemetry)) << i;
    ASSERT_LT(std::abs(rig.vehicle.plant_state().x(control::kPsiT)), 20.0 * kDegRad)
        << "heading east all along, " << i;
  }
  EXPECT_LT(rig.telemetry.tractor_error_m, 0.1) << "converged onto pass 1";
  EXPECT_NEAR(rig.vehicle.plant_state().x(control::kYt), -0.4, 0.1);
}

TEST(OpenPath, SteeringPushedOffThePathTripsOffPathWithinTheConfirmationTimePlusOnePeriod) {
  LockstepRig rig = make_rig(share(control::make_figure_eight()), true);
  ASSERT_TRUE(rig.run_until(engaged, 50));
  for (int i = 0; i < 100; ++i) rig.step();
  ASSERT_TRUE(engaged(rig.telemetry));
  // The tractor's steering fails to full left lock (its measured angle keeps being reported):
  // the vehicle turns off the path. (A trailer stuck at its 25 deg lock is not enough: the NMPC
  // holds the trailer 0.55 m off with the tractor, inside the limits.)
  rig.filter = [](Direction d, vio::CanFrame& f, double) {
    if (d != Direction::kToVehicle ||
        vio::decode_id(f.id).pgn != vio::pgn::kGuidanceSystemCommand) {
      return true;
    }
    auto c = vio::decode_guidance_system_command(f);
    if (!c.ok() || c.message.status != vio::CurvatureCommandStatus::kIntendedToSteer) return true;
    c.message.curvature_per_m = 0.5;  // tan(35 deg) / 1.4 m
    const vio::J1939Id id = vio::decode_id(f.id);
    f = vio::encode(c.message, id.source_address, id.destination_address).frame;
    return true;
  };
  const std::size_t pushed_at = rig.history.size();
  const SupervisorOptions limits;
  ASSERT_TRUE(rig.run_until([](const SampleTelemetry& t) { return !engaged(t); }, 300));
  const SampleTelemetry& trip = rig.telemetry;
  ASSERT_EQ(trip.state, SupervisorState::kSafeState);
  EXPECT_EQ(trip.trip_faults, fault::kOffPath);
  // The first sample whose estimate was outside the limits.
  std::size_t first_out = rig.history.size();
  for (std::size_t k = pushed_at; k < rig.history.size(); ++k) {
    const SampleTelemetry& t = rig.history[k];
    const bool out = t.tractor_error_m > limits.max_cross_track_m ||
                     t.trailer_error_m > limits.max_cross_track_m ||
                     std::abs(t.tractor_heading_error_rad) > limits.max_heading_error_rad ||
                     std::abs(t.trailer_heading_error_rad) > limits.max_heading_error_rad;
    if (out) {
      first_out = k;
      break;
    }
  }
  ASSERT_LT(first_out, rig.history.size());
  const double over_s =
      static_cast<double>(trip.started_ns - rig.history[first_out].started_ns) * 1e-9;
  std::printf("off path: pushed at sample %zu, first outside %zu, tripped %.2f s later\n",
              pushed_at, first_out, over_s);
  EXPECT_GE(over_s, limits.off_path_confirm_s - 1e-6) << "an outlier shorter than this is no fault";
  EXPECT_LE(over_s, limits.off_path_confirm_s + rig.loop.options().loop.period_s + 1e-6);
  // Every sample in between was outside: the trip is the confirmed condition.
  for (std::size_t k = first_out; k < rig.history.size(); ++k) {
    EXPECT_TRUE(rig.history[k].trailer_error_m > limits.max_cross_track_m ||
                std::abs(rig.history[k].trailer_heading_error_rad) > limits.max_heading_error_rad ||
                rig.history[k].tractor_error_m > limits.max_cross_track_m ||
                std::abs(rig.history[k].tractor_heading_error_rad) > limits.max_heading_error_rad)
        << k;
  }
  // The figures: in the telemetry, the state change and the fault event.
  EXPECT_NE(trip.off_path.body, Body::kNone);
  EXPECT_NEAR(trip.off_path.duration_s, over_s, 1e-6);
  EXPECT_EQ(trip.off_path.max_cross_track_m, limits.max_cross_track_m);
  const PathFigures& f = trip.off_path;
  EXPECT_TRUE(f.cross_track_m > f.max_cross_track_m ||
              std::abs(f.heading_error_rad) > f.max_heading_rad);
  const RuntimeEvent* changed = last_event(rig, EventKind::kStateChanged);
  ASSERT_NE(changed, nullptr);
  EXPECT_EQ(changed->to_state, SupervisorState::kSafeState);
  EXPECT_EQ(changed->faults, fault::kOffPath);
  EXPECT_EQ(changed->figures.body, f.body);
  EXPECT_EQ(changed->figures.cross_track_m, f.cross_track_m);
  const RuntimeEvent* raised = last_event(rig, EventKind::kFaultRaised);
  ASSERT_NE(raised, nullptr);
  EXPECT_EQ(raised->faults, fault::kOffPath);
  EXPECT_EQ(raised->figures.duration_s, f.duration_s);
  // The safe state on the bus, with the reason 1 + the fault's bit (14).
  const SampleResult& next = rig.step();
  EXPECT_EQ(heartbeat_of(next).state, vio::ControllerState::kSafeState);
  EXPECT_EQ(heartbeat_of(next).safe_state_reason, 14);
  EXPECT_EQ(rig.vehicle.steering().trailer_mode, vio::TrailerSteerMode::kHold);
  EXPECT_EQ(rig.telemetry.off_path.body, f.body) << "latched while in the safe state";
  EXPECT_EQ(rig.telemetry.faults & fault::kOffPath, 0u) << "not measured while not engaged";
  // A re-engage is refused while the vehicle is still off the path.
  rig.context.request = Request::kEngage;
  const SampleResult& again = rig.step();
  EXPECT_EQ(again.refusal, Refusal::kNotOnPath);
  EXPECT_GT(again.figures.cross_track_m + std::abs(again.figures.heading_error_rad), 0.5);
  // Acknowledged: standby, and the figures go with the safe state.
  rig.context.request = Request::kDisengage;
  rig.step();
  EXPECT_EQ(rig.telemetry.state, SupervisorState::kStandby);
  EXPECT_EQ(rig.telemetry.off_path.body, Body::kNone);
}

/// Largest |value| of `field` over the engaged samples of `rig`.
template <class F>
double max_engaged(const LockstepRig& rig, F field) {
  double m = 0.0;
  for (const SampleTelemetry& t : rig.history) {
    if (engaged(t)) m = std::max(m, std::abs(field(t)));
  }
  return m;
}

/// Drives the field pattern with `mode` from the start to its end: engaged all the way, no fault,
/// path_complete at the end; returns the samples at the completion.
void drive_field_pattern_to_its_end(LockstepRig& rig, const char* name) {
  ASSERT_TRUE(rig.run_until(engaged, 50)) << "never engaged";
  const std::size_t engaged_at = rig.history.size() - 1;
  const double length_m = rig.loop.path()->length_m();
  ASSERT_TRUE(rig.run_until([](const SampleTelemetry& t) { return !engaged(t); }, 4000))
      << "still engaged at the end";
  for (std::size_t k = engaged_at; k + 1 < rig.history.size(); ++k) {
    ASSERT_TRUE(engaged(rig.history[k])) << "sample " << k;
    ASSERT_EQ(rig.history[k].faults, 0u) << "sample " << k;
  }
  const SampleTelemetry& end = rig.telemetry;
  EXPECT_EQ(end.state, SupervisorState::kStandby) << "handed back, not a safe state";
  EXPECT_EQ(end.trip_faults, 0u);
  EXPECT_TRUE(end.path_complete);
  EXPECT_LE(end.path_progress.remaining_m, rig.loop.options().path_end_tolerance_m);
  EXPECT_NEAR(end.path_progress.done_m, length_m, rig.loop.options().path_end_tolerance_m);
  const RuntimeEvent* complete = last_event(rig, EventKind::kPathComplete);
  ASSERT_NE(complete, nullptr);
  EXPECT_EQ(complete->sample_index, end.index);
  EXPECT_EQ(complete->figures.body, Body::kTractor);
  EXPECT_LE(complete->figures.remaining_m, rig.loop.options().path_end_tolerance_m);
  const RuntimeEvent* changed = last_event(rig, EventKind::kStateChanged);
  ASSERT_NE(changed, nullptr);
  EXPECT_EQ(changed->sample_index, end.index);
  EXPECT_EQ(changed->from_state, SupervisorState::kEngaged);
  EXPECT_EQ(changed->to_state, SupervisorState::kStandby);
  EXPECT_TRUE(changed->path_complete);
  EXPECT_LT(complete - rig.events.data(), changed - rig.events.data()) << "path_complete first";
  // The last 3 s (the horizon reaching past the end) on the last pass, a straight: the steering
  // stays straight too, no turning towards the end point.
  double last_command_rad = 0.0;
  for (std::size_t k = rig.history.size() - 31; k + 1 < rig.history.size(); ++k) {
    last_command_rad = std::max({last_command_rad, std::abs(rig.history[k].command.tractor_rad),
                                 std::abs(rig.history[k].command.trailer_rad)});
  }
  EXPECT_LT(last_command_rad, 3.0 * kDegRad);
  const control::RunMetrics m = rig.vehicle.summary().metrics;
  std::printf(
      "%s field pattern (%.1f m) on wet grass, TRUE errors mean/max (m): tractor straight "
      "%.3f/%.3f curved %.3f/%.3f, trailer straight %.3f/%.3f curved %.3f/%.3f; estimated max "
      "distance %.3f/%.3f m, max heading error %.1f/%.1f deg (tractor/trailer); %zu samples; "
      "largest steering command in the last 3 s %.2f deg\n",
      name, length_m, m.errors.tractor_straight.mean_m, m.errors.tractor_straight.max_m,
      m.errors.tractor_curved.mean_m, m.errors.tractor_curved.max_m,
      m.errors.trailer_straight.mean_m, m.errors.trailer_straight.max_m,
      m.errors.trailer_curved.mean_m, m.errors.trailer_curved.max_m,
      max_engaged(rig, [](const SampleTelemetry& t) { return t.tractor_error_m; }),
      max_engaged(rig, [](const SampleTelemetry& t) { return t.trailer_error_m; }),
      max_engaged(rig, [](const SampleTelemetry& t) { return t.tractor_heading_error_rad; }) /
          kDegRad,
      max_engaged(rig, [](const SampleTelemetry& t) { return t.trailer_heading_error_rad; }) /
          kDegRad,
      rig.history.size(), last_command_rad / kDegRad);
  // The estimate never comes near the off-path limits (so the fault never trips on it).
  const SupervisorOptions limits;
  EXPECT_LT(max_engaged(rig,
                        [](const SampleTelemetry& t) {
                          return std::max(t.tractor_error_m, t.trailer_error_m);
                        }),
            0.75 * limits.max_cross_track_m);
  EXPECT_LT(max_engaged(rig,
                        [](const SampleTelemetry& t) {
                          return std::max(std::abs(t.tractor_heading_error_rad),
                                          std::abs(t.trailer_heading_error_rad));
                        }),
            0.75 * limits.max_heading_error_rad);
  // Bounded on the 4 m bulb turns: far inside the 1 m off-path limit.
  EXPECT_LT(m.errors.tractor_curved.max_m, 0.5);
  EXPECT_LT(m.errors.trailer_curved.max_m, 0.5);
  EXPECT_LT(m.errors.tractor_straight.mean_m, 0.1);
  EXPECT_LT(m.errors.trailer_straight.mean_m, 0.1);
}

TEST(OpenPath, AFieldPatternIsDrivenToItsEndThenTheVehicleStopsAndTheEngagementIsRefused) {
  const auto pattern = share(field_pattern(4));
  LockstepRig rig = make_rig(pattern, true);
  rig.history.reserve(4000);
  ASSERT_NO_FATAL_FAILURE(drive_field_pattern_to_its_end(rig, "centralized"));
  // Progress on the way: time to go = remaining / (mu v) with the estimated mu.
  const SampleTelemetry& mid = rig.history[rig.history.size() / 2];
  EXPECT_NEAR(mid.path_progress.done_m + mid.path_progress.remaining_m, pattern->length_m(), 1e-9);
  EXPECT_NEAR(mid.path_progress.time_to_go_s,
              mid.path_progress.remaining_m / (mid.slip.mu * rig.loop.options().speed_mps), 1e-9);
  // The hand-back on the bus: not intended to steer, trailer disengaged, heartbeat standby with
  // the reason "path complete"; the vehicle stops where a driver would.
  const SampleResult& r = rig.step();
  EXPECT_EQ(heartbeat_of(r).state, vio::ControllerState::kStandby);
  EXPECT_EQ(heartbeat_of(r).safe_state_reason, vio::kReasonPathComplete);
  const auto g = vio::decode_guidance_system_command(r.frames.frames[0]);
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g.message.status, vio::CurvatureCommandStatus::kNotIntendedToSteer);
  for (int i = 0; i < 25; ++i) rig.step();
  EXPECT_TRUE(rig.vehicle.stopped_at_path_end());
  EXPECT_EQ(rig.vehicle.speed_mps(), 0.0);
  EXPECT_EQ(rig.vehicle.steering().trailer_mode, vio::TrailerSteerMode::kDisengaged);
  const control::PathPoint end = pattern->at(pattern->length_m());
  const double past_end_m = std::hypot(rig.vehicle.plant_state().x(control::kXt) - end.x_m,
                                       rig.vehicle.plant_state().x(control::kYt) - end.y_m);
  std::printf("stopped %.2f m from the end point\n", past_end_m);
  EXPECT_LT(past_end_m, 1.0) << "the hand-back and a 1 m/s^2 stop";
  // Still standby, no fault (the estimator keeps running at standstill).
  for (int i = 0; i < 30; ++i) {
    rig.step();
    EXPECT_EQ(rig.telemetry.state, SupervisorState::kStandby) << i;
    EXPECT_EQ(rig.telemetry.faults, 0u) << i;
    EXPECT_TRUE(rig.telemetry.path_complete);
  }
  // Engaging again on the completed path is refused, with where the tractor is.
  rig.context.request = Request::kEngage;
  const SampleResult& refused = rig.step();
  EXPECT_EQ(refused.refusal, Refusal::kPathComplete);
  EXPECT_EQ(refused.figures.body, Body::kTractor);
  EXPECT_LE(refused.figures.remaining_m, rig.loop.options().path_end_tolerance_m);

  // A path activated from where it stands: the reason leaves the bus, and engaging drives on.
  const double psi = rig.telemetry.estimate(control::kPsiT);
  const Eigen::Vector2d at(rig.telemetry.estimate(control::kXt),
                           rig.telemetry.estimate(control::kYt));
  const Eigen::Vector2d heading(std::cos(psi), std::sin(psi));
  auto onward = rig.loop.make_path_switch(line(at - 5.0 * heading, at + 60.0 * heading));
  rig.context.path_switch = onward.get();
  const SampleResult& switched = rig.step();
  rig.context.path_switch = nullptr;
  ASSERT_TRUE(onward->applied);
  EXPECT_EQ(heartbeat_of(switched).safe_state_reason, 0);
  EXPECT_FALSE(rig.telemetry.path_complete);
  EXPECT_TRUE(rig.vehicle.stopped_at_path_end()) << "the driver waits for guidance";
  rig.context.request = Request::kEngage;
  EXPECT_EQ(rig.step().refusal, Refusal::kNone);
  for (int i = 0; i < 30; ++i) rig.step();
  EXPECT_TRUE(engaged(rig.telemetry));
  EXPECT_FALSE(rig.vehicle.stopped_at_path_end());
  EXPECT_GT(rig.vehicle.speed_mps(), 0.9);
}

TEST(OpenPath, TheOtherStructuresDriveTheFieldPatternToItsEndToo) {
  for (const Mode mode : {Mode::kDecentralized, Mode::kDistributed}) {
    SCOPED_TRACE(std::string(to_string(mode)));
    LockstepRig rig = make_rig(share(field_pattern(4)), true, nullptr, mode);
    rig.history.reserve(4000);
    ASSERT_NO_FATAL_FAILURE(
        drive_field_pattern_to_its_end(rig, std::string(to_string(mode)).c_str()));
  }
}

TEST(OpenPath, WetGrassLapsOfTheFigureEightStayInsideTheOffPathLimits) {
  const SupervisorOptions limits;
  for (const Mode mode : {Mode::kCentralized, Mode::kDecentralized, Mode::kDistributed}) {
    SCOPED_TRACE(std::string(to_string(mode)));
    LockstepRig rig = make_rig(share(control::make_figure_eight()), true, nullptr, mode);
    rig.history.reserve(2000);
    ASSERT_TRUE(rig.run_until(engaged, 50));
    const std::size_t engaged_at = rig.history.size() - 1;
    while (rig.vehicle.laps() < 1.0 && rig.history.size() < 2500) rig.step();
    ASSERT_GE(rig.vehicle.laps(), 1.0);
    for (std::size_t k = engaged_at; k < rig.history.size(); ++k) {
      ASSERT_TRUE(engaged(rig.history[k])) << k;
      ASSERT_EQ(rig.history[k].faults, 0u) << k;
    }
    const double tractor_m =
        max_engaged(rig, [](const SampleTelemetry& t) { return t.tractor_error_m; });
    const double trailer_m =
        max_engaged(rig, [](const SampleTelemetry& t) { return t.trailer_error_m; });
    const double tractor_rad =
        max_engaged(rig, [](const SampleTelemetry& t) { return t.tractor_heading_error_rad; });
    const double trailer_rad =
        max_engaged(rig, [](const SampleTelemetry& t) { return t.trailer_heading_error_rad; });
    std::printf(
        "%s figure-8 lap on wet grass: estimated max distance %.3f/%.3f m, max heading "
        "error %.1f/%.1f deg (tractor/trailer)\n",
        std::string(to_string(mode)).c_str(), tractor_m, trailer_m, tractor_rad / kDegRad,
        trailer_rad / kDegRad);
    // At most half of either limit: a margin of two.
    EXPECT_LT(std::max(tractor_m, trailer_m), 0.5 * limits.max_cross_track_m);
    EXPECT_LT(std::max(tractor_rad, trailer_rad), 0.5 * limits.max_heading_error_rad);
  }
}

TEST(OpenPath, RunSampleDoesNotAllocateFromAcquisitionToTheEndOfThePath) {
  // Standby with re-acquisition every sample; engagements refused outside the window (the
  // nearest-point figures), granted, ended at the end of the path; refusals on the completed
  // path. Counted sample by sample (the rig's own vectors are reserved).
  LockstepRig far = make_rig(line({0.0, 8.0}, {25.0, 8.0}), false, line({0.0, 0.0}, {100.0, 0.0}));
  LockstepRig near = make_rig(line({0.0, 0.0}, {25.0, 0.0}), false);
  long allocations = 0;
  int refusals = 0;
  for (LockstepRig* rig : {&far, &near}) {
    rig->history.reserve(1000);
    rig->events.reserve(1000);
    ASSERT_TRUE(rig->run_until(standby, 50));
    for (int i = 0; i < 300; ++i) {
      if (rig->telemetry.state == SupervisorState::kStandby)
        rig->context.request = Request::kEngage;
      hitch::testing::AllocationCounter counter;
      const SampleResult& r = rig->step();
      allocations += counter.count();
      refusals += r.refusal != Refusal::kNone ? 1 : 0;
    }
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(far.events.back().refusal, Refusal::kNotOnPath);
  EXPECT_NE(last_event(near, EventKind::kPathComplete), nullptr);
  EXPECT_EQ(near.events.back().refusal, Refusal::kPathComplete);
  EXPECT_GT(refusals, 300);
}

TEST(OpenPath, AVehicleMovedWhileNotSteeringRestartsTheEstimatorAndEngagesAfterItsWarmUp) {
  // The driver brings the vehicle to the start of another field's pattern (50 m away) while
  // guidance is disengaged and the loop follows that pattern.
  const std::shared_ptr<const control::Path> here = line({0.0, 0.0}, {60.0, 0.0});
  control::HeadlandPatternOptions pattern;
  pattern.passes = 2;
  pattern.start = control::Pose2{0.0, 50.0, 0.0};
  const std::shared_ptr<const control::Path> there = share(control::make_headland_pattern(pattern));
  LockstepRig rig = make_rig(here, true);
  ASSERT_TRUE(rig.run_until(engaged, 50));
  rig.context.request = Request::kDisengage;
  ASSERT_TRUE(rig.run_until(standby, 5));
  std::unique_ptr<PathSwitch> sw = rig.loop.make_path_switch(there);
  rig.context.path_switch = sw.get();
  rig.step();
  rig.context.path_switch = nullptr;
  ASSERT_TRUE(sw->applied);
  // Not on the new path: engaging is refused (the vehicle is still where it was).
  rig.context.request = Request::kEngage;
  rig.step();
  EXPECT_FALSE(engaged(rig.telemetry));
  const std::size_t before_move = rig.events.size();
  rig.vehicle.relocate(there, 5.0);

  // The next fixes are far from the estimate: the estimator starts again on them.
  ASSERT_TRUE(rig.run_until(
      [&](const SampleTelemetry&) {
        return last_event(rig, EventKind::kEstimatorRestarted) != nullptr &&
               rig.events.size() > before_move;
      },
      3));
  const RuntimeEvent* restart = last_event(rig, EventKind::kEstimatorRestarted);
  EXPECT_GT(restart->distance_m, 30.0);
  // During the warm-up an engage request is refused as initialising ...
  rig.context.request = Request::kEngage;
  EXPECT_EQ(rig.step().refusal, Refusal::kInitialising);
  // ... and after it accepted: the estimate is where the vehicle is, on the new path.
  for (int i = 0; i < 15; ++i) rig.step();
  rig.context.request = Request::kEngage;
  const Refusal refusal = rig.step().refusal;
  ASSERT_TRUE(engaged(rig.telemetry)) << "refusal " << to_string(refusal);
  const control::State& x = rig.vehicle.plant_state().x;
  EXPECT_LT(std::hypot(rig.telemetry.estimate(control::kXt) - x(control::kXt),
                       rig.telemetry.estimate(control::kYt) - x(control::kYt)),
            0.1);
  for (int i = 0; i < 100; ++i) rig.step();
  EXPECT_TRUE(engaged(rig.telemetry));
  EXPECT_LT(rig.telemetry.tractor_error_m, 0.1);
}

TEST(OpenPath, AJumpOfTheFixesWhileEngagedIsTheSupervisorsBusinessNotARestart) {
  LockstepRig rig = make_rig(line({0.0, 0.0}, {60.0, 0.0}), true);
  ASSERT_TRUE(rig.run_until(engaged, 50));
  for (int i = 0; i < 10; ++i) rig.step();
  // Every GNSS fix from now on 5 m north of the truth.
  rig.filter = [](Direction d, vio::CanFrame& f, double) {
    if (d != Direction::kToController ||
        vio::decode_id(f.id).pgn != vio::pgn::kPositionRapidUpdate) {
      return true;
    }
    const auto p = vio::decode_position_rapid_update(f);
    if (!p.ok()) return true;
    vio::PositionRapidUpdate moved = p.message;
    moved.latitude_deg += 5.0 / 111320.0;
    const auto e = vio::encode(moved, p.id.source_address);
    if (e.ok()) {
      const std::int64_t t = f.timestamp_ns;
      f = e.frame;
      f.timestamp_ns = t;
    }
    return true;
  };
  // Engaged, the estimate follows the fixes off the path, and the off-path fault trips after
  // its confirmation time; the estimator was not restarted while steering.
  ASSERT_TRUE(rig.run_until(
      [](const SampleTelemetry& t) { return t.state == SupervisorState::kSafeState; }, 20));
  EXPECT_EQ(rig.telemetry.trip_faults, fault::kOffPath);
  const std::uint64_t tripped_at = rig.telemetry.index;
  for (int i = 0; i < 5; ++i) rig.step();
  for (const RuntimeEvent& e : rig.events) {
    if (e.kind == EventKind::kEstimatorRestarted) {
      EXPECT_GE(e.sample_index, tripped_at);
    }
  }
}

}  // namespace
}  // namespace hitch::runtime
