# hitch::vio: vehicle I/O. The CAN codec (pure functions: J1939 identifiers, ISO 11783-7 guidance,
# NMEA 2000 position, proprietary steering frames with counters and checksums), geodesy, and the
# transports (SocketCAN, socketpair, UDP in the cannelloni format, a fault injector).
add_library(hitch_vio STATIC)
add_library(hitch::vio ALIAS hitch_vio)
target_compile_features(hitch_vio PUBLIC cxx_std_20)
target_include_directories(hitch_vio PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                     PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(hitch_vio PRIVATE hitch::warnings)

include(codec.cmake)       # codec, DBC-described messages, geodesy
include(transports.cmake)  # transports and the fault injector
