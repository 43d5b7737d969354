# Bad input to every `nanoservo` subcommand: one clear error naming the offending item,
# non-zero exit, no output written (tools/design/README.md, "Acceptance bounds").
set(expect ${CMAKE_CURRENT_SOURCE_DIR}/expect_bad_input.sh)
set(fixtures ${CMAKE_CURRENT_SOURCE_DIR}/fixtures)
set(out ${CMAKE_CURRENT_BINARY_DIR}/bad-input-out)

function(nanoservo_bad_input_test name expected)
  add_test(NAME cli.bad_input.${name}
    COMMAND ${expect} $<TARGET_FILE:nanoservo> "${expected}" ${out}/${name}/out -- ${ARGN})
endfunction()

# The outputs directory placeholder ${out}/<name>/out is where a run would write (below a
# parent of the test's own, which must not exist afterwards); ARGN may refer to it through the
# literal string OUT, substituted here.
macro(nanoservo_bad_input name expected)
  set(arguments ${ARGN})
  list(TRANSFORM arguments REPLACE "^OUT$" ${out}/${name}/out)
  nanoservo_bad_input_test(${name} "${expected}" ${arguments})
endmacro()

nanoservo_bad_input(unknown_subcommand "frobnicate" frobnicate)
nanoservo_bad_input(unknown_top_flag "--frobnicate" --frobnicate)

# Parse errors (CLI11's own codes 105-109) leave with the bad-input code 2, like every other
# rejected input.
function(nanoservo_bad_input_status_test name expected)
  set(arguments ${ARGN})
  list(TRANSFORM arguments REPLACE "^OUT$" ${out}/${name}/out)
  add_test(NAME cli.bad_input.${name}
    COMMAND ${CMAKE_COMMAND} -E env EXPECT_STATUS=2
            ${expect} $<TARGET_FILE:nanoservo> "${expected}" ${out}/${name}/out -- ${arguments})
endfunction()
nanoservo_bad_input_status_test(unknown_flag_exits_2 "--frobnicate" --frobnicate)

if(TARGET nanoservo_design_cli)
  nanoservo_bad_input_status_test(design_missing_out_exits_2 "--out"
    design ${PROJECT_SOURCE_DIR}/tools/designs/paper-50hz.toml)
  nanoservo_bad_input(design_unknown_flag "--frobnicate"
    design ${PROJECT_SOURCE_DIR}/tools/designs/paper-50hz.toml --frobnicate --out OUT)
  nanoservo_bad_input(design_missing_file "no-such-design.toml"
    design ${fixtures}/no-such-design.toml --out OUT)
  # A directory opens as an empty stream: it must not read as a file with no tables.
  nanoservo_bad_input(design_directory "is a directory" design ${fixtures} --out OUT)
  nanoservo_bad_input(design_malformed_toml "malformed.toml" design ${fixtures}/malformed.toml --out OUT)
  nanoservo_bad_input(design_negative_rate "rate_hz" design ${fixtures}/negative-rate.toml --out OUT)
  nanoservo_bad_input(design_sigma_order "sigma" design ${fixtures}/sigma-order.toml --out OUT)
  nanoservo_bad_input(design_adaptive_rate "forgetting_rate" design ${fixtures}/adaptive-rate.toml --out OUT)
  # An --out below a file is refused up front, before the design's progress lines.
  nanoservo_bad_input(design_out_below_a_file "malformed.toml is not a directory"
    design ${PROJECT_SOURCE_DIR}/tools/designs/paper-50hz.toml --out ${fixtures}/malformed.toml/sub)
endif()

