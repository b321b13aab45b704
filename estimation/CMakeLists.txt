# cairn_estimation: odometry and state estimation (wheel-inertial, lidar-inertial). The odometry issue
# fills this library; until then it only carries its include directory and dependency on core.
add_library(cairn_estimation INTERFACE)
target_link_libraries(cairn_estimation INTERFACE cairn_core)
