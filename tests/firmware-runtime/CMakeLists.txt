# Firmware runtime: coefficient blob, reference generator, supervisor, telemetry, servo app.
add_executable(firmware_runtime_tests
  crc32_test.cpp
  coefficient_blob_test.cpp
  coefficient_blob_fuzz_test.cpp
  reference_generator_test.cpp
  injection_generator_test.cpp
  rounded_triangle_test.cpp
  telemetry_test.cpp
  servo_app_fault_test.cpp
  servo_app_test.cpp
  supervisor_test.cpp
  identify_lock_in_test.cpp
  identify_mode_test.cpp
)
target_link_libraries(firmware_runtime_tests PRIVATE nanoservo_testing nanoservo_hal GTest::gtest_main)
# The kernels' consistent closed-loop test design (support/test_loop.hpp), reused, not copied.
gtest_discover_tests(firmware_runtime_tests TEST_PREFIX "firmware.runtime.")

# The board link (firmware/link): the codec, the runtime's safety rules and refusals, and the
# fuzz test of the command path. The fuzz test is built twice in a build without
# NANOSERVO_SANITIZE (the host preset CI runs): once plain and once with AddressSanitizer and
# UndefinedBehaviorSanitizer, so every CI run covers both; in the host-debug preset the plain
# one is sanitized already.
add_executable(firmware_link_tests link_codec_test.cpp link_runtime_test.cpp link_identify_test.cpp)
target_link_libraries(firmware_link_tests PRIVATE nanoservo_firmware GTest::gtest_main)
gtest_discover_tests(firmware_link_tests TEST_PREFIX "firmware.link.")
add_executable(firmware_link_fuzz link_fuzz_test.cpp)
target_link_libraries(firmware_link_fuzz PRIVATE nanoservo_firmware GTest::gtest_main)
gtest_discover_tests(firmware_link_fuzz TEST_PREFIX "firmware.link.")
if(NOT NANOSERVO_SANITIZE)
  set(link_sanitizers -fsanitize=address,undefined,float-cast-overflow)
  add_executable(firmware_link_fuzz_sanitized link_fuzz_test.cpp)
  target_compile_options(firmware_link_fuzz_sanitized PRIVATE ${link_sanitizers}
                         -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(firmware_link_fuzz_sanitized PRIVATE ${link_sanitizers})
  target_link_libraries(firmware_link_fuzz_sanitized PRIVATE nanoservo_firmware GTest::gtest_main)
  gtest_discover_tests(firmware_link_fuzz_sanitized TEST_PREFIX "firmware.link.asan_ubsan.")
endif()

# Every runtime header must compile for both MCUs with the firmware flags (-Werror included).
nanoservo_find_test_tool(ARM_NONE_EABI_GXX NAMES arm-none-eabi-g++
  TESTS firmware.runtime.compiles_for_cortex_m4f firmware.runtime.compiles_for_cortex_m3
        firmware.link.compiles_for_cortex_m4f firmware.link.compiles_for_cortex_m3)
if(ARM_NONE_EABI_GXX)
  set(runtime_mcu_flags -std=c++20 -Os -fno-exceptions -fno-rtti -fno-threadsafe-statics
      -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wdouble-promotion -Wshadow
      -Wcast-align -Wnull-dereference -Wold-style-cast -Werror -ffp-contract=off
      -I${CMAKE_CURRENT_SOURCE_DIR} @${CMAKE_CURRENT_BINARY_DIR}/mcu_includes.rsp)
  # The include roots of the firmware and the HAL, from their targets.
  file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/mcu_includes.rsp CONTENT
       "-I$<JOIN:$<TARGET_PROPERTY:nanoservo_firmware,INTERFACE_INCLUDE_DIRECTORIES>;$<TARGET_PROPERTY:nanoservo_hal,INTERFACE_INCLUDE_DIRECTORIES>,\n-I>\n")
  add_test(NAME firmware.runtime.compiles_for_cortex_m4f
    COMMAND ${ARM_NONE_EABI_GXX} -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard
            ${runtime_mcu_flags} -c ${CMAKE_CURRENT_SOURCE_DIR}/mcu_compile_check.cpp
            -o ${CMAKE_CURRENT_BINARY_DIR}/mcu_check_m4f.o)
  add_test(NAME firmware.runtime.compiles_for_cortex_m3
    COMMAND ${ARM_NONE_EABI_GXX} -mcpu=cortex-m3 -mthumb -mfloat-abi=soft
            ${runtime_mcu_flags} -c ${CMAKE_CURRENT_SOURCE_DIR}/mcu_compile_check.cpp
            -o ${CMAKE_CURRENT_BINARY_DIR}/mcu_check_m3.o)
  add_test(NAME firmware.link.compiles_for_cortex_m4f
    COMMAND ${ARM_NONE_EABI_GXX} -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard
            ${runtime_mcu_flags} -c ${CMAKE_CURRENT_SOURCE_DIR}/link_mcu_compile_check.cpp
            -o ${CMAKE_CURRENT_BINARY_DIR}/link_mcu_check_m4f.o)
  add_test(NAME firmware.link.compiles_for_cortex_m3
    COMMAND ${ARM_NONE_EABI_GXX} -mcpu=cortex-m3 -mthumb -mfloat-abi=soft
            ${runtime_mcu_flags} -c ${CMAKE_CURRENT_SOURCE_DIR}/link_mcu_compile_check.cpp
            -o ${CMAKE_CURRENT_BINARY_DIR}/link_mcu_check_m3.o)
endif()
