# One GUI smoke test under Xvfb (label gui): ImageJ with the TomoDEM plugins
# opens a calibrated stack and About TomoDEM, and a screenshot of the virtual
# screen is taken to build/tests/gui/smoke/screenshot.png (smoke.sh).
if(NOT TARGET tomodem_macro_test_imagej OR NOT DEFINED TOMODEM_TEST_IMAGEJ_DIR)
  return()
endif()
find_program(TOMODEM_XVFB_RUN xvfb-run)
if(NOT TOMODEM_XVFB_RUN)
  message(WARNING "TomoDEM: xvfb-run not found (./tomodem setup); the GUI test is skipped")
  return()
endif()
add_test(NAME gui.smoke
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/smoke.sh ${TOMODEM_TEST_IMAGEJ_DIR} ${CMAKE_CURRENT_BINARY_DIR}/smoke)
set_tests_properties(gui.smoke PROPERTIES LABELS gui RESOURCE_LOCK xvfb TIMEOUT 180)
include(${CMAKE_CURRENT_SOURCE_DIR}/suite.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/editor_crash.cmake)
