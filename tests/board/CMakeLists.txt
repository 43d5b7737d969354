# tests/board: the host end of the board link and the virtual board (ctest prefix: board.)
add_executable(board_tests serial_port_test.cpp link_stream_test.cpp telemetry_capture_test.cpp
                           capture_outputs_test.cpp virtual_board_port_test.cpp)
target_link_libraries(board_tests PRIVATE nanoservo_board_capture nanoservo_virtual_board
                      nanoservo_host_flags GTest::gtest_main)
gtest_discover_tests(board_tests TEST_PREFIX "board.")
