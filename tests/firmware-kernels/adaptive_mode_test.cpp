// The adaptive antiwindup mode (tools/design/README.md, "Adaptive internal-model control") with
// the shipped paper_50hz tables in the Fig. 3 loop against the design's own plant model G_m
// (its W-P block z·G_m, run in long double), as generated_design_loop_test.cpp does. Shows:
//  - with ĝ pinned to 1 (gain_min = gain_max = 1) the mode is W-P with M = I bit for bit, in
//    float32 and Q31, through saturation: the paper's "particular case of the W-P compensator";
//  - on a plant whose gain differs from the model's, ĝ converges to that gain;
//  - under the encoder faults the supervisor tests inject (a count jump above the step limit,
//    a frozen count after loss of signal, a non-finite reading) the estimate stays within its
//    clamps and every signal stays finite; a non-finite reading latches the non-finite flag;
//  - configure() refuses parameters the law cannot run and keeps the active set.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "nanoservo/control/tracking_controller.hpp"
#include "nanoservo/generated/paper_50hz.hpp"
#include "nanoservo/testing/reference_filters.hpp"

namespace nanoservo {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr long double kQ31 = 2147483648.0L;
constexpr double kFs = 20000.0;
constexpr double kCountUm = 0.0012;  // the 1.2 nm encoder

// Table II's reference, 50 sin(2π 50 t + π/2) + 50 µm after a 0.25 s raised-cosine ramp.
double reference_um(std::size_t n) {
  const double t = static_cast<double>(n) / kFs;
  const double ramp = t < 0.25 ? 0.5 - 0.5 * std::cos(kPi * t / 0.25) : 1.0;
  return ramp * (50.0 + 50.0 * std::sin(2 * kPi * 50.0 * t + kPi / 2));
}

// What the encoder reports instead of the plant's position.
enum class Fault { kNone, kJump, kFrozen, kNotANumber };

struct Run {
  std::vector<double> dac;
  std::vector<double> gain;  // ĝ after every step
  bool finite = true;        // u, u_m, y_d finite at every step
  bool nonfinite_flag = false;
  std::uint32_t saturations = 0;
};

struct Options {
  AntiwindupMode mode = AntiwindupMode::kAdaptive;
  double plant_gain = 1.0;  // the plant is plant_gain × G_m
  float sigma2_v = 6.75F;   // Table II's bound: u saturates every period
  Fault fault = Fault::kNone;
  std::size_t steps = 20000;
  AdaptiveModelParameters adaptive{};
};

// The fault acts from 0.5 s to 0.6 s: a jump of 501 counts (one above the supervisor's step
// limit of servo_app_fault_test.cpp), a frozen count, or NaN (f32; Q31 reads cannot be NaN).
double measured_um(double y_um, std::size_t n, Fault fault, double& frozen) {
  const bool active = n >= 10000 && n < 12000;
  if (!active) frozen = y_um;
  if (!active || fault == Fault::kNone) return y_um;
  if (fault == Fault::kJump) return y_um + 501 * kCountUm;
  if (fault == Fault::kFrozen) return frozen;
  return std::numeric_limits<double>::quiet_NaN();
}

template <class Format, class Coefficients>
Run run(Coefficients c, const Options& o) {
  constexpr bool kQ = std::same_as<Format, Q31>;
  c.sigma2_v = o.sigma2_v;
  c.adaptive = o.adaptive;
  TrackingController<Format> controller;
  EXPECT_EQ(controller.configure(c), ConfigureStatus::kOk);
  controller.set_mode(o.mode);
  testing::ReferenceCascade<long double> plant(c.theta2_wp);
  const long double p_fs = c.scaling.position_full_scale_um;
  const long double v_fs = c.scaling.voltage_full_scale_v;
  long double y = 0;  // plant output in µm
  double frozen = 0.0;
  Run out;
  for (std::size_t n = 0; n < o.steps; ++n) {
    const double r = reference_um(n);
    const double y_read = measured_um(static_cast<double>(y), n, o.fault, frozen);
    double u_m = 0.0;
    if constexpr (kQ) {
      const auto to_q31 = [](double fraction) {
        return static_cast<std::int32_t>(
            std::llround(std::isfinite(fraction) ? fraction * kQ31 : 0.0));
      };
      const std::int32_t code = controller.step(to_q31(r / static_cast<double>(p_fs)),
                                                to_q31(y_read / static_cast<double>(p_fs)));
      u_m = static_cast<double>(code / kQ31 * v_fs);
      y = plant.step(code / kQ31) * p_fs * o.plant_gain;
    } else {
      u_m = controller.step(static_cast<float>(r), static_cast<float>(y_read));
      y = plant.step(u_m) * o.plant_gain;
      const auto s = controller.signals();
      out.finite = out.finite && std::isfinite(s.u) && std::isfinite(s.y_d);
    }
    out.finite = out.finite && std::isfinite(u_m);
    out.dac.push_back(u_m);
    out.gain.push_back(controller.model_gain());
  }
  out.nonfinite_flag = controller.nonfinite();
  out.saturations = controller.saturation_count();
  return out;
}

template <class Format, class Coefficients>
void expect_unit_gain_is_weston_postlethwaite(const Coefficients& c) {
  Options adaptive;
  adaptive.adaptive.gain_min = 1.0F;
  adaptive.adaptive.gain_max = 1.0F;
  Options wp = adaptive;
  wp.mode = AntiwindupMode::kWestonPostlethwaite;
  const Run a = run<Format>(c, adaptive);
  const Run w = run<Format>(c, wp);
  EXPECT_EQ(a.dac, w.dac);
  // Table II's bound clips the command in every period, so the θ path is exercised.
  std::size_t clipped = 0;
  for (double u : w.dac) clipped += u >= 6.75 - 1e-6 ? 1U : 0U;
  EXPECT_GT(clipped, 100U);
}

TEST(AdaptiveMode, F32WithUnitGainIsWestonPostlethwaite) {
  expect_unit_gain_is_weston_postlethwaite<F32>(generated::paper_50hz::kControllerF32);
}
TEST(AdaptiveMode, Q31WithUnitGainIsWestonPostlethwaite) {
  expect_unit_gain_is_weston_postlethwaite<Q31>(generated::paper_50hz::kControllerQ31);
}

// A plant 15 % weaker than the model, unsaturated (σ2 = 10 V): ĝ's time constant is at most
// 1/(μ α) = 2048 samples (model_gain_estimator.hpp), so from 1 the error is below 1 % of 0.85
// after ln(0.15 / 0.0085) · 2048 ≈ 5900 samples; the test allows 8000 (0.4 s), and the
// estimate then sits at the plant's gain to 1e-3 (the sensor is ideal here; what remains is the
// slow tail of the high-pass transient).
template <class Format, class Coefficients>
void expect_convergence(const Coefficients& c) {
  Options o;
  o.plant_gain = 0.85;
  o.sigma2_v = 10.0F;
  const Run r = run<Format>(c, o);
  for (std::size_t n = 8000; n < r.gain.size(); ++n) {
    ASSERT_NEAR(r.gain[n], 0.85, 0.01 * 0.85) << "sample " << n;
  }
  EXPECT_NEAR(r.gain.back(), 0.85, 1e-3);
  std::printf("%s: ĝ at 0.4 s %.6f, at 1 s %.6f\n", Format::kName, r.gain[8000], r.gain.back());
}

TEST(AdaptiveMode, F32ConvergesToThePlantGain) {
  expect_convergence<F32>(generated::paper_50hz::kControllerF32);
}
TEST(AdaptiveMode, Q31ConvergesToThePlantGain) {
  expect_convergence<Q31>(generated::paper_50hz::kControllerQ31);
}

template <class Format, class Coefficients>
void expect_bounded_under(const Coefficients& c, Fault fault) {
  Options o;
  o.fault = fault;
  const Run r = run<Format>(c, o);
  const AdaptiveModelParameters limits{};
  for (double g : r.gain) {
    ASSERT_TRUE(g >= static_cast<double>(limits.gain_min) &&
                g <= static_cast<double>(limits.gain_max))
        << g;
  }
  if (fault == Fault::kNotANumber) {
    EXPECT_TRUE(r.nonfinite_flag) << "a NaN reading must reach the fault path";
  } else {
    EXPECT_TRUE(r.finite);
    EXPECT_FALSE(r.nonfinite_flag);
  }
  std::printf("%s fault %d: ĝ range [%.4f, %.4f], Q31 saturations %u\n", Format::kName,
              static_cast<int>(fault), *std::min_element(r.gain.begin(), r.gain.end()),
              *std::max_element(r.gain.begin(), r.gain.end()), r.saturations);
}

TEST(AdaptiveMode, F32BoundedUnderEncoderFaults) {
  for (Fault f : {Fault::kJump, Fault::kFrozen, Fault::kNotANumber}) {
    expect_bounded_under<F32>(generated::paper_50hz::kControllerF32, f);
  }
}
TEST(AdaptiveMode, Q31BoundedUnderEncoderFaults) {
  for (Fault f : {Fault::kJump, Fault::kFrozen}) {
    expect_bounded_under<Q31>(generated::paper_50hz::kControllerQ31, f);
  }
}

template <class Coefficients>
void expect_refused(Coefficients c, void (*spoil)(AdaptiveModelParameters&)) {
  TrackingController<std::conditional_t<std::same_as<Coefficients, ControllerQ31>, Q31, F32>> t;
  ASSERT_EQ(t.configure(c), ConfigureStatus::kOk);
  spoil(c.adaptive);
  EXPECT_EQ(t.configure(c), ConfigureStatus::kBadAdaptiveModel);
  EXPECT_TRUE(t.configured());
  EXPECT_EQ(t.model_gain(), 1.0F);  // the active set is kept
}

TEST(AdaptiveMode, ConfigureRefusesParametersTheLawCannotRun) {
  for (auto spoil : std::vector<void (*)(AdaptiveModelParameters&)>{
           [](AdaptiveModelParameters& a) { a.gain_min = 1.1F; },           // above gain_initial
           [](AdaptiveModelParameters& a) { a.gain_max = 2.5F; },           // beyond the Q31 range
           [](AdaptiveModelParameters& a) { a.forgetting_rate = 0.001F; },  // not a power of two
           [](AdaptiveModelParameters& a) { a.step_size = 0.3F; },          // not a power of two
           [](AdaptiveModelParameters& a) { a.max_gain_step = 0.1F; },      // Newton step too far
           [](AdaptiveModelParameters& a) { a.power_floor_um2 = 0.0F; }}) {
    expect_refused(generated::paper_50hz::kControllerF32, spoil);
    expect_refused(generated::paper_50hz::kControllerQ31, spoil);
  }
}

// Q31: a floor below 2 µm² would make the normalizing shift negative (α = 2^-10, μ = 1/2 need
// ⌊log2 D⌋ ≥ 18 with D = R_min · 2^31 / 128²), so configure() raises it to 2 µm², the smallest
// floor the shift represents: the law then runs exactly as with R_min = 2 µm².
TEST(AdaptiveMode, Q31RaisesAFloorItsShiftCannotRepresent) {
  Options stated, raised;
  stated.plant_gain = raised.plant_gain = 0.85;
  stated.steps = raised.steps = 4000;
  raised.adaptive.power_floor_um2 = 1.0F;
  ASSERT_EQ(stated.adaptive.power_floor_um2, 2.0F);
  const nanoservo::Run a = run<Q31>(generated::paper_50hz::kControllerQ31, stated);
  const nanoservo::Run b = run<Q31>(generated::paper_50hz::kControllerQ31, raised);
  ASSERT_EQ(a.gain.size(), b.gain.size());
  EXPECT_EQ(a.gain, b.gain);
  EXPECT_NE(a.gain.back(), 1.0);  // the law moved: the comparison is not of two idle runs
}

}  // namespace
}  // namespace nanoservo
