#pragma once
// The control structure of Fig. 3: stabilizer K, internal-model unit, actuator saturation (11),
// dead zone (12) and the antiwindup filters θ1, θ2 (26), (37), one step per sample.
//
// Step order (tools/design/README.md, "Discrete realization"; coefficients.hpp), with u_d and y_d
// the values the θ filters produced at the end of the previous step (they store z·θ, so there is no
// algebraic loop):
//   y_lin = y + y_d                      (Fig. 3, the disturbance-filter correction)
//   e     = r - y_lin
//   u_lin = K e
//   u     = A_d/Λ_d (u_lin - u_d) + u_b  (internal-model unit (1 - F)^-1, F = F1·F2)
//         (+ d with step(r, y, d): a test signal injected ahead of the saturation, below)
//   u_m   = sat(u) in [σ1, σ2]           (11), branch-free min/max
//   ũ     = u - u_m                      (12)
//   u_d   ← z·θ1 ũ   (robust only, 0 otherwise)
//   y_d   ← z·θ2 ũ   (robust), z·G_m ũ (W-P with M = I), 0 (none)
// Mode none drops both θ paths, so every saturation winds up the internal model (Fig. 17).
// W-P uses M = I, the IMC choice: u_d = (M - I) ũ = 0 and y_d = G_m M ũ = G_m ũ, which needs
// no extra filter design and makes W-P differ from robust AW only through θ̃1 (29).
// Adaptive is the internal-model control of tools/design/README.md, "Adaptive internal-model
// control": the IMC filter Q = ĝ⁻¹·C/(1 + C·G_m) realized as C in feedback around the model,
// which is W-P's structure with the model G̃ = ĝ·G_m and the command scaled by ĥ ≈ 1/ĝ:
//   u     = ĥ·A_d/Λ_d (u_lin) + u_b (+ d)
//   y_d   ← ĝ·z·G_m ũ,   m ← z·G_m u_m   (theta2_wp's sections, two states; u_m is the
//                                           plant's input, d included)
//   ĝ, ĥ  ← the estimator's update from (m, y) (model_gain_estimator.hpp)
//
// Units. F32: positions in µm, voltages in V; the float cascades carry the physical gains.
// Q31: every signal is a fraction of its ControllerScaling full scale; r, y, y_d, y_lin of the
// position full scale, e of the error full scale, all voltages of the voltage full scale. The
// Q31 cascades act on these normalized signals (K is scaled by e_fs/v_fs, θ2 by v_fs/p_fs, ...);
// `nanoservo design` emits them that way. e = (r - y_lin) * p_fs/e_fs is a saturating shift, so
// p_fs/e_fs must be a power of two in [1, 2^30].
//
// Bumpless changes, only between samples:
//  - set_mode() keeps the states of K and of the internal model (the linear tracking controller
//    runs on undisturbed) and clears the θ states and u_d, y_d. While ũ has stayed 0 since
//    the θ states were last cleared, the θ outputs are exactly zero in every mode, so a switch
//    then leaves the DAC sequence identical to not switching at all (tests Bumpless.*). After
//    a saturation the θ states decay but need not reach zero: float32 robust settles into a
//    limit cycle near 1e-36 under flush-to-zero (numeric/README.md, "Float environment").
//  - configure() while running clears all filter states and starts a transfer offset u_b at the
//    last DAC command; u_b decays by (1 - 2^-7) per sample (τ = 128 samples, 6.4 ms at 20 kHz),
//    so the command continues from where it was and the new controller takes over smoothly.
//    With u_b = 0 (first configure, or after reset()) the loop is exactly Fig. 3.
//
// Test-signal injection (the periodic interference of Figs. 13, 17, 18, or any excitation a
// servo engineer applies to the control signal): step(r, y, d) adds d to u ahead of the
// saturation, exactly where the paper's model adds its interference, so u_m = sat(u + d) and
// the dead zone ũ = u - u_m, hence θ1 and θ2, see the clipping d causes. Everything the loop
// does with u then holds with d included; Lemma 2 (13) becomes y_lin = G_A u_lin + G_m d (d is
// an input disturbance at the plant, the antiwindup removes only what the saturation takes
// away). step(r, y) is the step without that input: it has no add and no parameter, so a
// controller that never injects pays nothing for the feature.
//
// Constant time: for given coefficients and mode the step runs the same instructions for any
// data; clamps and saturations are min/max selects (on the MCU, checked under QEMU). On 64-bit
// hosts the Q31 saturations (kernel clamps and the int32 saturations, never the σ1/σ2 clamp of u)
// are predicted branches with the same values, slower only in a sample that saturates
// (wide_arithmetic.hpp, clamp_counted). Overflow: F32 keeps a sticky nonfinite flag
// and u_m finite (a NaN u yields σ2's clamp side via min/max ordering, the supervisor then
// ramps to safe). The flag probes u only: a non-finite e makes u non-finite in the same step
// (K's first operation on e, p0*e + s1, and the internal model's on u_lin - u_d propagate it),
// a non-finite u_d or y_d (θ outputs) does so in the next step through u_lin - u_d or
// y_lin, e, and a non-finite state reaches its cascade's output within two samples
// (section_f32.hpp). So no command computed from a non-finite value reaches the DAC: the step
// whose u is non-finite is the one that latches the flag. Q31 saturates and counts every
// clamp inside a kernel or on an intermediate sum (saturation_count) and, separately, clips of
// e at the error full scale (error_clip_count).
//
// Signals (signals()): F32 stores r, y, y_d, u_d, u_lin, u, u_m in the step and derives
// y_lin = y + y_d, e = r - y_lin and ũ = u - u_m when they are read, with the same float32
// operations the step performs on the same operands, so they are bit-identical to the values
// the step used; the ISR does not spend three stores on signals only telemetry reads. Q31
// stores all of them (e carries the clip of the error full scale).
#include <cstdint>

