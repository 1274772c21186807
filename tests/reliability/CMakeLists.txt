# Reliability (issue 10): every row of the bad-input table of docs/reliability.md
# against the built CLI, and the resource guards of tomodem/resources.hpp.
# Added by tests/CMakeLists.txt's foreach(sub ...) like cli and macros.
add_test(NAME reliability.bad_inputs
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs.sh $<TARGET_FILE:tomodem_cli> ${CMAKE_SOURCE_DIR})
# The kill row runs `phantom --preset medium` for up to a minute; the table
# rows share the output names, so nothing else may run beside it in one tree.
set_tests_properties(reliability.bad_inputs PROPERTIES LABELS "reliability;cli" TIMEOUT 300
  RESOURCE_LOCK reliability_cli)

add_executable(test_reliability ${CMAKE_CURRENT_SOURCE_DIR}/test_resources.cpp)
target_link_libraries(test_reliability PRIVATE tomodem_core GTest::gtest_main)
gtest_discover_tests(test_reliability DISCOVERY_MODE PRE_TEST
  TEST_PREFIX "reliability." PROPERTIES LABELS "native;reliability" TIMEOUT 120)
