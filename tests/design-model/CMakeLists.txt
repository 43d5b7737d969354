# tests/design-model: design file, internal model, antiwindup, loop analysis, `nanoservo design`,
# and the gnuplot helper. ctest prefix: design.
add_executable(design_plot_test plot_test.cpp)
target_link_libraries(design_plot_test PRIVATE nanoservo_plot GTest::gtest_main nanoservo_host_flags)
target_compile_definitions(design_plot_test PRIVATE
  NANOSERVO_PLOT_SCRATCH_DIR="${CMAKE_CURRENT_BINARY_DIR}/plot-scratch")
gtest_discover_tests(design_plot_test TEST_PREFIX "design.")

add_executable(design_model_test design_spec_test.cpp antiwindup_test.cpp antiwindup_search_test.cpp
  pipeline_test.cpp
  design_grid_test.cpp pinned_design_figures_test.cpp harmonic_design_test.cpp)
target_link_libraries(design_model_test PRIVATE nanoservo_design nanoservo_stage GTest::gtest_main
                      nanoservo_host_flags)
# The pinned figures of the shared fixtures (nanoservo/testing/pinned_figures.hpp), without the
# firmware's warning flags that linking nanoservo_testing would bring.
target_include_directories(design_model_test PRIVATE
  $<TARGET_PROPERTY:nanoservo_testing,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_definitions(design_model_test PRIVATE
  NANOSERVO_DESIGNS_DIR="${PROJECT_SOURCE_DIR}/tools/designs")
gtest_discover_tests(design_model_test TEST_PREFIX "design.")

# The checked-in generated headers must be exactly what the tool writes today, for every design
# file: a new one gets its test, and a row in the table of all of them, by being there.
# Design file tools/designs/<name>.toml -> header <name with '-' as '_'>.hpp.
file(GLOB design_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/designs/*.toml)
foreach(design_file IN LISTS design_files)
  get_filename_component(design ${design_file} NAME_WE)
  string(REPLACE "-" "_" symbol ${design})
  add_test(NAME design.generated.${symbol}_header_is_current
    COMMAND ${CMAKE_COMMAND} -DNANOSERVO=$<TARGET_FILE:nanoservo>
            -DDESIGN=${PROJECT_SOURCE_DIR}/tools/designs/${design}.toml
            -DCHECKED_IN=${PROJECT_SOURCE_DIR}/firmware/generated/nanoservo/generated/${symbol}.hpp
            -DWORK=${CMAKE_CURRENT_BINARY_DIR}/regenerated-${design}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/regenerate_and_diff.cmake)
endforeach()
add_test(NAME design.generated.all_controllers_header_is_current
  COMMAND ${CMAKE_COMMAND} -DNANOSERVO=$<TARGET_FILE:nanoservo>
          -DDESIGNS=${PROJECT_SOURCE_DIR}/tools/designs
          -DCHECKED_IN=${PROJECT_SOURCE_DIR}/firmware/generated/nanoservo/generated/all_controllers.hpp
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/regenerated-all-controllers
          -P ${CMAKE_CURRENT_SOURCE_DIR}/regenerate_and_diff.cmake)

# A design file's [adaptive] table reaches design.json, the header and the blob.
add_test(NAME design.generated.adaptive_table_reaches_the_blob
  COMMAND ${CMAKE_COMMAND} -DNANOSERVO=$<TARGET_FILE:nanoservo>
          -DDESIGN=${PROJECT_SOURCE_DIR}/tools/designs/paper-50hz.toml
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/adaptive-table
          -P ${CMAKE_CURRENT_SOURCE_DIR}/adaptive_table_reaches_the_blob.cmake)

# `nanoservo design` on bad input: one message, exit 2, nothing written.
add_test(NAME design.cli.bad_file_writes_nothing
  COMMAND ${CMAKE_COMMAND} -DNANOSERVO=$<TARGET_FILE:nanoservo>
          -DGOOD=${PROJECT_SOURCE_DIR}/tools/designs/paper-50hz.toml
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli-bad
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_input.cmake)
