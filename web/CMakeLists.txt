# The field dashboard: Vite bundles web/ into ${HITCH_WEB_DIST} (the build tree, never the source
# tree), which `hitch serve` serves at / by default (http.static_dir = "auto").
#
# Needs Node >= 20.19 (Vite 7) and web/node_modules (`npm --prefix web ci`; deploy/install-deps.sh
# does both checks and the install). A missing piece fails the configuration with what to do:
# a build that silently has no dashboard would only be found in the field. Build without it
# explicitly with -DHITCH_BUILD_WEB=OFF (then the service serves the API alone).

option(HITCH_BUILD_WEB "Build the dashboard bundle (Node >= 20.19, web/node_modules)" ON)
if(NOT HITCH_BUILD_WEB)
  message(STATUS "hitch: the dashboard is not built: HITCH_BUILD_WEB=OFF")
  return()
endif()

set(_hitch_web_off "or configure with -DHITCH_BUILD_WEB=OFF to build the service without it")

find_program(NODE_EXE node)
if(NOT NODE_EXE)
  message(FATAL_ERROR "web: Node.js (node >= 20.19) was not found; it builds the dashboard "
                      "(deploy/install-deps.sh says how to get it), ${_hitch_web_off}")
endif()
execute_process(COMMAND ${NODE_EXE} --version OUTPUT_VARIABLE _hitch_node_version
                OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _hitch_node_rc)
string(REGEX REPLACE "^v" "" _hitch_node_version "${_hitch_node_version}")
if(NOT _hitch_node_rc EQUAL 0 OR _hitch_node_version VERSION_LESS 20.19)
  message(FATAL_ERROR "web: ${NODE_EXE} is version '${_hitch_node_version}'; Vite 7 needs node >= 20.19 "
                      "(Debian 12's nodejs is 18), ${_hitch_web_off}")
endif()

set(_hitch_vite ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/vite/bin/vite.js)
if(NOT EXISTS ${_hitch_vite})
  message(FATAL_ERROR "web: Vite is not installed in ${CMAKE_CURRENT_SOURCE_DIR}/node_modules; run "
                      "`npm --prefix ${CMAKE_CURRENT_SOURCE_DIR} ci` (deploy/install-deps.sh does), "
                      "${_hitch_web_off}")
endif()

# Everything the bundle is made of: a change to any of these rebuilds it.
file(GLOB _hitch_web_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*
     ${CMAKE_CURRENT_SOURCE_DIR}/public/*)
list(APPEND _hitch_web_sources ${CMAKE_CURRENT_SOURCE_DIR}/index.html
     ${CMAKE_CURRENT_SOURCE_DIR}/vite.config.js ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json)

add_custom_command(
  OUTPUT ${HITCH_WEB_DIST}/index.html
  COMMAND ${NODE_EXE} ${_hitch_vite} build --logLevel warn --outDir ${HITCH_WEB_DIST} --emptyOutDir
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  DEPENDS ${_hitch_web_sources}
  COMMENT "Bundling the dashboard (Vite) into ${HITCH_WEB_DIST}"
  VERBATIM)
add_custom_target(hitch_web ALL DEPENDS ${HITCH_WEB_DIST}/index.html)

# Installed next to the executable's prefix, where http.static_dir = "auto" looks for it.
install(DIRECTORY ${HITCH_WEB_DIST}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/hitch/web)
