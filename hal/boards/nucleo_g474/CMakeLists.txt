# NUCLEO-G474RE image (Cortex-M4F only): .elf, .bin, .hex, map file, memory report, and a
# `flash` target that programs the board through its ST-LINK with OpenOCD.
if(NOT NANOSERVO_MCU STREQUAL "cortex-m4f")
  return()
endif()

add_executable(nanoservo_nucleo_g474 main.cpp nucleo_board.cpp vectors.cpp controller_store.cpp)
target_include_directories(nanoservo_nucleo_g474 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(nanoservo_nucleo_g474 PRIVATE nanoservo_board_common nanoservo_firmware)
target_link_options(nanoservo_nucleo_g474 PRIVATE -T${CMAKE_CURRENT_SOURCE_DIR}/memory.ld)
set_property(TARGET nanoservo_nucleo_g474 APPEND PROPERTY LINK_DEPENDS
             ${CMAKE_CURRENT_SOURCE_DIR}/memory.ld ${NANOSERVO_BOARDS_DIR}/common/sections.ld)
nanoservo_add_image(nanoservo_nucleo_g474)

# `cmake --build <dir> --target flash`: program, verify and reset over the on-board ST-LINK.
nanoservo_find_test_tool(NANOSERVO_OPENOCD NAMES openocd TESTS target.nucleo_g474.flash_command)
set(NANOSERVO_OPENOCD_COMMAND ${NANOSERVO_OPENOCD} -f board/st_nucleo_g4.cfg
    -c "program $<TARGET_FILE:nanoservo_nucleo_g474> verify reset exit")
add_custom_target(flash COMMAND ${NANOSERVO_OPENOCD_COMMAND} DEPENDS nanoservo_nucleo_g474
                  USES_TERMINAL VERBATIM COMMENT "Flashing NUCLEO-G474RE with OpenOCD")

# The flash target cannot run here (no board); check the command it would run and that
# OpenOCD knows the board configuration.
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/flash_command.txt
     CONTENT "$<JOIN:${NANOSERVO_OPENOCD_COMMAND},\n>\n")
if(NANOSERVO_OPENOCD)
  add_test(NAME target.nucleo_g474.flash_command
           COMMAND ${CMAKE_COMMAND} -DCOMMAND_FILE=${CMAKE_CURRENT_BINARY_DIR}/flash_command.txt
                   -DIMAGE=$<TARGET_FILE:nanoservo_nucleo_g474> -DOPENOCD=${NANOSERVO_OPENOCD}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_flash_command.cmake)
endif()
add_test(NAME target.nucleo_g474.image_fits
         COMMAND ${CMAKE_COMMAND} -DSIZE=${CMAKE_SIZE} -DIMAGE=$<TARGET_FILE:nanoservo_nucleo_g474>
                 -DFLASH_BYTES=262144 -DRAM_BYTES=98304
                 -P ${NANOSERVO_BOARDS_DIR}/common/check_image_size.cmake)
