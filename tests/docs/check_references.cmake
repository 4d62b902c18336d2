# ctest docs.references: every citation of a heading of the project's documents names a heading
# that the document has. A citation is the document's name, an optional comma or colon, and the
# heading in double quotes; the documents are DESIGN.md and CONTRIBUTING.md at the top level and
# RESULTS.md under perf/ (cited as perf/RESULTS.md). A heading is a line of one to six #'s and a
# space, outside fenced code blocks; its text is what follows. A citation may be broken over two
# comment lines. Run as cmake -DROOT=<source dir> -P check_references.cmake.

cmake_minimum_required(VERSION 3.25) # policies of this CMake in script mode (while, if)

# The documents: a label (its cited name), its file and the regex of its cited name.
set(documents DESIGN CONTRIBUTING RESULTS)
set(DESIGN_label "DESIGN.md")
set(DESIGN_file ${ROOT}/DESIGN.md)
set(DESIGN_pattern "DESIGN\\.md")
set(CONTRIBUTING_label "CONTRIBUTING.md")
set(CONTRIBUTING_file ${ROOT}/CONTRIBUTING.md)
set(CONTRIBUTING_pattern "CONTRIBUTING\\.md")
set(RESULTS_label "perf/RESULTS.md")
set(RESULTS_file ${ROOT}/perf/RESULTS.md)
set(RESULTS_pattern "perf/RESULTS\\.md")

# CMake lists split at ';' and do not split inside [...], so texts hold those three characters
# as placeholders while they are in lists: encode(VAR) and decode(VAR) swap them.
macro(encode variable)
  string(REPLACE ";" "<semicolon>" ${variable} "${${variable}}")
  string(REPLACE "[" "<open>" ${variable} "${${variable}}")
  string(REPLACE "]" "<close>" ${variable} "${${variable}}")
endmacro()
macro(decode variable)
  string(REPLACE "<semicolon>" ";" ${variable} "${${variable}}")
  string(REPLACE "<open>" "[" ${variable} "${${variable}}")
  string(REPLACE "<close>" "]" ${variable} "${${variable}}")
endmacro()

# headings_of(FILE OUT): the heading texts of a markdown file, fenced code blocks left out.
function(headings_of file out)
  set(result "")
  if(EXISTS ${file})
    file(READ ${file} text)
    encode(text)
    set(text "\n${text}")
    set(kept "")
    while(TRUE)
      string(FIND "${text}" "\n```" fence)
      if(fence EQUAL -1)
        string(APPEND kept "${text}")
        break()
      endif()
      string(SUBSTRING "${text}" 0 ${fence} before)
      string(APPEND kept "${before}\n")
      math(EXPR after_open "${fence} + 4")
      string(SUBSTRING "${text}" ${after_open} -1 text)
      string(FIND "${text}" "\n```" close)
      if(close EQUAL -1)
        break() # an unclosed fence runs to the end of the file
      endif()
      math(EXPR after_close "${close} + 4")
      string(SUBSTRING "${text}" ${after_close} -1 text)
      string(FIND "${text}" "\n" line_end) # the rest of the closing fence's line
      if(line_end EQUAL -1)
        set(text "")
      else()
        string(SUBSTRING "${text}" ${line_end} -1 text)
      endif()
    endwhile()
    string(REGEX MATCHALL "\n##?#?#?#?#? [^\n]+" heading_lines "${kept}")
    foreach(line IN LISTS heading_lines)
      string(REGEX REPLACE "^\n#+ +" "" heading "${line}")
      string(STRIP "${heading}" heading)
      if(heading MATCHES "[ \t]#+$") # a closing sequence of #'s
        string(REGEX REPLACE "[ \t]+#+$" "" heading "${heading}")
      endif()
      list(APPEND result "${heading}")
    endforeach()
  endif()
  set(${out} "${result}" PARENT_SCOPE)
endfunction()

