# The bead editor's GUI test (issue 8, item 5), included at the end of tests/gui/CMakeLists.txt.
add_test(NAME gui.editor
  COMMAND ${TOMODEM_XVFB_RUN} -a -s "-screen 0 1280x1024x24"
    ${CMAKE_CURRENT_SOURCE_DIR}/editor.sh ${TOMODEM_TEST_IMAGEJ_DIR} ${CMAKE_CURRENT_BINARY_DIR}/editor)
set_tests_properties(gui.editor PROPERTIES LABELS gui RESOURCE_LOCK xvfb TIMEOUT 300)
