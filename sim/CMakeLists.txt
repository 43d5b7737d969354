# sim: the physical stage model, the simulated piezo stage (header-only stepping core, also
# built for the MCU for processor-in-the-loop runs), the host set-up, the scenario runner, the
# report writers and `nanoservo sim`. Their order: cmake/ComponentOrder.cmake.

# The physical stage model (stack, bridge, platform, load -> plant coefficients): what the
# design tool and the simulator both build on, with no simulator code in it.
add_library(nanoservo_stage INTERFACE)
target_include_directories(nanoservo_stage INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/stage/include)

# The stepping core: stage, hysteresis, DAC, encoder and the SimBoard backend of the board
# interface. Firmware-clean, so it carries the firmware's flags.
add_library(nanoservo_sim_core INTERFACE)
target_include_directories(nanoservo_sim_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(nanoservo_sim_core INTERFACE nanoservo_firmware_flags)

# The closed loop itself, ServoApp<SimBoard, Format> stepped with the simulated stage: one
# header-only core for `nanoservo sim`, the processor-in-the-loop host and the MPS2 PIL image
# (firmware-clean, so it builds for the MCU too).
add_library(nanoservo_closed_loop INTERFACE)
target_include_directories(nanoservo_closed_loop INTERFACE
                           ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop/include)

if(CMAKE_CROSSCOMPILING)
  return()
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

# Host set-up: matrix exponentials, presets, calibration, measurements.
add_library(nanoservo_sim_setup STATIC src/plant_setup.cpp src/loop_width.cpp)
target_link_libraries(nanoservo_sim_setup PUBLIC Eigen3::Eigen PRIVATE nanoservo_host_flags)

# The scenario runner. The scenario files are compiled in, so `nanoservo sim --scenario NAME`
# runs anywhere.
file(GLOB scenario_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.toml)
set(builtin_scenarios_cpp ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenarios.cpp)
add_custom_command(OUTPUT ${builtin_scenarios_cpp}
  COMMAND ${CMAKE_COMMAND} -DSCENARIO_DIR=${CMAKE_CURRENT_SOURCE_DIR}/scenarios
          -DOUTPUT=${builtin_scenarios_cpp} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake_embed_scenarios.cmake
  DEPENDS ${scenario_files} ${CMAKE_CURRENT_SOURCE_DIR}/cmake_embed_scenarios.cmake
  COMMENT "Embedding sim/scenarios/*.toml")
add_library(nanoservo_sim_runner STATIC
  src/runner/scenario.cpp
  src/runner/run.cpp
  src/runner/scenario_loop.cpp
  src/runner/controller_source.cpp
  src/runner/triangle_drive.cpp
  ${builtin_scenarios_cpp})
target_include_directories(nanoservo_sim_runner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/runner)
target_link_libraries(nanoservo_sim_runner PRIVATE nanoservo_host_flags)

# The report writers: a run's metrics.json, trace.csv and plots, and `sim --all`'s report.md
# with its sweeps and the linear robustness column (which uses the design library's loop).
add_library(nanoservo_sim_report STATIC
  src/report/outputs.cpp
  src/report/adaptation_plot.cpp
  src/report/report_adaptive.cpp
  src/report/report.cpp
  src/report/report_linear_loop.cpp
  src/report/report_sweeps.cpp
  src/report/report_loop_shape.cpp
  src/report/report_depth_sweep.cpp
  src/report/report_optimized_aw.cpp
  src/report/report_format_rule.cpp
  src/report/report_paper_tables.cpp
  src/report/report_harmonic.cpp
  src/report/report_raster.cpp)
target_include_directories(nanoservo_sim_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/report)
target_link_libraries(nanoservo_sim_report PUBLIC nlohmann_json::nlohmann_json
                      PRIVATE nanoservo_host_flags)

# `nanoservo sim`
add_library(nanoservo_sim_command STATIC src/cli/sim_command.cpp)
target_link_libraries(nanoservo_sim_command PRIVATE nanoservo_host_flags)
nanoservo_register_subcommand(nanoservo_sim_command NANOSERVO_HAVE_SIM)

# `nanoservo virtual-board`: the firmware on the simulated stage in real time behind a pty.
add_library(nanoservo_virtual_board STATIC src/virtual_board/pty_port.cpp
                                           src/virtual_board/wall_pacer.cpp
                                           src/virtual_board/virtual_stage.cpp
                                           src/virtual_board/virtual_board.cpp)
target_include_directories(nanoservo_virtual_board PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/virtual_board)
target_link_libraries(nanoservo_virtual_board PRIVATE nanoservo_host_flags)
add_library(nanoservo_virtual_board_command STATIC src/cli/virtual_board_command.cpp)
target_link_libraries(nanoservo_virtual_board_command PRIVATE nanoservo_host_flags)
nanoservo_register_subcommand(nanoservo_virtual_board_command NANOSERVO_HAVE_VIRTUAL_BOARD)
