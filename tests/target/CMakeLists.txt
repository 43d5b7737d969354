# Host-side tests of the target port: the trace/cycle-model parsers, `nanoservo bench` end to
# end, and host-target equivalence (QEMU run of the cross-built images vs the host build).
add_executable(target_bench_parser_tests trace_parser_test.cpp cycle_model_test.cpp)
target_link_libraries(target_bench_parser_tests PRIVATE nanoservo_bench_target nanoservo_host_flags
                      GTest::gtest_main)
gtest_discover_tests(target_bench_parser_tests TEST_PREFIX "target.")

nanoservo_find_test_tool(NANOSERVO_QEMU NAMES qemu-system-arm
  TESTS target.equivalence.* target.bench.* target.pil.* target.qemu_board.*)
# Without the images (tools/bench/target warned or stopped about the cross compiler) or QEMU
# there is nothing to run.
if(NOT NANOSERVO_HAVE_TARGET_IMAGES OR NOT NANOSERVO_QEMU)
  return()
endif()

# Host-target equivalence of the firmware determinism scenario (f32 and Q31 closed loop with a
# saturating reference, every signal hashed): QEMU output must equal the host output exactly.
if(TARGET firmware_determinism_O2)
  foreach(mcu cortex-m4f cortex-m3)
    string(REPLACE "-" "_" id ${mcu})
    if(mcu STREQUAL "cortex-m4f")
      set(machine mps2-an386)
    else()
      set(machine mps2-an385)
    endif()
    add_test(NAME target.equivalence.determinism_${mcu}
      COMMAND ${CMAKE_COMMAND} -DQEMU=${NANOSERVO_QEMU} -DMACHINE=${machine}
              -DIMAGE=${NANOSERVO_DETERMINISM_IMAGE_${id}}
              -DHOST=$<TARGET_FILE:firmware_determinism_O2>
              -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_host_and_qemu.cmake)
    set_tests_properties(target.equivalence.determinism_${mcu} PROPERTIES TIMEOUT 120)
  endforeach()
endif()

# `nanoservo bench` end to end: runs both images, writes bench.json; the checker asserts the
# structure, that every number was measured, and the constant-time and budget claims.
add_test(NAME target.bench.run
  COMMAND ${CMAKE_COMMAND} -DNANOSERVO=$<TARGET_FILE:nanoservo>
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/bench-out
          -P ${CMAKE_CURRENT_SOURCE_DIR}/run_bench.cmake)
set_tests_properties(target.bench.run PROPERTIES TIMEOUT 320 FIXTURES_SETUP bench_json)
add_executable(target_bench_json_check bench_json_check.cpp)
target_link_libraries(target_bench_json_check PRIVATE nlohmann_json::nlohmann_json
                      nanoservo_host_flags)
foreach(check structure constant_time_f32_m4f constant_time_q31 robust_f32_m4f_within_400
              robust_f32_m4f_not_above_df2t injected_steps injection_constant_time
              kernels_before_after q31_biquad_within_45 f32_biquad_m4f_within_16
              robust_f32_m4f_within_280 robust_q31_below_cmsis_style robust_q31_within_800
              harmonic_steps)
  add_test(NAME target.bench.${check}
           COMMAND target_bench_json_check ${CMAKE_CURRENT_BINARY_DIR}/bench-out/bench.json ${check})
  set_tests_properties(target.bench.${check} PROPERTIES FIXTURES_REQUIRED bench_json)
endforeach()

# Processor-in-the-loop equivalence: the closed loop with the simulated stage on the target
# (QEMU) against the host run of the same input, for the paper's Table I and II scenarios.
if(TARGET nanoservo_sim_runner)
  add_executable(target_pil_host pil_host.cpp)
  target_link_libraries(target_pil_host PRIVATE nanoservo_closed_loop nanoservo_sim_runner
                        nanoservo_host_flags)
  add_dependencies(target_pil_host nanoservo_target_images_cortex-m4f nanoservo_target_images_cortex-m3)
  foreach(scenario table1-50hz table2-saturation)
    foreach(combo "cortex-m4f;mps2-an386;f32" "cortex-m3;mps2-an385;q31")
      list(GET combo 0 mcu)
      list(GET combo 1 machine)
      list(GET combo 2 numeric)
      string(REPLACE "-" "_" id ${mcu})
      add_test(NAME target.pil.${scenario}_${mcu}_${numeric}
               COMMAND target_pil_host ${scenario} ${numeric} robust ${NANOSERVO_QEMU} ${machine}
                       ${NANOSERVO_PIL_IMAGE_${id}} ${CMAKE_CURRENT_BINARY_DIR}/pil)
      set_tests_properties(target.pil.${scenario}_${mcu}_${numeric} PROPERTIES TIMEOUT 300)
    endforeach()
  endforeach()
  # The other format on each core: soft-float f32 on the M3, Q31 on the M4F.
  add_test(NAME target.pil.table1-50hz_cortex-m3_f32
           COMMAND target_pil_host table1-50hz f32 robust ${NANOSERVO_QEMU} mps2-an385
                   ${NANOSERVO_PIL_IMAGE_cortex_m3} ${CMAKE_CURRENT_BINARY_DIR}/pil)
  add_test(NAME target.pil.table1-50hz_cortex-m4f_q31
           COMMAND target_pil_host table1-50hz q31 robust ${NANOSERVO_QEMU} mps2-an386
                   ${NANOSERVO_PIL_IMAGE_cortex_m4f} ${CMAKE_CURRENT_BINARY_DIR}/pil)
  set_tests_properties(target.pil.table1-50hz_cortex-m3_f32 target.pil.table1-50hz_cortex-m4f_q31
                       PROPERTIES TIMEOUT 300)
  # The scenario's periodic interference as the firmware's test-signal injection (added ahead of
  # the controller's saturation) on the target: still bit-identical to the host run.
  foreach(combo "cortex-m4f;mps2-an386;f32" "cortex-m3;mps2-an385;q31")
    list(GET combo 0 mcu)
    list(GET combo 1 machine)
    list(GET combo 2 numeric)
    string(REPLACE "-" "_" id ${mcu})
    add_test(NAME target.pil.table2-saturation_interference_${mcu}_${numeric}
             COMMAND target_pil_host table2-saturation ${numeric} robust ${NANOSERVO_QEMU} ${machine}
                     ${NANOSERVO_PIL_IMAGE_${id}} ${CMAKE_CURRENT_BINARY_DIR}/pil interference)
    set_tests_properties(target.pil.table2-saturation_interference_${mcu}_${numeric}
                         PROPERTIES TIMEOUT 300)
  endforeach()
