# Regenerates a checked-in controller header with `nanoservo design` and fails on any byte
# difference (generated code is deterministic,
# checked in, and diffed: tools/design/README.md, "Acceptance bounds").
#   -DNANOSERVO=<program> -DDESIGN=<file.toml> -DCHECKED_IN=<header> -DWORK=<scratch dir>
# With -DDESIGNS=<directory> instead of -DDESIGN, the header is the table of every design file in
# it (`nanoservo design --controller-table`, all_controllers.hpp).
# With -DUPDATE=ON it copies the regenerated header over the checked-in one instead.
file(REMOVE_RECURSE "${WORK}")
if(DESIGNS)
  set(command --controller-table "${DESIGNS}")
  set(generated "${WORK}/all_controllers.hpp")
  set(what "--controller-table ${DESIGNS}")
else()
  set(command "${DESIGN}" --no-plots)
  set(generated "${WORK}/controller.hpp")
  set(what "${DESIGN}")
endif()
execute_process(
  COMMAND "${NANOSERVO}" design ${command} --out "${WORK}" --quiet
  RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "nanoservo design ${what} failed (${status}):\n${out}${err}")
endif()
if(UPDATE)
  file(COPY_FILE "${generated}" "${CHECKED_IN}")
  message(STATUS "updated ${CHECKED_IN}")
  return()
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${generated}" "${CHECKED_IN}"
                RESULT_VARIABLE different)
if(different)
  execute_process(COMMAND diff -u "${CHECKED_IN}" "${generated}" OUTPUT_VARIABLE d)
  string(SUBSTRING "${d}" 0 4000 d)
  message(FATAL_ERROR "${CHECKED_IN} differs from what `nanoservo design ${what}` generates "
                      "(regenerate with cmake -DUPDATE=ON -P this script):\n${d}")
endif()
if(DESIGNS)
  file(REMOVE_RECURSE "${WORK}")
  return()
endif()
# The same input twice gives the same blob too.
execute_process(
  COMMAND "${NANOSERVO}" design "${DESIGN}" --out "${WORK}-again" --no-plots --quiet
  RESULT_VARIABLE status2)
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${WORK}/controller.bin"
                        "${WORK}-again/controller.bin" RESULT_VARIABLE blob_different)
file(REMOVE_RECURSE "${WORK}" "${WORK}-again")
if(NOT status2 EQUAL 0 OR blob_different)
  message(FATAL_ERROR "controller.bin for ${DESIGN} is not byte-identical between two runs")
endif()
