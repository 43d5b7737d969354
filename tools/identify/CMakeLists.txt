# tools/identify: plant identification from a measured frequency response (tools/design/
# README.md, "Plant identification"). fit: frf.csv, the model fit and its output files.
add_library(nanoservo_identify_fit STATIC
  fit/src/frf_csv.cpp
  fit/src/plant_model.cpp
  fit/src/measured_response.cpp
  fit/src/linearized_fit.cpp
  fit/src/output_error_fit.cpp
  fit/src/additive_weight.cpp
  fit/src/plant_fit.cpp)
target_include_directories(nanoservo_identify_fit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/fit/include)
target_link_libraries(nanoservo_identify_fit PUBLIC nanoservo_design_headers
                      PRIVATE nanoservo_config nanoservo_host_flags)

# board: `nanoservo identify --port`, the measurement on a board over its link
# (firmware/identify/README.md), handed to the fit as frf.csv rows.
add_library(nanoservo_identify_board STATIC board/src/board_identification.cpp
                                            board/src/cli/identify_on_board.cpp)
target_include_directories(nanoservo_identify_board PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/board/include
                                                           ${CMAKE_CURRENT_SOURCE_DIR}/board/src/cli)
target_link_libraries(nanoservo_identify_board PRIVATE nanoservo_host_flags)
