set(control_tests test_model test_path test_path_acquisition test_reference test_plant test_ocp
    test_ipopt_solver test_controllers test_metrics test_box_qp test_estimator
    test_headland_pattern)
foreach(t IN LISTS control_tests)
  hitch_add_test(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE hitch::control)
endforeach()
target_link_libraries(test_box_qp PRIVATE PkgConfig::IPOPT)  # the reference solver
# White-box checks of the estimator's window problem (a private header).
target_include_directories(test_estimator PRIVATE ${PROJECT_SOURCE_DIR}/control/src)

# White-box tests of the real-time iteration's private QP layer, with Ipopt as the reference.
hitch_add_test(test_rti_solver test_rti_solver.cpp)
target_link_libraries(test_rti_solver PRIVATE hitch::control PkgConfig::IPOPT)
target_include_directories(test_rti_solver PRIVATE ${PROJECT_SOURCE_DIR}/control/src)

# Replaces the global operator new to count allocations on the real-time path.
hitch_add_test(test_no_allocation test_no_allocation.cpp)
target_link_libraries(test_no_allocation PRIVATE hitch::control)
