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

# Static stack bound: GCC writes each translation unit's call graph with every function's frame
# (-fcallgraph-info=su, a .ci file beside the object); check_stack_bound.cmake takes the deepest
# chain from the reset handler and from each interrupt. ccache does not restore .ci files on a
# hit, so these objects are always compiled.
target_compile_options(nanoservo_nucleo_g474 PRIVATE -fcallgraph-info=su)
set_target_properties(nanoservo_nucleo_g474 PROPERTIES CXX_COMPILER_LAUNCHER "")
find_program(NANOSERVO_CXXFILT NAMES arm-none-eabi-c++filt c++filt)  # optional: readable chains
# The reset handler's constructor calls reach the static constructors; the clock set-up's
# delay callback is delay_1us. STACK_BYTES is memory.ld's STACK_SIZE.
set(NANOSERVO_NUCLEO_STACK_CHECK
    ${CMAKE_COMMAND}
    "-DCI_DIRS=${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/nanoservo_nucleo_g474.dir$<SEMICOLON>${NANOSERVO_BOARDS_BINARY_DIR}/CMakeFiles/nanoservo_board_common.dir"
    -DIMAGE=$<TARGET_FILE:nanoservo_nucleo_g474> -DOBJDUMP=${CMAKE_OBJDUMP} -DNM=${CMAKE_NM}
    -DCXXFILT=${NANOSERVO_CXXFILT} -DSTACK_BYTES=8192
    "-DINDIRECT=Reset_Handler=_GLOBAL__sub_I_$<SEMICOLON>configure_sysclk_170mhz=delay_1us"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_stack_bound.cmake)
add_custom_command(TARGET nanoservo_nucleo_g474 POST_BUILD COMMAND ${NANOSERVO_NUCLEO_STACK_CHECK}
                   VERBATIM)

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
add_test(NAME target.nucleo_g474.stack_bound COMMAND ${NANOSERVO_NUCLEO_STACK_CHECK})
