cmake_minimum_required(VERSION 3.20)
# Fails, listing every offender as "file:line: name is N lines", if a function definition in the
# host tools', the simulator's or the boards' sources is longer than LIMIT lines (default 80):
# past that a function is split into named steps before it is changed.
#
# A definition is found the way .clang-format lays it out: its signature starts at column 0 and
# its body ends with a "}" at column 0. Its length counts from the first signature line (a
# "template <...>" line included) to that brace. Member functions defined inside a class body are
# indented and not measured.
#
# KNOWN (optional) lists the longer functions that predate the rule, one a line as
# "path function lines" (# starts a comment): each may stay as long as it is, never grow, and
# its line must go once it is split, so the list only ever shrinks.
if(NOT DEFINED LIMIT)
  set(LIMIT 80)
endif()
set(known_entries "")
if(DEFINED KNOWN)
  file(STRINGS ${KNOWN} known_lines)
  foreach(known_line IN LISTS known_lines)
    string(REGEX REPLACE "#.*$" "" known_line "${known_line}")
    string(STRIP "${known_line}" known_line)
    if(known_line STREQUAL "")
      continue()
    endif()
    if(NOT known_line MATCHES "^([^ ]+) +([^ ]+) +([0-9]+)$")
      message(FATAL_ERROR "${KNOWN}: expected 'path function lines', got '${known_line}'")
    endif()
    set(known_${CMAKE_MATCH_1}|${CMAKE_MATCH_2} ${CMAKE_MATCH_3})
    list(APPEND known_entries "${CMAKE_MATCH_1}|${CMAKE_MATCH_2}")
  endforeach()
endif()
set(seen_known "")
file(GLOB_RECURSE sources ${ROOT}/sim/src/*.cpp ${ROOT}/tools/*.cpp ${ROOT}/hal/boards/*.cpp)
list(SORT sources)

set(offenders "")
set(function_count 0)
foreach(source IN LISTS sources)
  file(READ ${source} text)
  # One list element per line. ";", "\", "[" and "]" would change how CMake splits the list, so
  # they are replaced first; every element gets a leading "|" so that empty lines stay elements.
  string(REPLACE "\\" "<bs>" text "${text}")
  string(REPLACE ";" "<sc>" text "${text}")
  string(REPLACE "[" "<lb>" text "${text}")
  string(REPLACE "]" "<rb>" text "${text}")
  string(REPLACE "\n" ";|" text "|${text}")
  file(RELATIVE_PATH relative ${ROOT} ${source})

  set(state outside)  # outside, signature, body (a function) or skip (a class, an initializer)
  set(number 0)
  foreach(element IN LISTS text)
    math(EXPR number "${number} + 1")
    string(SUBSTRING "${element}" 1 -1 line)
    if(state STREQUAL "outside")
      # Blank, indented, preprocessor, comment and closing lines start nothing; neither does a
      # namespace, using declaration or linkage block.
      if(line STREQUAL "" OR line MATCHES "^[ \t#/}*]" OR
         line MATCHES "^(namespace|using|extern|static_assert|typedef)([ \t]|$)")
        continue()
      endif()
      set(state signature)
      set(start ${number})
      set(signature "")
    endif()
    if(state STREQUAL "signature")
      string(APPEND signature " ${line}")
      string(REGEX REPLACE "[ \t]*//.*$" "" code "${line}")
      string(REGEX REPLACE "[ \t]+$" "" code "${code}")
      if(code MATCHES "{$")
        # A function has its parameter list before any "=" (default arguments come after it);
        # a variable's initializer or a lambda bound to a name has the "=" first.
        string(REGEX REPLACE "operator[^(]*" "operator" plain "${signature}")
        string(FIND "${plain}" "(" paren)
        string(FIND "${plain}" "=" equals)
        if(plain MATCHES "^ (template[ \t]*<.*>[ \t]*)?(struct|class|union|enum)[ \t]" OR
           paren EQUAL -1 OR (NOT equals EQUAL -1 AND equals LESS paren))
          set(state skip)
        else()
          set(state body)
        endif()
      elseif(code MATCHES "(<sc>|})$")
        set(state outside)  # a declaration, or a definition on one line
      endif()
      continue()
    endif()
    if(line MATCHES "^}")
      if(state STREQUAL "body")
        math(EXPR length "${number} - ${start} + 1")
        math(EXPR function_count "${function_count} + 1")
        if(length GREATER LIMIT)
          set(name "?")
          if(signature MATCHES "(operator[^(]*|[A-Za-z_~][A-Za-z0-9_:~]*)[ \t]*\\(")
            set(name "${CMAKE_MATCH_1}")
          endif()
          set(key "${relative}|${name}")
          if(DEFINED known_${key})
            list(APPEND seen_known "${key}")
            if(length GREATER known_${key})
              list(APPEND offenders
                   "${relative}:${start}: ${name} is ${length} lines, more than the ${known_${key}} it is listed with")
            endif()
          else()
            list(APPEND offenders "${relative}:${start}: ${name} is ${length} lines")
          endif()
        endif()
      endif()
      set(state outside)
    endif()
  endforeach()
endforeach()

foreach(key IN LISTS known_entries)
  if(NOT key IN_LIST seen_known)
    string(REPLACE "|" " " entry "${key}")
    list(APPEND offenders "${entry}: listed in ${KNOWN} but no longer over ${LIMIT} lines (or gone): remove its line")
  endif()
endforeach()

list(LENGTH sources file_count)
if(offenders)
  list(LENGTH offenders offender_count)
  string(REPLACE ";" "\n  " listing "${offenders}")
  message(FATAL_ERROR
    "${offender_count} of ${function_count} functions in ${file_count} files are longer than "
    "${LIMIT} lines; split them into named steps:\n  ${listing}")
endif()
list(LENGTH known_entries known_count)
message(STATUS "${function_count} functions in ${file_count} files: none is longer than ${LIMIT} "
               "lines but the ${known_count} listed in KNOWN, and none of those grew")