if(TARGET nanoservo_sim_command)
  nanoservo_bad_input(sim_unknown_flag "--frobnicate" sim --scenario table1-50hz --frobnicate --out OUT)
  nanoservo_bad_input(sim_unknown_scenario "no-such-scenario" sim --scenario no-such-scenario --out OUT)
  nanoservo_bad_input(sim_bad_aw "--aw" sim --scenario table1-50hz --aw sometimes --out OUT)
  nanoservo_bad_input(sim_negative_duration "duration_s"
    sim --scenario ${fixtures}/negative-duration-scenario.toml --out OUT)
  nanoservo_bad_input(sim_missing_controller "no-such-controller"
    sim --scenario table1-50hz --controller ${fixtures}/no-such-controller --out OUT)
  # A directory read as an empty file ("name: missing"), a controller.bin directory as an
  # internal error (exit 3).
  nanoservo_bad_input(sim_scenario_directory "is a directory, not a scenario file"
    sim --scenario ${fixtures} --out OUT)
  nanoservo_bad_input_status_test(sim_controller_bin_directory
    "controller.bin is a directory, not a controller blob"
    sim --scenario table1-50hz --controller ${fixtures}/controller-bin-directory --out OUT)
  # A case label names files: '../escape' wrote escape-trace.csv beside --out and exited 0.
  nanoservo_bad_input(sim_case_label_escape "[case] label: '../escape'"
    sim --scenario ${fixtures}/case-label-escape.toml --no-plots --out OUT)
  # The 20 kHz controller at 10 kHz ran and diverged without a word about the rate.
  nanoservo_bad_input(sim_controller_other_rate "was designed for 20000 Hz"
    sim --scenario ${fixtures}/other-sample-rate.toml --out OUT)
  # The ramp/window check ran only inside a [reference] table.
  nanoservo_bad_input(sim_window_inside_ramp "[reference] ramp_s"
    sim --scenario ${fixtures}/window-inside-ramp.toml --out OUT)
  # --all picks its own modes, formats and stages: these were silently ignored.
  nanoservo_bad_input_status_test(sim_all_excludes_aw "--all excludes --aw"
    sim --all --aw none --out OUT)
  nanoservo_bad_input_status_test(sim_all_excludes_case "--all excludes --case"
    sim --all --case 0g --out OUT)
  nanoservo_bad_input(sim_list_takes_no_other_option "--list takes no other option (got --out)"
    sim --list --out OUT)

  # --list: one column of names as wide as the longest (it was 20 characters, and the longer
  # names pushed their titles out of line).
  nanoservo_add_checked_test(cli.sim_list_is_aligned EXIT_CODE 0
    PASS_REGEX "fig14-parameters-robust-design  Fig\\. 14.*\ntable2-saturation               Table II"
    COMMAND nanoservo sim --list)
endif()

if(TARGET nanoservo_design_cli)
  # --help said "--no-plots{false}" (CLI11's spelling of a negated flag).
  nanoservo_add_checked_test(cli.design_help_says_no_plots EXIT_CODE 0
    PASS_REGEX "\n  --no-plots +skip the gnuplot figures" FAIL_REGEX "\\{false\\}"
    COMMAND nanoservo design --help)
endif()

