#pragma once
// A fixed closed-loop scenario whose every signal is hashed, to compare builds bit for bit:
// -O0 against -O2 on the host (ctest firmware.determinism_O0_vs_O2), and host against
// Cortex-M4F / Cortex-M3 under QEMU (the target port prints the same hashes). Firmware-clean:
// no heap, no libm, no I/O; the plant stub and the reference are integer-driven, so the only
// floating-point operations are the controller's and the plant's, all without contraction.
//
// Design: the dyadic loop of nanoservo/testing/test_loop.hpp (plant b z^-1/A with
// A = (1 - 7/8 z^-1)(1 - 1/2 z^-1), internal model at κ = 2^-12, θ̃1 = z^-1/4 / (1 - 3/4 z^-1)),
// robust antiwindup, σ = [0, 5] V, a 0..95 µm triangle reference that saturates the actuator.
#include <cstdint>
#include <cstring>

#include "nanoservo/control/tracking_controller.hpp"
#include "nanoservo/numeric/quantize.hpp"

namespace nanoservo::determinism {

inline constexpr std::uint32_t kScenarioSteps = 20000;

struct ScenarioResult {
  std::uint64_t hash = 14695981039346656037ULL;  // FNV-1a 64 offset basis
  std::uint32_t saturated_steps = 0;
  std::uint32_t saturation_count = 0;
};

inline void fnv1a(std::uint64_t& h, const void* data, std::size_t n) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= bytes[i];
    h *= 1099511628211ULL;
  }
}

template <class Sample>
void hash_signals(std::uint64_t& h, const LoopSignals<Sample>& s) {
  const Sample all[] = {s.r, s.y, s.y_d, s.y_lin, s.e, s.u_lin, s.u_d, s.u, s.u_m, s.u_tilde};
  fnv1a(h, all, sizeof(all));
}

// Section tables, physical units (gain_k, gain_theta2 = 1) or Q31-normalized.
template <class Section>
constexpr ControllerCoefficients<Section> scenario_coefficients(double gain_k, double gain_theta2) {
  using numeric::SectionDouble;
  constexpr SectionKind B = SectionKind::kBiquad;
  constexpr double kappa = 1.0 / 4096.0, k = 236.0 / 1024.0, kc = 57.0 / 64.0;
  const SectionDouble k_s{B, {gain_k * k, -gain_k * k * kc, 0.0, -23.0 / 64.0, 0.0}};
  const SectionDouble im{SectionKind::kDelta2, {1.0, 0.625, 0.0625, kappa, kappa}};
  const SectionDouble lambda_over_a{B, {1.0, -(2 - kappa), 1.0, -1.375, 0.4375}};
  const SectionDouble theta_tilde{B, {0.25, 0.0, 0.0, -0.75, 0.0}};
  const SectionDouble plant{B, {gain_theta2, 0.0, 0.0, -1.375, 0.4375}};
  const SectionDouble one_plus_theta_tilde{B, {1.0, -0.5, 0.0, -0.75, 0.0}};
  ControllerCoefficients<Section> c;
  auto set = [](CascadeCoefficients<Section>& cascade, std::size_t i, const SectionDouble& d) {
    (void)numeric::quantize(d, cascade.sections[i]);
    cascade.section_count = static_cast<std::uint8_t>(i + 1);
  };
  set(c.k, 0, k_s);
  set(c.internal_model, 0, im);
  set(c.theta1, 0, lambda_over_a);
  set(c.theta1, 1, theta_tilde);
  set(c.theta2, 0, plant);
  set(c.theta2, 1, one_plus_theta_tilde);
  set(c.theta2_wp, 0, plant);
  c.sigma1_v = 0.0F;
  c.sigma2_v = 5.0F;
  return c;
}

// Triangle 0 .. 95 µm with a 400-sample period (50 Hz), in units of 95/200 µm.
inline std::int32_t triangle_counts(std::uint32_t n) {
  const auto phase = static_cast<std::int32_t>(n % 400U);
  return phase < 200 ? phase : 400 - phase;
}

inline constexpr ControllerF32 kScenarioF32 = scenario_coefficients<SectionF32>(1.0, 1.0);
inline constexpr ControllerQ31 kScenarioQ31 = scenario_coefficients<SectionQ31>(0.25, 0.25);

// Layout: kAnyControllerLayout (run-time cascades) or the scenario's own layout (unrolled
// FixedCascade); both must hash identically.
template <ControllerLayout Layout = kAnyControllerLayout>
ScenarioResult run_f32_scenario() {
  static TrackingController<F32, Layout> c;
  static const ControllerF32 coefficients = kScenarioF32;
  ScenarioResult r;
  c.reset();
  if (c.configure(coefficients) != ConfigureStatus::kOk) return r;
  c.set_mode(AntiwindupMode::kRobust);
  float y1 = 0.0F, y2 = 0.0F, u1 = 0.0F;  // plant b z^-1 / A in float
  for (std::uint32_t n = 0; n < kScenarioSteps; ++n) {
    const float y = (1.375F * y1 - 0.4375F * y2) + u1;
    const float reference = static_cast<float>(triangle_counts(n)) * (95.0F / 200.0F);
    const float u_m = c.step(reference, y);
    y2 = y1;
    y1 = y;
    u1 = u_m;
    hash_signals(r.hash, c.signals());
    r.saturated_steps += c.signals().u_tilde != 0.0F ? 1U : 0U;
  }
  r.saturation_count = c.saturation_count();
  return r;
}

// Q31 normalization with the default scaling (128 µm, 8 µm, 32 V).
template <ControllerLayout Layout = kAnyControllerLayout>
ScenarioResult run_q31_scenario() {
  static TrackingController<Q31, Layout> c;
  static const ControllerQ31 coefficients = kScenarioQ31;
  ScenarioResult r;
  c.reset();
  if (c.configure(coefficients) != ConfigureStatus::kOk) return r;
  c.set_mode(AntiwindupMode::kRobust);
  // Plant in Q31 of 128 µm, input Q31 of 32 V: y = 11/8 y1 - 7/16 y2 + u1 / 4 (b = 1 µm/V).
  std::int64_t y1 = 0, y2 = 0, u1 = 0;
  for (std::uint32_t n = 0; n < kScenarioSteps; ++n) {
    const std::int64_t y = ((11 * y1) >> 3) - ((7 * y2) >> 4) + (u1 >> 2);
    // 95/200 µm per count = 95/200/128 of full scale.
    const auto reference = static_cast<std::int32_t>(
        (std::int64_t{triangle_counts(n)} * 95 * (std::int64_t{1} << 31)) / (200 * 128));
    const std::int32_t u_m = c.step(reference, static_cast<std::int32_t>(y));
    y2 = y1;
    y1 = y;
    u1 = u_m;
    hash_signals(r.hash, c.signals());
    r.saturated_steps += c.signals().u_tilde != 0 ? 1U : 0U;
  }
  r.saturation_count = c.saturation_count();
  return r;
}

inline constexpr ControllerLayout kScenarioLayoutF32 = controller_layout_of(kScenarioF32);
inline constexpr ControllerLayout kScenarioLayoutQ31 = controller_layout_of(kScenarioQ31);

}  // namespace nanoservo::determinism
