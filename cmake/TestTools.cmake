# The programs some tests run (valgrind, the arm-none-eabi toolchain, QEMU, OpenOCD).
#
# NANOSERVO_REQUIRE_ALL_TOOLS=ON (the default, and set in the presets CI runs) makes each of
# them required: the configure stops and names the missing program and the tests that need it,
# so a CI run can never pass with tests left out. OFF is for a developer without them: the
# build works, the tests that need a missing program are not registered, and the configure
# warns which ones. The sim tests that need a generated controller follow the same option
# (tests/sim/generated_controller.hpp): skipped when OFF, failed when ON.
option(NANOSERVO_REQUIRE_ALL_TOOLS
       "Fail the configure when a program a test runs is missing (OFF: drop those tests)" ON)

# nanoservo_find_test_tool(<var> NAMES <name>... TESTS <test or test group>...)
# Sets the cache variable <var> to the program found (as find_program does); when it is not
# found, stops the configure (required) or warns that TESTS are dropped (not required). The
# caller registers TESTS only if <var> is set.
function(nanoservo_find_test_tool var)
  cmake_parse_arguments(arg "" "" "NAMES;TESTS" ${ARGN})
  find_program(${var} NAMES ${arg_NAMES})
  if(${var})
    return()
  endif()
  list(JOIN arg_NAMES " / " names)
  list(JOIN arg_TESTS ", " tests)
  if(NANOSERVO_REQUIRE_ALL_TOOLS)
    message(FATAL_ERROR
      "${names} not found (${var}), needed by: ${tests}. Install it (tools/setup/"
      "ensure-packages.sh all), or configure with -DNANOSERVO_REQUIRE_ALL_TOOLS=OFF to build "
      "without these tests.")
  endif()
  message(WARNING "${names} not found (NANOSERVO_REQUIRE_ALL_TOOLS=OFF): dropped ${tests}")
endfunction()
