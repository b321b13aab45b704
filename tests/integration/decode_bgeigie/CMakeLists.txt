# `cairn decode --sensor bgeigie` on the real Safecast logs (runs the built cairn binary).
add_executable(decode_bgeigie_cli_test decode_bgeigie_cli_test.cc)
target_link_libraries(decode_bgeigie_cli_test PRIVATE cairn_drivers nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(decode_bgeigie_cli_test PRIVATE
  CAIRN_SHARED_DATA_DIR="${CAIRN_SHARED_DATA_DIR}" CAIRN_SOURCE_DIR="${CMAKE_SOURCE_DIR}" CAIRN_BINARY_DIR="${CMAKE_BINARY_DIR}")
cairn_target_defaults(decode_bgeigie_cli_test)
add_dependencies(decode_bgeigie_cli_test cairn)
gtest_discover_tests(decode_bgeigie_cli_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "integration" TIMEOUT 120)
