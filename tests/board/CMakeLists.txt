# tests/board: the host end of the board link and the virtual board (ctest prefix: board.)
add_executable(board_tests serial_port_test.cpp link_stream_test.cpp telemetry_capture_test.cpp
                           capture_outputs_test.cpp virtual_board_port_test.cpp
                           virtual_stage_test.cpp link_budget_test.cpp)
target_link_libraries(board_tests PRIVATE nanoservo_board_capture nanoservo_virtual_board
                      nanoservo_host_flags GTest::gtest_main)
gtest_discover_tests(board_tests TEST_PREFIX "board.")

# The program end to end: `nanoservo virtual-board` in the background, `nanoservo board
# monitor` on its pty (virtual_board_telemetry.sh says what each checks and derives its
# tolerance). Timing-sensitive: each takes one processor of its own.
set(telemetry_driver ${CMAKE_CURRENT_SOURCE_DIR}/virtual_board_telemetry.sh)
set(signal_driver ${CMAKE_CURRENT_SOURCE_DIR}/virtual_board_signal.sh)
add_test(NAME board.virtual_board.idle_telemetry_at_real_time
         COMMAND ${telemetry_driver} $<TARGET_FILE:nanoservo> ${CMAKE_CURRENT_BINARY_DIR}/vb-real-time
                 1 2)
add_test(NAME board.virtual_board.idle_telemetry_at_speed_4
         COMMAND ${telemetry_driver} $<TARGET_FILE:nanoservo> ${CMAKE_CURRENT_BINARY_DIR}/vb-speed-4
                 4 2 --stage linear --load-g 50 --resonance-scale 1.1 --seed 7)
add_test(NAME board.virtual_board.stops_on_sigint
         COMMAND ${signal_driver} $<TARGET_FILE:nanoservo> ${CMAKE_CURRENT_BINARY_DIR}/vb-sigint
                 INT 1 "virtual board: stopped; simulated")
# At a speed no host reaches, it says so and still stops cleanly.
add_test(NAME board.virtual_board.says_when_the_host_cannot_keep_up
         COMMAND ${signal_driver} $<TARGET_FILE:nanoservo> ${CMAKE_CURRENT_BINARY_DIR}/vb-lag
                 TERM 1.5 "the host cannot keep up: [0-9]+ ms behind" --speed 1e9)
set_tests_properties(board.virtual_board.idle_telemetry_at_real_time
                     board.virtual_board.idle_telemetry_at_speed_4
                     board.virtual_board.stops_on_sigint
                     board.virtual_board.says_when_the_host_cannot_keep_up
                     PROPERTIES TIMEOUT 60 PROCESSORS 1)

# The headline end to end: a fresh virtual board (speed 4), `board load` of the paper-50hz
# design, `board run --scenario table1-50hz`, against `nanoservo sim` of the same controller,
# stage and seed; board_run_matches_sim.sh derives the tolerance.
add_test(NAME board.run.table1_50hz_matches_sim
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/board_run_matches_sim.sh $<TARGET_FILE:nanoservo>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/run-matches-sim)
set_tests_properties(board.run.table1_50hz_matches_sim PROPERTIES TIMEOUT 120 PROCESSORS 1)
# The same on a raster scan: the harmonic internal model and the rounded triangle over the link.
add_test(NAME board.run.raster_10hz_harmonic_matches_sim
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/board_run_matches_sim.sh $<TARGET_FILE:nanoservo>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/run-matches-sim-raster
                 raster-10hz-harmonic raster-10hz-harmonic)
set_tests_properties(board.run.raster_10hz_harmonic_matches_sim PROPERTIES TIMEOUT 120 PROCESSORS 1)

# Ctrl-C during `board run` stops the board before the program leaves, and writes nothing.
add_test(NAME board.run.interrupt_stops_the_board
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/board_run_interrupted.sh $<TARGET_FILE:nanoservo>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/run-interrupted)
set_tests_properties(board.run.interrupt_stops_the_board PROPERTIES TIMEOUT 60 PROCESSORS 1)

# Bad devices (board_bad_device.sh): a firmware of protocol version 2 and a silent device
# (fake_link_device.cpp on a pty), a blob designed for 10 kHz, telemetry beyond the link
# budget, the board lost mid-run.
add_executable(fake_link_device fake_link_device.cpp)
target_link_libraries(fake_link_device PRIVATE nanoservo_virtual_board nanoservo_host_flags)
foreach(case version silent rate budget lost_mid_run)
  add_test(NAME board.bad_device.${case}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/board_bad_device.sh $<TARGET_FILE:nanoservo>
                   $<TARGET_FILE:fake_link_device> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/bad-device-${case} ${case})
  set_tests_properties(board.bad_device.${case} PROPERTIES TIMEOUT 60 PROCESSORS 1)
endforeach()

