# Native tests: each folder tests/native/<concern>/ becomes test_<concern>,
# a GoogleTest binary linked to that concern's library; ctest runs every test.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB concern_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/native/*)
foreach(dir IN LISTS concern_dirs)
  if(NOT IS_DIRECTORY ${dir})
    continue()
  endif()
  get_filename_component(concern ${dir} NAME)
  file(GLOB srcs CONFIGURE_DEPENDS ${dir}/*.cpp)
  if(NOT srcs)
    continue()
  endif()
  add_executable(test_${concern} ${srcs})
  target_include_directories(test_${concern} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/native)
  # A concern's tests link only that concern (and what it needs), so work in
  # progress elsewhere cannot break them.
  if(TARGET tomodem_${concern})
    target_link_libraries(test_${concern} PRIVATE tomodem_${concern} GTest::gtest_main)
  else()
    target_link_libraries(test_${concern} PRIVATE tomodem_all GTest::gtest_main)
  endif()
  target_compile_definitions(test_${concern} PRIVATE
    TOMODEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}" TOMODEM_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(test_${concern} DISCOVERY_MODE PRE_TEST
    TEST_PREFIX "${concern}." PROPERTIES LABELS "native;${concern}" TIMEOUT 600)
endforeach()

foreach(sub java macros gui cli liggghts reliability)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
