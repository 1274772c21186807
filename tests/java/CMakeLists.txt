# JUnit 5 tests of the Java API (plugins/tests/), run with Debian's console
# launcher (no Maven here). Two runs: the library loaded from TomoDEM_.jar as a
# user's Fiji does, and from java.library.path (the fallback). Label: java.
if(NOT TARGET tomodem_classes)
  return()
endif()
include(${CMAKE_SOURCE_DIR}/native/jni/java_home.cmake)
find_package(Java 11 REQUIRED COMPONENTS Runtime Development)
include(UseJava)

find_file(TOMODEM_JUNIT_JAR junit-platform-console-standalone.jar PATHS /usr/share/java NO_DEFAULT_PATH)
if(NOT TOMODEM_JUNIT_JAR)
  message(WARNING "TomoDEM: junit5 is not installed (./tomodem setup); the Java tests are skipped")
  return()
endif()

set(CMAKE_JAVA_COMPILE_FLAGS --release 8 -encoding UTF-8 -Xlint:all -Xlint:-options)
file(GLOB_RECURSE test_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/plugins/tests/*.java)
add_jar(tomodem_java_tests
  SOURCES ${test_sources}
  INCLUDE_JARS tomodem_classes ${TOMODEM_IJ_JAR} ${TOMODEM_JUNIT_JAR}
  OUTPUT_NAME tomodem_java_tests)
add_dependencies(tomodem_java_tests tomodem_plugin_jar)
get_target_property(tests_jar tomodem_java_tests JAR_FILE)

set(common
  -Djava.awt.headless=true
  -Dtomodem.test.version=${PROJECT_VERSION}
  -Djava.io.tmpdir=${CMAKE_CURRENT_BINARY_DIR}/tmp)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)
set(launcher --scan-class-path ${tests_jar} --fail-if-no-tests --disable-ansi-colors
  --details=tree)

add_test(NAME java.junit_from_jar
  COMMAND ${Java_JAVA_EXECUTABLE} ${common}
    -Dtomodem.test.expect_source=jar:native/${TOMODEM_JNI_PLATFORM}/libtomodem_jni.so
    -jar ${TOMODEM_JUNIT_JAR}
    --class-path ${tests_jar}:${TOMODEM_PLUGIN_JAR}:${TOMODEM_IJ_JAR} ${launcher}
    --reports-dir=${CMAKE_CURRENT_BINARY_DIR}/reports/from_jar)
add_test(NAME java.junit_from_library_path
  COMMAND ${Java_JAVA_EXECUTABLE} ${common}
    -Dtomodem.test.expect_source=java.library.path
    -Djava.library.path=$<TARGET_FILE_DIR:tomodem_jni>
    -jar ${TOMODEM_JUNIT_JAR}
    --class-path ${tests_jar}:${TOMODEM_CLASSES_JAR}:${TOMODEM_IJ_JAR} ${launcher}
    --reports-dir=${CMAKE_CURRENT_BINARY_DIR}/reports/from_library_path)
set_tests_properties(java.junit_from_jar java.junit_from_library_path PROPERTIES
  LABELS java TIMEOUT 300)
