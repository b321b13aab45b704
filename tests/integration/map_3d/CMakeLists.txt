# 3D odometry of a simulated recording (cairn-sim ramps, 6 s): RPE over 0.5 s windows vs ground truth.
cairn_add_gtest(map_3d_ramps_test SOURCES map_3d_ramps_test.cc LIBS cairn_daemon LABELS integration)
target_compile_definitions(map_3d_ramps_test PRIVATE CAIRN_SIM_BINARY="$<TARGET_FILE:cairn-sim>")
add_dependencies(map_3d_ramps_test cairn-sim)

# cairn-map-3d: the 3D mode of `cairn map` as a stand-alone runner for tools/bench/odometry-3d (until
# `cairn map` dispatches MCAP inputs to run_map_3d).
add_executable(cairn-map-3d map_3d_runner.cc ${CMAKE_SOURCE_DIR}/tools/cli/map_3d.cc)
target_include_directories(cairn-map-3d PRIVATE ${CMAKE_SOURCE_DIR}/tools/cli)
target_link_libraries(cairn-map-3d PRIVATE cairn_daemon CLI11::CLI11 nlohmann_json::nlohmann_json)
cairn_target_defaults(cairn-map-3d)

# cairnd's own odometry on a lockstep replay of the same course: deterministic, equal to the offline
# pipeline, close to the ground truth.
cairn_add_gtest(cairnd_odometry_test SOURCES cairnd_odometry_test.cc ${CMAKE_SOURCE_DIR}/tests/integration/daemon/process_runner.cc
                LIBS cairn_daemon nlohmann_json::nlohmann_json LABELS integration)
target_include_directories(cairnd_odometry_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration/daemon)
target_compile_definitions(cairnd_odometry_test PRIVATE CAIRN_SIM_BINARY="$<TARGET_FILE:cairn-sim>")
add_dependencies(cairnd_odometry_test cairn-sim cairnd)

# The actuator angle from simulated GPIO index pulses (config/profiles/sim-index.yaml, a varying
# actuator speed): cairnd counts every pulse, and the offline mapping with the pulses has a smaller
# relative pose error than a constant_speed reading of the same recording.
cairn_add_gtest(index_pulse_mapping_test SOURCES index_pulse_mapping_test.cc ${CMAKE_SOURCE_DIR}/tests/integration/daemon/process_runner.cc
                LIBS cairn_daemon cairn_sim nlohmann_json::nlohmann_json LABELS integration)
target_include_directories(index_pulse_mapping_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration/daemon)
add_dependencies(index_pulse_mapping_test cairnd)

# Loop closure (GlobalSlam3d) on the first 50 s of the simulated loops-900m course: loop closures found,
# the optimised trajectory close to the ground truth and no worse than the odometry.
cairn_add_gtest(loop_closure_3d_test SOURCES loop_closure_3d_test.cc LIBS cairn_daemon LABELS integration)
target_compile_definitions(loop_closure_3d_test PRIVATE CAIRN_SIM_BINARY="$<TARGET_FILE:cairn-sim>")
add_dependencies(loop_closure_3d_test cairn-sim)

# Saved 3D map (GlobalSlam3d state) on a simulated recording: the recording localised in its own saved
# map from an offset start, and a map continued from a saved first part close to an uninterrupted run.
cairn_add_gtest(localization_3d_test SOURCES localization_3d_test.cc LIBS cairn_daemon LABELS integration)
target_compile_definitions(localization_3d_test PRIVATE CAIRN_SIM_BINARY="$<TARGET_FILE:cairn-sim>")
add_dependencies(localization_3d_test cairn-sim)

# cairnd saves its 3D SLAM state at shutdown and a second cairnd localises in it (loop_closure.save_state,
# load_state, localize, initial_pose); a corrupt or missing state file stops start-up.
cairn_add_gtest(cairnd_state_test SOURCES cairnd_state_test.cc ${CMAKE_SOURCE_DIR}/tests/integration/daemon/process_runner.cc
                LIBS cairn_daemon nlohmann_json::nlohmann_json LABELS integration)
target_include_directories(cairnd_state_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration/daemon)
target_compile_definitions(cairnd_state_test PRIVATE CAIRN_SIM_BINARY="$<TARGET_FILE:cairn-sim>")
add_dependencies(cairnd_state_test cairn-sim cairnd)
