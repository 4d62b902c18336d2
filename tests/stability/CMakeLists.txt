# Numerical stability, bad input and fuzzing (tests/STABILITY.md): the programs beside the ctest
# suite in tests/stability_test.cpp. Included from tests/CMakeLists.txt.
#   agglo_stability_table  prints the case x builder table of tests/STABILITY.md
#   agglo_soak             the long randomized run (tests/stability/soak.sh)
#   agglo_fuzz_*_replay    the libFuzzer entry points of tests/fuzz/ replayed over
#                          tests/fuzz/regressions/<target>/ (ctest: fuzz.regressions.*)

set(AGGLO_TESTS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/..)

add_executable(agglo_stability_table table.cpp)
add_executable(agglo_soak soak.cpp)
foreach(target IN ITEMS agglo_stability_table agglo_soak)
  target_include_directories(${target} PRIVATE ${AGGLO_TESTS_DIR})
  target_link_libraries(${target} PRIVATE agglo::engine agglo_warnings)
endforeach()

foreach(fuzzer IN ITEMS csv engine)
  add_executable(agglo_fuzz_${fuzzer}_replay ${AGGLO_TESTS_DIR}/fuzz/fuzz_${fuzzer}.cpp ${AGGLO_TESTS_DIR}/fuzz/replay_main.cpp)
  target_include_directories(agglo_fuzz_${fuzzer}_replay PRIVATE ${AGGLO_TESTS_DIR})
  target_link_libraries(agglo_fuzz_${fuzzer}_replay PRIVATE agglo::engine agglo_warnings)
  add_test(NAME fuzz.regressions.${fuzzer}
    COMMAND agglo_fuzz_${fuzzer}_replay ${AGGLO_TESTS_DIR}/fuzz/regressions/${fuzzer})
endforeach()

# The scene-file loaders' fuzz targets, replayed the same way (agglo::scene_files is optional).
if(TARGET agglo::scene_files)
  foreach(fuzzer IN ITEMS bsp scene_file)
    add_executable(agglo_fuzz_${fuzzer}_replay ${AGGLO_TESTS_DIR}/fuzz/fuzz_${fuzzer}.cpp ${AGGLO_TESTS_DIR}/fuzz/replay_main.cpp)
    target_link_libraries(agglo_fuzz_${fuzzer}_replay PRIVATE agglo::scene_files agglo_warnings)
    add_test(NAME fuzz.regressions.${fuzzer}
      COMMAND agglo_fuzz_${fuzzer}_replay ${AGGLO_TESTS_DIR}/fuzz/regressions/${fuzzer})
  endforeach()
endif()

# A short soak (300 cases) as a smoke test of the program itself; the long run is soak.sh.
add_test(NAME stability.soak_smoke COMMAND agglo_soak --cases 300 --seed 1)
