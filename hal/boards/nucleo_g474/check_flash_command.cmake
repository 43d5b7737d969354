# The flash target's command: OpenOCD, the NUCLEO-G4 board file, and program+verify+reset of
# exactly the built image. Also checks that the installed OpenOCD ships board/st_nucleo_g4.cfg.
file(STRINGS ${COMMAND_FILE} words)
list(LENGTH words count)
set(expected "${OPENOCD};-f;board/st_nucleo_g4.cfg;-c;program ${IMAGE} verify reset exit")
if(NOT "${words}" STREQUAL "${expected}")
  message(FATAL_ERROR "flash command is\n  ${words}\nexpected\n  ${expected}")
endif()
if(NOT EXISTS ${IMAGE})
  message(FATAL_ERROR "flash command names ${IMAGE}, which was not built")
endif()
execute_process(COMMAND ${OPENOCD} -f board/st_nucleo_g4.cfg -c "echo board-config-ok; shutdown"
                RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
# `shutdown` ends OpenOCD with status 0 once the configuration has loaded.
if(NOT result EQUAL 0 OR NOT "${out}${err}" MATCHES "board-config-ok")
  message(FATAL_ERROR "openocd cannot load board/st_nucleo_g4.cfg (exit ${result}):\n${out}${err}")
endif()
message(STATUS "flash: ${words}")
