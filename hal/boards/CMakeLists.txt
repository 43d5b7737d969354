# MCU images and the target tests that run them under QEMU. Processed only in cross builds.
#
# ctest looks for tests at the top of the build tree, so testing must be enabled there too; the
# top-level CMakeLists.txt enables it only for host builds.
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL enable_testing)
enable_testing()

set(NANOSERVO_BOARDS_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# The toolchain file runs the images in QEMU through CMAKE_CROSSCOMPILING_EMULATOR when it
# finds qemu-system-arm; without it the image tests are not registered (the images still build).
nanoservo_find_test_tool(NANOSERVO_QEMU_SYSTEM_ARM NAMES qemu-system-arm
  TESTS "the MPS2 images' QEMU runs (every target.* test but target.size.* and target.nucleo_g474.*)")

# Reset handler, fault handlers, semihosting, console and the target test harness.
add_library(nanoservo_board_common OBJECT common/startup.cpp common/fault_handlers.cpp)
target_include_directories(nanoservo_board_common PUBLIC common)
target_link_libraries(nanoservo_board_common PUBLIC nanoservo_hal nanoservo_firmware_flags)
target_link_options(nanoservo_board_common INTERFACE -nostartfiles -L${CMAKE_CURRENT_SOURCE_DIR}/common)
# The reset handler and the fault handlers are part of the NUCLEO image's stack bound
# (nucleo_g474/CMakeLists.txt): their call graphs too, compiled without ccache (no .ci on a hit).
set(NANOSERVO_BOARDS_BINARY_DIR ${CMAKE_CURRENT_BINARY_DIR})
if(NANOSERVO_MCU STREQUAL "cortex-m4f")
  target_compile_options(nanoservo_board_common PRIVATE -fcallgraph-info=su)
  set_target_properties(nanoservo_board_common PROPERTIES CXX_COMPILER_LAUNCHER "")
endif()

add_subdirectory(mps2)
add_subdirectory(nucleo_g474)
