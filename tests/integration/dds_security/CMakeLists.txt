# DDS Security: cairnd with config/dds/cyclonedds-robot-secure.xml and keys from tools/dds-keys, against
# cairn-station with the operator's identity, without security, with an identity that may not command,
# with forged key folders (impostor_keys.cc), and under a tcpdump capture (wire_capture.cc, skipped
# without tcpdump). Every case runs inside its own network namespace with only lo, multicast on
# (tests/netns-run).
add_executable(dds_security_test dds_security_test.cc impostor_keys.cc wire_capture.cc
  ${CMAKE_SOURCE_DIR}/tests/integration/daemon/process_runner.cc)
target_include_directories(dds_security_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration/daemon)
target_link_libraries(dds_security_test PRIVATE cairn_daemon nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(dds_security_test PRIVATE
  CAIRN_SOURCE_DIR="${CMAKE_SOURCE_DIR}" CAIRN_BINARY_DIR="${CMAKE_BINARY_DIR}")
cairn_target_defaults(dds_security_test)
add_dependencies(dds_security_test cairnd cairn-station)
set_target_properties(dds_security_test PROPERTIES CROSSCOMPILING_EMULATOR "${CMAKE_SOURCE_DIR}/tests/netns-run")
gtest_discover_tests(dds_security_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "integration" TIMEOUT 90)
