# Trajectory import: every format, the canonical form, and the bad-input battery.
hitch_add_test(test_trajectory_import test_formats.cpp test_canonical.cpp)
target_link_libraries(test_trajectory_import PRIVATE hitch::trajectory)

hitch_add_test(test_trajectory_rejections test_rejections.cpp test_limits.cpp)
target_link_libraries(test_trajectory_rejections PRIVATE hitch::trajectory)

# The vertex rule: the same verdict in every format and at every rounding.
hitch_add_test(test_trajectory_drivability test_drivability.cpp)
target_link_libraries(test_trajectory_drivability PRIVATE hitch::trajectory)

# The example trajectories of deploy/examples/: the generator (make_examples, a tool for the
# developer, not installed) and the test that the committed files are what it produces.
set(examples_dir ${PROJECT_SOURCE_DIR}/deploy/examples)
add_library(hitch_examples STATIC ${examples_dir}/examples.cpp)
target_include_directories(hitch_examples PUBLIC ${examples_dir})
target_link_libraries(hitch_examples PUBLIC hitch::trajectory PRIVATE hitch::warnings)
add_executable(make_examples ${examples_dir}/make_examples.cpp)
target_link_libraries(make_examples PRIVATE hitch_examples hitch::warnings)

hitch_add_test(test_trajectory_examples test_examples.cpp)
target_link_libraries(test_trajectory_examples PRIVATE hitch_examples)
target_compile_definitions(test_trajectory_examples PRIVATE
                           HITCH_EXAMPLES_DIR="${examples_dir}")
