# cairnd's live map with loop closure (daemon/live_world_map.h): a lockstep replay of a simulated loops
# course with the DDS outlet on re-assembles the live map after optimisations and writes the same
# map.ply as one without an observer. Runs inside its own network namespace with only lo
# (tests/netns-run), like station_topics.
if(NOT CAIRN_BUILD_SIM)
  return()
endif()
add_executable(cairnd_live_map_test cairnd_live_map_test.cc ${CMAKE_SOURCE_DIR}/tests/integration/daemon/process_runner.cc)
target_include_directories(cairnd_live_map_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration/daemon)
target_link_libraries(cairnd_live_map_test PRIVATE nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(cairnd_live_map_test PRIVATE
  CAIRN_SOURCE_DIR="${CMAKE_SOURCE_DIR}" CAIRN_BINARY_DIR="${CMAKE_BINARY_DIR}" CAIRN_SIM_BINARY="$<TARGET_FILE:cairn-sim>")
cairn_target_defaults(cairnd_live_map_test)
add_dependencies(cairnd_live_map_test cairnd cairn-sim)
set_target_properties(cairnd_live_map_test PROPERTIES CROSSCOMPILING_EMULATOR "${CMAKE_SOURCE_DIR}/tests/netns-run")
gtest_discover_tests(cairnd_live_map_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "integration;long" TIMEOUT 600)
