# cairn_mapping: map representations, range-data inserters and map exports.
file(GLOB_RECURSE CAIRN_MAPPING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(cairn_mapping ${CAIRN_MAPPING_SOURCES})
target_include_directories(cairn_mapping PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cairn_mapping PUBLIC cairn_core PRIVATE Ceres::ceres)
cairn_target_defaults(cairn_mapping)
