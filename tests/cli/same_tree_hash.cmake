# Builds one scene with several builders and checks that they report the same tree: equal
# tree_hash (same clusters), element count and SAH cost. Invoked by ctest as
#   cmake -DAGGLO=path -DSCENE=random:2000:7 -DBUILDERS=heap,local [-DMETRIC=volume]
#         -P same_tree_hash.cmake
cmake_minimum_required(VERSION 3.25)

if(NOT METRIC)
  set(METRIC area)
endif()
string(REPLACE "," ";" builders "${BUILDERS}")
set(reference "")
foreach(builder IN LISTS builders)
  execute_process(COMMAND "${AGGLO}" build "${SCENE}" --builder ${builder} --metric ${METRIC} --json
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "agglo build ${SCENE} --builder ${builder} failed (${rc}): ${err}")
  endif()
  if(NOT out MATCHES "\"tree_hash\":\"([0-9a-f]+)\"")
    message(FATAL_ERROR "no tree_hash in the output of --builder ${builder}: ${out}")
  endif()
  set(hash "${CMAKE_MATCH_1}")
  string(REGEX MATCH "\"elements\":[0-9]+" elements "${out}")
  string(REGEX MATCH "\"sah_cost\":[^,}]+" cost "${out}")
  set(summary "${hash} ${elements} ${cost}")
  message(STATUS "${builder}: ${summary}")
  if(reference STREQUAL "")
    set(reference "${summary}")
    set(reference_builder ${builder})
  elseif(NOT summary STREQUAL reference)
    message(FATAL_ERROR "${SCENE}: --builder ${builder} gave '${summary}', --builder ${reference_builder} gave '${reference}'")
  endif()
endforeach()
