hitch_add_test(test_summary_json test_summary_json.cpp)
target_link_libraries(test_summary_json PRIVATE hitch_app_lib)

hitch_add_test(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE hitch_app_lib)
target_compile_definitions(test_cli PRIVATE HITCH_EXE="$<TARGET_FILE:hitch>"
                                            HITCH_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/deploy/examples")
add_dependencies(test_cli hitch)

hitch_add_test(test_thread_pair_runner test_thread_pair_runner.cpp)
target_link_libraries(test_thread_pair_runner PRIVATE hitch_app_lib)

hitch_add_test(test_bench test_bench.cpp)
target_link_libraries(test_bench PRIVATE hitch_app_lib)
target_compile_definitions(test_bench PRIVATE HITCH_EXE="$<TARGET_FILE:hitch>")
add_dependencies(test_bench hitch)

hitch_add_test(test_serve_config test_serve_config.cpp)
target_link_libraries(test_serve_config PRIVATE hitch_app_lib)
target_compile_definitions(test_serve_config PRIVATE HITCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# deploy/: the can0 script parses (and passes shellcheck where installed) and stops with a clear
# message for a missing interface; the systemd unit passes `systemd-analyze verify` (with the
# built hitch and the script from the source tree in place of the installed paths), warnings
# included. Registered only where the tools exist.
add_test(NAME deploy.can0_up_script
         COMMAND sh -c "bash -n \"$0\" && { ! command -v shellcheck >/dev/null || shellcheck \"$0\"; } && ! out=$(\"$0\" hitch-none0 2>&1) && echo \"$out\" && echo \"$out\" | grep -q \"interface 'hitch-none0' does not exist\""
                 ${PROJECT_SOURCE_DIR}/deploy/can0-up.sh)
find_program(SYSTEMD_ANALYZE_EXE systemd-analyze)
if(SYSTEMD_ANALYZE_EXE)
  add_test(NAME deploy.systemd_unit_verifies
           COMMAND sh -c "d=$(mktemp -d) && sed -e \"s|/usr/local/bin/hitch|$1|\" -e \"s|/usr/local/lib/hitch/can0-up.sh|$2|\" \"$0\" > \"$d/hitch.service\" && out=$(\"$3\" verify \"$d/hitch.service\" 2>&1); rc=$?; rm -rf \"$d\"; echo \"$out\"; [ $rc -eq 0 ] && [ -z \"$out\" ]"
                   ${PROJECT_SOURCE_DIR}/deploy/hitch.service $<TARGET_FILE:hitch>
                   ${PROJECT_SOURCE_DIR}/deploy/can0-up.sh ${SYSTEMD_ANALYZE_EXE})
endif()

hitch_add_test(test_serve_command test_serve_command.cpp)
target_link_libraries(test_serve_command PRIVATE hitch::db hitch_http_test_client nlohmann_json::nlohmann_json)
target_compile_definitions(test_serve_command PRIVATE HITCH_EXE="$<TARGET_FILE:hitch>")
add_dependencies(test_serve_command hitch)

hitch_add_test(test_telemetry_hub test_telemetry_hub.cpp)
target_link_libraries(test_telemetry_hub PRIVATE hitch_app_lib)

hitch_add_test(test_run_recorder test_run_recorder.cpp)
target_link_libraries(test_run_recorder PRIVATE hitch_app_lib)

hitch_add_test(test_service_metrics test_service_metrics.cpp)
target_link_libraries(test_service_metrics PRIVATE hitch_app_lib)

# End-to-end API tests: the whole service in process on 127.0.0.1, port 0 (docs/api.md).
hitch_add_test(test_api_routes test_api_routes.cpp)
target_link_libraries(test_api_routes PRIVATE hitch_app_lib hitch_http_test_client)
target_compile_definitions(test_api_routes PRIVATE HITCH_EXPECTED_VERSION="${PROJECT_VERSION}")

hitch_add_test(test_api_security test_api_security.cpp)
target_link_libraries(test_api_security PRIVATE hitch_app_lib hitch_http_test_client)

hitch_add_test(test_api_bad_input test_api_bad_input.cpp)
target_link_libraries(test_api_bad_input PRIVATE hitch_app_lib hitch_http_test_client)

hitch_add_test(test_api_stream test_api_stream.cpp)
target_link_libraries(test_api_stream PRIVATE hitch_app_lib hitch_http_test_client)

hitch_add_test(test_api_path test_api_path.cpp)
target_link_libraries(test_api_path PRIVATE hitch_app_lib hitch_http_test_client)

hitch_add_test(test_api_storage test_api_storage.cpp)
target_link_libraries(test_api_storage PRIVATE hitch_app_lib hitch_http_test_client hitch::db)

hitch_add_test(test_dashboard_dir test_dashboard_dir.cpp)
target_link_libraries(test_dashboard_dir PRIVATE hitch_app_lib)
target_compile_definitions(test_dashboard_dir PRIVATE HITCH_WEB_DIST="${HITCH_WEB_DIST}")

# The installed layout: `cmake --install` puts hitch in <prefix>/bin and the dashboard in
# <prefix>/share/hitch/web, where http.static_dir = "auto" finds it (and not the build tree's).
if(TARGET hitch_web)
  add_test(NAME deploy.installed_service_serves_its_dashboard
           COMMAND sh -c "set -e; p=\"$0/prefix\"; rm -rf \"$p\"; cmake --install \"$1\" --prefix \"$p\" >/dev/null; \"$p/bin/hitch\" serve --http 127.0.0.1:0 --data \"$0/data\" --duration 1 2>\"$0/serve.log\"; grep \"dashboard at http://127.0.0.1:[0-9]*/ from $p/share/hitch/web (http.static_dir = \\\"auto\\\")\" \"$0/serve.log\""
                   ${CMAKE_CURRENT_BINARY_DIR}/installed ${PROJECT_BINARY_DIR})
  set_tests_properties(deploy.installed_service_serves_its_dashboard PROPERTIES TIMEOUT 120)
endif()
