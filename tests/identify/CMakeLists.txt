# tests/identify: frf.csv, the plant fit and `nanoservo identify`. ctest prefix: identify.
add_executable(identify_fit_test frf_csv_test.cpp fit_accuracy_test.cpp lm_refinement_test.cpp
                                 synthetic_frf.cpp)
target_link_libraries(identify_fit_test PRIVATE nanoservo_identify_fit nanoservo_sim_setup
                      nanoservo_sim_core GTest::gtest_main nanoservo_host_flags)
gtest_discover_tests(identify_fit_test TEST_PREFIX "identify.")
