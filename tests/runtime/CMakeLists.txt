hitch_add_test(test_supervisor test_supervisor.cpp)
target_link_libraries(test_supervisor PRIVATE hitch::runtime)

hitch_add_test(test_control_loop test_control_loop.cpp)
target_link_libraries(test_control_loop PRIVATE hitch::runtime hitch::vehicle hitch::simulation)

hitch_add_test(test_open_path test_open_path.cpp)
target_link_libraries(test_open_path PRIVATE hitch::runtime hitch::vehicle hitch::simulation)

# Real time between two processes for ~3 minutes: alone (RUN_SERIAL), see the file comment.
add_executable(test_udp_lap test_udp_lap.cpp)
target_link_libraries(test_udp_lap PRIVATE hitch::simulation nlohmann_json::nlohmann_json GTest::gtest
                                           GTest::gtest_main hitch::warnings)
target_include_directories(test_udp_lap PRIVATE ${PROJECT_SOURCE_DIR}/tests)
gtest_discover_tests(test_udp_lap DISCOVERY_TIMEOUT 60
                     PROPERTIES FAIL_REGULAR_EXPRESSION "MPI_ABORT" TIMEOUT 900 RUN_SERIAL TRUE)
target_compile_definitions(test_udp_lap PRIVATE HITCH_EXE="$<TARGET_FILE:hitch>")
add_dependencies(test_udp_lap hitch)

hitch_add_test(test_runtime test_runtime.cpp)
target_link_libraries(test_runtime PRIVATE hitch::runtime hitch::vehicle)
