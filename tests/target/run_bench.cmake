# Runs `nanoservo bench --out OUT` from a clean directory; it must succeed and write bench.json.
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${NANOSERVO} bench --out ${OUT} --host-min-time 0.02
                RESULT_VARIABLE status OUTPUT_VARIABLE output ERROR_VARIABLE errors TIMEOUT 300)
message("${output}${errors}")
if(NOT status EQUAL 0)
  message(FATAL_ERROR "nanoservo bench failed with status ${status}")
endif()
if(NOT EXISTS ${OUT}/bench.json OR NOT EXISTS ${OUT}/bench.txt)
  message(FATAL_ERROR "nanoservo bench did not write bench.json and bench.txt")
endif()
