# Checks one list of names that a command's --help offers (builders, trees, metrics, ...)
# against what the command does. Invoked by ctest as
#   cmake -DAGGLO=path -DHELP="build --help" "-DLIST_REGEX=\\[--builder ([a-z0-9|-]+)\\]"
#         -DARGS="build grid:200 --builder @NAME@ --json" "-DEXPECT=\"builder\":\"@NAME@\""
#         [-DALT_NAMES=a,b -DALT_ARGS="..."] -DMODE=name|rest|unknown [-DNAME=heap] [-DTESTED=a,b]
#         -P help_names.cmake
# The list is LIST_REGEX's first group in the help text, its names separated by '|'. ARGS runs one
# name (@NAME@ stands for it; the names of ALT_NAMES run ALT_ARGS instead), split like a shell
# command line. Modes:
#   name     the help still offers NAME, and ARGS with it exits 0, with nothing on stderr and
#            stdout matching EXPECT;
#   rest     every offered name not in TESTED (the names with a test of their own) does the same,
#            so that a name added to the help without working fails here;
#   unknown  a name not in the list exits 2 with one 'agglo: error:' line that lists every
#            offered name.
cmake_minimum_required(VERSION 3.25)
include(${CMAKE_CURRENT_LIST_DIR}/run_agglo.cmake)

agglo_run_ok("${HELP}")
set(help "${out}")
if(NOT help MATCHES "${LIST_REGEX}")
  message(FATAL_ERROR "agglo ${HELP}: no list matching '${LIST_REGEX}' in\n${help}")
endif()
string(REPLACE "|" ";" offered "${CMAKE_MATCH_1}")
list(LENGTH offered count)
if(count LESS 2)
  message(FATAL_ERROR "agglo ${HELP}: '${CMAKE_MATCH_1}' is no list of names")
endif()
string(REPLACE "," ";" alt_names "${ALT_NAMES}")

# Runs the command for `name` (agglo_run); sets rc, out, err and shown in the caller.
function(run_name name)
  set(template "${ARGS}")
  if(name IN_LIST alt_names)
    set(template "${ALT_ARGS}")
  endif()
  string(REPLACE "@NAME@" "${name}" line "${template}")
  agglo_run("${line}")
  foreach(result IN ITEMS rc out err shown)
    set(${result} "${${result}}" PARENT_SCOPE)
  endforeach()
endfunction()

# Fails unless `name` runs: exit code 0, nothing on stderr, EXPECT (with the name) on stdout.
function(check_runs name)
  run_name("${name}")
  string(REPLACE "@NAME@" "${name}" expected "${EXPECT}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "'${name}', offered by agglo ${HELP}, fails:\n${shown}")
  endif()
  if(NOT err STREQUAL "")
    message(FATAL_ERROR "'${name}': expected nothing on stderr:\n${shown}")
  endif()
  if(NOT out MATCHES "${expected}")
    message(FATAL_ERROR "'${name}': stdout does not match '${expected}':\n${shown}")
  endif()
endfunction()

if(MODE STREQUAL "name")
  if(NOT NAME IN_LIST offered)
    string(REPLACE ";" ", " offered_text "${offered}")
    message(FATAL_ERROR "agglo ${HELP} no longer offers '${NAME}' (it offers ${offered_text})")
  endif()
  check_runs("${NAME}")
elseif(MODE STREQUAL "rest")
  string(REPLACE "," ";" tested "${TESTED}")
  set(ran "")
  foreach(name IN LISTS offered)
    if(NOT name IN_LIST tested)
      check_runs("${name}")
      list(APPEND ran "${name}")
    endif()
  endforeach()
  if(ran STREQUAL "")
    set(ran "none")
  endif()
  string(REPLACE ";" ", " offered_text "${offered}")
  string(REPLACE ";" ", " ran_text "${ran}")
  message(STATUS "agglo ${HELP} offers ${offered_text}; ran here (no test of their own): ${ran_text}")
elseif(MODE STREQUAL "unknown")
  set(bad "no-such-name")
  run_name("${bad}")
  if(NOT rc EQUAL 2)
    message(FATAL_ERROR "expected exit code 2 for a name not in the list:\n${shown}")
  endif()
  if(NOT err MATCHES "^agglo: error: [^\n]+\n$" OR NOT out STREQUAL "")
    message(FATAL_ERROR "expected one 'agglo: error: ...' line on stderr and nothing on stdout:\n${shown}")
  endif()
  if(NOT err MATCHES "'${bad}'")
    message(FATAL_ERROR "the message does not name '${bad}':\n${shown}")
  endif()
  foreach(name IN LISTS offered)
    if(NOT err MATCHES "[^a-z0-9-]${name}[^a-z0-9-]")
      message(FATAL_ERROR "the message does not list '${name}', which agglo ${HELP} offers:\n${shown}")
    endif()
  endforeach()
else()
  message(FATAL_ERROR "MODE must be name, rest or unknown, not '${MODE}'")
endif()
