# The live bench (issue 5): cairn-sim --live feeds cairnd over loopback UDP and ptys for 10 s; cairnd's
# health monitor must report every simulated source alive at its expected rate. Loopback and ptys
# only (no DDS), so no network namespace; ~13 s, part of the normal integration run (not "long").
if(NOT CAIRN_BUILD_SIM)
  return()
endif()
add_executable(sim_live_test sim_live_test.cc ${CMAKE_SOURCE_DIR}/tests/integration/daemon/process_runner.cc)
target_include_directories(sim_live_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration/daemon)
target_link_libraries(sim_live_test PRIVATE nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(sim_live_test PRIVATE
  CAIRN_SOURCE_DIR="${CMAKE_SOURCE_DIR}" CAIRN_BINARY_DIR="${CMAKE_BINARY_DIR}" CAIRN_SIM_BINARY="$<TARGET_FILE:cairn-sim>")
cairn_target_defaults(sim_live_test)
add_dependencies(sim_live_test cairn-sim cairnd)
gtest_discover_tests(sim_live_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "integration" TIMEOUT 60)

# Closed loop: cairnd drives the simulated tracks (cairn-sim --drive commanded) from cairn-station's
# rt/cmd_vel setpoints. DDS, so inside a network namespace with only lo (tests/netns-run); ~16 s.
add_executable(sim_closed_loop_test sim_closed_loop_test.cc ${CMAKE_SOURCE_DIR}/tests/integration/daemon/process_runner.cc)
target_include_directories(sim_closed_loop_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration/daemon)
target_link_libraries(sim_closed_loop_test PRIVATE nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main Eigen3::Eigen)
target_compile_definitions(sim_closed_loop_test PRIVATE
  CAIRN_SOURCE_DIR="${CMAKE_SOURCE_DIR}" CAIRN_BINARY_DIR="${CMAKE_BINARY_DIR}" CAIRN_SIM_BINARY="$<TARGET_FILE:cairn-sim>")
cairn_target_defaults(sim_closed_loop_test)
add_dependencies(sim_closed_loop_test cairn-sim cairnd cairn-station)
set_target_properties(sim_closed_loop_test PROPERTIES CROSSCOMPILING_EMULATOR "${CMAKE_SOURCE_DIR}/tests/netns-run")
gtest_discover_tests(sim_closed_loop_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "integration" TIMEOUT 90)
