// Closed-loop structural identities of Fig. 3 with the plant stub of nanoservo/testing/test_loop.hpp:
//  - without saturation, robust, W-P and none give bit-identical outputs;
//  - y_lin = G_A,d u_lin (Lemma 2, (13)) sample by sample while the actuator saturates, to
//    rounding error: the residual equals the propagation of the measured per-block rounding
//    errors (and, in Q31, stays below the 1.2 nm encoder resolution).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <vector>

#include "nanoservo/control/tracking_controller.hpp"
#include "nanoservo/reference/injection_generator.hpp"
#include "nanoservo/testing/reference_filters.hpp"
#include "nanoservo/testing/test_loop.hpp"

namespace nanoservo {
namespace {

using testing::ReferenceCascade;

constexpr std::size_t kSteps = 20000;  // 1 s
constexpr long double kQ31 = 2147483648.0L;

// Converts between physical units and the format's samples.
struct F32Units {
  static float position(long double um) { return static_cast<float>(um); }
  static float voltage(long double v) { return static_cast<float>(v); }
  static long double volts(float v) { return v; }
  static long double um(float p) { return p; }
  static long double value(float s) { return s; }  // a sample in its cascade's units
};
struct Q31Units {
  static std::int32_t position(long double um) {
    return static_cast<std::int32_t>(std::llround(um / testing::kPositionFs * kQ31));
  }
  static long double volts(std::int32_t v) { return v / kQ31 * testing::kVoltageFs; }
  static long double um(std::int32_t p) { return p / kQ31 * testing::kPositionFs; }
  static long double value(std::int32_t s) { return s / kQ31; }
};

template <class Format>
auto make_coefficients(float sigma2) {
  if constexpr (std::same_as<Format, F32>) {
    return testing::controller_f32(sigma2);
  } else {
    return testing::controller_q31(sigma2);
  }
}

template <class Format>
using UnitsOf = std::conditional_t<std::same_as<Format, F32>, F32Units, Q31Units>;

template <class Format>
std::vector<typename Format::Sample> run_loop(AntiwindupMode mode, float sigma2,
                                              std::size_t* saturated_samples = nullptr) {
  using U = UnitsOf<Format>;
  TrackingController<Format> c;
  EXPECT_EQ(c.configure(make_coefficients<Format>(sigma2)), ConfigureStatus::kOk);
  c.set_mode(mode);
  testing::PlantStub plant;
  std::vector<typename Format::Sample> out;
  std::size_t saturated = 0;
  for (std::size_t n = 0; n < kSteps; ++n) {
    const long double y = plant.output();
    const auto u_m = c.step(U::position(testing::reference_um(n)), U::position(y));
    plant.commit(y, U::volts(u_m));
    out.push_back(u_m);
    saturated += c.signals().u_tilde != 0 ? 1U : 0U;
  }
  if (saturated_samples != nullptr) *saturated_samples = saturated;
  return out;
}

template <class Format>
void expect_modes_identical_without_saturation() {
  std::size_t saturated = 1;
  const auto robust = run_loop<Format>(AntiwindupMode::kRobust, 30.0F, &saturated);
  EXPECT_EQ(saturated, 0U);
  const auto wp = run_loop<Format>(AntiwindupMode::kWestonPostlethwaite, 30.0F);
  const auto none = run_loop<Format>(AntiwindupMode::kNone, 30.0F);
  EXPECT_EQ(robust, wp);
  EXPECT_EQ(robust, none);
  // The loop really tracks: the command follows the 45 µm / 16 µm/V sinusoid.
  const auto [lo, hi] = std::minmax_element(robust.end() - 500, robust.end());
  EXPECT_GT(UnitsOf<Format>::volts(*hi) - UnitsOf<Format>::volts(*lo), 4.0L);
}

TEST(ClosedLoop, F32ModesIdenticalWithoutSaturation) {
  expect_modes_identical_without_saturation<F32>();
}
TEST(ClosedLoop, Q31ModesIdenticalWithoutSaturation) {
  expect_modes_identical_without_saturation<Q31>();
}

struct IdentityResult {
  long double max_residual_um = 0;     // |y_lin - G_A u_lin|
  long double max_unexplained_um = 0;  // |residual - propagated block rounding errors|
  std::size_t saturated_samples = 0;
  long double max_u_tilde_v = 0;
};

// Runs the loop with σ2 = 5 V (the 50 µm + 45 µm sinusoid needs ~5.9 V) and evaluates Lemma 2.
// Each block is shadowed by a long-double cascade fed with the block's actual inputs, which
// gives its rounding error ε; with exact block algebra the identity residual must equal
//   G_A (ε_sub - ε_1) + G_m (ε_IM + ε_dz) + ε_2 + ε_add      (derivation in the report)
// where ε_sub, ε_dz, ε_add are the roundings of u_lin - u_d, u - u_m and y + y_d.
// With a test signal d injected ahead of the saturation (step(r, y, d), pulse amplitude
// `injection_v`) the identity becomes y_lin = G_A u_lin + G_m d: d reaches the plant like an
// input disturbance and the antiwindup removes only what the saturation takes away; ε_IM then
// also holds the rounding of the added d. `with_gm_d = false` leaves G_m d out of the identity
// (negative control).
template <class Format>
IdentityResult lemma2(AntiwindupMode mode, float injection_v = 0.0F, bool with_gm_d = true) {
  using U = UnitsOf<Format>;
  constexpr bool kQ = std::same_as<Format, Q31>;
  const auto coefficients = make_coefficients<Format>(5.0F);
  TrackingController<Format> c;
  EXPECT_EQ(c.configure(coefficients), ConfigureStatus::kOk);
  c.set_mode(mode);
  ReferenceCascade<long double> im(coefficients.internal_model);
  ReferenceCascade<long double> th1(coefficients.theta1);
  ReferenceCascade<long double> th2(mode == AntiwindupMode::kRobust ? coefficients.theta2
                                                                    : coefficients.theta2_wp);
  // In cascade units: Q31 positions are fractions of p_fs, voltages of v_fs.
  const long double g_scale = kQ ? testing::kVoltageFs / testing::kPositionFs : 1.0L;
  testing::NominalLinearResponse nominal, prop_sub_1;
  nominal.gain = prop_sub_1.gain = testing::kPlantB * g_scale;
  testing::PlantFilter prop_im_dz;
  prop_im_dz.gain = g_scale;
  testing::PlantFilter injection_response;  // G_m d
  injection_response.gain = g_scale;
  reference::InjectionConfig pulse;
  pulse.shape = reference::InjectionShape::kPulse;
  pulse.amplitude_v = injection_v;
  pulse.frequency_hz = 40.0F;
  pulse.width_s = 0.004F;
  pulse.start_s = 0.1F;
  pulse.voltage_full_scale_v = static_cast<float>(testing::kVoltageFs);
  reference::InjectionGenerator<Format> generator;
  EXPECT_EQ(generator.configure(pulse), reference::InjectionStatus::kOk);
  testing::PlantStub plant;
  long double u_d_exact = 0, y_d_exact = 0;
  IdentityResult r;
  const long double to_um = kQ ? testing::kPositionFs : 1.0L;
  for (std::size_t n = 0; n < kSteps; ++n) {
    const long double y = plant.output();
    const auto y_sample = U::position(y);
    const auto d = generator.next();
    const auto r_sample = U::position(testing::reference_um(n));
    const auto u_m =
        injection_v == 0.0F ? c.step(r_sample, y_sample) : c.step(r_sample, y_sample, d);
    plant.commit(y, U::volts(u_m));
    const auto& s = c.signals();
    const long double u_lin = U::value(s.u_lin), u_d = U::value(s.u_d);
    const long double eps_1 = mode == AntiwindupMode::kRobust ? u_d - u_d_exact : 0;
    const long double eps_2 = mode == AntiwindupMode::kNone ? 0 : U::value(s.y_d) - y_d_exact;
    const auto v = static_cast<typename Format::Sample>(s.u_lin - s.u_d);
    const long double eps_sub = U::value(v) - (u_lin - u_d);
    const long double eps_im = U::value(s.u) - (im.step(U::value(v)) + U::value(d));
    const long double eps_dz = U::value(s.u_tilde) - (U::value(s.u) - U::value(s.u_m));
    // ε_add includes the measurement's own rounding: y enters the controller as y_sample.
    const long double y_value = kQ ? y / testing::kPositionFs : y;
    const long double eps_add = U::value(s.y_lin) - (y_value + U::value(s.y_d));
    u_d_exact = th1.step(U::value(s.u_tilde));
    y_d_exact = th2.step(U::value(s.u_tilde));
    const long double gm_d = injection_response.step(U::value(d));
    const long double residual =
        U::value(s.y_lin) - nominal.step(u_lin) - (with_gm_d ? gm_d : 0.0L);
    const long double predicted =
        prop_sub_1.step(eps_sub - eps_1) + prop_im_dz.step(eps_im + eps_dz) + eps_2 + eps_add;
    r.max_residual_um = std::max(r.max_residual_um, std::fabs(residual) * to_um);
    r.max_unexplained_um = std::max(r.max_unexplained_um, std::fabs(residual - predicted) * to_um);
    r.saturated_samples += s.u_tilde != 0 ? 1U : 0U;
    r.max_u_tilde_v = std::max(r.max_u_tilde_v, std::fabs(U::volts(s.u_tilde)));
  }
  return r;
}

void print(const char* what, const IdentityResult& r) {
  std::printf(
      "%-22s max|y_lin - G_A u_lin| %.3Le um, unexplained %.3Le um, saturated %zu of %zu, "
      "max|u~| %.3Lf V\n",
      what, r.max_residual_um, r.max_unexplained_um, r.saturated_samples, kSteps, r.max_u_tilde_v);
}

// Long-double shadows and propagation: 2^-64 per operation through ||G_A||_1 over 1 s
// (~1e6 for the undamped internal model) on signals of ~10: ~1e-12; 1e-9 µm leaves margin.
constexpr long double kUnexplainedToleranceUm = 1e-9L;
// The encoder resolves 1.2 nm (tools/design/README.md, "Encoder"). The Q31 residual stays below it
// over 1 s; the float32 one need not: G_A's undamped internal-model poles integrate θ1's float
// rounding (2^-24 of volts) without bound in this open-loop identity, which the stable closed loop
// never sees. The float32 residual is reported, and it is fully explained by rounding.
constexpr long double kEncoderResolutionUm = 1.2e-3L;

template <class Format>
void expect_lemma2_holds() {
  for (AntiwindupMode mode : {AntiwindupMode::kRobust, AntiwindupMode::kWestonPostlethwaite}) {
    const IdentityResult r = lemma2<Format>(mode);
    print(mode == AntiwindupMode::kRobust ? "robust" : "wp", r);
    EXPECT_GT(r.saturated_samples, kSteps / 10);  // saturation really is active
    EXPECT_GT(r.max_u_tilde_v, 0.3L);
    EXPECT_LE(r.max_unexplained_um, kUnexplainedToleranceUm);
    if constexpr (std::same_as<Format, Q31>) {
      EXPECT_LE(r.max_residual_um, kEncoderResolutionUm);
    }
  }
  // Negative control: without antiwindup y_lin = y and the identity fails by ~G_m ũ.
  const IdentityResult none = lemma2<Format>(AntiwindupMode::kNone);
  print("none", none);
  EXPECT_GT(none.max_residual_um, 1.0L);
}

TEST(ClosedLoop, F32Lemma2HoldsWhileSaturated) {
  expect_lemma2_holds<F32>();
}
TEST(ClosedLoop, Q31Lemma2HoldsWhileSaturated) {
  expect_lemma2_holds<Q31>();
}

// Lemma 2 with a 1.5 V pulse injected ahead of the saturation (36 pulses in 0.9 s):
// y_lin = G_A u_lin + G_m d. The pulse adds saturated samples (the dead zone sees the clipping
// it causes); without the G_m d term the identity misses by the pulse's plant response
// (1.5 V · 16 µm/V over 4 ms: several µm).
template <class Format>
void expect_lemma2_holds_with_injection() {
  for (AntiwindupMode mode : {AntiwindupMode::kRobust, AntiwindupMode::kWestonPostlethwaite}) {
    const IdentityResult plain = lemma2<Format>(mode);
    const IdentityResult r = lemma2<Format>(mode, 1.5F);
    print(mode == AntiwindupMode::kRobust ? "robust, 1.5 V pulse" : "wp, 1.5 V pulse", r);
    EXPECT_GT(r.saturated_samples, plain.saturated_samples);
    EXPECT_LE(r.max_unexplained_um, kUnexplainedToleranceUm);
    if constexpr (std::same_as<Format, Q31>) {
      EXPECT_LE(r.max_residual_um, kEncoderResolutionUm);
    }
    const IdentityResult without = lemma2<Format>(mode, 1.5F, false);
    EXPECT_GT(without.max_residual_um, 1.0L);
  }
}

TEST(ClosedLoop, F32Lemma2HoldsWithInjection) {
  expect_lemma2_holds_with_injection<F32>();
}
TEST(ClosedLoop, Q31Lemma2HoldsWithInjection) {
  expect_lemma2_holds_with_injection<Q31>();
}

}  // namespace
}  // namespace nanoservo

