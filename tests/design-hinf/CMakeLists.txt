# tests/design-hinf: Riccati solver, H∞ synthesis, mixed-sensitivity stabilizer (ctest prefix: design.)
add_executable(design_hinf_tests
  riccati_test.cpp
  synthesis_test.cpp
  mixed_sensitivity_test.cpp
  stage_designs_test.cpp
  uncertainty_weight_test.cpp
)
target_link_libraries(design_hinf_tests PRIVATE nanoservo_hinf GTest::gtest_main)
# stage_physics.hpp (the documented mass split) for closed-form checks of the uncertainty set.
target_include_directories(design_hinf_tests PRIVATE
  $<TARGET_PROPERTY:nanoservo_sim_core,INTERFACE_INCLUDE_DIRECTORIES>)
gtest_discover_tests(design_hinf_tests TEST_PREFIX "design.")
