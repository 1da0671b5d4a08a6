# hitch::simulation: the lockstep scheme and whole simulated runs of the shipped control loop.
foreach(t test_lockstep test_simulation_run test_simulation_laps test_tracking_goals)
  hitch_add_test(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE hitch::simulation)
endforeach()