# The board link's programs: a bad option is refused before any port is opened (a check that
# let one through would leave the board running: the timeout ends it).
if(TARGET nanoservo_virtual_board_command AND TARGET nanoservo_board_command)
  nanoservo_bad_input(virtual_board_zero_speed "--speed 0: must be a positive number"
    virtual-board --speed 0)
  nanoservo_bad_input(virtual_board_unknown_stage "--stage: wobbly not in" virtual-board --stage wobbly)
  nanoservo_bad_input(virtual_board_negative_load "--load-g -3" virtual-board --load-g -3)
  nanoservo_bad_input(virtual_board_unknown_scenario "unknown scenario 'no-such-scenario'"
    virtual-board --scenario no-such-scenario)
  nanoservo_bad_input(virtual_board_link_file_nowhere "--link-file /no-such-dir/link: cannot write in"
    virtual-board --link-file /no-such-dir/link)
  nanoservo_bad_input(board_missing_port "no such port: /dev/no-such-port"
    board --port /dev/no-such-port monitor --seconds 1 --out OUT)
  nanoservo_bad_input(board_not_a_tty "not a tty: /dev/null"
    board --port /dev/null monitor --seconds 1 --out OUT)
  nanoservo_bad_input(board_zero_seconds "--seconds 0: must be a positive number"
    board --port /dev/null monitor --seconds 0 --out OUT)
  nanoservo_bad_input(board_bad_baud "--baud 12345: not a rate this host offers"
    board --port /dev/null --baud 12345 monitor --seconds 1 --out OUT)
  nanoservo_bad_input(board_info_missing_port "no such port: /dev/no-such-port"
    board --port /dev/no-such-port info)
  nanoservo_bad_input(board_load_missing_blob "no-such-dir: no such controller blob"
    board --port /dev/null load ${fixtures}/no-such-dir)
  nanoservo_bad_input(board_load_corrupt_blob "corrupt-controller/controller.bin"
    board --port /dev/null load ${fixtures}/corrupt-controller)
  nanoservo_bad_input(board_run_unknown_scenario "unknown scenario 'no-such-scenario'"
    board --port /dev/null run --scenario no-such-scenario --out OUT)
  nanoservo_bad_input(board_track_off_stroke "the reference leaves the stroke [0, 100] um"
    board --port /dev/null track --offset 80 --amplitude 50)
  # --aw adaptive passes the option check (the port is the first thing refused); others do not.
  nanoservo_bad_input(board_track_aw_adaptive_reaches_the_port "no such port: /dev/no-such-port"
    board --port /dev/no-such-port track --aw adaptive)
  nanoservo_bad_input(board_run_aw_adaptive_reaches_the_port "no such port: /dev/no-such-port"
    board --port /dev/no-such-port run --scenario table1-50hz --aw adaptive --out OUT)
  nanoservo_bad_input(board_track_unknown_aw "--aw: bogus not in" board --port /dev/null track --aw bogus)
  set_tests_properties(cli.bad_input.virtual_board_zero_speed cli.bad_input.virtual_board_unknown_stage
                       cli.bad_input.virtual_board_negative_load
                       cli.bad_input.virtual_board_unknown_scenario
                       cli.bad_input.virtual_board_link_file_nowhere PROPERTIES TIMEOUT 20)
endif()

if(TARGET nanoservo_identify_command)
  # frf.csv files the reader refuses (the row's file line and column are named), and fits that
  # are refused: the sign-reversed stage fits with b0 < 0 (tools/design/README.md, "Plant
  # identification").
  set(frf ${fixtures}/identify-paper-12.csv)
  nanoservo_bad_input(identify_nan "identify-nan.csv:9: g_re: nan is not finite"
    identify --frf ${fixtures}/identify-nan.csv --out OUT)
  nanoservo_bad_input(identify_non_monotonic
    "identify-non-monotonic.csv:12: frequency_hz 406.50406504065046 is not above the previous row's 671.27344521224097"
    identify --frf ${fixtures}/identify-non-monotonic.csv --out OUT)
  nanoservo_bad_input(identify_duplicate
    "identify-duplicate.csv:13: frequency_hz 671.27344521224097 is not above the previous row's 671.27344521224097 (duplicate"
    identify --frf ${fixtures}/identify-duplicate.csv --out OUT)
  nanoservo_bad_input(identify_fewer_points_than_parameters
    "identify-three-points.csv: 3 frequency points, fewer than the model's 4 parameters"
    identify --frf ${fixtures}/identify-three-points.csv --out OUT)
  nanoservo_bad_input(identify_negative_gain "the fitted b0 = -512999 is not positive"
    identify --frf ${fixtures}/identify-negative-gain.csv --no-plots --out OUT)
  nanoservo_bad_input(identify_missing_frf "--frf FILE is required" identify --out OUT)
  nanoservo_bad_input(identify_frf_and_port "--frf and --port: give one of them"
    identify --frf ${frf} --port /dev/null --out OUT)
  nanoservo_bad_input(identify_port_too_few_points "--points 1: must be 2 to 64"
    identify --port /dev/null --points 1 --out OUT)
  nanoservo_bad_input(identify_port_second_amplitude
    "--amplitude2: must be 0 (none) or differ from --amplitude"
    identify --port /dev/null --amplitude 0.2 --amplitude2 0.2 --out OUT)
  nanoservo_bad_input(identify_missing_file "no-such.csv: cannot open"
    identify --frf ${fixtures}/no-such.csv --out OUT)
  nanoservo_bad_input(identify_excess_above_order "--excess 4: must be 1 to the order (3)"
    identify --frf ${frf} --excess 4 --out OUT)
  nanoservo_bad_input(identify_bad_template "--template: ${fixtures}/malformed.toml"
    identify --frf ${frf} --template ${fixtures}/malformed.toml --out OUT)
  add_test(NAME cli.bad_input.identify_out_not_writable
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/expect_out_not_writable.sh $<TARGET_FILE:nanoservo>
            ${out}/identify_out_not_writable -- identify --frf ${frf} --no-plots)
  set_tests_properties(cli.bad_input.identify_out_not_writable PROPERTIES SKIP_RETURN_CODE 77)
