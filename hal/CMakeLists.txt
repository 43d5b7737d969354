# The register-level drivers (hal/include/nanoservo/hal): templates over a register bus that
# implement the board the application needs (firmware/app, board.hpp). The MCU images that put
# them together live in hal/boards.
add_library(nanoservo_hal INTERFACE)
target_include_directories(nanoservo_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(nanoservo_hal INTERFACE nanoservo_firmware_flags)