namespace nanoservo {
namespace {

// Bumpless mode switch: without saturation the θ outputs are exact zeros in every mode, so
// switching modes between samples leaves the DAC sequence bit for bit unchanged.
template <class Format>
void expect_mode_switch_bumpless() {
  using U = UnitsOf<Format>;
  const auto reference = run_loop<Format>(AntiwindupMode::kRobust, 30.0F);
  TrackingController<Format> c;
  ASSERT_EQ(c.configure(make_coefficients<Format>(30.0F)), ConfigureStatus::kOk);
  testing::PlantStub plant;
  for (std::size_t n = 0; n < kSteps; ++n) {
    if (n % 3000 == 1500) {
      c.set_mode(static_cast<AntiwindupMode>((n / 3000) % 3));
    }
    const long double y = plant.output();
    const auto u_m = c.step(U::position(testing::reference_um(n)), U::position(y));
    plant.commit(y, U::volts(u_m));
    ASSERT_EQ(u_m, reference[n]) << "sample " << n;
  }
}

TEST(Bumpless, F32ModeSwitchWithoutSaturationChangesNothing) {
  expect_mode_switch_bumpless<F32>();
}
TEST(Bumpless, Q31ModeSwitchWithoutSaturationChangesNothing) {
  expect_mode_switch_bumpless<Q31>();
}

// Reloading coefficients while running: the first command after the reload continues from the
// last one before it (to the new controller's first proportional response), and the transfer
// offset decays by (1 - 2^-7) per sample.
template <class Format>
void expect_reload_bumpless() {
  using U = UnitsOf<Format>;
  TrackingController<Format> c;
  ASSERT_EQ(c.configure(make_coefficients<Format>(30.0F)), ConfigureStatus::kOk);
  testing::PlantStub plant;
  long double last = 0;
  std::size_t n = 0;
  for (; n < 5000; ++n) {
    const long double y = plant.output();
    last = U::volts(c.step(U::position(testing::reference_um(n)), U::position(y)));
    plant.commit(y, last);
  }
  ASSERT_GT(last, 0.5L);  // the loop is driving the stage
  ASSERT_EQ(c.configure(make_coefficients<Format>(30.0F)), ConfigureStatus::kOk);
  // Hold position, zero error: the new controller's own output is exactly 0 on its first
  // sample (all states cleared), so the command is the transfer offset alone.
  const auto y_hold = U::position(plant.output());
  const long double first = U::volts(c.step(y_hold, y_hold));
  EXPECT_NEAR(static_cast<double>(first), static_cast<double>(last), 1e-6 * 32);
  const long double second = U::volts(c.step(y_hold, y_hold));
  EXPECT_NEAR(static_cast<double>(second / first), 1.0 - 1.0 / 128, 1e-5);
}

TEST(Bumpless, F32ReloadContinuesFromLastCommand) {
  expect_reload_bumpless<F32>();
}
TEST(Bumpless, Q31ReloadContinuesFromLastCommand) {
  expect_reload_bumpless<Q31>();
}

// A bad block is named and nothing changes.
TEST(Configure, RejectsBadBlocksAndKeepsThePreviousController) {
  TrackingController<F32> c;
  ControllerF32 good = testing::controller_f32(5.0F);
  ASSERT_EQ(c.configure(good), ConfigureStatus::kOk);
  (void)c.step(10.0F, 0.0F);
  const LoopSignals<float> before = c.signals();
  ControllerF32 bad = good;
  bad.theta1.sections[1].c[3] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(c.configure(bad), ConfigureStatus::kBadTheta1);
  bad = good;
  bad.sigma1_v = 6.0F;
  EXPECT_EQ(c.configure(bad), ConfigureStatus::kBadSaturationBounds);
  bad = good;
  bad.k.section_count = kMaxSections + 1;
  EXPECT_EQ(c.configure(bad), ConfigureStatus::kBadK);
  EXPECT_EQ(c.signals().u_m, before.u_m);
  TrackingController<Q31> q;
  ControllerQ31 gq = testing::controller_q31(5.0F);
  gq.scaling.error_full_scale_um = 3.0F;
  EXPECT_EQ(q.configure(gq), ConfigureStatus::kBadScaling);
  EXPECT_FALSE(q.configured());
}

// A NaN measurement sets the sticky flag and the command stays finite and inside [σ1, σ2].
TEST(Configure, NonFiniteInputLatchesFlagAndKeepsCommandFinite) {
  TrackingController<F32> c;
  ASSERT_EQ(c.configure(testing::controller_f32(5.0F)), ConfigureStatus::kOk);
  (void)c.step(10.0F, 0.0F);
  EXPECT_FALSE(c.nonfinite());
  const float u = c.step(10.0F, std::numeric_limits<float>::quiet_NaN());
  EXPECT_TRUE(c.nonfinite());
  EXPECT_TRUE(std::isfinite(u));
  EXPECT_GE(u, 0.0F);
  EXPECT_LE(u, 5.0F);
  (void)c.step(10.0F, 0.0F);
  EXPECT_TRUE(c.nonfinite());
  c.reset();
  EXPECT_FALSE(c.nonfinite());
}

}  // namespace
}  // namespace nanoservo

