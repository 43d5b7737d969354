# nanoservo_add_checked_test(<name> EXIT_CODE <code> [PASS_REGEX <re>] [FAIL_REGEX <re>]
#                            COMMAND <program or executable target> <arg>...)
#
# A test that checks both what the command prints and how it exits. ctest's own
# PASS_REGULAR_EXPRESSION ignores the exit code (a crash that printed the expected line
# passed), so the command runs under check_exit_and_output.cmake instead: the exit code must
# equal EXIT_CODE, the output (stdout and stderr together) must match PASS_REGEX if given and
# must not match FAIL_REGEX. An executable target as the program runs as its file, under
# CMAKE_CROSSCOMPILING_EMULATOR in a cross build (as add_test would run it).
set(NANOSERVO_CHECK_EXIT_AND_OUTPUT ${CMAKE_CURRENT_LIST_DIR}/check_exit_and_output.cmake)

function(nanoservo_add_checked_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "EXIT_CODE;PASS_REGEX;FAIL_REGEX" "COMMAND")
  if(NOT DEFINED arg_EXIT_CODE OR NOT arg_COMMAND)
    message(FATAL_ERROR "nanoservo_add_checked_test(${name}): EXIT_CODE and COMMAND are required")
  endif()
  list(POP_FRONT arg_COMMAND program)
  if(TARGET ${program})
    set(program $<TARGET_FILE:${program}>)
    if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
      set(program ${CMAKE_CROSSCOMPILING_EMULATOR} ${program})
    endif()
  endif()
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND} -DEXIT_CODE=${arg_EXIT_CODE} "-DPASS_REGEX=${arg_PASS_REGEX}"
            "-DFAIL_REGEX=${arg_FAIL_REGEX}" -P ${NANOSERVO_CHECK_EXIT_AND_OUTPUT}
            -- ${program} ${arg_COMMAND})
endfunction()
