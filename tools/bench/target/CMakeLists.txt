# `nanoservo bench` (host) and the cross-built benchmark images it runs under QEMU.
#
# The images are built from this same source tree by two nested cross builds (toolchain file
# cmake/arm-none-eabi.cmake), one per core, inside this build directory; `nanoservo bench`
# defaults to them.
# Without the cross compiler there are no images: `nanoservo bench` then needs --m4f-image and
# --m3-image, and tests/target registers none of its QEMU tests.
nanoservo_find_test_tool(NANOSERVO_ARM_GXX NAMES arm-none-eabi-g++
  TESTS "nanoservo bench's default images" target.equivalence.* target.bench.* target.pil.*
        target.qemu_board.*)

include(ExternalProject)
set(NANOSERVO_TARGET_IMAGES_DIR ${CMAKE_BINARY_DIR}/target-images)
foreach(mcu cortex-m4f cortex-m3)
  set(image ${NANOSERVO_TARGET_IMAGES_DIR}/${mcu}/bin/nanoservo_bench_${mcu}.elf)
  set(determinism ${NANOSERVO_TARGET_IMAGES_DIR}/${mcu}/bin/nanoservo_determinism_${mcu}.elf)
  set(pil ${NANOSERVO_TARGET_IMAGES_DIR}/${mcu}/bin/nanoservo_pil_${mcu}.elf)
  set(qemu_board ${NANOSERVO_TARGET_IMAGES_DIR}/${mcu}/bin/nanoservo_qemu_board_${mcu}.elf)
  set(qemu_board_nolink
      ${NANOSERVO_TARGET_IMAGES_DIR}/${mcu}/bin/nanoservo_qemu_board_nolink_${mcu}.elf)
  if(NANOSERVO_ARM_GXX)
    ExternalProject_Add(nanoservo_target_images_${mcu}
      SOURCE_DIR ${PROJECT_SOURCE_DIR}
      BINARY_DIR ${NANOSERVO_TARGET_IMAGES_DIR}/${mcu}
      CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/cmake/arm-none-eabi.cmake
                 -DNANOSERVO_MCU=${mcu} -DCMAKE_BUILD_TYPE=MinSizeRel
                 # These builds only make the images; their QEMU tests are never run.
                 -DNANOSERVO_REQUIRE_ALL_TOOLS=OFF
      BUILD_COMMAND ${CMAKE_COMMAND} --build <BINARY_DIR> --target nanoservo_bench_${mcu}
                    nanoservo_determinism_${mcu} nanoservo_pil_${mcu}
                    nanoservo_qemu_board_${mcu} nanoservo_qemu_board_nolink_${mcu}
      INSTALL_COMMAND ""
      BUILD_ALWAYS ON
      BUILD_BYPRODUCTS ${image} ${determinism} ${pil} ${qemu_board} ${qemu_board_nolink})
  endif()
  # Read by tests/target (processed later, in another directory scope).
  string(REPLACE "-" "_" id ${mcu})
  set(NANOSERVO_BENCH_IMAGE_${id} ${image} CACHE INTERNAL "")
  set(NANOSERVO_DETERMINISM_IMAGE_${id} ${determinism} CACHE INTERNAL "")
  set(NANOSERVO_PIL_IMAGE_${id} ${pil} CACHE INTERNAL "")
  set(NANOSERVO_QEMU_BOARD_IMAGE_${id} ${qemu_board} CACHE INTERNAL "")
  set(NANOSERVO_QEMU_BOARD_NOLINK_IMAGE_${id} ${qemu_board_nolink} CACHE INTERNAL "")
endforeach()

add_library(nanoservo_bench_target STATIC
  src/trace.cpp src/cycle_model.cpp src/image_run.cpp src/host_step_benchmark.cpp
  src/bench_command.cpp src/harmonic_steps.cpp)
target_include_directories(nanoservo_bench_target PUBLIC include)
target_link_libraries(nanoservo_bench_target PUBLIC nanoservo_cli_support nanoservo_firmware
  nlohmann_json::nlohmann_json benchmark::benchmark PRIVATE nanoservo_host_flags)
target_compile_definitions(nanoservo_bench_target PRIVATE
  NANOSERVO_BENCH_DEFAULT_M4F_IMAGE="${NANOSERVO_BENCH_IMAGE_cortex_m4f}"
  NANOSERVO_BENCH_DEFAULT_M3_IMAGE="${NANOSERVO_BENCH_IMAGE_cortex_m3}")
set(NANOSERVO_HAVE_TARGET_IMAGES ${NANOSERVO_ARM_GXX} CACHE INTERNAL "")
if(NANOSERVO_ARM_GXX)
  add_dependencies(nanoservo_bench_target nanoservo_target_images_cortex-m4f
                   nanoservo_target_images_cortex-m3)
endif()
nanoservo_register_subcommand(nanoservo_bench_target NANOSERVO_HAVE_BENCH)
