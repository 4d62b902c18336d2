# Renders one scene through the BVHs of several builders and checks that they report the same
# image (equal image_hash) with the same number of eye and shadow rays. Invoked by ctest as
#   cmake -DAGGLO=path -DSCENE=random:800 -DBUILDERS=heap,median [-DOPTIONS="--threads 2"]
#         -P same_image_hash.cmake
cmake_minimum_required(VERSION 3.25)

separate_arguments(options UNIX_COMMAND "${OPTIONS}")
string(REPLACE "," ";" builders "${BUILDERS}")
set(reference "")
foreach(builder IN LISTS builders)
  execute_process(COMMAND "${AGGLO}" render "${SCENE}" --builder ${builder} --json ${options}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "agglo render ${SCENE} --builder ${builder} failed (${rc}): ${err}")
  endif()
  if(NOT out MATCHES "\"image_hash\":\"([0-9a-f]+)\"")
    message(FATAL_ERROR "no image_hash in the output of --builder ${builder}: ${out}")
  endif()
  set(hash "${CMAKE_MATCH_1}")
  string(REGEX MATCH "\"eye_rays\":[0-9]+,\"shadow_rays\":[0-9]+" rays "${out}")
  set(summary "${hash} ${rays}")
  message(STATUS "${builder}: ${summary}")
  if(reference STREQUAL "")
    set(reference "${summary}")
    set(reference_builder ${builder})
  elseif(NOT summary STREQUAL reference)
    message(FATAL_ERROR "${SCENE}: --builder ${builder} gave '${summary}', --builder ${reference_builder} gave '${reference}'")
  endif()
endforeach()
