# Included by ctest after doctest's discovered tests (TEST_INCLUDE_FILES, tests/CMakeLists.txt).
# The 10^6-element cases take minutes each on 2 cores; a high COST starts them first, so the
# other tests run beside them instead of after them. A rename fails loudly here.
set_tests_properties("parallel: identical to heap greedy on 10^6 boxes at 1, 2 and 4 threads [large]"
                     "parallel: identical to heap greedy on 10^6 duplicated boxes by volume at 1, 2 and 4 threads [large]"
                     "parallel: identical to heap greedy on 10^6 points by Ward at 1, 2 and 4 threads [large]"
                     PROPERTIES COST 1000)
