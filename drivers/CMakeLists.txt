# cairn_drivers: pure decoders (bytes -> measurements), transports (UDP, serial, SocketCAN, ...) and
# capture importers. Sources live in one folder per device kind under src/.
file(GLOB_RECURSE CAIRN_DRIVERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(cairn_drivers ${CAIRN_DRIVERS_SOURCES})
target_include_directories(cairn_drivers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cairn_drivers PUBLIC cairn_core PRIVATE PkgConfig::PCAP PkgConfig::LIBGPIOD nlohmann_json::nlohmann_json SQLite::SQLite3 ZLIB::ZLIB)
cairn_target_defaults(cairn_drivers)
