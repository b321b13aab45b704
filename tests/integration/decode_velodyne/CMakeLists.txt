# Whole-process tests of `cairn decode --sensor vlp16|vlp32c|hdl32e` and `cairn import rosbag2` (with a
# lockstep cairnd replay of the import). No network: the processes only read and write files.
add_executable(decode_velodyne_test decode_velodyne_test.cc ${CMAKE_SOURCE_DIR}/tests/integration/daemon/process_runner.cc)
target_include_directories(decode_velodyne_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration/daemon)
target_link_libraries(decode_velodyne_test PRIVATE cairn_drivers nlohmann_json::nlohmann_json SQLite::SQLite3 GTest::gtest GTest::gtest_main)
target_compile_definitions(decode_velodyne_test PRIVATE
  CAIRN_SHARED_DATA_DIR="${CAIRN_SHARED_DATA_DIR}" CAIRN_SOURCE_DIR="${CMAKE_SOURCE_DIR}" CAIRN_BINARY_DIR="${CMAKE_BINARY_DIR}")
cairn_target_defaults(decode_velodyne_test)
add_dependencies(decode_velodyne_test cairn cairnd)
gtest_discover_tests(decode_velodyne_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "integration" TIMEOUT 300)
