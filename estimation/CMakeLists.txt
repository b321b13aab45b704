# cairn_estimation: odometry and state estimation (thesis 5.4-5.5): IMU preintegration, wheel-inertial
# odometry on a Ceres sliding window, and the continuous-time trajectory used by lidar-inertial odometry.
file(GLOB_RECURSE CAIRN_ESTIMATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(cairn_estimation ${CAIRN_ESTIMATION_SOURCES})
target_include_directories(cairn_estimation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cairn_estimation PUBLIC cairn_core cairn_mapping PRIVATE Ceres::ceres Threads::Threads)
cairn_target_defaults(cairn_estimation)
