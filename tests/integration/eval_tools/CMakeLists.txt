# `cairn eval map-accuracy` against the world mesh cairn-sim writes, and `cairn eval plot` figures (runs
# the built cairn and cairn-sim binaries).
if(NOT CAIRN_BUILD_SIM)
  return()
endif()
add_executable(eval_tools_cli_test eval_tools_cli_test.cc)
target_link_libraries(eval_tools_cli_test PRIVATE cairn_mapping nlohmann_json::nlohmann_json PkgConfig::CAIRO
                      GTest::gtest GTest::gtest_main)
target_compile_definitions(eval_tools_cli_test PRIVATE
  CAIRN_SOURCE_DIR="${CMAKE_SOURCE_DIR}" CAIRN_BINARY_DIR="${CMAKE_BINARY_DIR}"
  CAIRN_SIM_BINARY="$<TARGET_FILE:cairn-sim>")
cairn_target_defaults(eval_tools_cli_test)
add_dependencies(eval_tools_cli_test cairn cairn-sim)
gtest_discover_tests(eval_tools_cli_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "integration" TIMEOUT 300)
