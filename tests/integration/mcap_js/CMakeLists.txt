# Cross-check of cairn's MCAP files against the reference TypeScript reader (@mcap/core in Node):
# the fixture writer records a file + manifest, check_mcap.mjs reads it back with McapIndexedReader and
# McapStreamReader. Node packages come from `tools/setup-deps --tests` (npm ci here).
add_executable(mcap_js_fixture_writer mcap_js_fixture_writer.cc)
target_link_libraries(mcap_js_fixture_writer PRIVATE cairn_core nlohmann_json::nlohmann_json)
cairn_target_defaults(mcap_js_fixture_writer)

foreach(compression zstd lz4 none)
  add_test(NAME mcap_js.cross_check_${compression}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_cross_check.sh
      $<TARGET_FILE:mcap_js_fixture_writer> ${compression} ${CMAKE_CURRENT_BINARY_DIR}/cross_check_${compression})
  set_tests_properties(mcap_js.cross_check_${compression} PROPERTIES LABELS integration TIMEOUT 120)
endforeach()

# cairnd's own recorder output, checked message by message against the recording it replayed.
add_executable(mcap_manifest mcap_manifest.cc)
target_link_libraries(mcap_manifest PRIVATE cairn_core nlohmann_json::nlohmann_json)
cairn_target_defaults(mcap_manifest)
add_test(NAME mcap_js.cairnd_recording
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_cairnd_check.sh $<TARGET_FILE:cairn> $<TARGET_FILE:cairnd>
    $<TARGET_FILE:mcap_manifest> ${CMAKE_SOURCE_DIR}/config/profiles/vlp16-static.yaml
    ${CMAKE_CURRENT_BINARY_DIR}/cairnd_recording)
set_tests_properties(mcap_js.cairnd_recording PROPERTIES LABELS integration TIMEOUT 120)
