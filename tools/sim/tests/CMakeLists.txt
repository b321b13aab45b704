# Simulator tests. tools/ is added before tests/, so cairn_add_gtest is not available here: each
# *_test.cc becomes its own GoogleTest executable (label unit; *_integration_test.cc → integration).
include(GoogleTest)
file(GLOB CAIRN_SIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(source ${CAIRN_SIM_TESTS})
  get_filename_component(name ${source} NAME_WE)
  add_executable(sim_${name} ${source})
  target_link_libraries(sim_${name} PRIVATE cairn_sim GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
  if(name STREQUAL "ouster_replay_integration_test" OR name STREQUAL "dosimeter_replay_integration_test")
    add_dependencies(sim_${name} cairnd)  # runs the daemon on a simulated recording
  endif()
  target_compile_definitions(sim_${name} PRIVATE
    CAIRN_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    CAIRN_BINARY_DIR="${CMAKE_BINARY_DIR}")
  cairn_target_defaults(sim_${name})
  set(labels unit)
  if(name MATCHES "_integration_test$")
    set(labels integration)
  endif()
  gtest_discover_tests(sim_${name} PROPERTIES LABELS "${labels}" DISCOVERY_TIMEOUT 60)
endforeach()
