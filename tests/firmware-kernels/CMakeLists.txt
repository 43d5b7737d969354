# tests/firmware-kernels: numeric kernels and the Fig. 3 tracking controller (ctest prefix firmware.)
add_executable(firmware_kernels_test quantize_test.cpp kernel_accuracy_test.cpp
  internal_model_frequency_test.cpp closed_loop_test.cpp q31_saturation_test.cpp
  fixed_layout_test.cpp injection_test.cpp host_kernel_equivalence_test.cpp)
target_link_libraries(firmware_kernels_test PRIVATE nanoservo_testing GTest::gtest_main)
gtest_discover_tests(firmware_kernels_test TEST_PREFIX "firmware.")

# Determinism: the same scenario built at -O0 and -O2 must hash identically.
foreach(opt O0 O2)
  add_executable(firmware_determinism_${opt} determinism/determinism_main.cpp)
  target_link_libraries(firmware_determinism_${opt} PRIVATE nanoservo_testing)
  target_compile_options(firmware_determinism_${opt} PRIVATE -${opt})
endforeach()
add_test(NAME firmware.determinism_O0_vs_O2
  COMMAND ${CMAKE_COMMAND} -DFIRST=$<TARGET_FILE:firmware_determinism_O0>
          -DSECOND=$<TARGET_FILE:firmware_determinism_O2>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/determinism/compare_outputs.cmake)

# Constant time: callgrind instruction counts of saturated and unsaturated steps must be equal.
# "Saturated" is the actuator's σ1/σ2 saturation, a select on every target. A Q31 kernel clamp
# that acts is a fault and on the host takes a cold branch (wide_arithmetic.hpp, clamp_counted);
# the MCU build keeps branch-free mask selects there, and its constant time is measured under
# QEMU (tests/target).
add_executable(firmware_step_cost_driver constant_time/step_cost_driver.cpp)
target_link_libraries(firmware_step_cost_driver PRIVATE nanoservo_testing)
target_compile_options(firmware_step_cost_driver PRIVATE -O2)
# The constant-time tests count the instructions of the uninstrumented step: a sanitizer build
# (NANOSERVO_SANITIZE, preset host-debug) has other counts, and the ASan runtime does not load
# under valgrind, so there they are left to the host preset, which CI runs.
if(NANOSERVO_SANITIZE)
  message(STATUS "NANOSERVO_SANITIZE: firmware.constant_time_* run in the host preset only")
else()
  nanoservo_find_test_tool(VALGRIND_EXECUTABLE NAMES valgrind
    TESTS firmware.constant_time_f32 firmware.constant_time_q31)
endif()
if(VALGRIND_EXECUTABLE AND NOT NANOSERVO_SANITIZE)
  foreach(format f32 q31)
    add_test(NAME firmware.constant_time_${format}
      COMMAND ${CMAKE_COMMAND} -DVALGRIND=${VALGRIND_EXECUTABLE}
              -DDRIVER=$<TARGET_FILE:firmware_step_cost_driver> -DFORMAT=${format} -DSTEPS=2000
              -P ${CMAKE_CURRENT_SOURCE_DIR}/constant_time/compare_instruction_counts.cmake)
  endforeach()
endif()

# The shipped paper designs in the loop with their own plant model (see the test's header).
add_executable(firmware_generated_design_test generated_design_loop_test.cpp
  adaptive_mode_test.cpp)
target_link_libraries(firmware_generated_design_test PRIVATE nanoservo_testing GTest::gtest_main)
gtest_discover_tests(firmware_generated_design_test TEST_PREFIX "firmware.")
