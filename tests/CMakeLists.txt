include(GoogleTest)

# Real recordings live outside the repository (never copied in); tests that need them skip with a
# message when the folder is absent.
# (CAIRN_SHARED_DATA_DIR is defined in the top-level CMakeLists.)

# cairn_add_gtest(name SOURCES ... LIBS ... [LABELS ...])
function(cairn_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    CAIRN_SHARED_DATA_DIR="${CAIRN_SHARED_DATA_DIR}"
    CAIRN_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    CAIRN_BINARY_DIR="${CMAKE_BINARY_DIR}")
  cairn_target_defaults(${name})
  set(labels unit)
  if(ARG_LABELS)
    set(labels ${ARG_LABELS})
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS "${labels}" DISCOVERY_TIMEOUT 60)
endfunction()

# cairn_add_test_folder(LIB): every *_test.cc in the current folder becomes one GoogleTest executable
# linked against LIB; files named *_long_test.cc get the label "long" (run with ctest -L long).
function(cairn_add_test_folder lib)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
  foreach(source ${test_sources})
    get_filename_component(name ${source} NAME_WE)
    if(name MATCHES "_long_test$")
      cairn_add_gtest(${name} SOURCES ${source} LIBS ${lib} LABELS long)
    else()
      cairn_add_gtest(${name} SOURCES ${source} LIBS ${lib})
    endif()
  endforeach()
endfunction()

set(test_dirs core drivers mapping estimation daemon)
if(CAIRN_BUILD_INTEGRATION_TESTS)
  list(APPEND test_dirs integration)
endif()
foreach(dir ${test_dirs})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
if(CAIRN_FUZZ)
  add_subdirectory(fuzz)
endif()
