// The real-time path does not allocate: every heap allocation of this test binary (malloc and
// friends, hence operator new and Eigen) is counted while a flag is set, and a few hundred
// closed-loop samples of every structure on the RTI solvers (prepare, feedback and the plan shift
// inside them) must count zero.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <tuple>

#include "hitch/control/controllers/nmpc_controllers.hpp"
#include "hitch/control/estimator/moving_horizon_estimator.hpp"
#include "hitch/control/path/figure_eight.hpp"
#include "hitch/control/path/horizon_reference.hpp"
#include "hitch/control/sim/plant.hpp"
#include "support/count_allocations.hpp"

namespace hitch::control {
namespace {

using testing::AllocationCounter;

TEST(AllocationCounter, SeesOperatorNewAndEigenAllocations) {  // the instrument itself works
  long with_new = 0, with_eigen = 0;
  {
    AllocationCounter counter;
    auto* v = new std::vector<double>(100);
    with_new = counter.count();
    delete v;
  }
  {
    AllocationCounter counter;
    Eigen::MatrixXd m = Eigen::MatrixXd::Identity(30, 30);
    with_eigen = counter.count();
    EXPECT_EQ(m(3, 3), 1.0);
  }
  EXPECT_GE(with_new, 2);
  EXPECT_GE(with_eigen, 1);
}

class NoAllocation : public ::testing::TestWithParam<std::tuple<ControllerStructure, RtiQpMethod>> {
};

TEST_P(NoAllocation, RtiSamplesDoNotAllocate) {
  const ScenarioOptions scenario = scenario_by_name("wet-grass");
  ControllerOptions options;
  options.structure = std::get<0>(GetParam());
  options.solver = SolverKind::kRti;
  options.rti.qp = std::get<1>(GetParam());
  const auto path = std::make_shared<const Path>(make_figure_eight());
  HorizonReferenceOptions ref_options;
  BodyReferenceTracker tractor_tracker(path, ref_options), trailer_tracker(path, ref_options);
  HorizonReference tractor_ref(options.horizon.horizon_steps);
  HorizonReference trailer_ref(options.horizon.horizon_steps);
  const PathPoint start = path->at(5.0);
  tractor_tracker.reset_at(start.s_m);
  trailer_tracker.reset_at(start.s_m - 2.4);
  PlantSimulator plant(scenario, 3);
  plant.reset(Pose2{start.x_m, start.y_m, start.tangent_rad}, start.tangent_rad);
  auto controller = make_controller(options, nullptr);
  ControllerOutput out(options.horizon.horizon_steps);

  long allocations = 0;
  int converged = 0;
  for (int k = 0; k < 400; ++k) {  // 40 s: straights and a curve of the figure-8
    const PlantMeasurement m = plant.measure();
    ControllerInput in;
    in.estimate << m.tractor_position_m, m.tractor_yaw_rad, m.trailer_position_m, m.trailer_yaw_rad;
    in.measured_steer_rad = m.steer_rad;
    tractor_tracker.update(in.estimate(kXt), in.estimate(kYt), in.estimate(kPsiT), tractor_ref);
    trailer_tracker.update(in.estimate(kXi), in.estimate(kYi), in.estimate(kPsiI), trailer_ref);
    in.tractor_reference = &tractor_ref;
    in.trailer_reference = &trailer_ref;
    {
      AllocationCounter counter;
      controller->prepare(in);
      controller->feedback(in, out);
      allocations += counter.count();
    }
    converged += out.all_converged ? 1 : 0;
    plant.step(out.command, options.horizon.dt_s);
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(converged, 400);  // and the samples did real work
}

TEST(NoAllocation, RtiEstimatorSamplesDoNotAllocate) {
  const ScenarioOptions scenario = scenario_by_name("wet-grass");
  PlantSimulator plant(scenario, 5);
  plant.reset(Pose2{}, 0.0);
  ModelParameters nominal;
  nominal.geometry = scenario.geometry;
  MovingHorizonEstimator estimator(nominal, MheOptions{});
  estimator.reset(plant.state().x, SlipParameters{});
  long allocations = 0;
  int succeeded = 0;
  for (int k = 0; k < 300; ++k) {  // fills the window, then shifts it with arrival-cost updates
    const PlantMeasurement m = plant.measure();
    {
      AllocationCounter counter;
      estimator.prepare();
      const MheEstimate& e =
          estimator.feedback({m.tractor_position_m, m.trailer_position_m, m.steer_rad});
      succeeded += solve_succeeded(e.status) ? 1 : 0;
      allocations += counter.count();
    }
    plant.step({0.1 * std::sin(0.05 * k), -0.05 * std::sin(0.03 * k)}, 0.1);
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(succeeded, 300);
}

INSTANTIATE_TEST_SUITE_P(Structures, NoAllocation,
                         ::testing::Combine(::testing::ValuesIn(kControllerStructures),
                                            ::testing::Values(RtiQpMethod::kRiccati,
                                                              RtiQpMethod::kCondensed)),
                         [](const auto& param_info) {
                           return std::string(to_string(std::get<0>(param_info.param))) + "_" +
                                  std::string(to_string(std::get<1>(param_info.param)));
                         });

}  // namespace
}  // namespace hitch::control
