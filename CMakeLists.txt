cmake_minimum_required(VERSION 3.25)
project(agglo VERSION 1.0.0 DESCRIPTION "Exact parallel agglomerative clustering" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The parts a user can take alone. The engine (agglo::engine) needs only oneTBB and GLM; every
# other part names what it adds. AGGLO_ENGINE_ONLY turns the defaults of all of them off, so that
# `cmake -S . -B build -DAGGLO_ENGINE_ONLY=ON` configures with oneTBB and GLM alone (on a fresh
# build folder: option() keeps a value already in the cache).
option(AGGLO_ENGINE_ONLY "Default every part but the engine to OFF (needs only oneTBB and GLM)" OFF)
if(AGGLO_ENGINE_ONLY)
  set(agglo_part_default OFF)
else()
  set(agglo_part_default ON)
endif()
option(AGGLO_WITH_FLANN "FLANN's k-means tree and the flann builder (libflann-dev, liblz4)" ${agglo_part_default})
option(AGGLO_WITH_SCENE_FILES "agglo::scene_files: mesh files and Quake III levels (assimp, libzip)" ${agglo_part_default})
option(AGGLO_BUILD_APPS "The agglo command line (needs scene files and nlohmann-json)" ${agglo_part_default})
option(AGGLO_BUILD_TESTS "The test suite (needs doctest, FLANN, scene files and the apps' libraries)" ${agglo_part_default})
option(AGGLO_BUILD_PERF "The perf/ programs (Google Benchmark; Embree 3 for the BVH table)" ${agglo_part_default})
option(AGGLO_BUILD_PYTHON "The Python module agglo (pybind11, NumPy at run time; apps/python)" ${agglo_part_default})
option(AGGLO_WERROR "Treat warnings as errors" OFF)
foreach(need IN ITEMS "AGGLO_BUILD_APPS;AGGLO_WITH_SCENE_FILES" "AGGLO_BUILD_TESTS;AGGLO_WITH_FLANN"
                      "AGGLO_BUILD_TESTS;AGGLO_WITH_SCENE_FILES")
  list(GET need 0 part)
  list(GET need 1 dependency)
  if(${part} AND NOT ${dependency})
    message(FATAL_ERROR "${part}=ON needs ${dependency}=ON (or turn ${part} off)")
  endif()
endforeach()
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
if(AGGLO_BUILD_PYTHON)
  add_subdirectory(apps/python)
endif()
if(AGGLO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(AGGLO_BUILD_PERF)
  add_subdirectory(perf)
endif()
