// The safety supervisor as a pure state machine.

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "hitch/runtime/supervisor.hpp"

namespace hitch::runtime {
namespace {

SupervisorInput healthy() {
  SupervisorInput in;
  in.tractor_gnss_age_s = in.trailer_gnss_age_s = 0.01;
  in.tractor_steer_age_s = in.trailer_feedback_age_s = 0.05;
  in.estimator_warmed_up = true;
  in.mode = Mode::kCentralized;
  return in;
}

Supervisor engaged_supervisor() {
  Supervisor s(SupervisorOptions{});
  s.update(healthy(), Request::kNone);
  EXPECT_EQ(s.state(), SupervisorState::kStandby);
  EXPECT_EQ(s.update(healthy(), Request::kEngage).refusal, Refusal::kNone);
  EXPECT_EQ(s.state(), SupervisorState::kEngaged);
  return s;
}

TEST(FaultNames, SetBitsInBitOrderOrNone) {
  EXPECT_EQ(fault::names(0), "none");
  EXPECT_EQ(fault::names(fault::kOffPath | fault::kTractorGnssStale),
            "tractor_gnss_stale,off_path");
  EXPECT_EQ(fault::names(fault::kWatchdog), "watchdog");
  std::uint32_t all = 0;
  for (int bit = 0; bit < fault::kCount; ++bit) all |= 1u << bit;
  const std::string every = fault::names(all);
  EXPECT_EQ(std::count(every.begin(), every.end(), ','), fault::kCount - 1);
  EXPECT_EQ(every.find("none"), std::string::npos);
}

TEST(Supervisor, WaitsForTheEstimatorThenEngagesOnRequestOnly) {
  Supervisor s(SupervisorOptions{});
  SupervisorInput in = healthy();
  in.estimator_warmed_up = false;
  EXPECT_EQ(s.update(in, Request::kEngage).refusal, Refusal::kInitialising);
  EXPECT_EQ(s.state(), SupervisorState::kInitialising);
  const SupervisorDecision d = s.update(healthy(), Request::kNone);
  EXPECT_EQ(d.state, SupervisorState::kStandby);
  EXPECT_FALSE(d.steer);
  EXPECT_TRUE(s.update(healthy(), Request::kEngage).steer);
}

TEST(Supervisor, RefusesToEngageWithAReason) {
  Supervisor s(SupervisorOptions{});
  s.update(healthy(), Request::kNone);
  SupervisorInput off = healthy();
  off.mode = Mode::kOff;
  EXPECT_EQ(s.update(off, Request::kEngage).refusal, Refusal::kModeOff);
  SupervisorInput lockout = healthy();
  lockout.operator_lockout = true;
  const SupervisorDecision d = s.update(lockout, Request::kEngage);
  EXPECT_EQ(d.refusal, Refusal::kFaultActive);
  EXPECT_EQ(d.faults, fault::kOperatorLockout);
  EXPECT_EQ(s.state(), SupervisorState::kStandby);
  EXPECT_EQ(s.update(healthy(), Request::kDisengage).refusal, Refusal::kNotEngaged);
}

TEST(Supervisor, EveryFaultTripsTheSafeStateWhileEngaged) {
  struct Case {
    const char* name;
    void (*apply)(SupervisorInput&);
    std::uint32_t bit;
  };
  const Case cases[] = {
      {"tractor gnss", [](SupervisorInput& i) { i.tractor_gnss_age_s = 0.31; },
       fault::kTractorGnssStale},
      {"trailer gnss", [](SupervisorInput& i) { i.trailer_gnss_age_s = 0.31; },
       fault::kTrailerGnssStale},
      {"tractor steer", [](SupervisorInput& i) { i.tractor_steer_age_s = 0.31; },
       fault::kTractorSteerStale},
      {"trailer feedback", [](SupervisorInput& i) { i.trailer_feedback_age_s = 1e9; },
       fault::kTrailerFeedbackStale},
      {"e2e", [](SupervisorInput& i) { i.e2e_errors_in_window = 6; }, fault::kE2eErrors},
      {"bus off", [](SupervisorInput& i) { i.bus_state = vio::BusState::kBusOff; }, fault::kBusOff},
      {"peer down", [](SupervisorInput& i) { i.bus_state = vio::BusState::kDown; }, fault::kBusOff},
      {"lockout", [](SupervisorInput& i) { i.operator_lockout = true; }, fault::kOperatorLockout},
      {"not ready", [](SupervisorInput& i) { i.steering_ready = false; }, fault::kSteeringNotReady},
      {"actuator", [](SupervisorInput& i) { i.trailer_actuator_fault = true; },
       fault::kTrailerActuatorFault},
      {"solver", [](SupervisorInput& i) { i.consecutive_fallbacks = 4; }, fault::kSolverFailure},
      {"estimator", [](SupervisorInput& i) { i.estimator_ok = false; }, fault::kEstimatorFailure},
      {"watchdog", [](SupervisorInput& i) { i.watchdog_tripped = true; }, fault::kWatchdog},
      {"send", [](SupervisorInput& i) { i.send_failed = true; }, fault::kSendFailure},
      {"off path", [](SupervisorInput& i) { i.off_path = true; }, fault::kOffPath},
      {"nan age", [](SupervisorInput& i) { i.tractor_gnss_age_s = 0.0 / 0.0; },
       fault::kTractorGnssStale},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    Supervisor s = engaged_supervisor();
    SupervisorInput in = healthy();
    c.apply(in);
    const SupervisorDecision d = s.update(in, Request::kNone);
    EXPECT_EQ(d.state, SupervisorState::kSafeState);
    EXPECT_FALSE(d.steer);
    EXPECT_EQ(d.trip_faults, c.bit);
    EXPECT_FALSE(fault::name(c.bit).empty());
    // Latched: the fault clearing does not resume steering by itself...
    EXPECT_EQ(s.update(healthy(), Request::kNone).state, SupervisorState::kSafeState);
    // ...an explicit re-engage does.
    const SupervisorDecision again = s.update(healthy(), Request::kEngage);
    EXPECT_EQ(again.refusal, Refusal::kNone);
    EXPECT_TRUE(again.steer);
    EXPECT_EQ(again.trip_faults, 0u);
  }
}

TEST(Supervisor, AgeLimitsAreInclusive) {
  Supervisor s = engaged_supervisor();
  SupervisorInput in = healthy();
  in.tractor_gnss_age_s = 0.3;
  EXPECT_EQ(s.update(in, Request::kNone).state, SupervisorState::kEngaged);
}

TEST(Supervisor, SolverLadderAllowsThreeFallbacksThenActs) {
  Supervisor s = engaged_supervisor();
  SupervisorInput in = healthy();
  for (int k = 1; k <= 3; ++k) {
    in.consecutive_fallbacks = k;
    EXPECT_TRUE(s.update(in, Request::kNone).steer) << k;
  }
  in.consecutive_fallbacks = 4;
  const SupervisorDecision d = s.update(in, Request::kNone);
  EXPECT_FALSE(d.steer);
  EXPECT_EQ(d.trip_faults, fault::kSolverFailure);
}

TEST(Supervisor, SolverFailuresDoNotBlockEngagingFromStandby) {
  Supervisor s(SupervisorOptions{});
  s.update(healthy(), Request::kNone);
  SupervisorInput in = healthy();
  in.consecutive_fallbacks = 10;  // not steering: the plan is not sent
  EXPECT_EQ(s.update(in, Request::kEngage).refusal, Refusal::kNone);
}

TEST(Supervisor, ReEngageIsRefusedWhileTheFaultPersistsAndDisengageAcknowledges) {
  Supervisor s = engaged_supervisor();
  SupervisorInput stale = healthy();
  stale.trailer_gnss_age_s = 0.5;
  s.update(stale, Request::kNone);
  const SupervisorDecision d = s.update(stale, Request::kEngage);
  EXPECT_EQ(d.refusal, Refusal::kFaultActive);
  EXPECT_EQ(d.state, SupervisorState::kSafeState);
  EXPECT_EQ(s.update(stale, Request::kDisengage).state, SupervisorState::kStandby);
}

TEST(Supervisor, ModeOffWhileEngagedDisengagesWithoutAFault) {
  Supervisor s = engaged_supervisor();
  SupervisorInput off = healthy();
  off.mode = Mode::kOff;
  const SupervisorDecision d = s.update(off, Request::kNone);
  EXPECT_EQ(d.state, SupervisorState::kStandby);
  EXPECT_EQ(d.trip_faults, 0u);
}

TEST(Supervisor, EngagingNeedsTheVehicleOnThePathAndNotAtItsEnd) {
  Supervisor s(SupervisorOptions{});
  s.update(healthy(), Request::kNone);
  SupervisorInput away = healthy();
  away.on_path = false;
  EXPECT_EQ(s.update(away, Request::kEngage).refusal, Refusal::kNotOnPath);
  EXPECT_EQ(s.state(), SupervisorState::kStandby);
  SupervisorInput end = healthy();
  end.at_path_end = true;
  EXPECT_EQ(s.update(end, Request::kEngage).refusal, Refusal::kPathComplete);
  end.on_path = false;  // at the end and off it: the end is the first thing to say
  EXPECT_EQ(s.update(end, Request::kEngage).refusal, Refusal::kPathComplete);
  SupervisorInput faulty = away;
  faulty.operator_lockout = true;  // a fault comes first
  EXPECT_EQ(s.update(faulty, Request::kEngage).refusal, Refusal::kFaultActive);
  EXPECT_EQ(s.update(healthy(), Request::kEngage).refusal, Refusal::kNone);
  // Once engaged, the acquisition window no longer matters (the off-path limits do).
  EXPECT_EQ(s.update(away, Request::kNone).state, SupervisorState::kEngaged);
  // Re-engaging from the safe state needs the window too.
  SupervisorInput off = healthy();
  off.off_path = true;
  EXPECT_EQ(s.update(off, Request::kNone).state, SupervisorState::kSafeState);
  EXPECT_EQ(s.update(away, Request::kEngage).refusal, Refusal::kNotOnPath);
  EXPECT_EQ(s.update(healthy(), Request::kEngage).refusal, Refusal::kNone);
}

TEST(Supervisor, TheEndOfThePathHandsBackToStandbyNotTheSafeState) {
  Supervisor s = engaged_supervisor();
  SupervisorInput end = healthy();
  end.at_path_end = true;
  const SupervisorDecision d = s.update(end, Request::kNone);
  EXPECT_TRUE(d.completed);
  EXPECT_TRUE(d.changed());
  EXPECT_EQ(d.state, SupervisorState::kStandby);
  EXPECT_FALSE(d.steer);
  EXPECT_EQ(d.trip_faults, 0u);
  EXPECT_FALSE(s.update(end, Request::kNone).completed) << "once";
  // A fault at the same sample wins: the safe state.
  Supervisor t = engaged_supervisor();
  SupervisorInput both = end;
  both.bus_state = vio::BusState::kBusOff;
  const SupervisorDecision e = t.update(both, Request::kNone);
  EXPECT_EQ(e.state, SupervisorState::kSafeState);
  EXPECT_FALSE(e.completed);
}

TEST(Supervisor, RejectsInvalidOptions) {
  SupervisorOptions o;
  o.max_gnss_age_s = -1.0;
  EXPECT_THROW(Supervisor{o}, std::invalid_argument);
  for (auto set : {+[](SupervisorOptions& x) { x.max_cross_track_m = 0.0; },
                   +[](SupervisorOptions& x) { x.max_heading_error_rad = 4.0; },
                   +[](SupervisorOptions& x) { x.off_path_confirm_s = -0.1; }}) {
    SupervisorOptions bad;
    set(bad);
    EXPECT_THROW(Supervisor{bad}, std::invalid_argument);
  }
}

}  // namespace
}  // namespace hitch::runtime
