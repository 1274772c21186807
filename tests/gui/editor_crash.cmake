# The bead editor's crash recovery under Xvfb (issue 10, item 3): edits by mouse and keys,
# kill -9 of the JVM, restore in a new ImageJ (editor_crash.sh). Included by CMakeLists.txt.
add_test(NAME gui.editor_crash
  COMMAND ${TOMODEM_XVFB_RUN} -a -s "-screen 0 1280x1024x24"
    ${CMAKE_CURRENT_SOURCE_DIR}/editor_crash.sh ${TOMODEM_TEST_IMAGEJ_DIR} ${CMAKE_CURRENT_BINARY_DIR}/editor_crash)
set_tests_properties(gui.editor_crash PROPERTIES LABELS "gui;reliability" RESOURCE_LOCK xvfb TIMEOUT 300)
