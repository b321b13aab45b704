# cairn_idl: ROS 2-compatible message IDL and cairn's command/status IDL, generated at build time by the
# DDS outlet issue. Until then this target only exports the folder.
add_library(cairn_idl INTERFACE)
target_include_directories(cairn_idl INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
