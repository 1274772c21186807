# Contract tests of the command line: --help everywhere, one-line errors with a
# non-zero exit on bad input, no file left under the requested name.
add_test(NAME cli.contract
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_contract_test.sh $<TARGET_FILE:tomodem_cli>)
set_tests_properties(cli.contract PROPERTIES LABELS "cli" TIMEOUT 300)
add_test(NAME cli.front_door
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/front_door_test.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(cli.front_door PROPERTIES LABELS "cli" TIMEOUT 120)
