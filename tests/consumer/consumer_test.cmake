# The ctest tests of outside projects built against an installed agglo, each driven by
# outside_project.cmake (install the engine into a fresh prefix, configure, build, run its ctest):
#   consumer_project  tests/consumer/project: the package comes from the prefix and names neither
#                     the source nor the build tree; the heap and locally-ordered trees agree;
#   examples          examples/: the programs a user copies, each checking its own result.

# The engine directory installs agglo::scene_files too when the build has it, so the install
# needs it built.
set(agglo_install_targets agglo_engine)
if(TARGET agglo_scene_files)
  list(APPEND agglo_install_targets agglo_scene_files)
endif()
string(REPLACE ";" "," agglo_install_targets "${agglo_install_targets}")

function(agglo_outside_project_test name source)
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND}
      -DAGGLO_BUILD_DIR=${CMAKE_BINARY_DIR}
      -DAGGLO_ENGINE_BUILD_DIR=${PROJECT_BINARY_DIR}/engine
      -DAGGLO_INSTALL_TARGETS=${agglo_install_targets}
      -DAGGLO_OUTSIDE_SOURCE=${source}
      -DAGGLO_OUTSIDE_WORK=${CMAKE_CURRENT_BINARY_DIR}/${name}
      -DAGGLO_GENERATOR=${CMAKE_GENERATOR}
      -DAGGLO_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
      -DAGGLO_CXX_COMPILER=${CMAKE_CXX_COMPILER}
      -DAGGLO_CONFIG=$<CONFIG>
      -P ${CMAKE_CURRENT_LIST_DIR}/outside_project.cmake)
  # RUN_SERIAL: both build in the outer tree, which two at once would race on.
  set_tests_properties(${name} PROPERTIES LABELS consumer TIMEOUT 900 RUN_SERIAL TRUE)
endfunction()

agglo_outside_project_test(consumer_project ${CMAKE_CURRENT_LIST_DIR}/project)
agglo_outside_project_test(examples ${PROJECT_SOURCE_DIR}/examples)
