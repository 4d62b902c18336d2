# Runs `agglo lightcuts` on one scene once per variant (extra options, "|"-separated) and checks
# that every variant reports the same light tree and the same cuts: equal tree_hash and
# avg_cut_size. Invoked by ctest as
#   cmake -DAGGLO=path -DSCENE=random:800:4 "-DVARIANTS=--builder naive|--builder heap"
#         "-DOPTIONS=..." -P same_light_tree.cmake
cmake_minimum_required(VERSION 3.25)

string(REPLACE "|" ";" variants "${VARIANTS}")
separate_arguments(options UNIX_COMMAND "${OPTIONS}")
set(reference "")
foreach(variant IN LISTS variants)
  separate_arguments(variant_options UNIX_COMMAND "${variant}")
  execute_process(COMMAND "${AGGLO}" lightcuts "${SCENE}" ${variant_options} ${options} --json
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "agglo lightcuts ${SCENE} ${variant} failed (${rc}): ${err}")
  endif()
  if(NOT out MATCHES "\"tree_hash\":\"([0-9a-f]+)\"")
    message(FATAL_ERROR "no tree_hash in the output of ${variant}: ${out}")
  endif()
  set(hash "${CMAKE_MATCH_1}")
  string(REGEX MATCH "\"avg_cut_size\":[^,}]+" cut "${out}")
  set(summary "${hash} ${cut}")
  message(STATUS "${variant}: ${summary}")
  if(reference STREQUAL "")
    set(reference "${summary}")
    set(reference_variant "${variant}")
  elseif(NOT summary STREQUAL reference)
    message(FATAL_ERROR "${SCENE}: '${variant}' gave '${summary}', '${reference_variant}' gave '${reference}'")
  endif()
endforeach()
