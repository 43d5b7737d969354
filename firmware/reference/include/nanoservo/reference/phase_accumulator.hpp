#pragma once
// 64-bit phase accumulator: phase advances by a constant increment per sample, modulo 2^64 (one
// period). Integer arithmetic keeps the phase error independent of run length:
//   frequency realized = increment · fs / 2^64. increment_for() rounds 2^64·(f/fs) computed in
//   double, so |increment − 2^64·f/fs| ≤ 2^11·(f/fs) + 1/2 (relative 2^-53 of the ratio plus
//   the final rounding): ≤ 5.6 for 50 Hz at 20 kHz. The phase error after N samples is then at
//   most N·(2^11·f/fs + 1/2)·2^-64 periods: 3.1e-11 periods (0.19 nrad) after 10^8 samples
//   (1.4 h at 20 kHz) at 50 Hz. The error grows linearly with N and never with the size of a
//   float argument: there is no sinf of n·ω·T.
// advance(n) computes n steps as one multiply-add modulo 2^64; it is bit-identical to n calls
// of step(), which is what lets a test check 10^8 samples of virtual time without looping.
#include <cstdint>

namespace nanoservo::reference {

class PhaseAccumulator {
 public:
  // Increment for f/fs as a fraction of a period per sample; fraction must be in [0, 0.5].
  static constexpr std::uint64_t increment_for(double cycles_per_sample) {
    return static_cast<std::uint64_t>(cycles_per_sample * 18446744073709551616.0 + 0.5);
  }
  // Phase of the fractional part of `periods` (φ/(2π), any finite value), in [0, 2^64).
  static constexpr std::uint64_t phase_for(double periods) {
    // Every double of magnitude 2^52 or more is a whole number of periods, phase 0; testing
    // first also keeps the conversion to int64 below in range (it overflows from 2^63 on).
    constexpr double kWhole = 4503599627370496.0;  // 2^52
    if (!(periods > -kWhole && periods < kWhole)) return 0U;
    double fraction = periods - static_cast<double>(static_cast<std::int64_t>(periods));
    if (fraction < 0.0) fraction += 1.0;
    const double scaled = fraction * 18446744073709551616.0;
    return scaled >= 18446744073709551615.0 ? 0U : static_cast<std::uint64_t>(scaled);
  }

  constexpr void set(std::uint64_t phase, std::uint64_t increment) {
    phase_ = phase;
    increment_ = increment;
  }
  constexpr void set_phase(std::uint64_t phase) { phase_ = phase; }
  constexpr void step() { phase_ += increment_; }
  constexpr void advance(std::uint64_t samples) { phase_ += samples * increment_; }

  constexpr std::uint64_t phase() const { return phase_; }
  constexpr std::uint32_t phase32() const { return static_cast<std::uint32_t>(phase_ >> 32U); }
  constexpr std::uint64_t increment() const { return increment_; }

 private:
  std::uint64_t phase_ = 0;
  std::uint64_t increment_ = 0;
};

}  // namespace nanoservo::reference
