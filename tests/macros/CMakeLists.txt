# Headless ImageJ macro tests through the front door, `./tomodem macro`, under
# Xvfb (label macro). A good macro must exit 0, and each kind of macro failure
# must exit 1 with its message: ImageJ's own -batch exits 0 or hangs on these
# (TOOLCHAIN.md), so each failing macro here is a test that the runner really
# fails. expect.sh checks the exact status, so a hang (124) never passes.
if(NOT TARGET tomodem_plugin_jar)
  return()
endif()
include(${CMAKE_SOURCE_DIR}/native/jni/java_home.cmake)
find_package(Java 11 REQUIRED COMPONENTS Development)
include(UseJava)

# A second ImageJ folder for the tests (also used by tests/gui): TomoDEM_.jar
# plus a test jar with a plugin that throws and a menu-path helper, so the
# shipped jar carries no test code.
set(test_ij ${CMAKE_CURRENT_BINARY_DIR}/imagej)
set(TOMODEM_TEST_IMAGEJ_DIR ${test_ij} CACHE INTERNAL "ImageJ folder with TomoDEM_.jar and the test plugins")
set(CMAKE_JAVA_COMPILE_FLAGS --release 8 -encoding UTF-8)
add_jar(tomodem_macro_test_plugin
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/plugin/org/tomodem/testing/ThrowingPlugin.java
    ${CMAKE_CURRENT_SOURCE_DIR}/plugin/org/tomodem/testing/MenuPath.java
  RESOURCES NAMESPACE "." plugin/plugins.config
  INCLUDE_JARS ${TOMODEM_IJ_JAR}
  OUTPUT_NAME TomoDEM_Tests_
  OUTPUT_DIR ${test_ij}/plugins)
add_custom_command(OUTPUT ${test_ij}/plugins/TomoDEM_.jar
  COMMAND ${CMAKE_COMMAND} -E make_directory ${test_ij}/plugins
  COMMAND ${CMAKE_COMMAND} -E copy ${TOMODEM_PLUGIN_JAR} ${test_ij}/plugins/TomoDEM_.jar
  DEPENDS tomodem_plugin_jar ${TOMODEM_PLUGIN_JAR}
  COMMENT "Test ImageJ folder with TomoDEM_.jar and the throwing test plugin"
  VERBATIM)
add_custom_target(tomodem_macro_test_imagej ALL DEPENDS ${test_ij}/plugins/TomoDEM_.jar)
add_dependencies(tomodem_macro_test_imagej tomodem_macro_test_plugin)

set(work ${CMAKE_CURRENT_BINARY_DIR}/work)
file(MAKE_DIRECTORY ${work})
set(expect ${CMAKE_CURRENT_SOURCE_DIR}/expect.sh)
set(front ${CMAKE_SOURCE_DIR}/tomodem)
set(env ${CMAKE_COMMAND} -E env TOMODEM_BUILD_DIR=${CMAKE_BINARY_DIR} TOMODEM_MACRO_TIMEOUT_S=120)

# tomodem_macro_test(NAME RC PATTERN [ABSENT PATTERN] [IMAGEJ DIR] [ARG A] [FILE MACRO])
function(tomodem_macro_test name rc pattern)
  cmake_parse_arguments(T "" "ABSENT;IMAGEJ;ARG;FILE" "" ${ARGN})
  if(NOT T_FILE)
    set(T_FILE ${CMAKE_CURRENT_SOURCE_DIR}/${name}.ijm)
  endif()
  set(e ${env})
  if(T_ABSENT)
    list(APPEND e EXPECT_ABSENT=${T_ABSENT})
  endif()
  if(T_IMAGEJ)
    list(APPEND e TOMODEM_IMAGEJ_DIR=${T_IMAGEJ})
  endif()
  add_test(NAME macro.${name}
    COMMAND ${e} ${expect} ${rc} ${pattern} ${front} macro ${T_FILE} ${T_ARG})
  set_tests_properties(macro.${name} PROPERTIES LABELS macro RESOURCE_LOCK xvfb TIMEOUT 180)
endfunction()

tomodem_macro_test(good 0 "good.ijm: all checks passed" ARG ${work})
tomodem_macro_test(syntax_error 1 "Macro Error.*line 3" ABSENT "not reached")
tomodem_macro_test(unknown_command 1 "Unrecognized command: \"No Such TomoDEM Command\"" ABSENT "not reached")
tomodem_macro_test(exit_quietly 0 "stopping early is fine" ABSENT "not reached")
tomodem_macro_test(exit_message 1 "failed: .*stopping on purpose" ABSENT "not reached")
tomodem_macro_test(plugin_throws 1 "IllegalStateException: thrown on purpose by the macro tests"
  ABSENT "not reached" IMAGEJ ${test_ij})
tomodem_macro_test(corrupt_tiff 1 "failed: .*corrupt\\.tif: .*TIFF" ABSENT "not reached" ARG ${work})
include(${CMAKE_CURRENT_SOURCE_DIR}/suite.cmake)
