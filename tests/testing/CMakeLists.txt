# Shared test fixtures: what tests, benchmarks and target images include (nanoservo/testing/).
# Header-only; the firmware-clean ones build for the MCU images too.
add_library(nanoservo_testing INTERFACE)
target_include_directories(nanoservo_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
