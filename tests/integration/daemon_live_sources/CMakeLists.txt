# cairnd with the non-Velodyne decoder stages: replayed Xsens serial bytes and CANopen frames through
# the same fan-outs as live devices (lockstep), and the live CAN transport's start-up error. Runs in its
# own network namespace (tests/netns-run) because the live case opens a CAN socket.
add_executable(daemon_live_sources_test daemon_live_sources_test.cc ${CMAKE_SOURCE_DIR}/tests/integration/daemon/process_runner.cc)
target_include_directories(daemon_live_sources_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration/daemon)
target_link_libraries(daemon_live_sources_test PRIVATE cairn_daemon nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(daemon_live_sources_test PRIVATE
  CAIRN_SHARED_DATA_DIR="${CAIRN_SHARED_DATA_DIR}" CAIRN_SOURCE_DIR="${CMAKE_SOURCE_DIR}" CAIRN_BINARY_DIR="${CMAKE_BINARY_DIR}")
cairn_target_defaults(daemon_live_sources_test)
add_dependencies(daemon_live_sources_test cairnd)
set_target_properties(daemon_live_sources_test PROPERTIES CROSSCOMPILING_EMULATOR "${CMAKE_SOURCE_DIR}/tests/netns-run")
gtest_discover_tests(daemon_live_sources_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "integration" TIMEOUT 60)
