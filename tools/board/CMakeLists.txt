# tools/board: the host end of a board's serial link (tools/board/README.md). The serial port
# layer, the telemetry capture with sim's files, and `nanoservo board`. Their order:
# cmake/ComponentOrder.cmake.
add_library(nanoservo_board_port STATIC src/serial_port.cpp)
target_include_directories(nanoservo_board_port PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(nanoservo_board_port PRIVATE nanoservo_host_flags)

add_library(nanoservo_board_capture STATIC src/link_stream.cpp src/telemetry_capture.cpp
                                           src/capture_outputs.cpp src/capture_trace.cpp
                                           src/link_budget.cpp src/board_session.cpp)
target_include_directories(nanoservo_board_capture PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(nanoservo_board_capture PUBLIC nlohmann_json::nlohmann_json
                      PRIVATE nanoservo_host_flags)

# `nanoservo board`
add_library(nanoservo_board_command STATIC src/cli/board_command.cpp src/cli/board_monitor.cpp
                                           src/cli/board_link.cpp src/cli/board_state_commands.cpp
                                           src/cli/board_upload.cpp src/cli/board_load.cpp
                                           src/cli/board_plan.cpp src/cli/board_track.cpp
                                           src/cli/board_capture_files.cpp src/cli/board_run.cpp)
target_link_libraries(nanoservo_board_command PRIVATE nanoservo_host_flags)
# Its session helpers (board_link.hpp: with_board, InterruptCatcher) serve `identify --port`.
target_include_directories(nanoservo_board_command PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/cli)
nanoservo_register_subcommand(nanoservo_board_command NANOSERVO_HAVE_BOARD)
