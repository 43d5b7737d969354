#pragma once
// Test-signal injection generator: the periodic interference of Figs. 13, 17, 18 as a firmware
// signal source, added to the control signal ahead of the saturation
// (TrackingController::step(r, y, d)), the way a servo drive injects its test signals.
//
// Shapes (the simulator's [interference] table, sim/scenarios):
//   kPulse: a raised-cosine bump of width W once per period N,
//           d[i] = A·½(1 − cos(2π i/W)) for i < W, 0 for W ≤ i < N;
//   kSine:  d[i] = A·sin(2π i/N);
// with i = (n − S) mod N the sample index within the period, n counted from restart() (the
// first tracking sample), S = round(start_s·fs) samples of delay (d = 0 before),
// N = round(fs/f) and W = round(width_s·fs), 2 ≤ W ≤ N. kOff (the default) is no injection.
//
// Constant time: next() runs the same instructions in every sample (counters and gates are
// selects, the waveform comes from the integer unit sine of unit_waveforms.hpp: no libm, no
// division, bit-identical on the host and both MCUs). The phase restarts at 0 every period,
// from a 64-bit increment round(2^64/N) (sine) or round(2^64/W) (pulse), so it never drifts:
// the phase error at the end of a period is at most N/2 units of 2^-64 periods.
// Accuracy: the unit sine is within 2.95e-7 of sin (unit_waveforms.hpp), so |d − d_exact| ≤
// 2.95e-7·|A| plus, in F32, the float32 rounding of the product (2^-24 relative); a 0.5 V
// pulse is within 1.5e-7 V, 1/60 of a 20-bit DAC step over 10 V.
//
// Units: F32 volts; Q31 a fraction of the voltage full scale (ControllerScaling), |A| below it.
// configure() runs between samples and changes nothing unless the configuration is valid.
#include <cstdint>

#include "nanoservo/base/control_rate.hpp"
#include "nanoservo/numeric/formats.hpp"
#include "nanoservo/reference/unit_waveforms.hpp"

namespace nanoservo::reference {

enum class InjectionShape : std::uint8_t { kOff = 0, kPulse = 1, kSine = 2 };

// [[nodiscard]] on a declaration of its own: clang-format 14 misreads an attribute in the
// head of an enum definition.
enum class [[nodiscard]] InjectionStatus : std::uint8_t;
enum class InjectionStatus : std::uint8_t {
  kOk = 0,
  kNonFinite,       // a configuration value is NaN or infinite
  kBadShape,        // not one of InjectionShape
  kBadSampleRate,   // sample rate not > 0
  kBadFrequency,    // the period round(fs/f) is not in [2, 2^30] samples
  kBadWidth,        // pulse width round(width·fs) not in [2, period]
  kBadStart,        // start_s negative or beyond 2^31 samples
  kOutOfFullScale,  // Q31: |amplitude| not below the voltage full scale
  kBadFullScale,    // Q31: voltage full scale not > 0
};

struct InjectionConfig {
  InjectionShape shape = InjectionShape::kOff;
  float amplitude_v = 0.0F;
  float frequency_hz = 5.0F;  // pulse repetition or sine frequency
  float width_s = 0.004F;     // pulse only
  float start_s = 0.0F;       // delay after restart()
  float sample_rate_hz = static_cast<float>(kControlRateHz);
  float voltage_full_scale_v = 32.0F;  // Q31 only (ControllerScaling)
};

template <NumericFormat Format>
class InjectionGenerator {
 public:
  using Sample = typename Format::Sample;

  static constexpr InjectionStatus check(const InjectionConfig& c) {
    Derived d;
    return derive(c, d);
  }

  constexpr InjectionStatus configure(const InjectionConfig& c) {
    Derived d;
    const InjectionStatus status = derive(c, d);
    if (status != InjectionStatus::kOk) return status;
    config_ = c;
    derived_ = d;
    restart();
    return InjectionStatus::kOk;
  }

  // Between samples: the next sample is n = 0 (the delay starts again).
  constexpr void restart() {
    delay_ = derived_.start_samples;
    index_ = 0;
    phase_ = 0;
    last_ = Sample{};
  }

  constexpr bool enabled() const { return config_.shape != InjectionShape::kOff; }

  // One sample of d; constant time (counters, gate and wrap as masks, no data branch).
  // Returns 0 while off.
  constexpr Sample next() {
    const std::int32_t unit = unit_value();
    const auto waiting = static_cast<std::uint32_t>(delay_ != 0U);  // 1 during the delay
    const std::uint32_t running = waiting ^ 1U;
    const std::uint32_t following = index_ + 1U;
    const auto wrap = static_cast<std::uint32_t>(following == derived_.period_samples);
    const std::uint32_t gate =
        static_cast<std::uint32_t>(index_ < derived_.width_samples) & running;
    // While delayed, index_ and phase_ stay at 0; afterwards they advance and restart at 0
    // every period.
    const std::uint32_t advance = running & (wrap ^ 1U);
    index_ = following & (0U - advance);
    phase_ = (phase_ + derived_.increment) & (std::uint64_t{0} - advance);
    delay_ -= waiting;
    last_ = scale(unit & -static_cast<std::int32_t>(gate));
    return last_;
  }

