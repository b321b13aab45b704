# Unit tests of cairn_estimation: one GoogleTest executable per *_test.cc (see tests/CMakeLists.txt).
cairn_add_test_folder(cairn_estimation)
# Tests that evaluate Ceres cost functions or instantiate templates on ceres::Jet.
foreach(test imu_factors_test continuous_trajectory_test)
  if(TARGET ${test})
    target_link_libraries(${test} PRIVATE Ceres::ceres)
  endif()
endforeach()
