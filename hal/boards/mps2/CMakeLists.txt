# QEMU MPS2 boards: AN386 (Cortex-M4F, float32 build) and AN385 (Cortex-M3, Q31 build). The
# toolchain file points CMAKE_CROSSCOMPILING_EMULATOR at the matching qemu-system-arm machine,
# so add_test() on an image runs it in QEMU and takes its semihosting exit status.
if(NANOSERVO_MCU STREQUAL "cortex-m4f")
  set(NANOSERVO_MPS2_MACHINE mps2-an386 CACHE INTERNAL "")
else()
  set(NANOSERVO_MPS2_MACHINE mps2-an385 CACHE INTERNAL "")
endif()

add_library(nanoservo_board_mps2 OBJECT board.cpp vectors.cpp)
target_include_directories(nanoservo_board_mps2 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(nanoservo_board_mps2 PUBLIC nanoservo_board_common)
target_link_options(nanoservo_board_mps2 INTERFACE -T${CMAKE_CURRENT_SOURCE_DIR}/memory.ld)
set_property(TARGET nanoservo_board_mps2 APPEND PROPERTY INTERFACE_LINK_DEPENDS
             ${CMAKE_CURRENT_SOURCE_DIR}/memory.ld ${NANOSERVO_BOARDS_DIR}/common/sections.ld)

# nanoservo_add_mps2_image(<name> SOURCES ... [LIBRARIES ...]): an MPS2 image.
function(nanoservo_add_mps2_image name)
  cmake_parse_arguments(arg "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${arg_SOURCES})
  target_link_libraries(${name} PRIVATE nanoservo_board_mps2 nanoservo_board_common
                        ${arg_LIBRARIES})
  nanoservo_add_image(${name})
endfunction()

# nanoservo_add_qemu_test(<name> EXIT_CODE <code> [PASS_REGEX <re>] [FAIL_REGEX <re>] IMAGE
# <target>): the image run under QEMU as ctest <name>, checked for its exact exit status and
# its output (cmake/CheckedTest.cmake); not registered without QEMU (hal/boards/CMakeLists.txt).
function(nanoservo_add_qemu_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "IMAGE;TIMEOUT" "")
  if(NOT NANOSERVO_QEMU_SYSTEM_ARM)
    return()
  endif()
  nanoservo_add_checked_test(${name} ${arg_UNPARSED_ARGUMENTS} COMMAND ${arg_IMAGE})
  set_tests_properties(${name} PROPERTIES TIMEOUT ${arg_TIMEOUT})
endfunction()

# nanoservo_add_target_test(<name> SOURCES ... [LIBRARIES ...]): a unit-test image run under
# QEMU as ctest `target.<name>`; its exit status is the number of failed tests, so 0 and no
# failure or fault line.
function(nanoservo_add_target_test name)
  nanoservo_add_mps2_image(target_test_${name} ${ARGN})
  nanoservo_add_qemu_test(target.${name} EXIT_CODE 0 FAIL_REGEX "FAILED|FAULT"
                          IMAGE target_test_${name} TIMEOUT 120)
endfunction()

add_subdirectory(tests)

# Timing-benchmark image: `nanoservo bench` counts its instructions under QEMU. Compiled with
# -O2 whatever the build type, so that its counts compare with the plain cascades it measures
# beside the step (tools/design/README.md, "MCU cost").
nanoservo_add_mps2_image(nanoservo_bench_${NANOSERVO_MCU} SOURCES bench/bench_main.cpp)
target_include_directories(nanoservo_bench_${NANOSERVO_MCU} PRIVATE bench)
target_link_libraries(nanoservo_bench_${NANOSERVO_MCU} PRIVATE nanoservo_testing)
target_compile_options(nanoservo_bench_${NANOSERVO_MCU} PRIVATE -O2)
nanoservo_add_qemu_test(target.bench_image_runs EXIT_CODE 0 PASS_REGEX "\nend\n"
                        IMAGE nanoservo_bench_${NANOSERVO_MCU} TIMEOUT 60)

# Host-target equivalence: the firmware determinism scenario, run under QEMU here and compared
# with the host build of the same scenario by the host test suite (tests/target).
nanoservo_add_mps2_image(nanoservo_determinism_${NANOSERVO_MCU} SOURCES equivalence/determinism_main.cpp)
target_link_libraries(nanoservo_determinism_${NANOSERVO_MCU} PRIVATE nanoservo_testing)
target_compile_options(nanoservo_determinism_${NANOSERVO_MCU} PRIVATE -O2)
if(NANOSERVO_QEMU_SYSTEM_ARM)
  add_test(NAME target.determinism_scenario COMMAND nanoservo_determinism_${NANOSERVO_MCU})
  set_tests_properties(target.determinism_scenario PROPERTIES TIMEOUT 120)
endif()

# Processor-in-the-loop image: the firmware's ServoApp on the simulated stage (sim/), input
# from a host-written file over semihosting; tests/target compares it with the host run.
nanoservo_add_mps2_image(nanoservo_pil_${NANOSERVO_MCU} SOURCES pil/pil_main.cpp)
target_link_libraries(nanoservo_pil_${NANOSERVO_MCU} PRIVATE nanoservo_closed_loop)
target_compile_options(nanoservo_pil_${NANOSERVO_MCU} PRIVATE -O2)

# QEMU board image: ServoApp on the simulated stage in the SysTick handler, the command link
# (BoardRuntime) on UART0 in the main loop (qemu_board/qemu_board_main.cpp); the host tests drive
# it over a pty (tests/target, target.qemu_board.*). -O2 like the PIL image, whose stage it runs.
# The `_nolink` variant: the same tick handler, the link compiled out (its main loop arms itself
# with the stage file's blob), for target.qemu_board.*.isr_untouched_by_the_link.
foreach(variant qemu_board qemu_board_nolink)
  set(image nanoservo_${variant}_${NANOSERVO_MCU})
  # qemu_board_app.cpp first: its copies of the tick's functions are the ones linked.
  nanoservo_add_mps2_image(${image} SOURCES qemu_board/qemu_board_app.cpp
                                            qemu_board/qemu_board_main.cpp)
  target_include_directories(${image} PRIVATE qemu_board)
  target_link_libraries(${image} PRIVATE nanoservo_closed_loop nanoservo_link)
  target_compile_options(${image} PRIVATE -O2)
  if(NANOSERVO_MCU STREQUAL "cortex-m3")
    target_compile_definitions(${image} PRIVATE NANOSERVO_QEMU_BOARD_Q31=1)
  endif()
  if(variant STREQUAL "qemu_board_nolink")
    target_compile_definitions(${image} PRIVATE NANOSERVO_QEMU_BOARD_WITHOUT_LINK=1)
  endif()
endforeach()

# Sizes of the MPS2 images (arm-none-eabi-size; the build also prints them and writes .map).
foreach(image nanoservo_bench_${NANOSERVO_MCU} nanoservo_determinism_${NANOSERVO_MCU}
              nanoservo_pil_${NANOSERVO_MCU} nanoservo_qemu_board_${NANOSERVO_MCU})
  add_test(NAME target.size.${image}
           COMMAND ${CMAKE_COMMAND} -DSIZE=${CMAKE_SIZE} -DIMAGE=$<TARGET_FILE:${image}>
                   -DFLASH_BYTES=4194304 -DRAM_BYTES=4194304
                   -P ${NANOSERVO_BOARDS_DIR}/common/check_image_size.cmake)
endforeach()
