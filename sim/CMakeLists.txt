# sim: the simulated piezo stage (header-only stepping core, also built for the MCU for
# processor-in-the-loop runs), the host HAL backend, the scenario runner and `nanoservo sim`.
add_library(nanoservo_sim_core INTERFACE)
target_include_directories(nanoservo_sim_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(nanoservo_sim_core INTERFACE nanoservo_hal nanoservo_firmware)

# The closed loop itself, ServoApp<SimBoard, Format> stepped with the simulated stage: one
# header-only core for `nanoservo sim`, the processor-in-the-loop host and the MPS2 PIL image
# (firmware-clean, so it builds for the MCU too).
add_library(nanoservo_closed_loop INTERFACE)
target_include_directories(nanoservo_closed_loop INTERFACE
                           ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop/include)
target_link_libraries(nanoservo_closed_loop INTERFACE nanoservo_sim_core nanoservo_firmware)

if(NOT CMAKE_CROSSCOMPILING)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  find_package(tomlplusplus REQUIRED)
  # Host set-up: matrix exponentials, presets, calibration, measurements.
  add_library(nanoservo_sim_setup STATIC src/plant_setup.cpp src/loop_width.cpp)
  target_link_libraries(nanoservo_sim_setup PUBLIC nanoservo_sim_core Eigen3::Eigen
                        PRIVATE nanoservo_host_flags)

  # The scenario files are compiled in, so `nanoservo sim --scenario NAME` runs anywhere.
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
    ${builtin_scenarios_cpp})
  target_include_directories(nanoservo_sim_runner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/runner)
  target_link_libraries(nanoservo_sim_runner PUBLIC nanoservo_sim_setup nanoservo_closed_loop
                        PRIVATE nanoservo_config nanoservo_host_flags)
endif()

if(NOT CMAKE_CROSSCOMPILING)
  find_package(nlohmann_json 3.10 REQUIRED)
  target_sources(nanoservo_sim_runner PRIVATE src/runner/outputs.cpp src/runner/report.cpp
                 src/runner/report_linear_loop.cpp src/runner/report_sweeps.cpp
                 src/runner/report_loop_shape.cpp src/runner/report_depth_sweep.cpp)
  # The report's linear robustness column: realize's δ-form sections and loop, model's ZOH.
  target_link_libraries(nanoservo_sim_runner PUBLIC nlohmann_json::nlohmann_json nanoservo_plot
                        PRIVATE nanoservo_design)
  # The report's "Q31 against float32": issue 5's 10 % (or 1 nm) rule on every pair of runs.
  target_sources(nanoservo_sim_runner PRIVATE src/runner/report_format_rule.cpp)

  # `nanoservo sim`
  add_library(nanoservo_sim_command STATIC src/cli/sim_command.cpp)
  target_link_libraries(nanoservo_sim_command PUBLIC nanoservo_sim_runner nanoservo_cli_support
                        PRIVATE nanoservo_host_flags)
  nanoservo_register_subcommand(nanoservo_sim_command NANOSERVO_HAVE_SIM)
endif()
