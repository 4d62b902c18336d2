cmake_minimum_required(VERSION 3.25)
project(agglo VERSION 0.1.0 DESCRIPTION "Exact parallel agglomerative clustering" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AGGLO_BUILD_APPS "Build the agglo command-line apps" ON)
option(AGGLO_BUILD_TESTS "Build the doctest suite" ON)
option(AGGLO_BUILD_PERF "Build the Google Benchmark programs in perf/" ON)
option(AGGLO_WERROR "Treat warnings as errors" OFF)
set(AGGLO_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined")

if(AGGLO_SANITIZE)
  add_compile_options(-fsanitize=${AGGLO_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${AGGLO_SANITIZE})
endif()

# Warnings for the project's own targets only (never exported to consumers).
add_library(agglo_warnings INTERFACE)
target_compile_options(agglo_warnings INTERFACE -Wall -Wextra -Wpedantic $<$<BOOL:${AGGLO_WERROR}>:-Werror>)

find_package(TBB REQUIRED)
find_package(glm REQUIRED)

add_subdirectory(engine)
if(AGGLO_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(AGGLO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(AGGLO_BUILD_PERF)
  add_subdirectory(perf)
endif()
