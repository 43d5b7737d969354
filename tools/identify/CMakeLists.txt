# tools/identify: plant identification from a measured frequency response (tools/design/
# README.md, "Plant identification"). fit: frf.csv, the model fit and its output files.
add_library(nanoservo_identify_fit STATIC fit/src/frf_csv.cpp)
target_include_directories(nanoservo_identify_fit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/fit/include)
target_link_libraries(nanoservo_identify_fit PRIVATE nanoservo_host_flags)
