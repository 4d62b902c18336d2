# ctest entry for the ThreadSanitizer race check; include(tests/race/race.cmake) from a CMakeLists
# that has enable_testing(). It compiles its own TSan binaries under build-race/ (not part of the
# CMake build), takes ~2-3 minutes, and is labelled so it can be run or skipped with -L/-LE race.
add_test(NAME race_check COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/run.sh)
set_tests_properties(race_check PROPERTIES LABELS "race;slow" TIMEOUT 600)
