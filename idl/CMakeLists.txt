# cairn_idl: the ROS 2 message types (DDS IDL in msg/<pkg>/msg/<Name>.idl, module <pkg>::msg::dds_,
# struct <Name>_, final extensibility, XCDR1) plus cairn_msgs, generated at build time by Cyclone's idlc,
# and the small C++ RAII layer over Cyclone's C API (include/cairn/idl/dds/). That layer is the only code
# in cairn that calls dds_*; everything else uses it and the generated C structs.
file(GLOB_RECURSE CAIRN_IDL_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/msg/*.idl)
idlc_generate(TARGET cairn_idl_generated
  FILES ${CAIRN_IDL_FILES}
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/msg
  BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/msg
  DEFAULT_EXTENSIBILITY final)

# The generated C, compiled once as C (it does not pass cairn's C++ warning set, e.g. -Wold-style-cast).
add_library(cairn_idl_types STATIC)
target_link_libraries(cairn_idl_types PRIVATE cairn_idl_generated PUBLIC CycloneDDS::ddsc)
target_include_directories(cairn_idl_types PUBLIC ${CMAKE_CURRENT_BINARY_DIR})

file(GLOB CAIRN_IDL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(cairn_idl ${CAIRN_IDL_SOURCES})
target_include_directories(cairn_idl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cairn_idl PUBLIC cairn_idl_types cairn_core CycloneDDS::ddsc)
cairn_target_defaults(cairn_idl)

# The IDL sources, for consumers that generate other bindings (the Fast DDS interop tests).
set(CAIRN_IDL_DIR ${CMAKE_CURRENT_SOURCE_DIR}/msg CACHE INTERNAL "cairn's DDS IDL folder")
