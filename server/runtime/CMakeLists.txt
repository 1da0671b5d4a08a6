# hitch::runtime: the on-vehicle control runtime. The fixed-rate control loop (estimator,
# active NMPC structure, safety supervisor) between the vehicle link (CAN frames through a
# hitch::vio transport) and the bounded lock-free telemetry and event queues.
add_library(hitch_runtime STATIC
  src/control_loop.cpp
  src/options.cpp
  src/path_monitor.cpp
  src/runtime.cpp
  src/supervisor.cpp
  src/vehicle_link.cpp
)
add_library(hitch::runtime ALIAS hitch_runtime)
target_compile_features(hitch_runtime PUBLIC cxx_std_20)
target_include_directories(hitch_runtime PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(hitch_runtime PUBLIC hitch::control hitch::vio Threads::Threads
                                    PRIVATE hitch::warnings)
