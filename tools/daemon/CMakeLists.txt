# cairn_daemon: the runtime of cairnd (profile, pipeline, queues, sources, recorder, replay, health,
# sd_notify). The executable only parses the command line and runs it.
file(GLOB CAIRN_DAEMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(cairn_daemon ${CAIRN_DAEMON_SOURCES})
target_include_directories(cairn_daemon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cairn_daemon
  PUBLIC cairn_core cairn_drivers cairn_mapping cairn_estimation cairn_planning
  PUBLIC CLI11::CLI11
  PRIVATE PkgConfig::SYSTEMD nlohmann_json::nlohmann_json cairn_idl ZLIB::ZLIB)
target_compile_definitions(cairn_daemon PUBLIC CAIRN_VERSION="${PROJECT_VERSION}")
cairn_target_defaults(cairn_daemon)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cairnd_main.cc)
  add_executable(cairnd cairnd_main.cc)
  target_link_libraries(cairnd PRIVATE cairn_daemon CLI11::CLI11)
  cairn_target_defaults(cairnd)
  install(TARGETS cairnd RUNTIME DESTINATION bin)
endif()
