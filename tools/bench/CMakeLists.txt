# Google Benchmark programs. Run from the build dir, e.g. tools/bench/cairn_bench_mcap.
add_executable(cairn_bench_mcap mcap_write_bench.cc)
target_link_libraries(cairn_bench_mcap PRIVATE cairn_core benchmark::benchmark)
cairn_target_defaults(cairn_bench_mcap)
