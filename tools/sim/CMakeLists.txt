# cairn-sim: the simulator (issue 5). Library cairn_sim (world, robot, sensor byte streams, recording)
# and the binary cairn-sim.
file(GLOB CAIRN_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(cairn_sim ${CAIRN_SIM_SOURCES})
target_include_directories(cairn_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cairn_sim PUBLIC cairn_daemon PRIVATE embree assimp::assimp nlohmann_json::nlohmann_json)
cairn_target_defaults(cairn_sim)

add_executable(cairn-sim ${CMAKE_CURRENT_SOURCE_DIR}/cairn_sim_main.cc)
target_link_libraries(cairn-sim PRIVATE cairn_sim CLI11::CLI11)
cairn_target_defaults(cairn-sim)
install(TARGETS cairn-sim RUNTIME DESTINATION bin)

if(CAIRN_BUILD_TESTS)
  add_subdirectory(tests)
endif()
