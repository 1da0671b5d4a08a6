# End-to-end tests of the field dashboard (issue #6): playwright-core drives Debian's Chromium
# against a real `hitch serve` with its embedded virtual vehicle, one ctest test per scenario file.
#
# Needs: Node >= 20, /usr/bin/chromium (apt-get install -y chromium), this folder's node_modules
# (npm --prefix tests/web ci) and the built dashboard, HITCH_WEB_DIST (web/dist). A missing piece
# fails the configuration: a browser test that silently does not run is a defect. Turn the whole
# suite off explicitly with -DHITCH_WEB_TESTS=OFF.
#
# Screenshots go to ${CMAKE_CURRENT_BINARY_DIR}/screenshots (the build tree, never committed).

option(HITCH_WEB_TESTS "End-to-end browser tests of the dashboard (Node, Chromium, playwright-core)" ON)
if(NOT HITCH_WEB_TESTS)
  message(STATUS "hitch: the browser tests (tests/web) are off: HITCH_WEB_TESTS=OFF")
  return()
endif()

set(_hitch_web_off "or configure with -DHITCH_WEB_TESTS=OFF to leave the browser tests out")

find_program(NODE_EXE node)
if(NOT NODE_EXE)
  message(FATAL_ERROR "tests/web: Node.js (node >= 20) was not found; install it (apt-get install -y nodejs), "
                      "${_hitch_web_off}")
endif()
execute_process(COMMAND ${NODE_EXE} --version OUTPUT_VARIABLE _hitch_node_version
                OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _hitch_node_rc)
string(REGEX REPLACE "^v" "" _hitch_node_version "${_hitch_node_version}")
if(NOT _hitch_node_rc EQUAL 0 OR _hitch_node_version VERSION_LESS 20)
  message(FATAL_ERROR "tests/web: ${NODE_EXE} is version '${_hitch_node_version}'; node >= 20 is needed "
                      "(node:test, fetch), ${_hitch_web_off}")
endif()

set(HITCH_CHROMIUM /usr/bin/chromium CACHE FILEPATH "The Chromium the browser tests drive")
if(NOT EXISTS ${HITCH_CHROMIUM})
  message(FATAL_ERROR "tests/web: ${HITCH_CHROMIUM} does not exist; install it (apt-get install -y chromium), "
                      "${_hitch_web_off}")
endif()

if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/playwright-core/package.json)
  message(FATAL_ERROR "tests/web: playwright-core is not installed in ${CMAKE_CURRENT_SOURCE_DIR}/node_modules; "
                      "run `npm --prefix ${CMAKE_CURRENT_SOURCE_DIR} ci`, ${_hitch_web_off}")
endif()

if(NOT DEFINED HITCH_WEB_DIST OR HITCH_WEB_DIST STREQUAL "")
  message(FATAL_ERROR "tests/web: HITCH_WEB_DIST (the built dashboard folder, web/dist) is not defined, "
                      "${_hitch_web_off}")
endif()
if(NOT TARGET hitch)
  message(FATAL_ERROR "tests/web: the hitch executable target is not defined before tests/web")
endif()

set(_hitch_web_shots ${CMAKE_CURRENT_BINARY_DIR}/screenshots)
file(MAKE_DIRECTORY ${_hitch_web_shots})

foreach(_scenario live control trajectories history reconnect)
  add_test(NAME web.${_scenario}
           COMMAND ${NODE_EXE} --test --test-reporter=tap
                   ${CMAKE_CURRENT_SOURCE_DIR}/${_scenario}.test.mjs
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(web.${_scenario} PROPERTIES
    ENVIRONMENT "HITCH_EXE=$<TARGET_FILE:hitch>;HITCH_WEB_DIST=${HITCH_WEB_DIST};HITCH_SCREENSHOT_DIR=${_hitch_web_shots};HITCH_CHROMIUM=${HITCH_CHROMIUM}"
    TIMEOUT 300
    RUN_SERIAL TRUE
    LABELS web
    # A scenario that skips, is left as todo, or holds no test at all fails (nothing may skip).
    FAIL_REGULAR_EXPRESSION "# skipped [1-9]|# todo [1-9]|# tests 0[^0-9]")
endforeach()
