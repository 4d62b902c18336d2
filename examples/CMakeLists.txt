# Three programs that use an installed agglo the way a user would: copy one, keep the
# find_package and target_link_libraries lines. See README.md here for the build.
cmake_minimum_required(VERSION 3.25)
project(agglo_examples LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# agglo::engine brings C++20, oneTBB, GLM and the -ffp-contract=off its header code needs.
find_package(agglo 1.0 REQUIRED)

enable_testing()
foreach(example IN ITEMS bvh_raycast light_tree linkage)
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE agglo::engine)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${example} PRIVATE -Wall -Wextra -Wpedantic)
  endif()
  # Each program checks its own result and exits nonzero when it is wrong.
  add_test(NAME ${example} COMMAND ${example})
endforeach()
