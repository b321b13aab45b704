# Whole-process tests of cairnd and cairn. Every case runs inside its own network namespace with only
# lo (tests/netns-run), because live cases bind the lidar ports on all addresses.
add_executable(daemon_process_test daemon_process_test.cc process_runner.cc)
target_link_libraries(daemon_process_test PRIVATE cairn_daemon nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(daemon_process_test PRIVATE
  CAIRN_SHARED_DATA_DIR="${CAIRN_SHARED_DATA_DIR}" CAIRN_SOURCE_DIR="${CMAKE_SOURCE_DIR}" CAIRN_BINARY_DIR="${CMAKE_BINARY_DIR}")
cairn_target_defaults(daemon_process_test)
add_dependencies(daemon_process_test cairnd cairn)
set_target_properties(daemon_process_test PROPERTIES CROSSCOMPILING_EMULATOR "${CMAKE_SOURCE_DIR}/tests/netns-run")
gtest_discover_tests(daemon_process_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "integration" TIMEOUT 120)
