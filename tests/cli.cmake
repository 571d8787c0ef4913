# CLI tests: the real qcar binary driven by a shell script.
if(TARGET qcar)
  add_test(NAME cli.qcar COMMAND bash ${CMAKE_SOURCE_DIR}/tests/cli/test_cli.sh $<TARGET_FILE:qcar>)
endif()
