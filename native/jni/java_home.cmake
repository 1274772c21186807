# Finds the JDK from the real path of `javac` (TOOLCHAIN.md: CMake's FindJNI
# misses Debian's JDK unless JAVA_HOME is set, and globbing /usr/lib/jvm may
# pick a JDK no package installed). Included by native/jni/ and plugins/.
if(NOT DEFINED TOMODEM_JAVA_HOME)
  if(DEFINED ENV{JAVA_HOME} AND EXISTS "$ENV{JAVA_HOME}/include/jni.h")
    set(home "$ENV{JAVA_HOME}")
  else()
    find_program(TOMODEM_JAVAC_PROGRAM javac)
    if(NOT TOMODEM_JAVAC_PROGRAM)
      message(FATAL_ERROR "TomoDEM: javac not found; install openjdk-17-jdk (./tomodem setup) "
                          "or configure with -DTOMODEM_JAVA=OFF")
    endif()
    file(REAL_PATH "${TOMODEM_JAVAC_PROGRAM}" javac_real)
    get_filename_component(bin_dir "${javac_real}" DIRECTORY)
    get_filename_component(home "${bin_dir}" DIRECTORY)
  endif()
  set(TOMODEM_JAVA_HOME "${home}" CACHE PATH "JDK used for the JNI library and the plugin jar")
endif()
set(ENV{JAVA_HOME} "${TOMODEM_JAVA_HOME}")
set(JAVA_HOME "${TOMODEM_JAVA_HOME}")
