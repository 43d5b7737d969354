#pragma once
// The linear encoder (MicroE, 1.2 nm resolution): position plus optional white noise, quantized
// to counts (round to nearest), wrapped to 32 bits like a hardware quadrature counter, with an
// optional fault injector (a count jump at one sample, a lost signal over an interval).
#include <cstdint>

#include "nanoservo/app/board.hpp"
#include "nanoservo/sim/noise.hpp"

namespace nanoservo::sim {

struct EncoderParameters {
  double resolution_m = 1.2e-9;
  double noise_rms_m = 0.3e-9;  // 0 disables the noise
  std::uint64_t noise_seed = 0x5EED5EEDULL;
  double zero_offset_m = 0.0;  // physical position that reads as count 0 (homing)
  // Fault injector; a sample index < 0 disables the fault.
  std::int64_t jump_at_sample = -1;
  std::int32_t jump_counts = 0;
  std::int64_t lost_from_sample = -1;
  std::int64_t lost_samples = 0;
};

class EncoderModel {
 public:
  constexpr EncoderModel() = default;
  constexpr explicit EncoderModel(const EncoderParameters& p)
      : p_(p),
        rng_(p.noise_seed),
        counts_per_m_(1.0 / p.resolution_m),
        first_fault_sample_(first_fault_sample(p)) {}

  // Samples the physical position at sample index n.
  constexpr app::EncoderSample sample(double position_m, std::int64_t n) {
    double measured = position_m - p_.zero_offset_m;
    if (p_.noise_rms_m > 0.0) measured += p_.noise_rms_m * rng_.gaussian();
    std::int64_t counts = round_to_count(measured * counts_per_m_);
    // Before the first sample a fault could touch, neither injector acts: one compare instead
    // of the two injectors' tests.
    if (n < first_fault_sample_) return {wrap(counts), true};
    if (p_.jump_at_sample >= 0 && n >= p_.jump_at_sample) counts += p_.jump_counts;
    app::EncoderSample s{};
    const bool lost = p_.lost_from_sample >= 0 && n >= p_.lost_from_sample &&
                      n < p_.lost_from_sample + p_.lost_samples;
    if (lost) {
      s.count = last_count_;  // a counter without its input holds its value
      s.signal_ok = false;
      return s;
    }
    s.count = wrap(counts);
    return s;
  }

  [[nodiscard]] constexpr const EncoderParameters& parameters() const { return p_; }

 private:
  // Two's-complement wrap of a 32-bit hardware counter; remembered for a lost signal.
  constexpr std::int32_t wrap(std::int64_t counts) {
    last_count_ = static_cast<std::int32_t>(
        static_cast<std::uint32_t>(static_cast<std::uint64_t>(counts) & 0xFFFFFFFFULL));
    return last_count_;
  }

  // The earliest sample index at which an enabled injector can act (INT64_MAX: none).
  static constexpr std::int64_t first_fault_sample(const EncoderParameters& p) {
    std::int64_t first = INT64_MAX;
    if (p.jump_at_sample >= 0) first = p.jump_at_sample;
    if (p.lost_from_sample >= 0 && p.lost_from_sample < first) first = p.lost_from_sample;
    return first;
  }

  // Round half away from zero; |x| is far below 2^62 for any physical position.
  static constexpr std::int64_t round_to_count(double x) {
    return x < 0.0 ? -static_cast<std::int64_t>(-x + 0.5) : static_cast<std::int64_t>(x + 0.5);
  }

  EncoderParameters p_{};
  Xoshiro256 rng_{};
  double counts_per_m_ = 1.0 / 1.2e-9;
  std::int64_t first_fault_sample_ = INT64_MAX;
  std::int32_t last_count_ = 0;
};

}  // namespace nanoservo::sim
