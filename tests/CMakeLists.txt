# Test suite. Each area has its own folder and CMakeLists.txt.
include(GoogleTest)

# Firmware code must stay formatted: fails on any file clang-format would change.
find_program(CLANG_FORMAT_EXECUTABLE NAMES clang-format clang-format-14 REQUIRED)
add_test(NAME format.firmware_and_hal
  COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${CLANG_FORMAT_EXECUTABLE}
          -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/format/check_format.cmake)
# Host, simulator and board functions stay short enough to change safely: fails listing every
# definition longer than 80 lines (file:line: name is N lines) that tests/format/long_functions.txt
# does not list with at least that length.
add_test(NAME format.function_length
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
          -DKNOWN=${CMAKE_CURRENT_SOURCE_DIR}/format/long_functions.txt
          -P ${CMAKE_CURRENT_SOURCE_DIR}/format/check_function_length.cmake)
add_subdirectory(design-lti)
add_subdirectory(design-hinf)
add_subdirectory(design-realize)
add_subdirectory(design-model)
add_subdirectory(identify)
add_subdirectory(firmware-kernels)
add_subdirectory(firmware-runtime)
add_subdirectory(sim)
add_subdirectory(hal)
add_subdirectory(store)
add_subdirectory(target)
add_subdirectory(cli)
add_subdirectory(board)
add_subdirectory(layout)
