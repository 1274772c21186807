# libFuzzer targets, one per reader of user files (issue 10, item 1). Built
# only with -DTOMODEM_FUZZ=ON and clang; tools/fuzz.sh configures build-fuzz/
# with the sanitizer flags on the whole core, builds these and runs them.
# Each target also becomes a ctest that replays its seed corpus and every
# saved crash (tests/fuzz/regressions/<target>/) once, so a fixed crash stays
# fixed.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "TOMODEM_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++); fuzz targets skipped")
  return()
endif()

# The readers of native/src/io/ alone, instrumented, without the writers of
# other formats: the fuzzers need no more, and clang 14 (Debian 12) cannot yet
# compile every io source (C++20 lambdas capturing structured bindings in
# liggghts_export.cpp need clang 16).
file(GLOB fuzz_io_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/native/src/io/*.cpp)
list(FILTER fuzz_io_sources EXCLUDE REGEX "liggghts_(export|binning)\\.cpp$")
add_library(tomodem_fuzz_io STATIC ${fuzz_io_sources})
target_include_directories(tomodem_fuzz_io PUBLIC ${CMAKE_SOURCE_DIR}/native/include ${CMAKE_SOURCE_DIR}/native/src)
target_link_libraries(tomodem_fuzz_io PUBLIC tomodem_core)

set(TOMODEM_FUZZ_TARGETS
  tiff:tomodem_volume
  beads_csv:tomodem_fuzz_io
  container_json:tomodem_fuzz_io
  scene_json:tomodem_fuzz_io
  liggghts_dump:tomodem_fuzz_io)

foreach(entry IN LISTS TOMODEM_FUZZ_TARGETS)
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 lib)
  add_executable(fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${lib})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  # Replay: libFuzzer runs each listed file once and exits non-zero on a crash.
  set(dirs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    list(APPEND dirs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  endif()
  add_test(NAME fuzz.${name}.replay
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay.sh $<TARGET_FILE:fuzz_${name}> ${dirs})
  set_tests_properties(fuzz.${name}.replay PROPERTIES LABELS "fuzz" TIMEOUT 120
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
endforeach()
