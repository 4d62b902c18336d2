find_package(doctest REQUIRED)
find_package(flann REQUIRED)
include(doctest)

# The test programs compile at -O2 in Release, about half the compile time of -O3 (most of CI's
# time is compiling): the builders they run on large inputs are the library's precompiled ones
# (agglomerative/precompiled.hpp), at -O3. Same results at any level (-ffp-contract=off, no
# fast-math), which the golden hashes check.
add_compile_options($<$<CONFIG:Release>:-O2>)

# One doctest binary for the library: every tests/*_test.cpp is part of it.
file(GLOB AGGLO_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# tests/sanitize.sh turns it off: the sanitizer run leaves the golden hashes out, so it need not
# compile them (about a minute of its build).
option(AGGLO_GOLDEN_TESTS "Build the golden-hash tests (golden_test.cpp)" ON)
if(NOT AGGLO_GOLDEN_TESTS)
  list(FILTER AGGLO_TEST_SOURCES EXCLUDE REGEX "/golden_test\\.cpp$")
endif()
if(NOT TARGET agglo_app)
  list(FILTER AGGLO_TEST_SOURCES EXCLUDE REGEX "/app_test\\.cpp$") # the app's helpers need the app
endif()
add_executable(agglo_tests main.cpp ${AGGLO_TEST_SOURCES})
target_include_directories(agglo_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The golden hashes of golden_test.cpp.
target_compile_definitions(agglo_tests PRIVATE AGGLO_GOLDEN_FILE="${CMAKE_CURRENT_SOURCE_DIR}/golden/hashes.txt")
# FLANN is the nearest-neighbour oracle; its headers are not ours to keep warning-free.
get_target_property(AGGLO_FLANN_INCLUDES flann::flann_cpp INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(agglo_tests SYSTEM PRIVATE ${AGGLO_FLANN_INCLUDES})
target_link_libraries(agglo_tests PRIVATE agglo::engine flann::flann_cpp doctest::doctest agglo_warnings)
# Scene file loaders (scene_file_test.cpp); libzip also writes the test's own .pk3 archives.
target_link_libraries(agglo_tests PRIVATE agglo::scene_files PkgConfig::AGGLO_LIBZIP)
if(TARGET agglo_app)
  # app_test.cpp parses `agglo time`'s JSON back.
  find_package(nlohmann_json 3 REQUIRED)
  target_link_libraries(agglo_tests PRIVATE agglo_app nlohmann_json::nlohmann_json)
endif()
doctest_discover_tests(agglo_tests)
add_test(NAME test_names.no_semicolon
  COMMAND ${CMAKE_COMMAND} -DTESTS=$<TARGET_FILE:agglo_tests> -P ${CMAKE_CURRENT_SOURCE_DIR}/check_test_names.cmake)
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/large_first.cmake)

# Command-line tests of the apps (exit codes, messages, JSON fields).
if(AGGLO_BUILD_APPS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt)
  add_subdirectory(cli)
endif()
# Outside projects (tests/consumer/project, examples/) built against an installed agglo.
include(${CMAKE_CURRENT_SOURCE_DIR}/consumer/consumer_test.cmake)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/stability/CMakeLists.txt)
  add_subdirectory(stability)
endif()
# The Python module against SciPy (pytest), and its install into a prefix.
if(TARGET agglo_python)
  add_test(NAME python.linkage COMMAND ${AGGLO_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
    ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.linkage PROPERTIES ENVIRONMENT "PYTHONPATH=${AGGLO_PYTHON_PATH}" TIMEOUT 900)
  add_test(NAME python.install COMMAND ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR}
    -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/python_prefix -DPYTHON=${AGGLO_PYTHON_EXECUTABLE}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/python/install_test.cmake)
endif()
# Every heading of DESIGN.md, CONTRIBUTING.md and perf/RESULTS.md that code or documents cite exists.
add_test(NAME docs.references COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_references.cmake)
# core/lanes.hpp's portable form (compilers without GCC's vector extension), on its own: the
# engine's templates stay with one form per program.
add_executable(agglo_scalar_lanes_tests main.cpp lanes_test.cpp)
target_include_directories(agglo_scalar_lanes_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(agglo_scalar_lanes_tests PRIVATE AGGLO_SCALAR_LANES)
target_link_libraries(agglo_scalar_lanes_tests PRIVATE agglo::engine doctest::doctest agglo_warnings)
doctest_discover_tests(agglo_scalar_lanes_tests TEST_PREFIX "scalar_lanes.")
