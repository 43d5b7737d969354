# tools/bench/sim: throughput of the simulated closed loop (Google Benchmark).
#   build/<dir>/bin/sim_loop_bench --benchmark_repetitions=5
add_executable(sim_loop_bench sim_loop_bench.cpp machine_probe.cpp)
target_link_libraries(sim_loop_bench PRIVATE nanoservo_testing)
target_link_libraries(sim_loop_bench PRIVATE nanoservo_sim_runner benchmark::benchmark)

# Instruction counts per sample and stage under callgrind (see the source's header comment).
add_executable(sim_loop_profile sim_loop_profile.cpp)
target_link_libraries(sim_loop_profile PRIVATE nanoservo_testing)
target_compile_options(sim_loop_profile PRIVATE -g)
target_link_libraries(sim_loop_profile PRIVATE nanoservo_sim_runner)
