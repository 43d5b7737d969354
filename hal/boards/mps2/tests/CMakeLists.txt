# Target unit tests: run on the emulated Cortex-M under QEMU.
nanoservo_add_target_test(startup SOURCES startup_test.cpp)
# Float environment inside an exception handler; the image defines its own SysTick_Handler.
nanoservo_add_target_test(isr_float_environment SOURCES isr_float_environment_test.cpp)
nanoservo_add_target_test(firmware_core SOURCES firmware_core_test.cpp)
target_link_libraries(target_test_firmware_core PRIVATE nanoservo_testing)
nanoservo_add_mps2_image(target_test_fault SOURCES fault_test.cpp)
add_test(NAME target.fault_handler COMMAND target_test_fault)
set_tests_properties(target.fault_handler PROPERTIES TIMEOUT 30
                     PASS_REGULAR_EXPRESSION "FAULT: UsageFault" FAIL_REGULAR_EXPRESSION "no trap")
