# The ctest test `consumer_project`: an outside project built against an installed agglo.
#
# This file has two roles. Included from tests/CMakeLists.txt it registers the test; run as a
# script (cmake -P, which is what the test does) it is the driver, which fails on any step:
#   1. brings agglo::engine up to date in the outer build tree (the install needs built files),
#   2. installs the engine directory's install rules (only those: the library, its headers and
#      the CMake package files, never the apps or other components) into a fresh prefix,
#   3. configures tests/consumer/project with -DCMAKE_PREFIX_PATH=<prefix>, the same generator,
#      compiler and build type as the outer build; that project does find_package(agglo) and
#      checks that the package came from <prefix>,
#   4. builds it, 5. runs it (it exits nonzero unless the heap and locally-ordered trees are
#      identical and valid).

if(NOT CMAKE_SCRIPT_MODE_FILE)
  add_test(NAME consumer_project
    COMMAND ${CMAKE_COMMAND}
      -DAGGLO_BUILD_DIR=${CMAKE_BINARY_DIR}
      -DAGGLO_SOURCE_DIR=${PROJECT_SOURCE_DIR}
      -DAGGLO_ENGINE_BUILD_DIR=${PROJECT_BINARY_DIR}/engine
      -DAGGLO_CONSUMER_SOURCE=${CMAKE_CURRENT_LIST_DIR}/project
      -DAGGLO_CONSUMER_WORK=${CMAKE_CURRENT_BINARY_DIR}/consumer_project
      -DAGGLO_GENERATOR=${CMAKE_GENERATOR}
      -DAGGLO_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
      -DAGGLO_CXX_COMPILER=${CMAKE_CXX_COMPILER}
      -DAGGLO_CONFIG=$<CONFIG>
      -P ${CMAKE_CURRENT_LIST_FILE})
  set_tests_properties(consumer_project PROPERTIES LABELS consumer TIMEOUT 900 RUN_SERIAL TRUE)
  return()
endif()

# ---- driver (script mode) ----
foreach(var AGGLO_BUILD_DIR AGGLO_SOURCE_DIR AGGLO_ENGINE_BUILD_DIR AGGLO_CONSUMER_SOURCE AGGLO_CONSUMER_WORK AGGLO_GENERATOR AGGLO_CXX_COMPILER)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "consumer driver: ${var} is not set")
  endif()
endforeach()
# An empty build type stays empty: the install rules of the export then expect no --config.
set(config_args)
if(NOT "${AGGLO_CONFIG}" STREQUAL "")
  set(config_args --config ${AGGLO_CONFIG})
endif()

set(prefix ${AGGLO_CONSUMER_WORK}/prefix)
set(build ${AGGLO_CONSUMER_WORK}/build)
file(REMOVE_RECURSE ${AGGLO_CONSUMER_WORK})
file(MAKE_DIRECTORY ${AGGLO_CONSUMER_WORK})

function(step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rv COMMAND_ECHO STDOUT)
  if(NOT rv EQUAL 0)
    message(FATAL_ERROR "consumer_project: ${what} failed (${rv})")
  endif()
  message(STATUS "consumer_project: ${what}: ok")
endfunction()

step("build agglo::engine and agglo::scene_files"
  ${CMAKE_COMMAND} --build ${AGGLO_BUILD_DIR} --target agglo_engine agglo_scene_files ${config_args})
# engine/ holds every install rule of the library; installing that directory alone leaves out
# whatever other directories (apps) install.
step("install into ${prefix}"
  ${CMAKE_COMMAND} --install ${AGGLO_ENGINE_BUILD_DIR} --prefix ${prefix} ${config_args})
foreach(f include/agglo/spatial/kd_tree.hpp)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "consumer_project: ${prefix}/${f} was not installed")
  endif()
endforeach()

set(make_program)
if(AGGLO_MAKE_PROGRAM)
  set(make_program -DCMAKE_MAKE_PROGRAM=${AGGLO_MAKE_PROGRAM})
endif()
step("configure the consumer"
  ${CMAKE_COMMAND} -S ${AGGLO_CONSUMER_SOURCE} -B ${build} -G ${AGGLO_GENERATOR} ${make_program}
    -DCMAKE_CXX_COMPILER=${AGGLO_CXX_COMPILER}
    "-DCMAKE_BUILD_TYPE=${AGGLO_CONFIG}"
    -DCMAKE_PREFIX_PATH=${prefix}
    -DAGGLO_EXPECTED_PREFIX=${prefix}
    -DAGGLO_SOURCE_TREE=${AGGLO_SOURCE_DIR}
    -DAGGLO_BUILD_TREE=${AGGLO_BUILD_DIR})
step("build the consumer" ${CMAKE_COMMAND} --build ${build} ${config_args})

find_program(app NAMES app PATHS ${build} ${build}/${AGGLO_CONFIG} NO_DEFAULT_PATH REQUIRED)
step("run the consumer" ${app})
