// Prints the scenario hashes; the ctest compares the -O0 and -O2 builds' output.
#include <cinttypes>
#include <cstdio>

#include "nanoservo/testing/determinism_scenario.hpp"

int main() {
  using namespace nanoservo::determinism;
  const ScenarioResult f = run_f32_scenario();
  const ScenarioResult q = run_q31_scenario();
  const ScenarioResult f_fixed = run_f32_scenario<kScenarioLayoutF32>();
  const ScenarioResult q_fixed = run_q31_scenario<kScenarioLayoutQ31>();
  std::printf("f32 hash %016" PRIx64 " saturated_steps %" PRIu32 " saturations %" PRIu32 "\n",
              f.hash, f.saturated_steps, f.saturation_count);
  std::printf("q31 hash %016" PRIx64 " saturated_steps %" PRIu32 " saturations %" PRIu32 "\n",
              q.hash, q.saturated_steps, q.saturation_count);
  // The unrolled fixed-layout controller must reproduce the run-time cascades bit for bit.
  std::printf("fixed layout f32 hash %016" PRIx64 " q31 hash %016" PRIx64 "\n", f_fixed.hash,
              q_fixed.hash);
  const bool fixed_identical = f_fixed.hash == f.hash && q_fixed.hash == q.hash;
  return (f.saturated_steps > 0 && q.saturated_steps > 0 && fixed_identical) ? 0 : 1;
}
