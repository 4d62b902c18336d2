# Included by ctest after doctest's discovered tests (TEST_INCLUDE_FILES, tests/CMakeLists.txt).
# The 10^6-element case alone takes about 4 of ctest's 5 minutes on 2 cores; a high COST starts it
# first, so the other tests run beside it instead of after it. A rename fails loudly here.
set_tests_properties("parallel: identical to heap greedy on 10^6 boxes at 1-16 threads [large]" PROPERTIES COST 1000)
