set(control_tests test_model test_path test_reference test_plant test_ocp test_ipopt_solver
    test_controllers test_metrics test_closed_loop)
foreach(t IN LISTS control_tests)
  hitch_add_test(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE hitch::control)
endforeach()
