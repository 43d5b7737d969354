# Target unit tests: run on the emulated Cortex-M under QEMU.
nanoservo_add_target_test(startup SOURCES startup_test.cpp)
# Float environment inside an exception handler; the image defines its own SysTick_Handler.
nanoservo_add_target_test(isr_float_environment SOURCES isr_float_environment_test.cpp)
nanoservo_add_target_test(firmware_core SOURCES firmware_core_test.cpp)
target_link_libraries(target_test_firmware_core PRIVATE nanoservo_testing)
nanoservo_add_mps2_image(target_test_fault SOURCES fault_test.cpp)
# The board's fault latch exits QEMU with status 128 (board.cpp).
nanoservo_add_qemu_test(target.fault_handler EXIT_CODE 128 PASS_REGEX "FAULT: UsageFault"
                        FAIL_REGEX "no trap" IMAGE target_test_fault TIMEOUT 30)
# The ARMv7-M section kernels against their portable references (section_q31_armv7m.hpp).
nanoservo_add_target_test(section_kernels SOURCES section_kernels_test.cpp)
target_link_libraries(target_test_section_kernels PRIVATE nanoservo_testing)
