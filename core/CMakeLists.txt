# cairn_core: time, geometry, point clouds, measurement types, queues, strict configuration, logging,
# and the MCAP recording format. Depends only on Debian packages.
file(GLOB CAIRN_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(cairn_core ${CAIRN_CORE_SOURCES})
target_include_directories(cairn_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cairn_core
  PUBLIC Eigen3::Eigen spdlog::spdlog yaml-cpp cairn_atomic_queue Threads::Threads
  PRIVATE PkgConfig::ZSTD PkgConfig::LZ4)
cairn_target_defaults(cairn_core)
