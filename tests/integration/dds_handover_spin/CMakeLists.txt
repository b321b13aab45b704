# dds.handover_spin_us: the outlet thread polls around predicted /odom hand-overs, and only around them.
# Runs inside tests/netns-run (only lo).
add_executable(dds_handover_spin_test dds_handover_spin_test.cc)
target_link_libraries(dds_handover_spin_test PRIVATE cairn_daemon cairn_idl GTest::gtest_main)
target_compile_definitions(dds_handover_spin_test PRIVATE CAIRN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
cairn_target_defaults(dds_handover_spin_test)
set_target_properties(dds_handover_spin_test PROPERTIES CROSSCOMPILING_EMULATOR "${CMAKE_SOURCE_DIR}/tests/netns-run")
# Timing (which hand-overs the thread catches while polling, its CPU time): run alone.
gtest_discover_tests(dds_handover_spin_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "integration" TIMEOUT 60 RUN_SERIAL TRUE)
