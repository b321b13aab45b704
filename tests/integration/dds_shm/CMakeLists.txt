# iceoryx shared memory for cairnd's participant (dds.shared_memory, shared_memory_supervisor.h): cairnd
# starts and stops its own RouDi and a shared-memory subscriber (this binary, --subscriber) receives
# /points through it; a RouDi that never gets ready or does not exist falls back to UDP in time.
# Runs inside tests/netns-run (only lo). RouDi is one per host (/tmp/iox-unique-roudi.lock, ~216 MB in
# /dev/shm): RUN_SERIAL plus a resource lock, so no other test meets this test's RouDi.
add_executable(dds_shm_test dds_shm_test.cc ${CMAKE_SOURCE_DIR}/tests/integration/daemon/process_runner.cc)
target_include_directories(dds_shm_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration/daemon)
# cairn_daemon: running_roudi_pid(); cairn_idl: the subscriber uses the DDS layer directly.
target_link_libraries(dds_shm_test PRIVATE cairn_daemon cairn_idl GTest::gtest)
target_compile_definitions(dds_shm_test PRIVATE
  CAIRN_SOURCE_DIR="${CMAKE_SOURCE_DIR}" CAIRN_BINARY_DIR="${CMAKE_BINARY_DIR}")
cairn_target_defaults(dds_shm_test)
add_dependencies(dds_shm_test cairnd cairn)
set_target_properties(dds_shm_test PROPERTIES CROSSCOMPILING_EMULATOR "${CMAKE_SOURCE_DIR}/tests/netns-run")
gtest_discover_tests(dds_shm_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "integration" TIMEOUT 120
  RUN_SERIAL TRUE RESOURCE_LOCK iceoryx_roudi)