endif()

if(TARGET nanoservo_bench_target)
  nanoservo_bad_input(bench_unknown_flag "--frobnicate" bench --frobnicate --out OUT)
  nanoservo_bad_input(bench_missing_image "no-such-image.elf"
    bench --m4f-image ${fixtures}/no-such-image.elf --skip-host --out OUT)
  # The message names the flag the user typed (it once said --cortex-m3-image).
  nanoservo_bad_input(bench_missing_m3_image "--m3-image ${fixtures}/no-such-image.elf"
    bench --m3-image ${fixtures}/no-such-image.elf --skip-host --out OUT)
  # NaN passes every comparison: each number is checked as positive and finite.
  nanoservo_bad_input(bench_nan_loop_rate "--loop-rate nan" bench --loop-rate nan --skip-host --out OUT)
  nanoservo_bad_input(bench_infinite_clock "--clocks inf" bench --clocks 170 inf --skip-host --out OUT)
  nanoservo_bad_input(bench_negative_host_time "--host-min-time"
    bench --host-min-time -0.5 --out OUT)
  nanoservo_bad_input(bench_wait_states "--flash-wait-states" bench --flash-wait-states 16 --skip-host --out OUT)
  # A missing emulator failed after staging, quoting the QEMU command line and the staging dir.
  nanoservo_bad_input(bench_missing_qemu "--qemu no-such-qemu: no such executable"
    bench --qemu no-such-qemu --skip-host --out OUT)
  # StagedOutputDir names the file in the way (it said "cannot create" the file).
  nanoservo_bad_input(bench_out_below_a_file "malformed.toml is not a directory"
    bench --skip-host --out ${fixtures}/malformed.toml/sub)
endif()

if(TARGET nanoservo_sim_command)
  add_test(NAME cli.sim_all_writes_report
    COMMAND ${CMAKE_COMMAND} -DNANOSERVO=$<TARGET_FILE:nanoservo>
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/sim-all -P ${CMAKE_CURRENT_SOURCE_DIR}/sim_all_report.cmake)
endif()

# The other tool binaries built from tools/ take the same contract for their own arguments.
function(nanoservo_tool_bad_input_test tool name expected)
  add_test(NAME cli.bad_input.${name}
    COMMAND ${expect} $<TARGET_FILE:${tool}> "${expected}" ${out}/${name}/out -- ${ARGN})
endfunction()

if(TARGET sim_loop_profile)
  nanoservo_tool_bad_input_test(sim_loop_profile profile_unknown_what "q31-robustt"
    q31-robustt 10)
  nanoservo_tool_bad_input_test(sim_loop_profile profile_short_what "'q3'" q3 10)
  nanoservo_tool_bad_input_test(sim_loop_profile profile_bad_count "'10k'" q31-robust-fixed 10k)
  nanoservo_tool_bad_input_test(sim_loop_profile profile_zero_count "'0'" plant 0)
