# Google Benchmark programs, one per *_bench.cc: tools/bench/cairn_bench_<name> in the build dir.
# Results and the commands that produced them are in docs/BENCHMARKS.md.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(source ${bench_sources})
  get_filename_component(name ${source} NAME_WE)
  string(REGEX REPLACE "_bench$" "" short ${name})
  add_executable(cairn_bench_${short} ${source})
  target_link_libraries(cairn_bench_${short} PRIVATE cairn_daemon benchmark::benchmark)
  target_compile_definitions(cairn_bench_${short} PRIVATE CAIRN_SHARED_DATA_DIR="${CAIRN_SHARED_DATA_DIR}")
  cairn_target_defaults(cairn_bench_${short})
endforeach()

# dds_latency also writes through the DDS layer itself (its raw-stack phase and subscriber process) and
# loads the loopback Cyclone config; run it through tools/bench/dds-latency (a network namespace with only lo).
if(TARGET cairn_bench_dds_latency)
  target_link_libraries(cairn_bench_dds_latency PRIVATE cairn_idl)
  target_compile_definitions(cairn_bench_dds_latency PRIVATE CAIRN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
