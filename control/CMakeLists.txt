# hitch::control: pure computation (model, paths, plant simulator, OCPs, solvers, controllers,
# metrics). Public dependency: Eigen only. Ipopt is private to the solver backend.
add_library(hitch_control
  src/path/path.cpp
  src/path/figure_eight.cpp
  src/path/headland_pattern.cpp
  src/path/horizon_reference.cpp
  src/sim/random.cpp
  src/sim/scenario.cpp
  src/sim/plant.cpp
  src/ocp/ocp_problem.cpp
  src/ocp/agent_ocps.cpp
  src/solvers/ipopt_solver.cpp
  src/solvers/box_qp.cpp
  src/solvers/ocp_solver.cpp
  src/solvers/rti_solver.cpp
  src/controllers/agent.cpp
  src/controllers/centralized.cpp
  src/controllers/decentralized.cpp
  src/controllers/distributed.cpp
  src/controllers/controller_factory.cpp
  src/metrics/metrics.cpp
  src/metrics/estimator_metrics.cpp
  src/estimator/mhe_options.cpp
  src/estimator/mhe_problem.cpp
  src/estimator/mhe_ipopt.cpp
  src/estimator/moving_horizon_estimator.cpp
)
add_library(hitch::control ALIAS hitch_control)
target_compile_features(hitch_control PUBLIC cxx_std_20)
target_include_directories(hitch_control PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(hitch_control PUBLIC Eigen3::Eigen PRIVATE PkgConfig::IPOPT hitch::warnings)
