# cairn-station: the ground-station tool on Cyclone DDS (topics, echo, status, command, save-map).
add_executable(cairn-station station_main.cc station_messages.cc known_message_types.cc topic_rate_meter.cc)
target_link_libraries(cairn-station PRIVATE cairn_idl cairn_mapping cairn_daemon CLI11::CLI11 nlohmann_json::nlohmann_json)
cairn_target_defaults(cairn-station)
install(TARGETS cairn-station RUNTIME DESTINATION bin)