foreach(document IN LISTS documents)
  headings_of(${${document}_file} ${document}_headings)
  set(${document}_checked 0)
endforeach()

file(GLOB_RECURSE sources
  ${ROOT}/engine/*.hpp ${ROOT}/engine/*.cpp ${ROOT}/engine/*.cmake ${ROOT}/engine/*.in
  ${ROOT}/engine/CMakeLists.txt
  ${ROOT}/apps/*.hpp ${ROOT}/apps/*.cpp ${ROOT}/apps/*.py ${ROOT}/apps/CMakeLists.txt
  ${ROOT}/perf/*.cpp ${ROOT}/perf/*.hpp ${ROOT}/perf/*.py ${ROOT}/perf/*.sh ${ROOT}/perf/*.md
  ${ROOT}/tests/*.hpp ${ROOT}/tests/*.cpp ${ROOT}/tests/*.py ${ROOT}/tests/*.sh ${ROOT}/tests/*.md
  ${ROOT}/tests/*.cmake ${ROOT}/tests/CMakeLists.txt
  ${ROOT}/examples/*.cpp ${ROOT}/examples/*.md ${ROOT}/docs/*.md
  ${ROOT}/.ci/*)
file(GLOB top_level ${ROOT}/*.md ${ROOT}/CMakeLists.txt ${ROOT}/setup.py)
list(APPEND sources ${top_level} ${ROOT}/DESIGN.md ${ROOT}/CONTRIBUTING.md)
list(REMOVE_DUPLICATES sources)

set(problems "")
foreach(path IN LISTS sources)
  file(RELATIVE_PATH shown ${ROOT} ${path})
  if(NOT EXISTS ${path} OR IS_DIRECTORY ${path} OR shown MATCHES "^build[^/]*/")
    continue() # build folders hold generated copies
  endif()
  file(READ ${path} text)
  encode(text)
  # Join comment lines, so that a citation broken over two lines reads as one: a line break, the
  # next line's indentation and its comment marker (//, /// or #) become one space.
  string(REGEX REPLACE "\n[ \t]*(///?|#+)?[ \t]*" " " text "${text}")
  foreach(document IN LISTS documents)
    # A name that only ends in the document's name (another folder's RESULTS.md, say) is no
    # citation of it: the name must not follow a letter, a digit, '_', '.' or '/'.
    string(REGEX REPLACE "([A-Za-z0-9_/.])${${document}_pattern}" "\\1<other>" scan "${text}")
    string(REGEX MATCHALL "${${document}_pattern}[,:]? \"[^\"]+\"" citations "${scan}")
    foreach(citation IN LISTS citations)
      string(REGEX REPLACE "^${${document}_pattern}[,:]? \"" "" heading "${citation}")
      string(REGEX REPLACE "\"$" "" heading "${heading}")
      math(EXPR ${document}_checked "${${document}_checked} + 1")
      list(FIND ${document}_headings "${heading}" found)
      if(found EQUAL -1)
        decode(heading)
        if(NOT EXISTS ${${document}_file})
          string(APPEND problems "${shown}: cites ${${document}_label} \"${heading}\", but there is no ${${document}_label}\n")
        else()
          string(APPEND problems "${shown}: cites ${${document}_label} \"${heading}\", which is no heading there\n")
        endif()
      endif()
    endforeach()
  endforeach()
endforeach()
if(problems)
  message(FATAL_ERROR "${problems}")
endif()

set(total 0)
set(summary "")
foreach(document IN LISTS documents)
  list(LENGTH ${document}_headings count)
  math(EXPR total "${total} + ${${document}_checked}")
  string(APPEND summary "\n  ${${document}_label}: ${${document}_checked} citations checked against its ${count} headings")
endforeach()
if(total EQUAL 0)
  message(FATAL_ERROR "no citation of DESIGN.md, CONTRIBUTING.md or perf/RESULTS.md found: the pattern no longer matches")
endif()
message(STATUS "${total} citations, each naming a heading of the document it cites:${summary}")
