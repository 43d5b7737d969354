# Design toolchain benchmarks (Google Benchmark): a whole design must take < 2 s.
add_executable(design_benchmark design_benchmark.cpp)
target_link_libraries(design_benchmark PRIVATE nanoservo_design benchmark::benchmark
  nanoservo_host_flags)
target_compile_definitions(design_benchmark PRIVATE
  NANOSERVO_DESIGNS_DIR="${PROJECT_SOURCE_DIR}/tools/designs")

# The plant fit of `nanoservo identify` on 40 points: < 0.1 s.
add_executable(identify_fit_benchmark identify_fit_benchmark.cpp)
target_link_libraries(identify_fit_benchmark PRIVATE nanoservo_identify_fit benchmark::benchmark
  nanoservo_host_flags)
