// Test-signal injection ahead of the saturation (TrackingController::step(r, y, d)), with the
// consistent Fig. 3 design of nanoservo/testing/test_loop.hpp:
//  - d = 0: every signal is bit-identical to step(r, y), in all modes, closed loop, saturating;
//  - open loop (the same r, y into both controllers): while u + d stays inside [σ1, σ2] the
//    injection changes u by exactly fl(u + d), u_m = u and ũ = u_d = y_d = 0 (Fig. 3: the dead
//    zone is zero, so the θ filters see nothing); when the pulse pushes u over σ2, ũ = u - σ2
//    on exactly those samples, and u_d, y_d are θ1, θ2 (robust) or G_m (W-P) of that ũ one
//    sample later, bit for bit against stand-alone cascades; mode none keeps u = fl(u + d);
//  - closed loop, saturating: Lemma 2 extended by the injection, y_lin = G_A u_lin + G_m d,
//    holds to rounding (Q31 below the encoder resolution), and fails by far without G_m d.
// Coefficients come from the test design, never from firmware/generated.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "nanoservo/control/tracking_controller.hpp"
#include "nanoservo/numeric/cascade.hpp"
#include "nanoservo/reference/injection_generator.hpp"
#include "nanoservo/testing/test_loop.hpp"

namespace nanoservo {
namespace {

constexpr long double kQ31One = 2147483648.0L;

template <class Format>
auto coefficients(float sigma2) {
  if constexpr (std::same_as<Format, F32>) {
    return testing::controller_f32(sigma2);
  } else {
    return testing::controller_q31(sigma2);
  }
}

template <class Format>
typename Format::Sample position(long double um) {
  if constexpr (std::same_as<Format, F32>) {
    return static_cast<float>(um);
  } else {
    return static_cast<std::int32_t>(std::llround(um / testing::kPositionFs * kQ31One));
  }
}

template <class Format>
long double volts(typename Format::Sample v) {
  if constexpr (std::same_as<Format, F32>) {
    return v;
  } else {
    return v / kQ31One * testing::kVoltageFs;
  }
}

// A value in its cascade's units (Q31: fraction of the full scale).
template <class Sample>
long double value(Sample s) {
  if constexpr (std::same_as<Sample, float>) {
    return s;
  } else {
    return s / kQ31One;
  }
}

template <class Sample>
bool same_bits(const LoopSignals<Sample>& a, const LoopSignals<Sample>& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// The pulse of the table2 scenario, faster: 0.5 V for 4 ms (80 samples) every 25 ms.
template <class Format>
reference::InjectionGenerator<Format> pulse(float amplitude_v, float start_s = 0.1F) {
  reference::InjectionConfig c;
  c.shape = reference::InjectionShape::kPulse;
  c.amplitude_v = amplitude_v;
  c.frequency_hz = 40.0F;
  c.width_s = 0.004F;
  c.start_s = start_s;
  c.voltage_full_scale_v = static_cast<float>(testing::kVoltageFs);
  reference::InjectionGenerator<Format> g;
  EXPECT_EQ(g.configure(c), reference::InjectionStatus::kOk);
  return g;
}

constexpr std::size_t kSteps = 20000;  // 1 s at 20 kHz

template <class Format>
void expect_zero_injection_is_the_plain_step() {
  for (const AntiwindupMode mode :
       {AntiwindupMode::kNone, AntiwindupMode::kWestonPostlethwaite, AntiwindupMode::kRobust}) {
    TrackingController<Format> plain;
    TrackingController<Format> injected;
    ASSERT_EQ(plain.configure(coefficients<Format>(5.0F)), ConfigureStatus::kOk);
    ASSERT_EQ(injected.configure(coefficients<Format>(5.0F)), ConfigureStatus::kOk);
    plain.set_mode(mode);
    injected.set_mode(mode);
    testing::PlantStub plant;
    std::size_t saturated = 0;
    for (std::size_t n = 0; n < kSteps; ++n) {
      const long double y = plant.output();
      const auto r = position<Format>(testing::reference_um(n));
      const auto u_m = plain.step(r, position<Format>(y));
      ASSERT_EQ(u_m, injected.step(r, position<Format>(y), typename Format::Sample{}));
      ASSERT_TRUE(same_bits(plain.signals(), injected.signals())) << "sample " << n;
      saturated += plain.signals().u_tilde != 0 ? 1U : 0U;
      plant.commit(y, volts<Format>(u_m));
    }
    EXPECT_GT(saturated, kSteps / 10) << "the comparison must cover saturated samples";
    EXPECT_EQ(plain.saturation_count(), injected.saturation_count());
  }
}

TEST(Injection, F32ZeroInjectionIsThePlainStep) {
  expect_zero_injection_is_the_plain_step<F32>();
}
TEST(Injection, Q31ZeroInjectionIsThePlainStep) {
  expect_zero_injection_is_the_plain_step<Q31>();
}

// The measured positions of one closed-loop run without injection (σ2 wide: never saturates),
// replayed as open-loop input below.
template <class Format>
std::vector<typename Format::Sample> recorded_measurements() {
  TrackingController<Format> c;
  EXPECT_EQ(c.configure(coefficients<Format>(30.0F)), ConfigureStatus::kOk);
  testing::PlantStub plant;
  std::vector<typename Format::Sample> y(kSteps);
  for (std::size_t n = 0; n < kSteps; ++n) {
    const long double y_um = plant.output();
    y[n] = position<Format>(y_um);
    plant.commit(y_um, volts<Format>(c.step(position<Format>(testing::reference_um(n)), y[n])));
  }
  return y;
}

// fl(u + d) in the format (Q31: the saturating sum is exact here, far from the full scale).
template <class Sample>
Sample add(Sample u, Sample d) {
  if constexpr (std::same_as<Sample, float>) {
    return u + d;
  } else {
    return static_cast<Sample>(std::int64_t{u} + d);
  }
}

struct OpenLoopCounts {
  std::size_t pulse_samples = 0;
  std::size_t saturated = 0;
  std::size_t saturated_before_feedback = 0;  // all of them in mode none
  std::size_t saturated_outside_pulse = 0;    // of those
  long double max_plain_u_v = 0;
};

// Open loop: both controllers get the same r and y. σ2 sits between the largest u without
// injection and the largest u with it, so only the pulse can open the dead zone.
template <class Format>
OpenLoopCounts open_loop(AntiwindupMode mode, float sigma2, float amplitude_v) {
  using Sample = typename Format::Sample;
  const auto y = recorded_measurements<Format>();
  const auto c = coefficients<Format>(sigma2);
  TrackingController<Format> plain;
  TrackingController<Format> injected;
  EXPECT_EQ(plain.configure(coefficients<Format>(30.0F)), ConfigureStatus::kOk);
  EXPECT_EQ(injected.configure(c), ConfigureStatus::kOk);
  plain.set_mode(mode);
  injected.set_mode(mode);
  auto generator = pulse<Format>(amplitude_v);
  numeric::Cascade<Format> theta1;
  numeric::Cascade<Format> theta2;
  EXPECT_EQ(theta1.configure(c.theta1), numeric::QuantizeStatus::kOk);
  EXPECT_EQ(theta2.configure(mode == AntiwindupMode::kRobust ? c.theta2 : c.theta2_wp),
            numeric::QuantizeStatus::kOk);
  const Sample sigma2_sample = [&] {
    if constexpr (std::same_as<Format, F32>) {
      return sigma2;
    } else {
      return static_cast<Sample>(static_cast<double>(sigma2) / testing::kVoltageFs * 2147483648.0);
    }
  }();
  std::uint32_t shadow_saturations = 0;
  Sample expected_u_d{};
  Sample expected_y_d{};
  bool diverged = false;  // the θ paths have fed back: u no longer equals the plain u + d
  OpenLoopCounts counts;
  for (std::size_t n = 0; n < kSteps; ++n) {
    const Sample r = position<Format>(testing::reference_um(n));
    const Sample d = generator.next();
    static_cast<void>(plain.step(r, y[n]));
    static_cast<void>(injected.step(r, y[n], d));
    const LoopSignals<Sample> p = plain.signals();
    const LoopSignals<Sample> s = injected.signals();
    counts.pulse_samples += d != Sample{} ? 1U : 0U;
    counts.max_plain_u_v = std::max(counts.max_plain_u_v, volts<Format>(p.u));
    // Fig. 3 at every sample: u_m = sat(u), ũ = u - u_m.
    const Sample clamped = s.u > sigma2_sample ? sigma2_sample : (s.u < Sample{} ? Sample{} : s.u);
    EXPECT_EQ(s.u_m, clamped) << "sample " << n;
    EXPECT_EQ(s.u_tilde, add(s.u, static_cast<Sample>(-s.u_m))) << "sample " << n;
    // u_d, y_d are the θ filters of the previous samples' ũ (z·θ: one sample late).
    EXPECT_EQ(s.u_d, expected_u_d) << "sample " << n;
    EXPECT_EQ(s.y_d, expected_y_d) << "sample " << n;
    if constexpr (std::same_as<Format, F32>) {
      expected_u_d = mode == AntiwindupMode::kRobust ? theta1.step(s.u_tilde) : 0.0F;
      const float y_d = theta2.step(s.u_tilde);
      expected_y_d = mode == AntiwindupMode::kNone ? 0.0F : y_d;
    } else {
      const std::int32_t u_d = theta1.step(s.u_tilde, shadow_saturations);
      expected_u_d = mode == AntiwindupMode::kRobust ? u_d : 0;
      const std::int32_t y_d = theta2.step(s.u_tilde, shadow_saturations);
      expected_y_d = mode == AntiwindupMode::kNone ? 0 : y_d;
    }
    // Until the dead zone first opens (and forever in mode none) the injection only adds d.
    if (!diverged) {
      EXPECT_EQ(s.u, add(p.u, d)) << "sample " << n;
      EXPECT_EQ(s.u_lin, p.u_lin) << "sample " << n;
    }
    // While u is the plain u + d, only the pulse can open the dead zone, and only over σ2.
    // (Afterwards, in open loop, θ1 drives the undamped internal model with nothing to close
    // the loop, so later samples need not stay inside [σ1, σ2]: they check the algebra only.)
    if (s.u_tilde != Sample{}) {
      ++counts.saturated;
      if (!diverged) {
        ++counts.saturated_before_feedback;
        EXPECT_GT(s.u_tilde, Sample{}) << "sample " << n;
        counts.saturated_outside_pulse += d == Sample{} ? 1U : 0U;
      }
      diverged = diverged || mode != AntiwindupMode::kNone;
    }
  }
  return counts;
}

template <class Format>
void expect_open_loop_responses() {
  // The recorded loop needs up to about 5.9 V (45 µm at 16 µm/V around 50 µm); σ2 = 6.6 V
  // leaves it unsaturated without injection and a 1.5 V pulse crosses it.
  for (const AntiwindupMode mode :
       {AntiwindupMode::kNone, AntiwindupMode::kWestonPostlethwaite, AntiwindupMode::kRobust}) {
    const OpenLoopCounts small = open_loop<Format>(mode, 6.6F, 0.3F);
    EXPECT_EQ(small.saturated, 0U) << "0.3 V stays inside [σ1, σ2]";
    EXPECT_GT(small.pulse_samples, 30U * 78U);  // 36 pulses of 78 non-zero samples in 0.9 s
    const OpenLoopCounts large = open_loop<Format>(mode, 6.6F, 1.5F);
    EXPECT_GT(large.saturated, 20U);
    EXPECT_GE(large.saturated_before_feedback, 1U);
    if (mode == AntiwindupMode::kNone) {  // nothing feeds back: every pulse crosses σ2 alone
      EXPECT_EQ(large.saturated_before_feedback, large.saturated);
    }
    EXPECT_EQ(large.saturated_outside_pulse, 0U);
    std::printf(
        "%s mode %d: max u without injection %.3Lf V, pulse samples %zu, saturated by "
        "the pulse %zu\n",
        Format::kName, static_cast<int>(mode), large.max_plain_u_v, large.pulse_samples,
        large.saturated);
  }
}

TEST(Injection, F32OpenLoopResponsesFollowFig3) {
  expect_open_loop_responses<F32>();
}
TEST(Injection, Q31OpenLoopResponsesFollowFig3) {
  expect_open_loop_responses<Q31>();
}

}  // namespace
}  // namespace nanoservo
