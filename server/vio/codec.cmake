# The CAN codec (J1939 identifiers, ISO 11783-7 guidance, NMEA 2000 position, hitch's proprietary
# frames with counter and CRC) and the WGS84 <-> field-plane geodesy. Included from
# CMakeLists.txt: paths are relative to server/vio.
target_sources(hitch_vio PRIVATE src/codec.cpp src/guidance.cpp src/position.cpp
                                 src/proprietary.cpp src/e2e.cpp src/geodesy.cpp)

# Debian 12 ships GeographicLib without a CMake package config (only a FindGeographicLib.cmake
# without imported targets, outside CMake's module path), but with geographiclib.pc. GLOBAL:
# the imported target is referenced wherever the static hitch_vio is linked.
pkg_check_modules(GEOGRAPHICLIB REQUIRED IMPORTED_TARGET GLOBAL geographiclib)
target_link_libraries(hitch_vio PRIVATE PkgConfig::GEOGRAPHICLIB)
