# tools/bench/firmware: host cost of the controller step (Google Benchmark).
#   build/<dir>/bin/firmware_step_bench --benchmark_repetitions=5
add_executable(firmware_step_bench firmware_step_bench.cpp)
target_link_libraries(firmware_step_bench PRIVATE nanoservo_testing)
target_link_libraries(firmware_step_bench PRIVATE nanoservo_firmware benchmark::benchmark)
