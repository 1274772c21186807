# The Java side: org.tomodem.core (plain Java API over the JNI library) and
# org.tomodem.ij (ImageJ commands), compiled with --release 8 so the jar loads
# in every Fiji, against Debian's ImageJ. No Maven is reachable here, so this
# uses CMake's UseJava.
#
#   tomodem_classes      classes + plugins.config; also writes the JNI headers
#                        (target tomodem_jni_headers, used by native/jni)
#   tomodem_plugin_jar   imagej/plugins/TomoDEM_.jar = the classes jar plus
#                        native/<os>-<arch>/libtomodem_jni.so, the layout
#                        org.tomodem.core.NativeLibrary loads from
# The header-making jar and the JNI library are separate targets and the final
# jar is assembled from both afterwards, so there is no dependency cycle.
include(${CMAKE_SOURCE_DIR}/native/jni/java_home.cmake)
find_package(Java 11 REQUIRED COMPONENTS Development)
include(UseJava)

find_file(TOMODEM_IJ_JAR ij.jar PATHS /usr/share/java NO_DEFAULT_PATH)
if(NOT TOMODEM_IJ_JAR)
  message(FATAL_ERROR "TomoDEM: /usr/share/java/ij.jar not found; install libij-java (./tomodem setup)")
endif()

set(CMAKE_JAVA_COMPILE_FLAGS --release 8 -encoding UTF-8 -Xlint:all -Xlint:-options -Xlint:-serial)

file(GLOB_RECURSE plugin_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.java)
add_jar(tomodem_classes
  SOURCES ${plugin_sources}
  RESOURCES NAMESPACE "." resources/plugins.config
  INCLUDE_JARS ${TOMODEM_IJ_JAR}
  OUTPUT_NAME tomodem_classes
  GENERATE_NATIVE_HEADERS tomodem_jni_headers DESTINATION ${CMAKE_CURRENT_BINARY_DIR}/jni_headers)
get_target_property(TOMODEM_CLASSES_JAR tomodem_classes JAR_FILE)
set(TOMODEM_CLASSES_JAR ${TOMODEM_CLASSES_JAR} CACHE INTERNAL "jar of the TomoDEM classes")

set(TOMODEM_IMAGEJ_DIR ${CMAKE_BINARY_DIR}/imagej CACHE INTERNAL "ImageJ folder whose plugins/ holds TomoDEM_.jar")
set(TOMODEM_PLUGIN_JAR ${TOMODEM_IMAGEJ_DIR}/plugins/TomoDEM_.jar CACHE INTERNAL "the plugin jar")
set(stage ${CMAKE_CURRENT_BINARY_DIR}/jar_native)
set(native_dir native/${TOMODEM_JNI_PLATFORM})
add_custom_command(OUTPUT ${TOMODEM_PLUGIN_JAR}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${stage}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${stage}/${native_dir} ${TOMODEM_IMAGEJ_DIR}/plugins
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:tomodem_jni> ${stage}/${native_dir}/libtomodem_jni.so
  COMMAND ${CMAKE_COMMAND} -E copy ${TOMODEM_CLASSES_JAR} ${TOMODEM_PLUGIN_JAR}.partial
  COMMAND ${Java_JAR_EXECUTABLE} uf ${TOMODEM_PLUGIN_JAR}.partial -C ${stage} ${native_dir}/libtomodem_jni.so
  COMMAND ${CMAKE_COMMAND} -E rename ${TOMODEM_PLUGIN_JAR}.partial ${TOMODEM_PLUGIN_JAR}
  DEPENDS tomodem_classes ${TOMODEM_CLASSES_JAR} tomodem_jni $<TARGET_FILE:tomodem_jni>
  COMMENT "Assembling imagej/plugins/TomoDEM_.jar (classes + ${native_dir}/libtomodem_jni.so)"
  VERBATIM)
add_custom_target(tomodem_plugin_jar ALL DEPENDS ${TOMODEM_PLUGIN_JAR})
