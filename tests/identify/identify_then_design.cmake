# The 150 g stage as the simulated board measures it -> `nanoservo identify` -> `nanoservo
# design identified.toml`: every file is written, and the design takes the identified file as
# it is. Inputs: NANOSERVO, SYNTHETIC, WORK.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "${what} exited ${status}:\n${out}\n${err}")
  endif()
  message(STATUS "${what}:\n${out}")
endfunction()
run_step("synthetic frf.csv" ${SYNTHETIC} ${WORK}/frf-150g.csv 150 1 1)
run_step("nanoservo identify" ${NANOSERVO} identify --frf ${WORK}/frf-150g.csv --out ${WORK}/identify)
foreach(file frf.csv fit.json identified.toml bode.png)
  if(NOT EXISTS ${WORK}/identify/${file})
    message(FATAL_ERROR "nanoservo identify did not write ${file}")
  endif()
endforeach()
run_step("nanoservo design" ${NANOSERVO} design ${WORK}/identify/identified.toml --out ${WORK}/design
         --no-plots -q)
if(NOT EXISTS ${WORK}/design/controller.bin)
  message(FATAL_ERROR "nanoservo design wrote no controller.bin for identified.toml")
endif()
