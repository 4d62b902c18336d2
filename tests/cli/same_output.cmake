# Runs one agglo command once per variant and checks that every variant reports the same values
# of the JSON keys KEYS: the same tree, image or cuts whatever builder or recipe made them.
# Invoked by ctest as
#   cmake -DAGGLO=path "-DARGS=render random:600:5 --json --width 48" \
#         "-DVARIANTS=--builder heap|--builder median --optimize 2" -DKEYS=image_hash,eye_rays \
#         -P same_output.cmake
# Each run is ARGS followed by one variant ('|'-separated); the first key must be in every
# output, the others are compared where they appear.
cmake_minimum_required(VERSION 3.25)
include(${CMAKE_CURRENT_LIST_DIR}/run_agglo.cmake)

string(REPLACE "|" ";" variants "${VARIANTS}")
string(REPLACE "," ";" keys "${KEYS}")
list(GET keys 0 first_key)
set(reference "")
foreach(variant IN LISTS variants)
  agglo_run_ok("${ARGS} ${variant}")
  if(NOT out MATCHES "\"${first_key}\":")
    message(FATAL_ERROR "no ${first_key} in the output of '${variant}':\n${shown}")
  endif()
  set(summary "")
  foreach(key IN LISTS keys)
    string(REGEX MATCH "\"${key}\":(\"[^\"]*\"|[^,}]*)" value "${out}")
    list(APPEND summary "${value}")
  endforeach()
  string(REPLACE ";" " " summary "${summary}")
  message(STATUS "${variant}: ${summary}")
  if(reference STREQUAL "")
    set(reference "${summary}")
    set(reference_variant "${variant}")
  elseif(NOT summary STREQUAL reference)
    message(FATAL_ERROR "agglo ${ARGS}: '${variant}' gave '${summary}', '${reference_variant}' gave '${reference}'")
  endif()
endforeach()
