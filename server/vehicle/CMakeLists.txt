# hitch::vehicle: the virtual vehicle, i.e. the plant simulator (hitch::control) as a CAN node that
# speaks only frame bytes (hitch::vio): GNSS positions, machine info and steering feedback out,
# guidance and trailer steering commands in. The node itself is pure and time-driven; the
# real-time loop (steady clock, a transport) is in vehicle_loop.cpp.
add_library(hitch_vehicle STATIC
  src/virtual_vehicle_options.cpp
  src/virtual_vehicle.cpp
  src/virtual_vehicle_frames.cpp
  src/vehicle_loop.cpp
)
add_library(hitch::vehicle ALIAS hitch_vehicle)
target_compile_features(hitch_vehicle PUBLIC cxx_std_20)
target_include_directories(hitch_vehicle PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(hitch_vehicle PUBLIC hitch::control hitch::vio
                                    PRIVATE hitch::warnings)
