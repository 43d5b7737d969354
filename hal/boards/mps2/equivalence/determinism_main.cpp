// The firmware's determinism scenario (tests/firmware-kernels/determinism) on the target: the
// same closed loop, hashed signal by signal, printed in the host program's format so the
// host-target equivalence test compares the lines byte for byte.
#include <cstdint>

#include "console.hpp"
#include "nanoservo/testing/determinism_scenario.hpp"

namespace {

void print_hash64(std::uint64_t h) {
  nanoservo::board::print_hex(static_cast<std::uint32_t>(h >> 32));
  nanoservo::board::print_hex(static_cast<std::uint32_t>(h));
}

void print_result(const char* format, const nanoservo::determinism::ScenarioResult& r) {
  using nanoservo::board::print;
  print(format);
  print(" hash ");
  print_hash64(r.hash);
  print(" saturated_steps ");
  nanoservo::board::print_unsigned(r.saturated_steps);
  print(" saturations ");
  nanoservo::board::print_unsigned(r.saturation_count);
  print("\n");
}

}  // namespace

int main() {
  const auto f = nanoservo::determinism::run_f32_scenario();
  const auto q = nanoservo::determinism::run_q31_scenario();
  const auto f_fixed =
      nanoservo::determinism::run_f32_scenario<nanoservo::determinism::kScenarioLayoutF32>();
  const auto q_fixed =
      nanoservo::determinism::run_q31_scenario<nanoservo::determinism::kScenarioLayoutQ31>();
  print_result("f32", f);
  print_result("q31", q);
  nanoservo::board::print("fixed layout f32 hash ");
  print_hash64(f_fixed.hash);
  nanoservo::board::print(" q31 hash ");
  print_hash64(q_fixed.hash);
  nanoservo::board::print("\n");
  const bool fixed_identical = f_fixed.hash == f.hash && q_fixed.hash == q.hash;
  return (f.saturated_steps > 0 && q.saturated_steps > 0 && fixed_identical) ? 0 : 1;
}
