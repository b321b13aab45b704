# A stalled DDS subscriber never makes cairnd's pipeline wait: DdsOutlet producers against a SIGSTOPped
# subscriber process (the test binary itself, --stalled-subscriber). Runs inside tests/netns-run (only lo).
add_executable(dds_stall_test dds_stall_test.cc)
# cairn_idl: the control writer and the subscriber use the DDS layer directly.
target_link_libraries(dds_stall_test PRIVATE cairn_daemon cairn_idl GTest::gtest)
target_compile_definitions(dds_stall_test PRIVATE CAIRN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
cairn_target_defaults(dds_stall_test)
set_target_properties(dds_stall_test PROPERTIES CROSSCOMPILING_EMULATOR "${CMAKE_SOURCE_DIR}/tests/netns-run")
# Timing assertions (no sleep inside a producer call, outlet heartbeat age): run alone, not beside other
# suites under ctest -j, so a loaded machine does not decide the outcome.
gtest_discover_tests(dds_stall_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "integration" TIMEOUT 60 RUN_SERIAL TRUE)
