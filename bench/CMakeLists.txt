# Profiling and micro-benchmark programs (docs/benchmarks.md, "Real-time iteration"). Built with
# the project, never run by ctest: timings on a shared machine are not test conditions.

# hitch_step_profile: the centralized RTI closed loop for callgrind (deploy/callgrind-step.sh).
# It needs valgrind's client-request header; without it the program is not built.
find_path(HITCH_CALLGRIND_INCLUDE_DIR valgrind/callgrind.h)
if(HITCH_CALLGRIND_INCLUDE_DIR)
  add_executable(hitch_step_profile step_profile.cpp)
  target_include_directories(hitch_step_profile SYSTEM PRIVATE ${HITCH_CALLGRIND_INCLUDE_DIR})
  target_link_libraries(hitch_step_profile PRIVATE hitch::control hitch::warnings)
else()
  message(STATUS "valgrind/callgrind.h not found: hitch_step_profile is not built "
                 "(apt-get install valgrind)")
endif()

# hitch_micro_bench: Google Benchmark of the RTI phases and of the agents' thread hand-off.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(hitch_micro_bench micro_bench.cpp)
  target_link_libraries(hitch_micro_bench PRIVATE hitch_app_lib benchmark::benchmark
                                                  hitch::warnings)
else()
  message(STATUS "Google Benchmark not found: hitch_micro_bench is not built "
                 "(apt-get install libbenchmark-dev)")
endif()

# hitch_store_bench: the SQLite run store's sustained insert rate and one-hour query
# (docs/store.md, "Measured").
add_executable(hitch_store_bench hitch_store_bench.cpp)
target_link_libraries(hitch_store_bench PRIVATE hitch::db hitch::warnings)

# hitch_stream_bench: the control loop's lateness with and without live stream clients, the whole
# service in process (docs/benchmarks.md, "Live stream load"). Its WebSocket clients use Beast
# directly, with the same Beast configuration as hitch_http (one definition of its inline
# functions).
add_executable(hitch_stream_bench hitch_stream_bench.cpp)
target_link_libraries(hitch_stream_bench PRIVATE hitch_app_lib Boost::headers spdlog::spdlog
                                                 hitch::warnings)
target_compile_definitions(hitch_stream_bench PRIVATE BOOST_ASIO_NO_DEPRECATED
                                                      BOOST_BEAST_USE_STD_STRING_VIEW)

# hitch_api_bench: the API's history queries on a one-hour run, end to end over HTTP
# (docs/benchmarks.md, "API history queries"). Uses the tests' Beast client, so it exists only
# with the tests.
if(HITCH_BUILD_TESTS)
  add_executable(hitch_api_bench hitch_api_bench.cpp)
  target_link_libraries(hitch_api_bench PRIVATE hitch_app_lib hitch_http_test_client
                                                hitch::warnings)
endif()
