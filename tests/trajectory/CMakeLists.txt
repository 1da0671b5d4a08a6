# Trajectory import: every format, the canonical form, and the bad-input battery.
hitch_add_test(test_trajectory_import test_formats.cpp test_canonical.cpp)
target_link_libraries(test_trajectory_import PRIVATE hitch::trajectory)

hitch_add_test(test_trajectory_rejections test_rejections.cpp test_limits.cpp)
target_link_libraries(test_trajectory_rejections PRIVATE hitch::trajectory)

# The vertex rule: the same verdict in every format and at every rounding.
hitch_add_test(test_trajectory_drivability test_drivability.cpp)
target_link_libraries(test_trajectory_drivability PRIVATE hitch::trajectory)
