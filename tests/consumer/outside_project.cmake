# An outside project built against an installed agglo and run through its own ctest: the
# driver of the ctest tests `consumer_project` and `examples` (registered by consumer_test.cmake)
# and of tests/packaging/run.sh. Run as cmake -P; fails on any step:
#   1. brings the install targets (AGGLO_INSTALL_TARGETS, default agglo_engine) up to date in
#      the build tree AGGLO_BUILD_DIR,
#   2. installs the engine directory's install rules (AGGLO_ENGINE_BUILD_DIR: the library, its
#      headers and the CMake package files, never the apps) into a fresh prefix,
#   3. configures AGGLO_OUTSIDE_SOURCE (default examples/) with -DCMAKE_PREFIX_PATH=<prefix> and
#      AGGLO_GENERATOR, AGGLO_CXX_COMPILER, AGGLO_CONFIG (the outer build's), and checks that
#      it found agglo in the prefix, 4. builds it, 5. runs its ctest.
# With -DAGGLO_PREFIX=<prefix> steps 1 and 2 are skipped and that existing install is used: how
# tests/packaging/run.sh tests the engine-only install it made. Work goes to AGGLO_OUTSIDE_WORK.

if(NOT DEFINED AGGLO_OUTSIDE_SOURCE OR "${AGGLO_OUTSIDE_SOURCE}" STREQUAL "")
  get_filename_component(AGGLO_OUTSIDE_SOURCE ${CMAKE_CURRENT_LIST_DIR}/../../examples ABSOLUTE)
endif()
get_filename_component(what ${AGGLO_OUTSIDE_SOURCE} NAME)
get_filename_component(source_tree ${CMAKE_CURRENT_LIST_DIR}/../.. ABSOLUTE)
if(NOT DEFINED AGGLO_OUTSIDE_WORK OR "${AGGLO_OUTSIDE_WORK}" STREQUAL "")
  set(AGGLO_OUTSIDE_WORK ${CMAKE_CURRENT_BINARY_DIR}/build-outside/${what}) # under the caller's directory
endif()
set(required AGGLO_OUTSIDE_SOURCE AGGLO_OUTSIDE_WORK)
if("${AGGLO_PREFIX}" STREQUAL "")
  list(APPEND required AGGLO_BUILD_DIR AGGLO_ENGINE_BUILD_DIR AGGLO_GENERATOR AGGLO_CXX_COMPILER)
endif()
foreach(var IN LISTS required)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "outside_project.cmake: ${var} is not set")
  endif()
endforeach()
# An empty build type stays empty: the install rules of the export then expect no --config.
set(config_args)
if(NOT "${AGGLO_CONFIG}" STREQUAL "")
  set(config_args --config ${AGGLO_CONFIG})
endif()

set(build ${AGGLO_OUTSIDE_WORK}/build)
file(REMOVE_RECURSE ${AGGLO_OUTSIDE_WORK})
file(MAKE_DIRECTORY ${AGGLO_OUTSIDE_WORK})

function(step step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rv COMMAND_ECHO STDOUT)
  if(NOT rv EQUAL 0)
    message(FATAL_ERROR "${what}: ${step} failed (${rv})")
  endif()
  message(STATUS "${what}: ${step}: ok")
endfunction()

if("${AGGLO_PREFIX}" STREQUAL "")
  set(prefix ${AGGLO_OUTSIDE_WORK}/prefix)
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
    message(FATAL_ERROR "${what}: AGGLO_PREFIX ${prefix} does not exist")
  endif()
  message(STATUS "${what}: using the install in ${prefix}")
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
# Only the prefix: the project must find agglo there, never in the source or build tree. The
# consumer project also checks that the package names neither tree (the examples ignore that).
step("configure"
  ${CMAKE_COMMAND} -S ${AGGLO_OUTSIDE_SOURCE} -B ${build} ${configure_args} -DCMAKE_PREFIX_PATH=${prefix}
    --no-warn-unused-cli -DAGGLO_EXPECTED_PREFIX=${prefix} -DAGGLO_SOURCE_TREE=${source_tree}
    -DAGGLO_BUILD_TREE=${AGGLO_BUILD_DIR})
# The package must be the one in the prefix: an agglo_DIR or agglo_ROOT in the environment
# wins over CMAKE_PREFIX_PATH, and would test another install.
file(STRINGS ${build}/CMakeCache.txt found_dir REGEX "^agglo_DIR:")
string(REGEX REPLACE "^agglo_DIR:[A-Z]+=" "" found_dir "${found_dir}")
file(REAL_PATH "${found_dir}" found_dir)
file(REAL_PATH "${prefix}" real_prefix)
string(FIND "${found_dir}/" "${real_prefix}/" at)
if(NOT at EQUAL 0)
  message(FATAL_ERROR "${what}: agglo was found at ${found_dir}, not under ${prefix}")
endif()
step("build" ${CMAKE_COMMAND} --build ${build} ${config_args})
set(ctest_config)
if(NOT "${AGGLO_CONFIG}" STREQUAL "")
  set(ctest_config -C ${AGGLO_CONFIG})
endif()
step("run its tests" ${CMAKE_CTEST_COMMAND} --test-dir ${build} --output-on-failure ${ctest_config})
