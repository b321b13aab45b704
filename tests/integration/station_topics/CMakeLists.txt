# cairn-station topics against a live cairnd: QoS, rate and bandwidth of what cairnd publishes during a
# replay. Runs inside its own network namespace with only lo (tests/netns-run), like dds_interop.
add_executable(station_topics_test station_topics_test.cc ${CMAKE_SOURCE_DIR}/tests/integration/daemon/process_runner.cc)
target_include_directories(station_topics_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration/daemon)
target_link_libraries(station_topics_test PRIVATE nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(station_topics_test PRIVATE
  CAIRN_SOURCE_DIR="${CMAKE_SOURCE_DIR}" CAIRN_BINARY_DIR="${CMAKE_BINARY_DIR}")
cairn_target_defaults(station_topics_test)
add_dependencies(station_topics_test cairnd cairn cairn-station)
set_target_properties(station_topics_test PROPERTIES CROSSCOMPILING_EMULATOR "${CMAKE_SOURCE_DIR}/tests/netns-run")
gtest_discover_tests(station_topics_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "integration" TIMEOUT 120)
