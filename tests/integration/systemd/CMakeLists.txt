# The shipped unit passes `systemd-analyze verify` with the freshly built cairnd as ExecStart.
add_test(NAME systemd.verify_unit COMMAND ${CMAKE_SOURCE_DIR}/systemd/verify-unit.sh $<TARGET_FILE:cairnd>)
set_tests_properties(systemd.verify_unit PROPERTIES LABELS integration SKIP_REGULAR_EXPRESSION "skipped")
