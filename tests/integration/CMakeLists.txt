# Integration tests: whole processes (cairnd, cairn), recordings checked by @mcap/core in Node, network
# namespaces. Each subfolder registers its own tests. map_3d maps simulator courses, so it needs cairn-sim.
file(GLOB subdirs CONFIGURE_DEPENDS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${subdirs})
  get_filename_component(name ${dir} NAME)
  if(name STREQUAL "map_3d" AND NOT CAIRN_BUILD_SIM)
    continue()
  endif()
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
