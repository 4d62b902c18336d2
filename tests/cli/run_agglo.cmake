# Included by the CLI scripts: one run of the agglo binary.
#
# agglo_run(LINE): runs "${AGGLO} LINE", LINE split like a shell command line (single quotes keep
# paths with spaces together); sets rc, out, err and shown (the command line and everything it
# printed, for failure messages) in the caller's scope.
function(agglo_run line)
  separate_arguments(words UNIX_COMMAND "${line}")
  execute_process(COMMAND "${AGGLO}" ${words} RESULT_VARIABLE code OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
  set(rc "${code}" PARENT_SCOPE)
  set(out "${stdout}" PARENT_SCOPE)
  set(err "${stderr}" PARENT_SCOPE)
  set(shown "agglo ${line}\n  exit code: ${code}\n  stdout: ${stdout}\n  stderr: ${stderr}" PARENT_SCOPE)
endfunction()

# agglo_run_ok(LINE): agglo_run, then stops the script unless the run exited 0.
macro(agglo_run_ok line)
  agglo_run("${line}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "agglo failed:\n${shown}")
  endif()
endmacro()
