# LIGGGHTS cross-checks (issue 9): run Debian's liggghts 3.8 (and mpirun) on
# decks written by export_liggghts. Every test carries the ctest label
# "liggghts": `ctest -L liggghts` after
#     apt-get install -y --no-install-recommends liggghts
# and `ctest -LE liggghts` leaves them out. Without liggghts on PATH the tests
# fail with a message that says so (they never skip silently).
#
#   test_liggghts        needs only tomodem_io: closed-form contact cases and
#                        export -> run (1 and 2 MPI ranks) -> import
#   test_liggghts_xval   also TomoDEM's engine (tomodem_dem): the same scenes
#                        in both engines
if(NOT TARGET GTest::gtest_main)
  find_package(GTest REQUIRED)
endif()
include(GoogleTest)

set(liggghts_common ${CMAKE_CURRENT_LIST_DIR}/liggghts_run.cpp)

add_executable(test_liggghts ${liggghts_common}
  ${CMAKE_CURRENT_LIST_DIR}/test_liggghts_closed_form.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_liggghts_roundtrip.cpp)
target_link_libraries(test_liggghts PRIVATE tomodem_io GTest::gtest_main)
gtest_discover_tests(test_liggghts DISCOVERY_MODE PRE_TEST TEST_PREFIX "liggghts."
  PROPERTIES LABELS "liggghts" TIMEOUT 900 RESOURCE_LOCK liggghts)

if(TARGET tomodem_dem)
  add_executable(test_liggghts_xval ${liggghts_common}
    ${CMAKE_CURRENT_LIST_DIR}/test_liggghts_xval.cpp)
  target_link_libraries(test_liggghts_xval PRIVATE tomodem_dem tomodem_io GTest::gtest_main)
  gtest_discover_tests(test_liggghts_xval DISCOVERY_MODE PRE_TEST TEST_PREFIX "liggghts.xval."
    PROPERTIES LABELS "liggghts" TIMEOUT 1800 RESOURCE_LOCK liggghts ENVIRONMENT "OMP_NUM_THREADS=1")
endif()

if(TARGET tomodem_cli)
  add_test(NAME liggghts.cli COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/cli_liggghts_test.sh $<TARGET_FILE:tomodem_cli>)
  set_tests_properties(liggghts.cli PROPERTIES LABELS "liggghts;cli" TIMEOUT 900 RESOURCE_LOCK liggghts)
endif()
