# Every *_test.cc here is one GoogleTest executable linked against cairn_daemon; long cases carry the
# label "long" through the name suffix _long_test.cc.
file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(source ${test_sources})
  get_filename_component(name ${source} NAME_WE)
  if(name MATCHES "_long_test$")
    cairn_add_gtest(${name} SOURCES ${source} LIBS cairn_daemon LABELS long)
  else()
    cairn_add_gtest(${name} SOURCES ${source} LIBS cairn_daemon)
  endif()
endforeach()
