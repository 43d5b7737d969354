#pragma once
// The adaptive model gain of the `adaptive` antiwindup mode (tools/design/README.md, "Adaptive
// internal-model control"): ĝ of G̃ = ĝ·G_m, estimated once per sample from the model output
// m = G_m u_m (the plant's input) and the measured position y by a normalized gradient law with
// forgetting factor λ = 1 - α:
//
//   δm = m - m̄,  δy = y - ȳ,  m̄ += α δm,  ȳ += α δy      (high-pass: removes the DC offset)
//   R += α (δm² - R)                                      (power of the regressor)
//   ε  = δy - ĝ δm
//   ĝ ← clamp(ĝ + clamp(μ α δm ε / 2^⌊log2(R + R_min)⌋, ±Δ_max), [g_min, g_max])
//   ĥ ← ĥ (2 - ĝ ĥ)                                       (one Newton step: ĥ tracks 1/ĝ)
//
// The normalization is the power of two at or below R + R_min, so the step differs from μ α/R
// by a factor in [1, 2) and the Q31 law divides by a shift (CLZ on ARMv7-M, one instruction):
// constant time and no division. ĝ moves by at most Δ_max per sample, so ĝĥ stays within
// Δ_max/g_min of 1 and the Newton step converges quadratically every sample.
//
// Bounded: ĝ is clamped, ĥ follows it, the means stay within the range of m and y and R within
// that of δm². F32: a non-finite value anywhere makes the step candidate non-finite, which
// nonfinite_probe() latches (the controller's sticky flag, then the supervisor's fault path);
// the clamps keep ĝ finite even then (a NaN compares false and selects the bound). Q31 works in
// integers; its clamps are bounds of the law, not overflows, so they are not counted as
// saturations.
#include <bit>
#include <cstdint>

#include "nanoservo/base/float_bits.hpp"
#include "nanoservo/control/coefficients.hpp"
#include "nanoservo/numeric/formats.hpp"
#include "nanoservo/numeric/wide_arithmetic.hpp"

namespace nanoservo {

// Whether the parameters describe a law both formats can run: rates powers of two, bounds
// ordered and finite, ĝ within the Q31 range of 2^-29 units (|ĝ| < 4, ĝ·m clamped there).
constexpr bool adaptive_parameters_valid(const AdaptiveModelParameters& a) {
  return a.gain_min > 0.0F && a.gain_min <= a.gain_initial && a.gain_initial <= a.gain_max &&
         a.gain_max <= 2.0F && a.max_gain_step > 0.0F && a.max_gain_step <= 0x1p-6F &&
         is_positive_power_of_two(a.forgetting_rate) && a.forgetting_rate <= 0.5F &&
         a.forgetting_rate >= 0x1p-20F && is_positive_power_of_two(a.step_size) &&
         a.step_size <= 1.0F && a.step_size >= 0x1p-8F && a.power_floor_um2 > 0.0F &&
         a.power_floor_um2 < 1.0e6F && a.model_input_bound_v > 0.0F &&
         a.model_input_bound_v < 1.0e6F;
}

template <NumericFormat Format>
class ModelGainEstimator;

template <>
class ModelGainEstimator<F32> {
 public:
  void configure(const AdaptiveModelParameters& a) {
    parameters_ = a;
    rate_ = a.forgetting_rate;
    step_ = a.step_size * a.forgetting_rate;
    reset();
  }

  void reset() {
    gain_ = parameters_.gain_initial;
    inverse_ = 1.0F / parameters_.gain_initial;
    m_mean_ = 0.0F;
    y_mean_ = 0.0F;
    power_ = 0.0F;
  }

  // One sample; returns the step candidate before its clamps (non-finite when anything was).
  [[gnu::always_inline]] inline float update(float m, float y) {
    const float dm = m - m_mean_;
    const float dy = y - y_mean_;
    m_mean_ += rate_ * dm;
    y_mean_ += rate_ * dy;
    power_ += rate_ * (dm * dm - power_);
    const float error = dy - gain_ * dm;
    const float candidate =
        step_ * (dm * error) * inverse_power_of_two(power_ + parameters_.power_floor_um2);
    const float limit = parameters_.max_gain_step;
    const float upper = candidate < limit ? candidate : limit;
    const float delta = upper > -limit ? upper : -limit;
    const float g = gain_ + delta;
    const float g_upper = g < parameters_.gain_max ? g : parameters_.gain_max;
    gain_ = g_upper > parameters_.gain_min ? g_upper : parameters_.gain_min;
    inverse_ = inverse_ * (2.0F - gain_ * inverse_);
    return candidate;
  }

  float gain() const { return gain_; }
  float inverse_gain() const { return inverse_; }

 private:
  // 2^-⌊log2 v⌋ for a normal v ≥ R_min: the exponent field E of v gives 2^-(E - 127), whose
  // field is 254 - E. A non-finite v (E = 255) gives -inf, so the candidate stays non-finite.
  static float inverse_power_of_two(float v) {
    return std::bit_cast<float>(0x7F000000U - (std::bit_cast<std::uint32_t>(v) & 0x7F800000U));
  }

  AdaptiveModelParameters parameters_{};
  float rate_ = 0.0F;
  float step_ = 0.0F;
  float gain_ = 1.0F;
  float inverse_ = 1.0F;
  float m_mean_ = 0.0F;
  float y_mean_ = 0.0F;
  float power_ = 0.0F;
};

// Q31: m and y are fractions of the position full scale p_fs; ĝ and ĥ are in units of 2^-29;
// the means carry 32 extra bits (Q31 · 2^32), R is δm² in Q62. The f32 law's normalization
// ⌊log2(R + R_min)⌋ in µm² is n - 31 + 2 log2 p_fs with n = ⌊log2 D⌋, D = R/2^31 + R_min·2^31/p_fs²
// (p_fs is a power of two), so the step μ α δm ε/2^(n - 31) in units of 2^-29 is
// (δm ε / 2^31) >> (n + log2 μ + log2 α + 29) with both logs negative: the same law.
template <>
class ModelGainEstimator<Q31> {
 public:
  static constexpr int kGainFractionBits = 29;