endif()

# The QEMU board image (hal/boards/mps2/qemu_board) driven over its pty by target_qemu_board
# (qemu_board/checks.hpp): the link smoke test, the flood, the bound on the main loop's link
# work and the ISR's per-tick count with and without the link, on each core. The controller is
# paper-50hz as `nanoservo design` writes it.
if(TARGET nanoservo_virtual_board)
  add_executable(target_qemu_board
    qemu_board/main.cpp qemu_board/qemu_process.cpp qemu_board/link_client.cpp
    qemu_board/board_session.cpp qemu_board/trace_counter.cpp qemu_board/trace_session.cpp
    qemu_board/serve.cpp qemu_board/smoke.cpp qemu_board/flood.cpp qemu_board/service_bound.cpp
    qemu_board/isr_untouched.cpp)
  target_link_libraries(target_qemu_board PRIVATE nanoservo_board_port nanoservo_virtual_board
                        nanoservo_sim_runner nanoservo_bench_target nanoservo_closed_loop
                        nanoservo_link nanoservo_host_flags)
  add_dependencies(target_qemu_board nanoservo_target_images_cortex-m4f
                   nanoservo_target_images_cortex-m3)
  set(qemu_board_work ${CMAKE_CURRENT_BINARY_DIR}/qemu-board)
  add_test(NAME target.qemu_board.design_paper_50hz
           COMMAND nanoservo design ${PROJECT_SOURCE_DIR}/tools/designs/paper-50hz.toml
                   --out ${qemu_board_work}/paper-50hz --no-plots -q)
  set_tests_properties(target.qemu_board.design_paper_50hz PROPERTIES
                       FIXTURES_SETUP qemu_board_controller)
  foreach(combo "cortex-m4f;mps2-an386" "cortex-m3;mps2-an385")
    list(GET combo 0 mcu)
    list(GET combo 1 machine)
    string(REPLACE "-" "_" id ${mcu})
    foreach(check smoke flood service-bound isr-untouched)
      string(REPLACE "-" "_" name ${check})
      if(check STREQUAL "isr-untouched")
        set(name isr_untouched_by_the_link)
      endif()
      add_test(NAME target.qemu_board.${mcu}.${name}
               COMMAND target_qemu_board ${check} --qemu ${NANOSERVO_QEMU} --machine ${machine}
                       --image ${NANOSERVO_QEMU_BOARD_IMAGE_${id}}
                       --nolink-image ${NANOSERVO_QEMU_BOARD_NOLINK_IMAGE_${id}}
                       --controller ${qemu_board_work}/paper-50hz/controller.bin
                       --work ${qemu_board_work}/${mcu}-${check})
      # QEMU takes a processor of its own, and the host side a little of another. The checks
      # count instructions (-icount) and answer within seconds-long timeouts, so two of them may
      # share the machine: a traced run keeps only some 40 % of two cores busy.
      set_tests_properties(target.qemu_board.${mcu}.${name} PROPERTIES TIMEOUT 600 PROCESSORS 1
                           FIXTURES_REQUIRED qemu_board_controller)
    endforeach()
    # The same flow through `nanoservo board` (info, load, run, status): board_cli_run.sh.
    add_test(NAME target.qemu_board.${mcu}.board_run
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/qemu_board/board_cli_run.sh
                     $<TARGET_FILE:nanoservo> $<TARGET_FILE:target_qemu_board> ${NANOSERVO_QEMU}
                     ${machine} ${NANOSERVO_QEMU_BOARD_IMAGE_${id}} ${PROJECT_SOURCE_DIR}
                     ${qemu_board_work}/${mcu}-board-run)
    set_tests_properties(target.qemu_board.${mcu}.board_run PROPERTIES TIMEOUT 120 PROCESSORS 2)
  endforeach()
  # `nanoservo identify --port` on the M4F image against the same plan on the virtual board
  # (qemu_board/identify_on_target.sh); one core keeps the CI short, the M3 runs the same code.
  add_test(NAME target.qemu_board.cortex-m4f.identify
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/qemu_board/identify_on_target.sh
                   $<TARGET_FILE:nanoservo> $<TARGET_FILE:target_qemu_board> ${NANOSERVO_QEMU}
                   mps2-an386 ${NANOSERVO_QEMU_BOARD_IMAGE_cortex_m4f}
                   $<TARGET_FILE:identify_truth_check> ${qemu_board_work}/cortex-m4f-identify)
  set_tests_properties(target.qemu_board.cortex-m4f.identify PROPERTIES TIMEOUT 120 PROCESSORS 2)
endif()
