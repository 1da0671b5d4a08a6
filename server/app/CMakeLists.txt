# The hitch executable: the only place where components are wired together.
add_library(hitch_app_lib STATIC
  bench.cpp
  bench_report.cpp
  cli.cpp
  csv_writer.cpp
  run_recorder.cpp
  serve_command.cpp
  serve_config.cpp
  summary_json.cpp
  summary_tables.cpp
  telemetry_hub.cpp
  telemetry_log.cpp
  thread_pair_runner.cpp
  vehicle_command.cpp
)
target_compile_features(hitch_app_lib PUBLIC cxx_std_20)
target_include_directories(hitch_app_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hitch_app_lib PUBLIC hitch::control nlohmann_json::nlohmann_json CLI11::CLI11
                                           Threads::Threads hitch::runtime hitch::vehicle hitch::db
                                    PRIVATE hitch::warnings tomlplusplus::tomlplusplus spdlog::spdlog)
target_compile_definitions(hitch_app_lib PRIVATE HITCH_VERSION="${PROJECT_VERSION}")

add_executable(hitch main.cpp)
target_link_libraries(hitch PRIVATE hitch_app_lib hitch::warnings)
