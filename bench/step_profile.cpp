/// \file
/// hitch_step_profile: the centralized RTI controller in a closed loop on the simulated plant
/// (figure-8, wet-grass, seed 1), for callgrind's instruction count per controller step
/// (deploy/callgrind-step.sh). After `warmup` samples, collection is toggled on around
/// controller->step() only (CALLGRIND_TOGGLE_COLLECT; run with --collect-atstart=no), for
/// `samples` samples: the count then covers exactly K steps (prepare + feedback), not the
/// plant, the references or start-up. Toggling collection is cheap, unlike switching the
/// instrumentation (which flushes callgrind's code cache). Without valgrind the client
/// requests are no-ops.
///
/// The controller sees the true plant state and nominal slip (no estimator): the count is the
/// controller's alone and does not move when the estimator changes.
///
/// Usage: hitch_step_profile [warmup] [samples] [horizon_steps] [riccati|condensed]
/// (defaults 300 200 30 riccati). Prints the number of instrumented steps.

#include <valgrind/callgrind.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <string>

#include "hitch/control/controllers/nmpc_controllers.hpp"
#include "hitch/control/path/figure_eight.hpp"
#include "hitch/control/path/horizon_reference.hpp"
#include "hitch/control/sim/plant.hpp"
#include "hitch/control/sim/scenario.hpp"

namespace {

using namespace hitch::control;

struct ProfileArgs {
  int warmup = 300;
  int samples = 200;
  int horizon_steps = 30;
  RtiQpMethod qp = RtiQpMethod::kRiccati;
  /// The prediction model: "default" (steered axle, six states), "lag" (steered axle with the
  /// actuators' lag states, eight) or "paper" (eq. 1, six states).
  std::string model = "default";
};

ProfileArgs parse(int argc, char** argv) {
  ProfileArgs a;
  if (argc > 1) a.warmup = std::atoi(argv[1]);
  if (argc > 2) a.samples = std::atoi(argv[2]);
  if (argc > 3) a.horizon_steps = std::atoi(argv[3]);
  if (argc > 4) {
    const auto qp = parse_rti_qp_method(argv[4]);
    if (!qp) throw std::invalid_argument(std::string("unknown QP method '") + argv[4] + "'");
    a.qp = *qp;
  }
  if (argc > 5) a.model = argv[5];
  if (a.model != "default" && a.model != "lag" && a.model != "paper") {
    throw std::invalid_argument("unknown model '" + a.model + "' (default, lag, paper)");
  }
  if (a.warmup < 0 || a.samples < 1 || a.horizon_steps < 1) {
    throw std::invalid_argument("need warmup >= 0, samples >= 1, horizon_steps >= 1");
  }
  return a;
}

/// The plant, the references and the controller of a closed loop: measure, references, step.
struct Loop {
  explicit Loop(const ProfileArgs& a)
      : scenario(scenario_by_name("wet-grass")),
        path(std::make_shared<const Path>(make_figure_eight())),
        tractor_tracker(path, reference_options(a)),
        trailer_tracker(path, reference_options(a)),
        tractor_ref(a.horizon_steps),
        trailer_ref(a.horizon_steps),
        plant(scenario, 1),
        output(a.horizon_steps) {
    ControllerOptions o;
    o.structure = ControllerStructure::kCentralized;
    o.solver = SolverKind::kRti;
    o.rti.qp = a.qp;
    o.horizon.horizon_steps = a.horizon_steps;
    o.model.actuator_lag = a.model == "lag";
    if (a.model == "paper") o.model.kinematics = PredictionKinematics::kPaper;
    controller = make_controller(o, nullptr);  // no clock: nothing but the solver is counted

    const PathPoint start = path->at(5.0);
    const VehicleGeometry& g = scenario.geometry;
    const double behind_m = g.hitch_offset_m + g.trailer_drawbar_m;
    tractor_tracker.reset_at(start.s_m);
    trailer_tracker.reset_at(start.s_m - behind_m);
    plant.reset(Pose2{start.x_m, start.y_m, start.tangent_rad}, start.tangent_rad);
  }

  HorizonReferenceOptions reference_options(const ProfileArgs& a) const {
    HorizonReferenceOptions r;
    r.horizon_steps = a.horizon_steps;
    r.dt_s = HorizonOptions{}.dt_s;
    r.speed_mps = scenario.speed_mps;
    return r;
  }

  /// Inputs of the next sample from the plant.
  ControllerInput next_input() {
    ControllerInput in;
    in.estimate = plant.state().x;
    in.measured_steer_rad = plant.measure().steer_rad;
    tractor_tracker.update(in.estimate(kXt), in.estimate(kYt), in.estimate(kPsiT), tractor_ref);
    trailer_tracker.update(in.estimate(kXi), in.estimate(kYi), in.estimate(kPsiI), trailer_ref);
    in.tractor_reference = &tractor_ref;
    in.trailer_reference = &trailer_ref;
    return in;
  }

  ScenarioOptions scenario;
  std::shared_ptr<const Path> path;
  BodyReferenceTracker tractor_tracker, trailer_tracker;
  HorizonReference tractor_ref, trailer_ref;
  PlantSimulator plant;
  std::unique_ptr<Controller> controller;
  ControllerOutput output;
};

}  // namespace

int main(int argc, char** argv) {
  try {
    const ProfileArgs a = parse(argc, argv);
    Loop loop(a);
    int failures = 0;
    for (int k = 0; k < a.warmup + a.samples; ++k) {
      const ControllerInput in = loop.next_input();
      const bool counted = k >= a.warmup;
      if (counted) CALLGRIND_TOGGLE_COLLECT;
      loop.controller->step(in, loop.output);
      if (counted) CALLGRIND_TOGGLE_COLLECT;
      if (counted && !loop.output.all_converged) ++failures;
      loop.plant.step(loop.output.command, HorizonOptions{}.dt_s);
    }
    std::printf("instrumented steps: %d (after %d warm-up samples; N = %d, qp %s)\n", a.samples,
                a.warmup, a.horizon_steps, std::string(to_string(a.qp)).c_str());
    std::printf("steps without a successful solve: %d\n", failures);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hitch_step_profile: error: %s\n", e.what());
    return 2;
  }
}
