# The bead editor's native actions as macro commands (issue 8): split and refit on a
# segmented tiny phantom, and the error of a split in the air. Included at the end of
# tests/macros/suite.cmake (tomodem_macro_test, ${work}, ${long_env} defined there).
add_test(NAME macro.suite_split COMMAND ${long_env} ${expect} 0 "suite_split.ijm: all checks passed"
  ${front} macro ${CMAKE_CURRENT_SOURCE_DIR}/suite_split.ijm ${work})
set_tests_properties(macro.suite_split PROPERTIES LABELS macro RESOURCE_LOCK xvfb TIMEOUT 900)
tomodem_macro_test(suite_split_empty 1 "split of bead 41 into 2: .*empty region" ABSENT "not reached" ARG ${work})
