# A project outside agglo's build, using only an installed agglo (see ../consumer_test.cmake).
cmake_minimum_required(VERSION 3.25)
project(agglo_consumer LANGUAGES CXX)

find_package(agglo REQUIRED)

# The package must be the freshly installed one, and it must not point back into the build tree
# it was installed from (an export leaking BUILD_INTERFACE paths would still "work" here).
if(AGGLO_EXPECTED_PREFIX)
  file(REAL_PATH "${agglo_DIR}" found_dir)
  file(REAL_PATH "${AGGLO_EXPECTED_PREFIX}" expected_prefix)
  string(FIND "${found_dir}" "${expected_prefix}/" at)
  if(NOT at EQUAL 0)
    message(FATAL_ERROR "agglo found at ${agglo_DIR}, not under the test prefix ${AGGLO_EXPECTED_PREFIX}")
  endif()
endif()
if(NOT TARGET agglo::engine)
  message(FATAL_ERROR "find_package(agglo) did not define agglo::engine")
endif()
get_target_property(agglo_includes agglo::engine INTERFACE_INCLUDE_DIRECTORIES)
get_target_property(agglo_links agglo::engine INTERFACE_LINK_LIBRARIES)
# Paths the package may name: under the prefix only, never the source or build tree.
foreach(item IN LISTS agglo_includes agglo_links)
  if(AGGLO_EXPECTED_PREFIX AND item MATCHES "^${AGGLO_EXPECTED_PREFIX}/")
    continue()
  endif()
  foreach(forbidden IN ITEMS ${AGGLO_SOURCE_TREE} ${AGGLO_BUILD_TREE})
    if(item MATCHES "^${forbidden}/")
      message(FATAL_ERROR "agglo::engine refers to the source or build tree: ${item}")
    endif()
  endforeach()
endforeach()

add_executable(app main.cpp)
target_link_libraries(app PRIVATE agglo::engine)
enable_testing()
add_test(NAME app COMMAND app)