#include "nanoservo/control/coefficients.hpp"
#include "nanoservo/control/controller_layout.hpp"
#include "nanoservo/control/model_gain_estimator.hpp"
#include "nanoservo/control/signals.hpp"
#include "nanoservo/numeric/cascade.hpp"
#include "nanoservo/numeric/fixed_cascade.hpp"
#include "nanoservo/numeric/formats.hpp"
#include "nanoservo/numeric/wide_arithmetic.hpp"

namespace nanoservo {

// [[nodiscard]] on a declaration of its own: clang-format 14 misreads an attribute in the
// head of an enum definition.
enum class [[nodiscard]] ConfigureStatus : std::uint8_t;
enum class ConfigureStatus : std::uint8_t {
  kOk = 0,
  kBadK = 1,
  kBadInternalModel = 2,
  kBadTheta1 = 3,
  kBadTheta2 = 4,
  kBadTheta2Wp = 5,
  kBadSaturationBounds = 6,  // σ1 >= σ2, not finite, or (Q31) outside the voltage full scale
  kBadScaling = 7,           // Q31 full scales not positive powers of two with p_fs/e_fs <= 2^30
  kBadAdaptiveModel = 8,     // adaptive_parameters_valid() fails, or (Q31) R_min off its range
};

namespace detail {

// Exponent k with v == 2^k for a positive power of two, else -1000.
constexpr int power_of_two_exponent(float v) {
  if (!(v > 0.0F) || v > 1.0e30F) return -1000;
  int k = 0;
  float x = v;
  while (x >= 2.0F) {
    x *= 0.5F;
    ++k;
  }
  while (x < 1.0F) {
    x *= 2.0F;
    --k;
  }
  return x == 1.0F ? k : -1000;
}

inline constexpr std::int64_t kQ31One = std::int64_t{1} << 31;

}  // namespace detail

// Layout: kAnyControllerLayout (default) accepts coefficients of any shape and runs run-time
// cascades; controller_layout_of(<generated controller>) fixes the shape at compile time, which
// unrolls every block (same results, fewer instructions) and makes configure() reject
// coefficients of another shape with the status of the first block that differs.
template <NumericFormat Format, ControllerLayout Layout = kAnyControllerLayout>
class TrackingController {
 public:
  using Sample = typename Format::Sample;
  using Section = typename numeric::FormatTraits<Format>::Section;
  using Coefficients = ControllerCoefficients<Section>;
  using Estimator = ModelGainEstimator<Format>;

