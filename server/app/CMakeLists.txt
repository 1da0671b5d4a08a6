# The hitch executable: the only place where components are wired together.
# The OpenAPI document is compiled in (served by GET /api/v1/openapi.json); editing the JSON
# re-runs the configure step.
set(HITCH_OPENAPI_FILE ${CMAKE_CURRENT_SOURCE_DIR}/api/openapi.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${HITCH_OPENAPI_FILE})
file(READ ${HITCH_OPENAPI_FILE} HITCH_OPENAPI_TEXT)
configure_file(api/openapi_document.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/openapi_document.cpp @ONLY)

add_library(hitch_app_lib STATIC
  ${CMAKE_CURRENT_BINARY_DIR}/openapi_document.cpp
  api/api.cpp
  api/api_common.cpp
  api/api_control.cpp
  api/api_runs.cpp
  api/api_token.cpp
  api/api_trajectories.cpp
  api/prometheus_text.cpp
  api/sample_columns.cpp
  api/service_metrics.cpp
  bench.cpp
  bench_report.cpp
  cli.cpp
  config_document.cpp
  dashboard_dir.cpp
  csv_writer.cpp
  live_stream.cpp
  path_figures.cpp
  run_recorder.cpp
  serve_command.cpp
  serve_config.cpp
  service.cpp
  sim_command.cpp
  sim_report.cpp
  summary_json.cpp
  summary_tables.cpp
  telemetry_hub.cpp
  telemetry_log.cpp
  thread_pair_runner.cpp
  trajectory_file.cpp
  vehicle_command.cpp
)
target_compile_features(hitch_app_lib PUBLIC cxx_std_20)
target_include_directories(hitch_app_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hitch_app_lib PUBLIC hitch::control nlohmann_json::nlohmann_json CLI11::CLI11
                                           Threads::Threads hitch::runtime hitch::vehicle hitch::simulation
                                           hitch::db hitch::http
                                           hitch::trajectory
                                    PRIVATE hitch::warnings tomlplusplus::tomlplusplus spdlog::spdlog)
# Where http.static_dir = "auto" finds the dashboard (dashboard_dir.cpp): the installed bundle,
# relative to the executable, then this build tree's.
file(RELATIVE_PATH HITCH_DASHBOARD_FROM_BIN ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/hitch/web)
target_compile_definitions(hitch_app_lib PRIVATE HITCH_VERSION="${PROJECT_VERSION}"
                           HITCH_DASHBOARD_FROM_BIN="${HITCH_DASHBOARD_FROM_BIN}"
                           HITCH_DASHBOARD_BUILD_DIR="${HITCH_WEB_DIST}")

add_executable(hitch main.cpp)
target_link_libraries(hitch PRIVATE hitch_app_lib hitch::warnings)
install(TARGETS hitch RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
