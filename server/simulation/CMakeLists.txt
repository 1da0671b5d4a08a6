# hitch::simulation: the shipped control loop (hitch::runtime's ControlLoop) against the virtual
# vehicle (hitch::vehicle) in lockstep on simulated time, with real CAN frame bytes both ways,
# as fast as the machine goes: what `hitch sim`, `hitch compare` and `hitch bench` run. No
# threads, sockets or clocks of its own (the solver-timing clock and the agents' runner are
# injected).
add_library(hitch_simulation STATIC
  src/lockstep.cpp
  src/options.cpp
  src/run.cpp
)
add_library(hitch::simulation ALIAS hitch_simulation)
target_compile_features(hitch_simulation PUBLIC cxx_std_20)
target_include_directories(hitch_simulation PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(hitch_simulation PUBLIC hitch::runtime hitch::vehicle hitch::control
                                       PRIVATE hitch::warnings)