  // False when the floor is too large for D. A floor too small for the normalization's shift to
  // stay non-negative (R_min below p_fs²·2^(-31 - shift_base), i.e. p_fs above 128 µm at the
  // default R_min, μ and λ) is raised to the smallest one it represents: R_min only bounds the
  // step while the excitation is weak, and a larger full scale resolves smaller powers no
  // better. The float32 law keeps the stated R_min (tools/design/README.md, "Adaptive
  // internal-model control").
  bool configure(const AdaptiveModelParameters& a, float position_full_scale_um) {
    const double p = static_cast<double>(position_full_scale_um);
    double floor_units = static_cast<double>(a.power_floor_um2) / (p * p) * 2147483648.0;
    if (!(floor_units > 0.0) || !(floor_units <= 1073741824.0)) return false;
    // -log2 of a power of two from its exponent field (adaptive_parameters_valid holds).
    const auto negative_log2 = [](float v) {
      return 127 - static_cast<int>(std::bit_cast<std::uint32_t>(v) >> 23U);
    };
    const int step_shift = negative_log2(a.step_size);
    rate_shift_ = negative_log2(a.forgetting_rate);
    shift_base_ = rate_shift_ + step_shift - kGainFractionBits;
    if (shift_base_ > 0 || shift_base_ < -30) return false;
    const double smallest = static_cast<double>(1U << static_cast<unsigned>(-shift_base_));
    if (floor_units < smallest) floor_units = smallest;
    floor_ = static_cast<std::uint32_t>(floor_units);
    gain_initial_ = to_units(a.gain_initial);
    inverse_initial_ = to_units(1.0F / a.gain_initial);
    gain_min_ = to_units(a.gain_min);
    gain_max_ = to_units(a.gain_max);
    max_step_ = to_units(a.max_gain_step);
    reset();
    return true;
  }

  void reset() {
    gain_ = gain_initial_;
    inverse_ = inverse_initial_;
    m_mean_ = 0;
    y_mean_ = 0;
    power_ = 0;
  }

  [[gnu::always_inline]] inline void update(std::int32_t m, std::int32_t y) {
    const std::int32_t dm = deviation(m, m_mean_);
    const std::int32_t dy = deviation(y, y_mean_);
    m_mean_ += std::int64_t{dm} * (std::int64_t{1} << (32 - rate_shift_));
    y_mean_ += std::int64_t{dy} * (std::int64_t{1} << (32 - rate_shift_));
    power_ += (std::int64_t{dm} * dm - power_) >> rate_shift_;
    const std::int64_t predicted = (std::int64_t{gain_} * dm) >> kGainFractionBits;
    const std::int32_t error = clamp32(std::int64_t{dy} - predicted);
    const std::int32_t product = clamp32((std::int64_t{dm} * error) >> 31);
    const auto denominator = static_cast<std::uint32_t>(power_ >> 31) + floor_;
    const int shift = 31 - std::countl_zero(denominator) + shift_base_;
    // A select, not a branch, on every target (wide_arithmetic.hpp, min64).
    const auto bounded_shift = static_cast<int>(numeric::min64(shift, 31));
    const std::int32_t candidate = product >> bounded_shift;
    const std::int64_t delta = numeric::clamp64(candidate, -max_step_, max_step_);
    gain_ = static_cast<std::int32_t>(numeric::clamp64(gain_ + delta, gain_min_, gain_max_));
    const std::int64_t two = std::int64_t{2} << kGainFractionBits;
    const std::int64_t correction = two - ((std::int64_t{gain_} * inverse_) >> kGainFractionBits);
    inverse_ = static_cast<std::int32_t>((inverse_ * correction) >> kGainFractionBits);
  }

  std::int32_t gain_units() const { return gain_; }
  std::int32_t inverse_units() const { return inverse_; }
  float gain() const { return static_cast<float>(gain_) * 0x1p-29F; }

 private:
  static std::int32_t to_units(float v) {
    return static_cast<std::int32_t>(static_cast<double>(v) * 536870912.0 + 0.5);
  }
  static std::int32_t clamp32(std::int64_t v) {
    return static_cast<std::int32_t>(numeric::clamp64(v, INT32_MIN, INT32_MAX));
  }
  // x - mean (mean rounded from its 32 extra bits), clamped to int32.
  static std::int32_t deviation(std::int32_t x, std::int64_t mean_wide) {
    const std::int64_t mean = (mean_wide + (std::int64_t{1} << 31)) >> 32;
    return clamp32(std::int64_t{x} - mean);
  }

  std::int32_t gain_ = 1 << kGainFractionBits;
  std::int32_t inverse_ = 1 << kGainFractionBits;
  std::int32_t gain_initial_ = 1 << kGainFractionBits;
  std::int32_t inverse_initial_ = 1 << kGainFractionBits;
  std::int32_t gain_min_ = 0;
  std::int32_t gain_max_ = 0;
  std::int32_t max_step_ = 0;
  std::uint32_t floor_ = 1;
  int rate_shift_ = 10;
  int shift_base_ = 0;
  std::int64_t m_mean_ = 0;
  std::int64_t y_mean_ = 0;
  std::int64_t power_ = 0;
};

}  // namespace nanoservo