endif()

# main() exits 2 on any bad input "as the subcommands' --help says": every subcommand's help
# says so (sim's and bench's did not), and bench's budget is the loop period, not a fixed 50 us.
foreach(subcommand design sim bench identify)
  if(subcommand STREQUAL "bench")
    set(fail_regex "share of the 50 us budget")
  else()
    set(fail_regex "")
  endif()
  nanoservo_add_checked_test(cli.${subcommand}_help_states_the_bad_input_exit_code EXIT_CODE 0
    PASS_REGEX "nothing is written[^\\n]*\\n?[^\\n]*exit code is 2" FAIL_REGEX "${fail_regex}"
    COMMAND nanoservo ${subcommand} --help)
endforeach()

# A run that fails after the output is staged (--all loads --controller inside the job) leaves
# no directory it created above --out: the expect script removes OUT's parent and checks it is
# not there afterwards (main's binary left sim_out_parents_removed/new/a/b behind).
nanoservo_bad_input(sim_out_parents_removed "corrupt-controller/controller.bin"
  sim --all --no-plots --controller ${fixtures}/corrupt-controller
      --out ${out}/sim_out_parents_removed/new/a/b/out)

# An --out directory that exists but cannot be written in: the run went ahead, printed its
# summary and ended in "internal error: cannot rename" (exit 3).
if(TARGET nanoservo_sim_command)
  add_test(NAME cli.bad_input.sim_out_not_writable
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/expect_out_not_writable.sh $<TARGET_FILE:nanoservo>
            ${out}/sim_out_not_writable -- sim --scenario table1-50hz --no-plots)
  set_tests_properties(cli.bad_input.sim_out_not_writable PROPERTIES SKIP_RETURN_CODE 77)
endif()
if(TARGET nanoservo_design_cli)
  add_test(NAME cli.bad_input.design_out_not_writable
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/expect_out_not_writable.sh $<TARGET_FILE:nanoservo>
            ${out}/design_out_not_writable -- design ${PROJECT_SOURCE_DIR}/tools/designs/paper-50hz.toml --no-plots -q)
  set_tests_properties(cli.bad_input.design_out_not_writable PROPERTIES SKIP_RETURN_CODE 77)
endif()

# bench runs two images under QEMU's per-instruction trace (about 90 s): it says which one is
# running (it printed nothing until the table). A qemu that does nothing ends the run at the
# first image, after its progress line, with the image's "did not finish" (exit 2); --quiet
# drops the line.
if(TARGET nanoservo_bench_target)
  nanoservo_add_checked_test(cli.bench_shows_progress EXIT_CODE 2
    PASS_REGEX "bench: cortex-m4f \\(mps2-an386\\): .+ under QEMU"
    COMMAND nanoservo bench --qemu true --skip-host --out ${out}/bench_shows_progress)
  nanoservo_add_checked_test(cli.bench_quiet_has_no_progress EXIT_CODE 2
    PASS_REGEX "did not finish" FAIL_REGEX "under QEMU"
    COMMAND nanoservo bench --qemu true --skip-host --quiet --out ${out}/bench_quiet)
endif()

# trace.csv's header has no units: sim/README.md's table must name every column.
if(TARGET nanoservo_sim_command)
  add_test(NAME cli.sim_trace_columns_are_documented
    COMMAND ${CMAKE_COMMAND} -DNANOSERVO=$<TARGET_FILE:nanoservo>
            -DREADME=${PROJECT_SOURCE_DIR}/sim/README.md -DOUT=${CMAKE_CURRENT_BINARY_DIR}/trace-columns
            -P ${CMAKE_CURRENT_SOURCE_DIR}/trace_columns_documented.cmake)
endif()
