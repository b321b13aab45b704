# Integration tests: whole processes (cairnd, cairn), recordings checked by @mcap/core in Node, network
# namespaces. Each subfolder registers its own tests.
file(GLOB subdirs CONFIGURE_DEPENDS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${subdirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
