# libtomodem_jni.so: the JNI bridge between org.tomodem.core and the native
# core. One source per Java class it serves, all inside one exception guard
# (jni_support.hpp). It links the core's static libraries whole, so the jar
# that carries it needs nothing of ours at run time; symbols of the static
# libraries stay hidden so a Fiji that loads another libtiff or GSL is not
# confused by ours.
include(${CMAKE_CURRENT_SOURCE_DIR}/java_home.cmake)
find_package(JNI REQUIRED COMPONENTS JVM)

# The folder inside the jar that holds the library, as org.tomodem.core.
# NativeLibrary spells it: <os>-<arch> with Java's os.arch "amd64" -> x86_64.
string(TOLOWER "${CMAKE_SYSTEM_NAME}" os)
set(arch "${CMAKE_SYSTEM_PROCESSOR}")
if(arch STREQUAL "AMD64" OR arch STREQUAL "amd64")
  set(arch x86_64)
endif()
set(TOMODEM_JNI_PLATFORM "${os}-${arch}" CACHE INTERNAL "jar folder of the JNI library")

file(GLOB jni_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(tomodem_jni SHARED ${jni_sources})
target_include_directories(tomodem_jni PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(tomodem_jni SYSTEM PRIVATE ${JNI_INCLUDE_DIRS})
# tomodem_jni_headers: the javac -h headers, made by add_jar in plugins/.
target_link_libraries(tomodem_jni PRIVATE tomodem_all tomodem_jni_headers)
# The CLI's commands, run in-process by org.tomodem.core.Commands.
target_link_libraries(tomodem_jni PRIVATE tomodem_commands)
set_target_properties(tomodem_jni PROPERTIES
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
# Fail at link time, not in a user's Fiji, if a symbol is missing. libstdc++
# is linked in (hidden), so a Fiji on an older distribution than the build
# machine does not need our GLIBCXX version; what remains is listed by
# `ldd lib/libtomodem_jni.so` (glibc, libgomp, libtiff and its codecs).
target_link_options(tomodem_jni PRIVATE -Wl,--no-undefined -Wl,--exclude-libs,ALL
  -static-libstdc++ -static-libgcc)
