# tests/identify: frf.csv, the plant fit and `nanoservo identify`. ctest prefix: identify.
add_executable(identify_fit_test frf_csv_test.cpp fit_accuracy_test.cpp lm_refinement_test.cpp
                                 fit_outputs_test.cpp true_stage_test.cpp hysteresis_bias_test.cpp
                                 synthetic_frf.cpp)
target_link_libraries(identify_fit_test PRIVATE nanoservo_identify_fit nanoservo_sim_setup
                      nanoservo_sim_core GTest::gtest_main nanoservo_host_flags)
target_compile_definitions(identify_fit_test PRIVATE
  NANOSERVO_DESIGNS_DIR="${PROJECT_SOURCE_DIR}/tools/designs")
gtest_discover_tests(identify_fit_test TEST_PREFIX "identify.")

# frf.csv from the simulated board's measurement, for the command-line tests.
add_executable(identify_synthetic_frf synthetic_frf_main.cpp synthetic_frf.cpp)
target_link_libraries(identify_synthetic_frf PRIVATE nanoservo_identify_fit nanoservo_sim_setup
                      nanoservo_sim_core nanoservo_host_flags)

# The identified design is a design file `nanoservo design` takes as it is: the 150 g stage
# measured, identified (with the Bode plot) and designed.
add_test(NAME identify.cli.identified_design_is_accepted
  COMMAND ${CMAKE_COMMAND} -DNANOSERVO=$<TARGET_FILE:nanoservo>
          -DSYNTHETIC=$<TARGET_FILE:identify_synthetic_frf>
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/identify-then-design
          -P ${CMAKE_CURRENT_SOURCE_DIR}/identify_then_design.cmake)
