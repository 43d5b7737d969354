# tests/sim: the simulated stage, its set-up, scenarios and runner (ctest prefix: sim.)
add_executable(sim_tests
  stage_physics_test.cpp
  plant_frequency_response_test.cpp
  hysteresis_test.cpp
  scenario_test.cpp
  runner_test.cpp
  substep_test.cpp
  discrete_stage_test.cpp
  plant_step_equivalence_test.cpp
  sim_board_test.cpp
  saturation_depth_test.cpp
  saturation_event_test.cpp
  tracking_targets_test.cpp
  report_sweeps_test.cpp
  float_environment_test.cpp
  paper_loop_shape_test.cpp
  report_format_rule_test.cpp
  depth_sweep_test.cpp
  outputs_test.cpp
  loop_core_test.cpp
  pinned_figures_test.cpp
  harmonic_targets_test.cpp
  triangle_reference_test.cpp
  raster_floor_test.cpp
  adaptive_model_test.cpp
  builtin_controller_test.cpp)
target_link_libraries(sim_tests PRIVATE nanoservo_sim_runner nanoservo_sim_report nanoservo_testing
                      nanoservo_host_flags GTest::gtest_main)
# required_tools.hpp: skip or fail a test that needs a generated controller this build lacks
# (generated_controller.hpp).
configure_file(required_tools.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/required_tools.hpp)
target_include_directories(sim_tests PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/include)
gtest_discover_tests(sim_tests TEST_PREFIX "sim.")

# Bad scenario files through the program: one clear message, exit 2, nothing written.
foreach(case unknown_key negative_duration window_beyond_run reference_beyond_stroke
             triangle_too_fast scan_fraction_outside)
  set(expect_unknown_key "[stage] stiffness: unknown key")
  set(expect_negative_duration "[run] duration_s: must be positive, got -1")
  set(expect_window_beyond_run "t0_s + tf_s = 2.5 s lies beyond the run")
  set(expect_reference_beyond_stroke "reference 50 +- 55 um leaves the stroke [0, 100] um")
  set(expect_triangle_too_fast "[reference] frequency_hz: the triangle 50 +- 40 um at 250 Hz")
  set(expect_scan_fraction_outside "[reference] scan_fraction: must lie in (0, 1]")
  add_test(NAME sim.cli.bad_scenario.${case}
    COMMAND ${CMAKE_COMMAND} -DNANOSERVO=$<TARGET_FILE:nanoservo>
            -DSCENARIO=${CMAKE_CURRENT_SOURCE_DIR}/bad_scenarios/${case}.toml
            "-DEXPECT=${expect_${case}}" -DWORK=${CMAKE_CURRENT_BINARY_DIR}/bad_${case}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_scenario.cmake)
endforeach()

# The stepping core builds for Cortex-M4F and Cortex-M3 without libm (processor in the loop).
nanoservo_find_test_tool(ARM_CXX NAMES arm-none-eabi-g++ TESTS sim.core_builds_for_mcu_without_libm)
nanoservo_find_test_tool(ARM_NM NAMES arm-none-eabi-nm TESTS sim.core_builds_for_mcu_without_libm)
if(ARM_CXX AND ARM_NM)
  # The stepping core's include roots (and those of what it links), from its target.
  file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/mcu_core_includes.txt CONTENT
       "$<JOIN:$<TARGET_PROPERTY:nanoservo_sim_core,INTERFACE_INCLUDE_DIRECTORIES>,\n>\n")
  add_test(NAME sim.core_builds_for_mcu_without_libm
    COMMAND ${CMAKE_COMMAND} -DCXX=${ARM_CXX} -DNM=${ARM_NM}
            -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/mcu/plant_on_mcu.cpp
            -DINCLUDES_FILE=${CMAKE_CURRENT_BINARY_DIR}/mcu_core_includes.txt
            -DWORK=${CMAKE_CURRENT_BINARY_DIR}/mcu -P ${CMAKE_CURRENT_SOURCE_DIR}/mcu_core_check.cmake)
endif()