  // Validates everything first; on any error nothing changes and the status names the block.
  ConfigureStatus configure(const Coefficients& c) {
    if (!acceptable(Layout.k, c.k)) return ConfigureStatus::kBadK;
    if (!acceptable(Layout.internal_model, c.internal_model)) {
      return ConfigureStatus::kBadInternalModel;
    }
    if (!acceptable(Layout.theta1, c.theta1)) return ConfigureStatus::kBadTheta1;
    if (!acceptable(Layout.theta2, c.theta2)) return ConfigureStatus::kBadTheta2;
    if (!acceptable(Layout.theta2_wp, c.theta2_wp)) return ConfigureStatus::kBadTheta2Wp;
    if (!(c.sigma1_v < c.sigma2_v) || !(c.sigma1_v > -1.0e30F) || !(c.sigma2_v < 1.0e30F)) {
      return ConfigureStatus::kBadSaturationBounds;
    }
    int error_shift = 0;
    Sample sigma1{};
    Sample sigma2{};
    if constexpr (std::same_as<Format, Q31>) {
      const int p = detail::power_of_two_exponent(c.scaling.position_full_scale_um);
      const int e = detail::power_of_two_exponent(c.scaling.error_full_scale_um);
      const int v = detail::power_of_two_exponent(c.scaling.voltage_full_scale_v);
      if (p == -1000 || e == -1000 || v == -1000 || p - e < 0 || p - e > 30) {
        return ConfigureStatus::kBadScaling;
      }
      error_shift = p - e;
      const float vfs = c.scaling.voltage_full_scale_v;
      if (!(c.sigma1_v >= -vfs) || !(c.sigma2_v < vfs)) {
        return ConfigureStatus::kBadSaturationBounds;
      }
      sigma1 = to_q31(c.sigma1_v / vfs);
      sigma2 = to_q31(c.sigma2_v / vfs);
    } else {
      sigma1 = c.sigma1_v;
      sigma2 = c.sigma2_v;
    }
    if (!adaptive_parameters_valid(c.adaptive)) return ConfigureStatus::kBadAdaptiveModel;
    Estimator estimator;
    int model_shift = 0;
    if constexpr (std::same_as<Format, Q31>) {
      if (!estimator.configure(c.adaptive, c.scaling.position_full_scale_um)) {
        return ConfigureStatus::kBadAdaptiveModel;
      }
      const float a1 = c.sigma1_v < 0.0F ? -c.sigma1_v : c.sigma1_v;
      const float a2 = c.sigma2_v < 0.0F ? -c.sigma2_v : c.sigma2_v;
      float reach = c.adaptive.model_input_bound_v;
      while (reach < (a1 > a2 ? a1 : a2) && model_shift < 30) {
        reach *= 2.0F;
        ++model_shift;
      }
    } else {
      estimator.configure(c.adaptive);
    }
    // All checks passed: from here on nothing can fail. Each cascade's configure() returns kOk,
    // since acceptable() above ran its layout and validate() checks on the same coefficients.
    static_cast<void>(k_.configure(c.k));
    static_cast<void>(internal_model_.configure(c.internal_model));
    static_cast<void>(theta1_.configure(c.theta1));
    static_cast<void>(theta2_.configure(c.theta2));
    static_cast<void>(theta2_wp_.configure(c.theta2_wp));
    static_cast<void>(model_.configure(c.theta2_wp));
    estimator_ = estimator;
    model_shift_ = model_shift;
    error_shift_ = error_shift;
    sigma1_ = sigma1;
    sigma2_ = sigma2;
    const Sample last_command = signals_.u_m;
    const bool was_configured = configured_;
    clear_state();
    start_transfer(was_configured ? last_command : Sample{});
    configured_ = true;
    return ConfigureStatus::kOk;
  }

  // Between samples only. Keeps K and the internal model running; clears θ1, θ2, u_d, y_d.
  void set_mode(AntiwindupMode mode) {
    mode_ = mode;
    clear_antiwindup_state();
  }

  AntiwindupMode mode() const { return mode_; }

  // Clears all filter states, signals, counters, the nonfinite flag and the transfer offset.
  void reset() {
    clear_state();
    start_transfer(Sample{});
    saturations_ = 0;
    error_clips_ = 0;
    nonfinite_probe_ = 0.0F;
  }

  // One sample of Fig. 3; returns u_m, the DAC command. configure() must have succeeded.
  // Always inlined down to the kernels: the caller (the ISR, or a benchmark wrapper) holds the
  // step body, so one call is the whole call overhead; -Os would otherwise keep an inner call.
  [[gnu::always_inline]] inline Sample step(Sample reference, Sample measured_position) {
    if constexpr (std::same_as<Format, Q31>) {
      return step_q31<false>(reference, measured_position, 0);
    } else {
      return step_f32<false>(reference, measured_position, 0.0F);
    }
  }

