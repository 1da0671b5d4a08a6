find_package(GTest REQUIRED)
include(GoogleTest)

# One GoogleTest executable per file. Output mentioning MPI_ABORT fails the test: Ipopt's MUMPS
# (Ipopt 3.11 as packaged by Debian) prints it and exits with status 0 when Ipopt is used from two
# threads at once, which can make a crashing test look green. A skipped test fails too: GoogleTest
# reports the tests of a suite whose SetUpTestSuite() failed as SKIPPED, which ctest would otherwise
# count as neither passed nor failed (and nothing here may skip).
function(hitch_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main hitch::warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # support/
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES FAIL_REGULAR_EXPRESSION "MPI_ABORT|\\[  SKIPPED \\]"
                                  SKIP_REGULAR_EXPRESSION "hitch: no test is ever skipped"
                                  TIMEOUT 900)
endfunction()

add_subdirectory(control)
add_subdirectory(app)
add_subdirectory(vio)
add_subdirectory(vehicle)
add_subdirectory(runtime)
add_subdirectory(simulation)
add_subdirectory(trajectory)
add_subdirectory(db)
add_subdirectory(http)
add_subdirectory(web)  # the dashboard in Chromium (Node, playwright-core)

# control/ is pure computation: no sockets, SQLite, CAN, Beast or threads in it (STYLE.md).
add_test(NAME architecture.control_has_no_io_dependencies
         COMMAND sh -c "! grep -rnE '#include <(boost/|sqlite3|linux/can|sys/socket|thread>|chrono>|fstream>|iostream>)' '${PROJECT_SOURCE_DIR}/control'")

# Sources follow .clang-format (Google, 100 columns). clang-format ships on the development and
# CI machines; where it is missing the check is not registered.
find_program(CLANG_FORMAT_EXE clang-format)
if(CLANG_FORMAT_EXE)
  add_test(NAME style.clang_format
           COMMAND sh -c "git ls-files '*.cpp' '*.hpp' | xargs '${CLANG_FORMAT_EXE}' --dry-run -Werror"
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()
