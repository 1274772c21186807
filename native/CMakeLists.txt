# The native core: one static library per concern (native/src/<concern>),
# linked whole into libtomodem.so, the tomodem CLI and the JNI library.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(TIFF REQUIRED)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# Only OpenCV's core and imgproc modules (libopencv-core-dev and
# libopencv-imgproc-dev ship no CMake config, so find them by hand).
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(OPENCV_CORE_LIB opencv_core REQUIRED)
find_library(OPENCV_IMGPROC_LIB opencv_imgproc REQUIRED)

# GSL is linked statically so the native library in the jar needs little
# beyond glibc, libstdc++ and libgomp (docs/install.md lists the rest).
find_library(GSL_STATIC_LIB NAMES libgsl.a REQUIRED)
find_library(GSLCBLAS_STATIC_LIB NAMES libgslcblas.a REQUIRED)
find_path(GSL_INCLUDE_DIR gsl/gsl_version.h REQUIRED)

add_library(tomodem_build_flags INTERFACE)
target_compile_options(tomodem_build_flags INTERFACE -Wall -Wextra -Wno-unused-parameter)
target_compile_definitions(tomodem_build_flags INTERFACE
  TOMODEM_VERSION="${PROJECT_VERSION}")
if(TOMODEM_SANITIZE)
  target_compile_options(tomodem_build_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(tomodem_build_flags INTERFACE -fsanitize=address,undefined)
endif()

# tomodem_concern(NAME DEP...): a static library of native/src/NAME/*.cpp.
set(TOMODEM_CONCERNS "" CACHE INTERNAL "")
function(tomodem_concern name)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  add_library(tomodem_${name} STATIC ${srcs})
  target_include_directories(tomodem_${name} PUBLIC
    ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(tomodem_${name} PUBLIC tomodem_build_flags)
  foreach(dep IN LISTS ARGN)
    if(TARGET tomodem_${dep})
      target_link_libraries(tomodem_${name} PUBLIC tomodem_${dep})
    elseif(TARGET ${dep})
      target_link_libraries(tomodem_${name} PUBLIC ${dep})
    endif()
  endforeach()
  set(TOMODEM_CONCERNS ${TOMODEM_CONCERNS} tomodem_${name} CACHE INTERNAL "")
endfunction()

add_library(tomodem_gsl INTERFACE)
target_include_directories(tomodem_gsl INTERFACE ${GSL_INCLUDE_DIR})
target_link_libraries(tomodem_gsl INTERFACE ${GSL_STATIC_LIB} ${GSLCBLAS_STATIC_LIB} m)
add_library(tomodem_opencv INTERFACE)
target_include_directories(tomodem_opencv INTERFACE ${OPENCV_INCLUDE_DIR})
target_link_libraries(tomodem_opencv INTERFACE ${OPENCV_IMGPROC_LIB} ${OPENCV_CORE_LIB})

tomodem_concern(core TIFF::TIFF Eigen3::Eigen OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json tomodem_gsl)
tomodem_concern(volume core TIFF::TIFF)
tomodem_concern(io core)
tomodem_concern(plot io ZLIB::ZLIB)
tomodem_concern(preprocess volume io)
tomodem_concern(distance volume)
tomodem_concern(watershed volume distance)
tomodem_concern(container io volume)
tomodem_concern(dem io container)
# The contact code fuses multiply-adds only where dem/fused.hpp says so, on
# the scalar path and in the AVX2 lanes alike (the same bits on both).
if(TARGET tomodem_dem)
  target_compile_options(tomodem_dem PRIVATE -ffp-contract=off)
endif()
tomodem_concern(spheres volume io distance watershed preprocess container)
tomodem_concern(phantom volume io container dem)
tomodem_concern(analysis io container dem spheres volume plot)

# sqrt without the errno branch in the contact loop (nothing there reads errno).
target_compile_options(tomodem_dem PRIVATE -fno-math-errno)
# The refinement's model loop vectorises only without sqrt's errno call and
# with its selects if-converted (no trapping compares); nothing reads errno
# or the floating-point exception flags there.
target_compile_options(tomodem_spheres PRIVATE -fno-math-errno -fno-trapping-math)

# Everything, for the final binaries.
add_library(tomodem_all INTERFACE)
target_link_libraries(tomodem_all INTERFACE "$<LINK_GROUP:RESCAN,${TOMODEM_CONCERNS}>")

# libtomodem.so: the whole core as a shared library for other programs.
# It is built from the concerns' object files (not their archives), so every
# symbol is in it whatever uses it.
set(concern_objects "")
foreach(concern IN LISTS TOMODEM_CONCERNS)
  list(APPEND concern_objects $<TARGET_OBJECTS:${concern}>)
endforeach()
add_library(tomodem SHARED shared_library.cpp ${concern_objects})
target_link_libraries(tomodem PRIVATE tomodem_build_flags TIFF::TIFF ZLIB::ZLIB Eigen3::Eigen OpenMP::OpenMP_CXX
  nlohmann_json::nlohmann_json tomodem_gsl tomodem_opencv)
target_link_options(tomodem PRIVATE -Wl,--no-undefined)
target_include_directories(tomodem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)

# The command line: every cli/cmd_*.cpp registers one subcommand.
# The commands are an object library so their static registrations are kept,
# both in the CLI and in the JNI library, which runs them in-process for the
# ImageJ commands (org.tomodem.core.Commands).
file(GLOB TOMODEM_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
list(REMOVE_ITEM TOMODEM_COMMAND_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cpp)
add_library(tomodem_commands OBJECT ${TOMODEM_COMMAND_SOURCES})
target_include_directories(tomodem_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(tomodem_commands PUBLIC tomodem_all)
add_executable(tomodem_cli cli/main.cpp)
set_target_properties(tomodem_cli PROPERTIES OUTPUT_NAME tomodem)
target_link_libraries(tomodem_cli PRIVATE tomodem_commands tomodem_all)

if(TOMODEM_JAVA AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/jni/CMakeLists.txt)
  add_subdirectory(jni)
endif()