  // The same sample with a test signal injected ahead of the saturation (header comment):
  // u = A_d/Λ_d (u_lin - u_d) + u_b + d, in the format's voltage units (F32 volts, Q31 a
  // fraction of the voltage full scale). With d = 0 every signal equals step(r, y)'s.
  [[gnu::always_inline]] inline Sample step(Sample reference, Sample measured_position,
                                            Sample injection) {
    if constexpr (std::same_as<Format, Q31>) {
      return step_q31<true>(reference, measured_position, injection);
    } else {
      return step_f32<true>(reference, measured_position, injection);
    }
  }

  // The signals of the last step (F32 derives y_lin, e and ũ here; header comment).
  LoopSignals<Sample> signals() const {
    LoopSignals<Sample> s = signals_;
    if constexpr (!std::same_as<Format, Q31>) {
      s.y_lin = s.y + s.y_d;
      s.e = s.r - s.y_lin;
      s.u_tilde = s.u - s.u_m;
    }
    return s;
  }
  // r, y and u of the last step, stored in both formats: a reader that needs only these skips
  // signals()' copy of all ten fields.
  Sample reference() const { return signals_.r; }
  Sample measured_position() const { return signals_.y; }
  Sample command() const { return signals_.u; }
  std::uint32_t saturation_count() const { return saturations_; }
  std::uint32_t error_clip_count() const { return error_clips_; }
  bool nonfinite() const { return !(nonfinite_probe_ == 0.0F); }
  bool configured() const { return configured_; }
  // ĝ, the adaptive model gain (gain_initial outside the adaptive mode).
  float model_gain() const { return estimator_.gain(); }

 private:
  static constexpr bool acceptable(const numeric::CascadeLayout& layout,
                                   const CascadeCoefficients<Section>& c) {
    if (Layout.fixed && !numeric::matches(layout, c)) return false;
    return numeric::validate(c) == numeric::QuantizeStatus::kOk;
  }

  static std::int32_t to_q31(float fraction) {
    const double scaled = static_cast<double>(fraction) * static_cast<double>(detail::kQ31One);
    const double clamped = scaled > 2147483647.0 ? 2147483647.0 : scaled;
    return static_cast<std::int32_t>(clamped < -2147483648.0 ? -2147483648.0 : clamped);
  }

  void clear_antiwindup_state() {
    theta1_.reset();
    theta2_.reset();
    theta2_wp_.reset();
    model_.reset();
    estimator_.reset();
    model_next_ = Sample{};
    u_d_next_ = Sample{};
    y_d_next_ = Sample{};
  }

  void clear_state() {
    k_.reset();
    internal_model_.reset();
    clear_antiwindup_state();
    signals_ = LoopSignals<Sample>{};
  }

  void start_transfer(Sample command) {
    if constexpr (std::same_as<Format, Q31>) {
      transfer_wide_ = static_cast<std::int64_t>(command) * (std::int64_t{1} << 32);
    } else {
      transfer_ = command;
    }
  }

  // y_lin, e and ũ are locals here (not stored, signals() derives them). The mode is the only
  // run-time branch, taken once at the internal model's output; robust is tested first (its
  // path skips the others).
  template <bool kInject>
  [[gnu::always_inline]] inline float step_f32(float r, float y, [[maybe_unused]] float d) {
    LoopSignals<float>& s = signals_;
    s.r = r;
    s.y = y;
    const float y_d = y_d_next_;
    const float u_d = u_d_next_;
    s.y_d = y_d;
    s.u_d = u_d;
    const float y_lin = y + y_d;
    const float e = r - y_lin;
    const float u_lin = k_.step(e);
    s.u_lin = u_lin;
    const float v = internal_model_.step(u_lin - u_d);
    if (mode_ == AntiwindupMode::kRobust) return finish_f32<kInject, AntiwindupMode::kRobust>(v, d);
    if (mode_ == AntiwindupMode::kWestonPostlethwaite) {
      return finish_f32<kInject, AntiwindupMode::kWestonPostlethwaite>(v, d);
    }
    if (mode_ == AntiwindupMode::kAdaptive) {
      return finish_f32<kInject, AntiwindupMode::kAdaptive>(v, d);
    }
    return finish_f32<kInject, AntiwindupMode::kNone>(v, d);
  }

