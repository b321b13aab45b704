# `cairn decode --sensor xsens` on the real einride MTi captures (whole-process test of the CLI).
add_executable(decode_xsens_cli_test decode_xsens_cli_test.cc)
target_link_libraries(decode_xsens_cli_test PRIVATE cairn_drivers nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(decode_xsens_cli_test PRIVATE
  CAIRN_SHARED_DATA_DIR="${CAIRN_SHARED_DATA_DIR}" CAIRN_SOURCE_DIR="${CMAKE_SOURCE_DIR}" CAIRN_BINARY_DIR="${CMAKE_BINARY_DIR}")
cairn_target_defaults(decode_xsens_cli_test)
add_dependencies(decode_xsens_cli_test cairn)
gtest_discover_tests(decode_xsens_cli_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "integration" TIMEOUT 60)
