# cairn: the offline tool (replay, import, record-info, simulate, ...).
file(GLOB CAIRN_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(CAIRN_CLI_SOURCES)
  add_executable(cairn ${CAIRN_CLI_SOURCES})
  # cairo draws the figures of `cairn eval plot`.
  target_link_libraries(cairn PRIVATE cairn_daemon CLI11::CLI11 nlohmann_json::nlohmann_json PkgConfig::CAIRO)
  cairn_target_defaults(cairn)
  install(TARGETS cairn RUNTIME DESTINATION bin)
endif()
