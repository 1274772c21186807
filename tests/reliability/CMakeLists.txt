# Reliability (issue 10): every row of the bad-input table of docs/reliability.md
# against the built CLI, and the resource guards of tomodem/resources.hpp.
# Added by tests/CMakeLists.txt's foreach(sub ...) like cli and macros.
add_test(NAME reliability.bad_inputs
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs.sh $<TARGET_FILE:tomodem_cli> ${CMAKE_SOURCE_DIR})
# The kill row runs `phantom --preset medium` for up to a minute; the table
# rows share the output names, so nothing else may run beside it in one tree.
set_tests_properties(reliability.bad_inputs PROPERTIES LABELS "reliability;cli" TIMEOUT 300
  RESOURCE_LOCK reliability_cli)

add_executable(test_reliability ${CMAKE_CURRENT_SOURCE_DIR}/test_resources.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_interrupts.cpp)
target_link_libraries(test_reliability PRIVATE tomodem_core tomodem_io GTest::gtest_main)
gtest_discover_tests(test_reliability DISCOVERY_MODE PRE_TEST
  TEST_PREFIX "reliability." PROPERTIES LABELS "native;reliability" TIMEOUT 120)

# Batch macros resume after a kill (item 4): macros/batch_segment.ijm killed
# after its first tomograph, run again, then again after an input changed.
if(TARGET tomodem_plugin_jar)
  add_test(NAME reliability.batch_resume
    COMMAND ${CMAKE_COMMAND} -E env TOMODEM_BUILD_DIR=${CMAKE_BINARY_DIR} TOMODEM_MACRO_TIMEOUT_S=300
      bash ${CMAKE_CURRENT_SOURCE_DIR}/batch_resume.sh $<TARGET_FILE:tomodem_cli> ${CMAKE_SOURCE_DIR})
  set_tests_properties(reliability.batch_resume PROPERTIES LABELS "reliability;macro" TIMEOUT 600
    RESOURCE_LOCK xvfb)
endif()
