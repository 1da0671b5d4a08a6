cmake_minimum_required(VERSION 3.22)
project(hitch VERSION 0.6.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HITCH_BUILD_TESTS "Build the GoogleTest suites" ON)
option(HITCH_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus 3.3 REQUIRED)  # libtomlplusplus-dev ships a CMake config (shared library)
find_package(Threads REQUIRED)
find_package(Boost 1.74 REQUIRED)  # Beast and Asio are header-only: Boost::headers, no components
find_package(spdlog REQUIRED)
find_package(SQLite3 REQUIRED)
include(GNUInstallDirs)

# Where the dashboard bundle is built (web/), served by default by `hitch serve` from the build
# tree, and read by the browser tests (tests/web/).
set(HITCH_WEB_DIST ${CMAKE_BINARY_DIR}/web/dist)

# Warnings are attached per target through this interface library (no directory-wide flags).
add_library(hitch_warnings INTERFACE)
add_library(hitch::warnings ALIAS hitch_warnings)
target_compile_options(hitch_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                -Wno-sign-conversion)
if(HITCH_WARNINGS_AS_ERRORS)
  target_compile_options(hitch_warnings INTERFACE -Werror)
endif()

add_subdirectory(control)
add_subdirectory(db)
add_subdirectory(server)
add_subdirectory(bench)
add_subdirectory(web)

if(HITCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