# The virtual board flooded for 60 s of simulated time (link_flood.cpp, board_flood.sh).
add_executable(link_flood link_flood.cpp)
target_link_libraries(link_flood PRIVATE nanoservo_board_capture nanoservo_host_flags)
add_test(NAME board.virtual_board.flood_keeps_answering_and_its_state
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/board_flood.sh $<TARGET_FILE:nanoservo>
                 $<TARGET_FILE:link_flood> ${CMAKE_CURRENT_BINARY_DIR}/flood)
set_tests_properties(board.virtual_board.flood_keeps_answering_and_its_state
                     PROPERTIES TIMEOUT 120 PROCESSORS 2)

# `board track`, `board monitor` with its keepalive, `board stop`, and the watchdog when the
# host falls silent (board_track_monitor.sh). Real time: the watchdog is 500 ms of board time.
add_test(NAME board.track.monitor_keeps_it_tracking_and_silence_trips_the_watchdog
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/board_track_monitor.sh $<TARGET_FILE:nanoservo>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/track-monitor)
set_tests_properties(board.track.monitor_keeps_it_tracking_and_silence_trips_the_watchdog
                     PROPERTIES TIMEOUT 60 PROCESSORS 1)

# `nanoservo identify --port` on the virtual board (identify_virtual_board.sh): the firmware's
# identify mode over the pty, the fit, and the fitted a2, a1, a0, b0 against the simulated
# stage's true linear part (identify_truth_check.cpp), hysteresis off, within 0.5 %: the stage
# as shipped, a 15 % lower resonance with 60 % of the damping, and a 150 g load (20 points, one
# amplitude, speed 20: the claim needs no linearity check).
add_executable(identify_truth_check identify_truth_check.cpp)
target_link_libraries(identify_truth_check PRIVATE nanoservo_sim_setup nlohmann_json::nlohmann_json
                      nanoservo_host_flags)
set(identify_driver ${CMAKE_CURRENT_SOURCE_DIR}/identify_virtual_board.sh)
foreach(case "linear_stage;linear;0;1;1" "softer_stage;linear;0;0.85;0.6"
             "load_150g;linear;150;1;1")
  list(POP_FRONT case name)
  add_test(NAME board.identify.${name}
           COMMAND ${identify_driver} $<TARGET_FILE:nanoservo> $<TARGET_FILE:identify_truth_check>
                   ${CMAKE_CURRENT_BINARY_DIR}/identify-${name} 0.005 20 20 0 ${case})
  set_tests_properties(board.identify.${name} PROPERTIES TIMEOUT 60 PROCESSORS 1)
endforeach()
# The paper stage (hysteresis on) at the default 0.2 V about 3 V, 12 points, the linearity
# check at 0.8 V: the fit sees the electrical pole raised by the Bouc-Wen slope (section "Plant
# identification", "Hysteresis"). Eight runs gave a2 +16.9..+17.6 %, a1 +7.0..+7.3 %,
# a0 +19.7..+20.3 %, b0 -1.2..-0.7 % against the linear part (the board's noise runs in real
# time, so runs differ); the windows are +-2.5 % about the means, 3.5 times the widest spread
# (a2, 0.7 %), and b0 not raised, its mean 5 standard deviations (0.18 %) below 0. The
# linearity check must flag the 5 points below the resonance it measures at 0.8 V (+0.85 % to
# +1.4 %, threshold 0.5 %).
add_test(NAME board.identify.paper_stage_hysteresis_bias_is_flagged
         COMMAND ${identify_driver} $<TARGET_FILE:nanoservo> $<TARGET_FILE:identify_truth_check>
                 ${CMAKE_CURRENT_BINARY_DIR}/identify-paper-hysteresis 0 20 12 0.8 paper 0 1 1 5
                 a2=0.147:0.197 a1=0.047:0.097 a0=0.174:0.224 b0=-0.035:0)
set_tests_properties(board.identify.paper_stage_hysteresis_bias_is_flagged
                     PROPERTIES TIMEOUT 60 PROCESSORS 1)
# identify -> design -> load -> track on the 150 g stage, the shipped design's run beside it
# (identify_then_track.sh).
add_test(NAME board.identify.then_design_and_track_table1_50hz
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/identify_then_track.sh $<TARGET_FILE:nanoservo>
                 ${PROJECT_SOURCE_DIR}/tools/designs ${CMAKE_CURRENT_BINARY_DIR}/identify-track 20)
set_tests_properties(board.identify.then_design_and_track_table1_50hz
                     PROPERTIES TIMEOUT 120 PROCESSORS 1)
# An excitation beyond the drive or the travel: refused before anything moves, exit 2, nothing
# written (identify_refused.sh).
add_test(NAME board.identify.excitation_beyond_drive_or_travel_is_refused
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/identify_refused.sh $<TARGET_FILE:nanoservo>
                 ${CMAKE_CURRENT_BINARY_DIR}/identify-refused)
set_tests_properties(board.identify.excitation_beyond_drive_or_travel_is_refused
                     PROPERTIES TIMEOUT 60 PROCESSORS 1)
