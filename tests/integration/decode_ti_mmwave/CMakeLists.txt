# `cairn decode --sensor ti-mmwave` on a stream file the test writes with the frame encoder
# (whole-process test of the CLI).
add_executable(decode_ti_mmwave_cli_test decode_ti_mmwave_cli_test.cc)
target_link_libraries(decode_ti_mmwave_cli_test PRIVATE cairn_drivers nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(decode_ti_mmwave_cli_test PRIVATE
  CAIRN_SHARED_DATA_DIR="${CAIRN_SHARED_DATA_DIR}" CAIRN_SOURCE_DIR="${CMAKE_SOURCE_DIR}" CAIRN_BINARY_DIR="${CMAKE_BINARY_DIR}")
cairn_target_defaults(decode_ti_mmwave_cli_test)
add_dependencies(decode_ti_mmwave_cli_test cairn)
gtest_discover_tests(decode_ti_mmwave_cli_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "integration" TIMEOUT 60)
