# Input-file helpers shared by the host tools that read TOML (design files, sim scenarios).
add_library(nanoservo_config INTERFACE)
target_include_directories(nanoservo_config INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(nanoservo_config INTERFACE tomlplusplus::tomlplusplus)
