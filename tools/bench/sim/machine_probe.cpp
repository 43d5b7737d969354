// Machine-state probes for reading sim_loop_bench's figures on a shared VM.
//
// This 2-core VM has a fast and a slow state: in the slow one the closed loop takes 20-40 %
// longer (q31 robust 80 -> 110 ns per sample) with no change in the code or its instruction
// count. Two probes with no project code tell the states apart:
// - BM_ProbeLatencyChain: one dependent multiply-add chain. Its time is the core's latency
//   and clock, which the slow state leaves unchanged.
// - BM_ProbeThroughputChains: eight independent shift-xor-add chains, bound by issue
//   throughput like the closed loop (sim/README.md, "Throughput": two loops per iteration cost
//   twice one). This is the probe the slow state slows, by about 20 %.
// Run them interleaved with the loop (--benchmark_enable_random_interleaving=true
// --benchmark_repetitions=N): a slow loop figure beside a slow throughput probe is the machine,
// beside a normal probe it is the code.
#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>

namespace {

constexpr int kStepsPerIteration = 1000;

void BM_ProbeLatencyChain(benchmark::State& state) {
  std::uint64_t x = 1;
  for (auto _ : state) {
    for (int i = 0; i < kStepsPerIteration; ++i) {
      x = x * 6364136223846793005ULL + 1442695040888963407ULL;  // Knuth's MMIX LCG
    }
    benchmark::DoNotOptimize(x);
  }
  state.SetItemsProcessed(state.iterations() * kStepsPerIteration);
}
BENCHMARK(BM_ProbeLatencyChain);

void BM_ProbeThroughputChains(benchmark::State& state) {
  std::array<std::uint64_t, 8> x = {1, 2, 3, 4, 5, 6, 7, 8};
  constexpr std::array<int, 8> kShift = {3, 5, 7, 11, 13, 17, 19, 23};
  for (auto _ : state) {
    for (int i = 0; i < kStepsPerIteration; ++i) {
      for (std::size_t k = 0; k < x.size(); ++k) {
        x[k] = (x[k] ^ (x[k] >> kShift[k])) + 0x9E3779B97F4A7C15ULL;
      }
      // Keeps the eight chains scalar and in registers: vectorized they would measure the
      // vector units instead.
      asm volatile(""
                   : "+r"(x[0]), "+r"(x[1]), "+r"(x[2]), "+r"(x[3]), "+r"(x[4]), "+r"(x[5]),
                     "+r"(x[6]), "+r"(x[7]));
    }
    benchmark::DoNotOptimize(x);
  }
  state.SetItemsProcessed(state.iterations() * kStepsPerIteration);
}
BENCHMARK(BM_ProbeThroughputChains);

}  // namespace
