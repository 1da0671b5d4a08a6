# The virtual vehicle: the pure node (frames in, frames out, plain calls), the real-time loop over
# a socketpair, and `hitch vehicle` as a separate process over UDP.

# As hitch_add_test (tests/CMakeLists.txt), with every test name prefixed "vehicle." so that
# `ctest -R vehicle` selects exactly these suites.
function(hitch_add_vehicle_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE hitch::vehicle GTest::gtest GTest::gtest_main
                                        hitch::warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # support/
  gtest_discover_tests(${name} TEST_PREFIX "vehicle." DISCOVERY_TIMEOUT 60
                       PROPERTIES FAIL_REGULAR_EXPRESSION "MPI_ABORT" TIMEOUT 900)
endfunction()

hitch_add_vehicle_test(test_virtual_vehicle test_virtual_vehicle.cpp)

hitch_add_vehicle_test(test_vehicle_loop test_vehicle_loop.cpp)
target_link_libraries(test_vehicle_loop PRIVATE Threads::Threads)

hitch_add_vehicle_test(test_vehicle_command test_vehicle_command.cpp)
target_link_libraries(test_vehicle_command PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(test_vehicle_command PRIVATE HITCH_EXE="$<TARGET_FILE:hitch>")
add_dependencies(test_vehicle_command hitch)