  constexpr Sample last() const { return last_; }
  constexpr const InjectionConfig& config() const { return config_; }
  constexpr std::uint32_t period_samples() const { return derived_.period_samples; }
  constexpr std::uint32_t width_samples() const { return derived_.width_samples; }
  constexpr std::uint32_t start_samples() const { return derived_.start_samples; }

 private:
  struct Derived {
    std::uint32_t period_samples = 2;
    std::uint32_t width_samples = 0;  // 0 while off: the gate never opens
    std::uint32_t start_samples = 0;
    std::uint64_t increment = 0;
    bool pulse = false;
    float amplitude_per_unit = 0.0F;  // F32: A·2^-31
    std::int32_t amplitude_q31 = 0;   // Q31: A / v_fs
  };

  static constexpr bool finite(float v) { return v == v && v < 3.0e38F && v > -3.0e38F; }

  static constexpr std::uint32_t round_samples(double samples) {
    return static_cast<std::uint32_t>(samples + 0.5);
  }

  static constexpr InjectionStatus derive(const InjectionConfig& c, Derived& d) {
    if (!finite(c.amplitude_v) || !finite(c.frequency_hz) || !finite(c.width_s) ||
        !finite(c.start_s) || !finite(c.sample_rate_hz) || !finite(c.voltage_full_scale_v)) {
      return InjectionStatus::kNonFinite;
    }
    if (c.shape != InjectionShape::kOff && c.shape != InjectionShape::kPulse &&
        c.shape != InjectionShape::kSine) {
      return InjectionStatus::kBadShape;
    }
    d = Derived{};
    if (c.shape == InjectionShape::kOff) return InjectionStatus::kOk;
    if (!(c.sample_rate_hz > 0.0F)) return InjectionStatus::kBadSampleRate;
    const double fs = static_cast<double>(c.sample_rate_hz);
    constexpr double kMaxPeriod = 1073741824.0;  // 2^30 samples
    if (!(c.frequency_hz > 0.0F)) return InjectionStatus::kBadFrequency;
    const double period = fs / static_cast<double>(c.frequency_hz);
    if (!(period >= 1.5) || !(period < kMaxPeriod)) return InjectionStatus::kBadFrequency;
    d.period_samples = round_samples(period);
    d.pulse = c.shape == InjectionShape::kPulse;
    if (d.pulse) {
      const double width = static_cast<double>(c.width_s) * fs;
      if (!(width >= 1.5) || !(width < kMaxPeriod)) return InjectionStatus::kBadWidth;
      d.width_samples = round_samples(width);
      if (d.width_samples > d.period_samples) return InjectionStatus::kBadWidth;
    } else {
      d.width_samples = d.period_samples;
    }
    const double start = static_cast<double>(c.start_s) * fs;
    if (!(start >= 0.0) || !(start < 2147483648.0)) return InjectionStatus::kBadStart;
    d.start_samples = round_samples(start);
    // round(2^64 / samples), in two steps so the numerator fits 64 bits.
    const std::uint64_t cycle = d.pulse ? d.width_samples : d.period_samples;
    const std::uint64_t quotient = ~std::uint64_t{0} / cycle;
    const std::uint64_t remainder = ~std::uint64_t{0} - quotient * cycle + 1U;
    d.increment = quotient + (2U * remainder >= cycle ? 1U : 0U);
    if constexpr (std::same_as<Format, Q31>) {
      const float vfs = c.voltage_full_scale_v;
      if (!(vfs > 0.0F)) return InjectionStatus::kBadFullScale;
      const double fraction = static_cast<double>(c.amplitude_v) / static_cast<double>(vfs);
      constexpr double kLimit = 1.0 - 0x1p-30;  // the rounded Q31 amplitude stays in range
      if (!(fraction <= kLimit) || !(fraction >= -kLimit)) return InjectionStatus::kOutOfFullScale;
      const double scaled = fraction * 2147483648.0;
      d.amplitude_q31 = static_cast<std::int32_t>(scaled < 0.0 ? scaled - 0.5 : scaled + 0.5);
    } else {
      d.amplitude_per_unit = c.amplitude_v * 0x1p-31F;
    }
    return InjectionStatus::kOk;
  }

  // The unit waveform of the current phase in Q31: sin (sine) or ½(1 − cos) (pulse).
  constexpr std::int32_t unit_value() const {
    const auto phase32 = static_cast<std::uint32_t>(phase_ >> 32U);
    if (derived_.pulse) {
      const std::int32_t cosine = unit_sine_q31(phase32 + 0x40000000U);  // cos = sin(· + π/2)
      return static_cast<std::int32_t>(((std::int64_t{1} << 31) - cosine) >> 1);  // ≤ 2^31 − 1
    }
    return unit_sine_q31(phase32);
  }

  constexpr Sample scale(std::int32_t unit) const {
    if constexpr (std::same_as<Format, Q31>) {
      const std::int64_t product =
          std::int64_t{derived_.amplitude_q31} * unit + (std::int64_t{1} << 30);
      return static_cast<std::int32_t>(product >> 31);  // |A| < 1, |unit| < 1: no overflow
    } else {
      return static_cast<float>(unit) * derived_.amplitude_per_unit;
    }
  }

  InjectionConfig config_{};
  Derived derived_{};
  std::uint32_t delay_ = 0;
  std::uint32_t index_ = 0;
  std::uint64_t phase_ = 0;
  Sample last_{};
};

}  // namespace nanoservo::reference
