# Fails when a doctest test case name holds a ';': ctest's discovery splits such a name into
# two tests that each match no test case and pass without running anything.
#   cmake -DTESTS=path/to/agglo_tests -P check_test_names.cmake
execute_process(COMMAND "${TESTS}" --list-test-cases --no-version=true OUTPUT_VARIABLE listing RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${TESTS} --list-test-cases failed (${rc})")
endif()
string(FIND "${listing}" ";" semicolon)
if(NOT semicolon EQUAL -1)
  message(FATAL_ERROR "a test case name holds ';', which splits it in ctest:\n${listing}")
endif()