namespace nanoservo {
namespace {

// The flag probes u only (tracking_controller.hpp): a θ1 output that overflows to inf while u is
// finite latches the flag one step later, in the step whose u is the first computed from it; the
// step that produced it commanded a finite u_m, and no command is ever non-finite.
TEST(Configure, NonFiniteThetaOutputLatchesInTheStepItReaches) {
  ControllerF32 coefficients = testing::controller_f32(5.0F);
  const numeric::SectionDouble huge{SectionKind::kBiquad, {1.0e38, 0.0, 0.0, 0.0, 0.0}};
  ASSERT_EQ(numeric::quantize(huge, coefficients.theta1.sections[0]), numeric::QuantizeStatus::kOk);
  TrackingController<F32> c;
  ASSERT_EQ(c.configure(coefficients), ConfigureStatus::kOk);
  const float first = c.step(1000.0F, 0.0F);  // u ≈ 230 V: ũ ≈ 225 V, θ1 output 2e40 → inf
  EXPECT_TRUE(std::isfinite(c.signals().u));
  EXPECT_FALSE(c.nonfinite());
  EXPECT_EQ(first, 5.0F);
  const float second = c.step(1000.0F, 0.0F);
  EXPECT_TRUE(std::isinf(c.signals().u_d));
  EXPECT_FALSE(std::isfinite(c.signals().u));
  EXPECT_TRUE(c.nonfinite());
  EXPECT_TRUE(std::isfinite(second));
}

}  // namespace
}  // namespace nanoservo
