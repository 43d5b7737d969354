# The components of nanoservo, from the bottom of the dependency order up (README.md,
# "Components", draws the same order). A component may include from the components it depends
# on and from everything below them, never from above; tests/layout checks every #include of the
# tree against this table, and the TARGET components are linked to their dependencies here, so
# the link graph is this table.
include(Components)

# ---- firmware: runs on the MCU and, unchanged, in the simulation ----------------------------
nanoservo_component(base TARGET PATHS firmware/base)
nanoservo_component(numeric TARGET PATHS firmware/numeric DEPENDS base)
nanoservo_component(control TARGET PATHS firmware/control DEPENDS numeric)
nanoservo_component(reference TARGET PATHS firmware/reference DEPENDS control)
nanoservo_component(supervisor TARGET PATHS firmware/supervisor DEPENDS control)
nanoservo_component(telemetry TARGET PATHS firmware/telemetry DEPENDS control)
nanoservo_component(blob TARGET PATHS firmware/blob DEPENDS control)
# The persistent record store (two flash slots); the record it keeps is opaque to it.
nanoservo_component(store TARGET PATHS firmware/store DEPENDS base)
# app owns the board interface it needs (app/board.hpp); hal and sim implement it.
nanoservo_component(app TARGET PATHS firmware/app DEPENDS reference supervisor telemetry blob)
# link: the framed command protocol by which a host operates a board (firmware/link/README.md).
nanoservo_component(link TARGET PATHS firmware/link DEPENDS app store)
nanoservo_component(generated TARGET PATHS firmware/generated DEPENDS control)
nanoservo_component(firmware TARGET DEPENDS app link generated store)

# ---- boards: drivers, and the physical and simulated stage -----------------------------------
nanoservo_component(hal TARGET PATHS hal/include DEPENDS app store)
nanoservo_component(stage TARGET PATHS sim/stage)
nanoservo_component(sim_core TARGET PATHS sim/include DEPENDS app hal stage)
# The closed loop on the simulated stage, shared by `nanoservo sim`, the PIL host and the PIL
# image.
nanoservo_component(closed_loop TARGET PATHS sim/closed_loop DEPENDS sim_core)

# ---- host libraries --------------------------------------------------------------------------
nanoservo_component(config TARGET PATHS tools/config)
nanoservo_component(plot TARGET PATHS tools/plot)
nanoservo_component(cli_support TARGET PATHS tools/cli/cli_support.hpp tools/cli/cli_support.cpp
                    tools/cli/subcommands.hpp)
nanoservo_component(sim_setup TARGET
                    PATHS sim/src/plant_setup.cpp sim/src/loop_width.cpp
                          sim/include/nanoservo/sim/plant_setup.hpp
                          sim/include/nanoservo/sim/loop_width.hpp
                    DEPENDS sim_core)
nanoservo_component(lti TARGET
                    PATHS tools/design/lti tools/design/include/nanoservo/design/lti
                          tools/design/include/nanoservo/design/state_space.hpp)
nanoservo_component(hinf TARGET PATHS tools/design/hinf tools/design/include/nanoservo/design/hinf
                    DEPENDS lti stage)
nanoservo_component(realize TARGET
                    PATHS tools/design/realize tools/design/include/nanoservo/design/realize
                    DEPENDS lti blob)
nanoservo_component(design TARGET PATHS tools/design/model tools/design/include/nanoservo/design/model
                    DEPENDS hinf realize config plot)
nanoservo_component(design_cli TARGET PATHS tools/design/model/src/design_command.cpp
                    DEPENDS design cli_support)
# Plant identification on the host: frf.csv, the model fit, fit.json and identified.toml.
nanoservo_component(identify_fit TARGET PATHS tools/identify/fit DEPENDS design)
nanoservo_component(identify_command TARGET PATHS tools/identify/cli DEPENDS identify_fit cli_support)
nanoservo_component(sim_runner TARGET PATHS sim/src/runner
                    DEPENDS sim_setup closed_loop firmware config)
nanoservo_component(sim_report TARGET PATHS sim/src/report DEPENDS sim_runner design plot)
nanoservo_component(sim_command TARGET PATHS sim/src/cli DEPENDS sim_report cli_support)
# `nanoservo virtual-board`: ServoApp on the simulated stage in real time behind a pty.
nanoservo_component(virtual_board TARGET PATHS sim/src/virtual_board DEPENDS sim_runner)
nanoservo_component(virtual_board_command TARGET PATHS sim/src/cli/virtual_board_command.cpp
                    DEPENDS virtual_board cli_support)
# The host end of a board's serial link: the port, the telemetry capture, `nanoservo board`.
nanoservo_component(board_port TARGET PATHS tools/board/include/nanoservo/board/serial_port.hpp
                    tools/board/src/serial_port.cpp)
nanoservo_component(board_capture TARGET PATHS tools/board/include tools/board/src
                    DEPENDS board_port sim_report)
nanoservo_component(board_command TARGET PATHS tools/board/src/cli DEPENDS board_capture cli_support)

# ---- test fixtures, images, benchmarks, the program and the tests ----------------------------
# The shared test fixtures: firmware-clean headers that the target images use too, and on the
# host the sim runner's fixture controller.
nanoservo_component(testing TARGET PATHS tests/testing DEPENDS firmware sim_runner)
nanoservo_component(boards PATHS hal/boards DEPENDS hal closed_loop testing)
nanoservo_component(bench_target TARGET PATHS tools/bench/target DEPENDS cli_support testing)
nanoservo_component(benchmarks PATHS tools/bench/firmware tools/bench/sim tools/bench/design
                    DEPENDS testing sim_runner design identify_fit)
nanoservo_component(cli PATHS tools/cli DEPENDS sim_command design_cli bench_target
                    virtual_board_command board_command identify_command)
nanoservo_component(tests PATHS tests DEPENDS cli benchmarks sim_report)

nanoservo_write_components()
