# End-to-end tests of the field dashboard: playwright-core drives Debian's Chromium against a real
# `hitch serve` with its embedded virtual vehicle, one ctest test per scenario file.
#
# Needs: Node >= 20, /usr/bin/chromium (apt-get install -y chromium), this folder's node_modules
# (npm --prefix tests/web ci; deploy/install-deps.sh installs all three) and the dashboard built
# by web/CMakeLists.txt into HITCH_WEB_DIST. A missing piece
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

# The dashboard's build (web/CMakeLists.txt) has already found NODE_EXE and checked that it is
# recent enough (>= 20.19; these tests need >= 20 for node:test and fetch).
if(NOT TARGET hitch_web)
  message(FATAL_ERROR "tests/web: the dashboard is not built (HITCH_BUILD_WEB=OFF), so there is nothing "
                      "to test in a browser; ${_hitch_web_off}")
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

if(NOT TARGET hitch)
  message(FATAL_ERROR "tests/web: the hitch executable target is not defined before tests/web")
endif()

set(_hitch_web_shots ${CMAKE_CURRENT_BINARY_DIR}/screenshots)
file(MAKE_DIRECTORY ${_hitch_web_shots})

foreach(_scenario live control trajectories history reconnect faults network pathend)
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
