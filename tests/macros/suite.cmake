# The ImageJ suite's headless macro tests (issue 8): every command, the bead editor's macro
# actions, and the shipped macros (pipeline, batch). Included at the end of
# tests/macros/CMakeLists.txt, which defines tomodem_macro_test, ${work}, ${expect}, ${front}.
tomodem_macro_test(suite_edit 0 "suite_edit.ijm: all checks passed" ARG ${work})
tomodem_macro_test(suite_edit_bad_id 1 "no bead 812 in bad_id\\.csv" ABSENT "not reached" ARG ${work})
tomodem_macro_test(suite_bad_beads 1 "bad_radius\\.csv line 3: r_um" ABSENT "not reached" ARG ${work})

# The ones that segment and simulate phantoms need more than the 120 s of the quick tests.
set(long_env ${CMAKE_COMMAND} -E env TOMODEM_BUILD_DIR=${CMAKE_BINARY_DIR} TOMODEM_MACRO_TIMEOUT_S=840)
add_test(NAME macro.suite_commands COMMAND ${long_env} ${expect} 0 "suite_commands.ijm: all checks passed"
  ${front} macro ${CMAKE_CURRENT_SOURCE_DIR}/suite_commands.ijm ${work})
add_test(NAME macro.suite_batch COMMAND ${long_env} ${expect} 0 "suite_batch.ijm: all checks passed"
  ${front} macro ${CMAKE_CURRENT_SOURCE_DIR}/suite_batch.ijm "${work} ${CMAKE_SOURCE_DIR}")
add_test(NAME macro.pipeline COMMAND ${long_env} ${expect} 0 "TomoDEM pipeline wrote"
  ${front} macro ${CMAKE_SOURCE_DIR}/macros/pipeline.ijm "${work}/pipeline hole=container")
set_tests_properties(macro.suite_commands macro.suite_batch macro.pipeline PROPERTIES
  LABELS macro RESOURCE_LOCK xvfb TIMEOUT 900)
include(${CMAKE_CURRENT_SOURCE_DIR}/suite_split.cmake)
