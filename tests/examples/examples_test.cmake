# The ctest test `examples`: examples/ (the programs a user copies) built against an installed
# agglo and run through their own ctest.
#
# This file has two roles. Included from tests/CMakeLists.txt it registers the test; run as a
# script (cmake -P, which is what the test does) it is the driver, which fails on any step:
#   1. brings agglo::engine (and agglo::scene_files, when the build has it: the engine
#      directory installs both) up to date in the outer build tree,
#   2. installs the engine directory's install rules into a fresh prefix,
#   3. configures examples/ with -DCMAKE_PREFIX_PATH=<prefix>, the same generator, compiler and
#      build type as the outer build, 4. builds it, 5. runs its ctest (each example checks
#      its own result).
# With -DAGGLO_PREFIX=<prefix> steps 1 and 2 are skipped and that existing install is used: how
# a script tests an engine-only install it made itself, e.g.
#   cmake -S . -B build-engine -G Ninja -DAGGLO_ENGINE_ONLY=ON && cmake --build build-engine
#   cmake --install build-engine --prefix /tmp/agglo
#   cmake -DAGGLO_PREFIX=/tmp/agglo -DAGGLO_EXAMPLES_WORK=/tmp/agglo-examples -P tests/examples/examples_test.cmake
# There AGGLO_EXAMPLES_SOURCE defaults to this checkout's examples/, AGGLO_EXAMPLES_WORK to
# examples-test/ in the current directory, and the generator, compiler and build type to
# CMake's own defaults unless AGGLO_GENERATOR, AGGLO_CXX_COMPILER and AGGLO_CONFIG are given.

if(NOT CMAKE_SCRIPT_MODE_FILE)
  # The engine directory installs agglo::scene_files too when the build has it, so the
  # install needs it built.
  set(agglo_install_targets agglo_engine)
  if(TARGET agglo_scene_files)
    list(APPEND agglo_install_targets agglo_scene_files)
  endif()
  string(REPLACE ";" "," agglo_install_targets "${agglo_install_targets}")
  add_test(NAME examples
    COMMAND ${CMAKE_COMMAND}
      -DAGGLO_BUILD_DIR=${CMAKE_BINARY_DIR}
      -DAGGLO_ENGINE_BUILD_DIR=${PROJECT_BINARY_DIR}/engine
      -DAGGLO_INSTALL_TARGETS=${agglo_install_targets}
      -DAGGLO_EXAMPLES_SOURCE=${PROJECT_SOURCE_DIR}/examples
      -DAGGLO_EXAMPLES_WORK=${CMAKE_CURRENT_BINARY_DIR}/examples
      -DAGGLO_GENERATOR=${CMAKE_GENERATOR}
      -DAGGLO_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
      -DAGGLO_CXX_COMPILER=${CMAKE_CXX_COMPILER}
      -DAGGLO_CONFIG=$<CONFIG>
      -P ${CMAKE_CURRENT_LIST_FILE})
  set_tests_properties(examples PROPERTIES LABELS consumer TIMEOUT 900 RUN_SERIAL TRUE)
  return()
endif()

# ---- driver (script mode) ----
if(NOT DEFINED AGGLO_EXAMPLES_SOURCE OR "${AGGLO_EXAMPLES_SOURCE}" STREQUAL "")
  get_filename_component(AGGLO_EXAMPLES_SOURCE ${CMAKE_CURRENT_LIST_DIR}/../../examples ABSOLUTE)
endif()
if(NOT DEFINED AGGLO_EXAMPLES_WORK OR "${AGGLO_EXAMPLES_WORK}" STREQUAL "")
  set(AGGLO_EXAMPLES_WORK ${CMAKE_CURRENT_BINARY_DIR}/examples-test) # the caller's directory in -P mode
endif()
set(required AGGLO_EXAMPLES_SOURCE AGGLO_EXAMPLES_WORK)
if("${AGGLO_PREFIX}" STREQUAL "")
  list(APPEND required AGGLO_BUILD_DIR AGGLO_ENGINE_BUILD_DIR AGGLO_GENERATOR AGGLO_CXX_COMPILER)
