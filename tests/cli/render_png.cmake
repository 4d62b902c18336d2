# Runs `agglo render` and checks the PNG it wrote: the file exists, starts with the PNG
# signature and an IHDR chunk whose width and height are the ones asked for. Invoked by ctest as
#   cmake -DAGGLO=path -DARGS="render random:500 --width 33 --out f.png" -DPNG=f.png
#         -DWIDTH=33 -DHEIGHT=240 -P render_png.cmake
cmake_minimum_required(VERSION 3.25)

separate_arguments(command_args UNIX_COMMAND "${ARGS}")
file(REMOVE "${PNG}")
execute_process(COMMAND "${AGGLO}" ${command_args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "agglo ${ARGS} failed (${rc}):\n${out}${err}")
endif()
if(NOT EXISTS "${PNG}")
  message(FATAL_ERROR "agglo ${ARGS} wrote no ${PNG}:\n${out}")
endif()
# Bytes 0-7: signature; 8-11: IHDR length 13; 12-15: "IHDR"; 16-19, 20-23: width, height (big-endian).
file(READ "${PNG}" head LIMIT 24 HEX)
string(LENGTH "${head}" length)
if(NOT length EQUAL 48 OR NOT head MATCHES "^89504e470d0a1a0a0000000d49484452")
  message(FATAL_ERROR "${PNG} does not start with a PNG signature and an IHDR chunk: ${head}")
endif()
string(SUBSTRING "${head}" 32 8 width_hex)
string(SUBSTRING "${head}" 40 8 height_hex)
math(EXPR width "0x${width_hex}")
math(EXPR height "0x${height_hex}")
if(NOT width EQUAL WIDTH OR NOT height EQUAL HEIGHT)
  message(FATAL_ERROR "${PNG} is ${width} x ${height}, expected ${WIDTH} x ${HEIGHT}")
endif()
message(STATUS "${PNG}: ${width} x ${height}")
