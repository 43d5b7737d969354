#pragma once
// Conversions between the HAL's integer units (encoder counts, DAC codes) and the controller's
// samples (F32: µm and V; Q31: fractions of the ControllerScaling full scales).
//
// Position. The encoder count is free-running and wraps at 2^32; position_counts is the
// wrap-safe difference count − zero_count (modulo 2^32, as int32), correct for travel below
// 2^31 counts (2.5 km at 1.2 nm). F32: y = float(position_counts) · µm_per_count, exact in the
// count for |position_counts| < 2^24. Q31: y = round(position_counts · m · 2^-k), m a 31-bit
// multiplier for µm_per_count / position_full_scale · 2^31 · 2^k (relative error ≤ 2^-30);
// counts are clamped to ±2^30 first, far outside any travel limit, and y saturates at ±full
// scale.
//
// DAC code (AD5791: V_out = V_REFN + (V_REFP − V_REFN) · D / (2^20 − 1), here 0 V … 10 V).
// code = round_half_up(u / dac_full_scale · code_max), clamped to [0, code_max].
//   F32: u · (code_max / full_scale) in float32, + 0.5, truncated. The product (< 2^20) is
//        within 2^-5 LSB of the exact value, so the code is the exactly rounded one unless the
//        exact value lies within 1/32 LSB of a half code. NaN maps to 0 (callers fault first).
//   Q31: (u · m + 2^(k−1)) >> k with m = round(voltage_fs · code_max / dac_fs · 2^(k − 31)), a
//        31-bit multiplier: error below 10^-3 LSB over the whole range.
#include <cstdint>

#include "nanoservo/numeric/formats.hpp"

namespace nanoservo::app {

// m and k with m · 2^-k ≈ value, m < 2^31 as large as possible (value in (0, 2^31)).
struct FixedMultiplier {
  std::int64_t m = 0;
  unsigned k = 0;
  std::int64_t half = 0;  // 2^(k-1), the round-half-up offset, precomputed for the per-sample use
};

inline FixedMultiplier fixed_multiplier(double value, unsigned max_k) {
  FixedMultiplier f;
  if (!(value > 0.0) || !(value < 2147483648.0)) return f;
  unsigned k = 0;
  double scaled = value;
  while (k < max_k && scaled * 2.0 < 2147483647.0) {
    scaled *= 2.0;
    ++k;
  }
  f.m = static_cast<std::int64_t>(scaled + 0.5);
  f.k = k;
  f.half = k > 0 ? std::int64_t{1} << (k - 1) : 0;
  return f;
}

constexpr std::int32_t position_counts(std::int32_t count, std::int32_t zero_count) {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(count) -
                                   static_cast<std::uint32_t>(zero_count));
}

template <NumericFormat Format>
class UnitConversion {
 public:
  using Sample = typename Format::Sample;

  // Returns false for a non-positive or non-finite parameter.
  bool configure(float um_per_count, float dac_full_scale_v, std::uint32_t dac_max_code,
                 float position_full_scale_um, float voltage_full_scale_v) {
    if (!(um_per_count > 0.0F) || !(dac_full_scale_v > 0.0F) || dac_max_code == 0 ||
        !(position_full_scale_um > 0.0F) || !(voltage_full_scale_v > 0.0F) ||
        !(um_per_count < 1.0e6F) || !(dac_full_scale_v < 1.0e6F)) {
      return false;
    }
    dac_max_code_ = dac_max_code;
    dac_max_code_f_ = static_cast<float>(dac_max_code);
    um_per_count_ = um_per_count;
    codes_per_volt_ = static_cast<float>(dac_max_code) / dac_full_scale_v;
    if constexpr (std::is_same_v<Format, Q31>) {
      const double counts_to_q31 = static_cast<double>(um_per_count) /
                                   static_cast<double>(position_full_scale_um) * 2147483648.0;
      position_ = fixed_multiplier(counts_to_q31, 40);
      const double q31_to_code = static_cast<double>(voltage_full_scale_v) *
                                 static_cast<double>(dac_max_code) /
                                 static_cast<double>(dac_full_scale_v) / 2147483648.0;
      // q31_to_code < 1 for any sane DAC: k ≥ 31 keeps m's precision; k ≤ 62 keeps shifts legal.
      code_ = fixed_multiplier(q31_to_code, 62);
      if (position_.m == 0 || code_.m == 0 || code_.k < 1 || position_.k < 1) return false;
    }
    return true;
  }

  Sample position(std::int32_t counts) const {
    if constexpr (std::is_same_v<Format, Q31>) {
      constexpr std::int64_t kLimit = std::int64_t{1} << 30;
      const std::int64_t c = counts > kLimit ? kLimit : (counts < -kLimit ? -kLimit : counts);
      const std::int64_t y = (c * position_.m + position_.half) >> position_.k;
      constexpr std::int64_t kMax = 2147483647;
      return static_cast<std::int32_t>(y > kMax ? kMax : (y < -kMax - 1 ? -kMax - 1 : y));
    } else {
      return static_cast<float>(counts) * um_per_count_;
    }
  }

  std::uint32_t dac_code(Sample u) const {
    if constexpr (std::is_same_v<Format, Q31>) {
      const std::int64_t code = (std::int64_t{u} * code_.m + code_.half) >> code_.k;
      const auto max = static_cast<std::int64_t>(dac_max_code_);
      return static_cast<std::uint32_t>(code < 0 ? 0 : (code > max ? max : code));
    } else {
      const float scaled = u * codes_per_volt_ + 0.5F;
      if (!(scaled > 0.0F)) return 0U;  // also NaN
      if (scaled >= dac_max_code_f_) return dac_max_code_;
      return static_cast<std::uint32_t>(scaled);
    }
  }

  std::uint32_t dac_max_code() const { return dac_max_code_; }

 private:
  float um_per_count_ = 0.0012F;
  float codes_per_volt_ = 104857.5F;
  std::uint32_t dac_max_code_ = (1U << 20) - 1U;
  float dac_max_code_f_ = 1048575.0F;  // float(dac_max_code_), converted once in configure()
  FixedMultiplier position_{};
  FixedMultiplier code_{};
};

}  // namespace nanoservo::app