  // u from the internal model's output v, the saturation and the mode's antiwindup filters.
  template <bool kInject, AntiwindupMode kMode>
  [[gnu::always_inline]] inline float finish_f32(float v, [[maybe_unused]] float d) {
    constexpr float kTransferDecay = 1.0F - 1.0F / 128.0F;
    LoopSignals<float>& s = signals_;
    float u = 0.0F;
    if constexpr (kMode == AntiwindupMode::kAdaptive) {
      u = estimator_.inverse_gain() * v + transfer_;
    } else {
      u = v + transfer_;
    }
    if constexpr (kInject) u = u + d;
    s.u = u;
    transfer_ *= kTransferDecay;
    // Argument order makes a NaN u clamp to σ2 (std::min returns its first argument unless the
    // second compares less), so the command stays finite.
    const float upper = u < sigma2_ ? u : sigma2_;
    const float u_m = upper > sigma1_ ? upper : sigma1_;
    s.u_m = u_m;
    // One sticky test per step, without a compare: (0 + u) - u is exactly +0 for a finite u
    // and NaN for ±inf or NaN, and NaN stays (why u alone suffices: header comment). Before the
    // mode dispatch, so each mode's path ends the step without a jump back.
    nonfinite_probe_ = (nonfinite_probe_ + u) - u;
    const float u_tilde = u - u_m;
    if constexpr (kMode == AntiwindupMode::kRobust) {
      u_d_next_ = theta1_.step(u_tilde);
      y_d_next_ = theta2_.step(u_tilde);
    } else if constexpr (kMode == AntiwindupMode::kWestonPostlethwaite) {
      y_d_next_ = theta2_wp_.step(u_tilde);
    } else if constexpr (kMode == AntiwindupMode::kAdaptive) {
      const float y_model = theta2_wp_.step(u_tilde);
      // The estimate's own probe: a non-finite candidate is clamped to a finite ĝ, so u alone
      // would not show it.
      const float candidate = estimator_.update(model_next_, s.y);
      nonfinite_probe_ = (nonfinite_probe_ + candidate) - candidate;
      model_next_ = model_.step(u_m);
      y_d_next_ = estimator_.gain() * y_model;
    }
    return u_m;
  }

  template <bool kInject>
  [[gnu::always_inline]] inline std::int32_t step_q31(std::int32_t r, std::int32_t y,
                                                      [[maybe_unused]] std::int32_t d) {
    // Adaptive runs in a function of its own: inlined here, its registers and spills cost the
    // other modes' steps 12 to 17 instructions on ARMv7-M (`nanoservo bench`).
    if (mode_ == AntiwindupMode::kAdaptive) return step_adaptive_q31<kInject>(r, y, d);
    LoopSignals<std::int32_t>& s = signals_;
    // The saturation count in a local for the step: the section kernels write memory through
    // pointers the compiler cannot tell apart from saturations_, so it would store and reload
    // the member around each of them.
    std::uint32_t saturations = saturations_;
    const std::int32_t u_im = front_q31(r, y, saturations);
    const std::int64_t u_b = (transfer_wide_ + (std::int64_t{1} << 31)) >> 32;
    if constexpr (kInject) {
      // one clamp of the whole sum
      s.u = numeric::saturate_to_q31(std::int64_t{u_im} + u_b + d, saturations);
    } else {
      // u_b is an int32: |transfer_wide_| <= 2^63 - 2^32 (a Q31 command times 2^32, decaying).
      s.u = numeric::add_saturating_q31(u_im, static_cast<std::int32_t>(u_b), saturations);
    }
    transfer_wide_ -= transfer_wide_ >> 7;
    const std::int32_t upper = s.u < sigma2_ ? s.u : sigma2_;
    s.u_m = upper > sigma1_ ? upper : sigma1_;
    s.u_tilde = numeric::subtract_saturating_q31(s.u, s.u_m, saturations);
    step_antiwindup_q31(s.u_tilde, saturations);
    saturations_ = saturations;
    return s.u_m;
  }

  // r, y to the internal model's output: y_lin, e, K and A_d/Λ_d, the part every mode shares.
  [[gnu::always_inline]] inline std::int32_t front_q31(std::int32_t r, std::int32_t y,
                                                       std::uint32_t& saturations) {
    LoopSignals<std::int32_t>& s = signals_;
    s.r = r;
    s.y = y;
    s.y_d = y_d_next_;
    s.u_d = u_d_next_;
    s.y_lin = numeric::add_saturating_q31(y, s.y_d, saturations);
    // (r - y_lin) * 2^(p - e): |r - y_lin| < 2^32 and the shift is at most 30.
    s.e =
        numeric::shifted_difference_saturating_q31(r, s.y_lin, error_shift_amount(), error_clips_);
    s.u_lin = k_.step(s.e, saturations);
    return internal_model_.step(numeric::subtract_saturating_q31(s.u_lin, s.u_d, saturations),
                                saturations);
  }

