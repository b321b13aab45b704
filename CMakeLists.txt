cmake_minimum_required(VERSION 3.25)
project(cairn VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(CAIRN_WERROR "Treat compiler warnings as errors" OFF)
option(CAIRN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CAIRN_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(CAIRN_BUILD_TESTS "Build the test suite" ON)
option(CAIRN_BUILD_BENCHMARKS "Build the benchmarks in tools/bench" ON)
option(CAIRN_BUILD_SIM "Build the simulator (tools/sim, needs Embree and assimp)" ON)
option(CAIRN_BUILD_INTEGRATION_TESTS "Build the whole-process tests in tests/integration (need the tools)" ON)

include(cmake/CairnWarnings.cmake)
include(cmake/CairnDependencies.cmake)

enable_testing()

# Real recordings live outside the repository (never copied in); tests and benchmarks that need them
# skip with a message when the folder is absent.
set(CAIRN_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Folder with the shared real recordings")

add_subdirectory(core)
add_subdirectory(drivers)
add_subdirectory(estimation)
add_subdirectory(mapping)
add_subdirectory(planning)
add_subdirectory(idl)
add_subdirectory(tools)
if(CAIRN_BUILD_TESTS)
  add_subdirectory(tests)
endif()
