hitch_add_test(test_summary_json test_summary_json.cpp)
target_link_libraries(test_summary_json PRIVATE hitch_app_lib)

hitch_add_test(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE hitch_app_lib)
target_compile_definitions(test_cli PRIVATE HITCH_EXE="$<TARGET_FILE:hitch>")
add_dependencies(test_cli hitch)

hitch_add_test(test_thread_pair_runner test_thread_pair_runner.cpp)
target_link_libraries(test_thread_pair_runner PRIVATE hitch_app_lib)

hitch_add_test(test_bench test_bench.cpp)
target_link_libraries(test_bench PRIVATE hitch_app_lib)
target_compile_definitions(test_bench PRIVATE HITCH_EXE="$<TARGET_FILE:hitch>")
add_dependencies(test_bench hitch)
