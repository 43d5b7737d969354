# tools/identify: plant identification from a measured frequency response (tools/design/
# README.md, "Plant identification"). fit: frf.csv, the model fit and its output files.
add_library(nanoservo_identify_fit STATIC
  fit/src/frf_csv.cpp
  fit/src/plant_model.cpp
  fit/src/measured_response.cpp
  fit/src/linearized_fit.cpp
  fit/src/output_error_fit.cpp
  fit/src/additive_weight.cpp
  fit/src/plant_fit.cpp
  fit/src/design_template.cpp
  fit/src/fit_json.cpp
  fit/src/fit_outputs.cpp)
target_include_directories(nanoservo_identify_fit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/fit/include)
target_link_libraries(nanoservo_identify_fit PUBLIC nanoservo_design_headers nlohmann_json::nlohmann_json
                      PRIVATE nanoservo_config nanoservo_host_flags)

# `nanoservo identify`, with the default template design file built in.
set(default_template_cpp ${CMAKE_CURRENT_BINARY_DIR}/default_template.cpp)
set(default_template ${PROJECT_SOURCE_DIR}/tools/designs/paper-50hz.toml)
add_custom_command(OUTPUT ${default_template_cpp}
  COMMAND ${CMAKE_COMMAND} -DTEMPLATE=${default_template} -DOUTPUT=${default_template_cpp}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake_embed_template.cmake
  DEPENDS ${default_template} ${CMAKE_CURRENT_SOURCE_DIR}/cmake_embed_template.cmake)
add_library(nanoservo_identify_command STATIC cli/identify_command.cpp ${default_template_cpp})
target_include_directories(nanoservo_identify_command PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(nanoservo_identify_command PRIVATE nanoservo_identify_fit
                      nanoservo_cli_support nanoservo_plot nanoservo_host_flags)
nanoservo_register_subcommand(nanoservo_identify_command NANOSERVO_HAVE_IDENTIFY)