  unsigned error_shift_amount() const { return static_cast<unsigned>(error_shift_); }

  // Robust is tested first (its path skips the other test).
  [[gnu::always_inline]] inline void step_antiwindup_q31(std::int32_t u_tilde,
                                                         std::uint32_t& saturations) {
    if (mode_ == AntiwindupMode::kRobust) {
      u_d_next_ = theta1_.step(u_tilde, saturations);
      y_d_next_ = theta2_.step(u_tilde, saturations);
    } else if (mode_ == AntiwindupMode::kWestonPostlethwaite) {
      y_d_next_ = theta2_wp_.step(u_tilde, saturations);
    }
  }

  // The adaptive step: u = ĥ·v + u_b (+ d), ĥ·v a 2^-29 product, floored, inside the one clamp
  // of u; then y_d ← ĝ·z·G_m ũ, the estimator's update and m ← z·G_m u_m.
  template <bool kInject>
  [[gnu::noinline]] std::int32_t step_adaptive_q31(std::int32_t r, std::int32_t y,
                                                   [[maybe_unused]] std::int32_t d) {
    LoopSignals<std::int32_t>& s = signals_;
    std::uint32_t saturations = saturations_;
    const std::int32_t u_im = front_q31(r, y, saturations);
    const std::int64_t u_b = (transfer_wide_ + (std::int64_t{1} << 31)) >> 32;
    const std::int64_t scaled =
        (std::int64_t{estimator_.inverse_units()} * u_im) >> Estimator::kGainFractionBits;
    s.u = numeric::saturate_to_q31(scaled + u_b + (kInject ? d : 0), saturations);
    transfer_wide_ -= transfer_wide_ >> 7;
    const std::int32_t upper = s.u < sigma2_ ? s.u : sigma2_;
    s.u_m = upper > sigma1_ ? upper : sigma1_;
    s.u_tilde = numeric::subtract_saturating_q31(s.u, s.u_m, saturations);
    const std::int32_t y_model = theta2_wp_.step(s.u_tilde, saturations);
    estimator_.update(model_next_, s.y);
    // u_m / 2^s within the model's input bound; the output shift back is exact or counted.
    const std::int32_t model_output = model_.step(s.u_m >> model_shift_, saturations);
    model_next_ =
        numeric::saturate_to_q31(std::int64_t{model_output} * (1 << model_shift_), saturations);
    y_d_next_ = numeric::saturate_to_q31(
        (std::int64_t{estimator_.gain_units()} * y_model) >> Estimator::kGainFractionBits,
        saturations);
    saturations_ = saturations;
    return s.u_m;
  }

  numeric::CascadeFor<Format, Layout.fixed, Layout.k> k_;
  numeric::CascadeFor<Format, Layout.fixed, Layout.internal_model> internal_model_;
  numeric::CascadeFor<Format, Layout.fixed, Layout.theta1> theta1_;
  numeric::CascadeFor<Format, Layout.fixed, Layout.theta2> theta2_;
  numeric::CascadeFor<Format, Layout.fixed, Layout.theta2_wp> theta2_wp_;
  LoopSignals<Sample> signals_{};
  Sample u_d_next_{};
  Sample y_d_next_{};
  Sample sigma1_{};
  Sample sigma2_{};
  float transfer_ = 0.0F;           // F32 transfer offset u_b, volts
  float nonfinite_probe_ = 0.0F;    // +0 while every step was finite, NaN after (F32)
  std::int64_t transfer_wide_ = 0;  // Q31 transfer offset u_b, Q31 * 2^32
  int error_shift_ = 0;
  std::uint32_t saturations_ = 0;
  std::uint32_t error_clips_ = 0;
  AntiwindupMode mode_ = AntiwindupMode::kRobust;
  bool configured_ = false;
  // The adaptive mode's state last: the members above keep the offsets the other modes' steps
  // address with short immediates (placed before them, they cost the Q31 robust step 17
  // instructions on ARMv7-M; `nanoservo bench`).
  numeric::CascadeFor<Format, Layout.fixed, Layout.theta2_wp> model_;  // G_m u_m, adaptive
  Estimator estimator_{};
  Sample model_next_{};  // m of the next step, adaptive
  int model_shift_ = 0;  // Q31 adaptive model input shift s (AdaptiveModelParameters)
};

}  // namespace nanoservo