endif()
foreach(var IN LISTS required)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "examples driver: ${var} is not set")
  endif()
endforeach()
# An empty build type stays empty: the install rules of the export then expect no --config.
set(config_args)
if(NOT "${AGGLO_CONFIG}" STREQUAL "")
  set(config_args --config ${AGGLO_CONFIG})
endif()

set(build ${AGGLO_EXAMPLES_WORK}/build)
file(REMOVE_RECURSE ${AGGLO_EXAMPLES_WORK})
file(MAKE_DIRECTORY ${AGGLO_EXAMPLES_WORK})

function(step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rv COMMAND_ECHO STDOUT)
  if(NOT rv EQUAL 0)
    message(FATAL_ERROR "examples: ${what} failed (${rv})")
  endif()
  message(STATUS "examples: ${what}: ok")
endfunction()

if("${AGGLO_PREFIX}" STREQUAL "")
  set(prefix ${AGGLO_EXAMPLES_WORK}/prefix)
  set(targets agglo_engine)
  if(AGGLO_INSTALL_TARGETS)
    string(REPLACE "," ";" targets "${AGGLO_INSTALL_TARGETS}")
  endif()
  step("build ${targets}" ${CMAKE_COMMAND} --build ${AGGLO_BUILD_DIR} --target ${targets} ${config_args})
  # engine/ holds every install rule of the library; installing that directory alone leaves
  # out whatever other directories (apps, the Python module) install.
  step("install into ${prefix}" ${CMAKE_COMMAND} --install ${AGGLO_ENGINE_BUILD_DIR} --prefix ${prefix} ${config_args})
else()
  get_filename_component(prefix ${AGGLO_PREFIX} ABSOLUTE)
  if(NOT EXISTS ${prefix})
    message(FATAL_ERROR "examples: AGGLO_PREFIX ${prefix} does not exist")
  endif()
  message(STATUS "examples: using the install in ${prefix}")
endif()

set(configure_args)
if(NOT "${AGGLO_GENERATOR}" STREQUAL "")
  list(APPEND configure_args -G ${AGGLO_GENERATOR})
endif()
if(AGGLO_MAKE_PROGRAM)
  list(APPEND configure_args -DCMAKE_MAKE_PROGRAM=${AGGLO_MAKE_PROGRAM})
endif()
if(NOT "${AGGLO_CXX_COMPILER}" STREQUAL "")
  list(APPEND configure_args -DCMAKE_CXX_COMPILER=${AGGLO_CXX_COMPILER})
endif()
if(NOT "${AGGLO_CONFIG}" STREQUAL "")
  list(APPEND configure_args -DCMAKE_BUILD_TYPE=${AGGLO_CONFIG})
endif()
# Only the prefix: the examples must find agglo there, never in the source or build tree.
step("configure the examples"
  ${CMAKE_COMMAND} -S ${AGGLO_EXAMPLES_SOURCE} -B ${build} ${configure_args} -DCMAKE_PREFIX_PATH=${prefix})
# The package must be the one in the prefix: an agglo_DIR or agglo_ROOT in the environment
# wins over CMAKE_PREFIX_PATH, and would test another install.
file(STRINGS ${build}/CMakeCache.txt found_dir REGEX "^agglo_DIR:")
string(REGEX REPLACE "^agglo_DIR:[A-Z]+=" "" found_dir "${found_dir}")
file(REAL_PATH "${found_dir}" found_dir)
file(REAL_PATH "${prefix}" real_prefix)
string(FIND "${found_dir}/" "${real_prefix}/" at)
if(NOT at EQUAL 0)
  message(FATAL_ERROR "examples: agglo was found at ${found_dir}, not under ${prefix}")
endif()
step("build the examples" ${CMAKE_COMMAND} --build ${build} ${config_args})
set(ctest_config)
if(NOT "${AGGLO_CONFIG}" STREQUAL "")
  set(ctest_config -C ${AGGLO_CONFIG})
endif()
step("run the examples" ${CMAKE_CTEST_COMMAND} --test-dir ${build} --output-on-failure ${ctest_config})
