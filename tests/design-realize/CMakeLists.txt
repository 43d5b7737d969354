# tests/design-realize: sections, structures, quantization, verification, code generation.
add_executable(design_realize_tests
  section_plan_test.cpp
  structure_test.cpp
  realization_test.cpp
  node_scaling_test.cpp
  delta_system_test.cpp)
target_link_libraries(design_realize_tests PRIVATE nanoservo_realize nanoservo_generated GTest::gtest_main
                      nanoservo_host_flags)
gtest_discover_tests(design_realize_tests TEST_PREFIX "design." DISCOVERY_TIMEOUT 30)

# The generated header is written at build time and compiled into a test that compares it with
# a fresh realization field by field.
add_executable(design_realize_generate_test_header generate_test_header.cpp)
target_link_libraries(design_realize_generate_test_header PRIVATE nanoservo_realize nanoservo_host_flags)
set(realize_generated_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${realize_generated_dir}/nanoservo/generated/realize_test.hpp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${realize_generated_dir}/nanoservo/generated
  COMMAND design_realize_generate_test_header ${realize_generated_dir}/nanoservo/generated/realize_test.hpp
  DEPENDS design_realize_generate_test_header
  COMMENT "Generating the realize test controller header")
add_executable(design_realize_generated_header_test generated_header_test.cpp
  ${realize_generated_dir}/nanoservo/generated/realize_test.hpp)
target_include_directories(design_realize_generated_header_test PRIVATE ${realize_generated_dir})
target_link_libraries(design_realize_generated_header_test PRIVATE nanoservo_realize GTest::gtest_main nanoservo_host_flags)
gtest_discover_tests(design_realize_generated_header_test TEST_PREFIX "design." DISCOVERY_TIMEOUT 30)
