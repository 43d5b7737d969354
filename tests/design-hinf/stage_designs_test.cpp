// The shipped stabilizers, judged in the 20 kHz discrete loop (ZOH plant, one-sample delay,
// internal-model unit A_d/Λ_d) against the bounds of tools/design/README.md, "Acceptance bounds".
#include "nanoservo/design/hinf/stage_designs.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace {

using namespace nanoservo::design;
using namespace nanoservo::design::hinf;

constexpr double kT = 1.0 / 20000.0;

struct PaperData {
  lti::TransferFunction plant = third_order_plant(5810.0, 1.09e7, 3.52e10, 5.13e5);  // (33)
  lti::TransferFunction w1 =
      lti::TransferFunction::continuous_descending({85.0}, {1.0, 0.02, 1e-4});
  lti::TransferFunction w2 = lti::TransferFunction::continuous_descending(
      {4.49e-5, 4.49e-5 * 251.67, 4.49e-5 * 98908.69}, {1.0, 722.57, 5.22e7});
};

using Mode = StageDesignSettings::Mode;

StageDesign design(double hz, Mode mode) {
  const PaperData p;
  StageDesignSettings s;
  s.mode = mode;
  return design_stage_stabilizer(p.plant, 2.0 * std::numbers::pi * hz, kT, p.w1, p.w2, s);
}

TEST(StageDesigns, DiscreteAugmentedPlantIsTwoSamplesOfDelayAwayFromGA) {
  // A_d/Λ_d ≈ T·A/Λ: gain ratio ∏(1 − e^{pT})/(−pT) over the plant poles (≈ 0.866 T), delay
  // one computation sample + half a ZOH sample + half a sample of the z⁻¹ normalization.
  const PaperData p;
  const auto m = match_augmented_plant(p.plant, 2.0 * std::numbers::pi * 50.0, kT);
  EXPECT_NEAR(m.gain_ratio / kT, 0.866, 0.002);
  EXPECT_NEAR(m.delay_s / kT, 2.0, 0.05);
}

TEST(StageDesigns, PaperWeightDesignsMeetTheLoopShapeBoundsInDiscreteTime) {
  for (const double hz : {50.0, 5.0}) {
    const StageDesign d = design(hz, Mode::kPaper);
    ASSERT_TRUE(d.synthesis.ok) << hz << ": " << d.synthesis.reason;
    const auto& n = d.nominal;
    EXPECT_TRUE(n.stable) << hz;
    EXPECT_LE(n.slowest_time_constant_s, 0.020) << hz;
    EXPECT_LE(n.max_sensitivity, 2.2) << hz;
    EXPECT_LE(n.s_at_2f, 0.12) << hz;
    EXPECT_LE(n.s_at_3f, 0.26) << hz;
    // Sensor noise: C = K·A/Λ must stay at the printed-K level above 2 kHz.
    EXPECT_LE(n.controller_max_gain_above_2khz, 1.3e7) << hz;
    // The synthesized closed-loop norm by sweep lies within [γ_opt lower bound, γ].
    EXPECT_LE(d.synthesis.achieved_norm_sweep, d.synthesis.gamma * (1 + 1e-9)) << hz;
    EXPECT_GE(d.synthesis.achieved_norm_sweep, 0.999 * d.synthesis.gamma_opt_lower) << hz;
  }
}

TEST(StageDesigns, PaperWeightsDoNotSurviveTheLoadRangeButTheResonanceTermDoes) {
  const PaperData p;
  const double w0 = 2.0 * std::numbers::pi * 50.0;
  const StageDesign paper = design(50.0, Mode::kPaper);
  ASSERT_TRUE(paper.synthesis.ok) << paper.synthesis.reason;
  const auto rp = check_robustness(paper.discrete.controller, p.plant, w0);
  EXPECT_FALSE(rp.loads_0_to_200g_stable);  // the paper's W2 asks for no robustness
  EXPECT_LT(rp.max_stable_load_kg, 0.2);

  const StageDesign robust = design(50.0, Mode::kResonanceTerm);
  ASSERT_TRUE(robust.synthesis.ok) << robust.synthesis.reason;
  EXPECT_TRUE(robust.nominal.stable);
  EXPECT_LE(robust.nominal.slowest_time_constant_s, 0.020);
  const auto rr = check_robustness(robust.discrete.controller, p.plant, w0);
  EXPECT_TRUE(rr.loads_0_to_200g_stable) << rr.max_stable_load_kg;
  EXPECT_LE(rr.min_stable_resonance_scale, 0.8 + 1e-9);
  EXPECT_GE(rr.max_stable_resonance_scale, 1.2 - 1e-9);
}

// table1-50hz's L2 ≤ 160 nm needs |S(3f)| ≈ 0.2 (tools/design/README.md, "Harmonic weight"). The
// optional harmonic channel (harmonic_gain = 1: W_h peaks at |W1(jkω0)| at 2f and 3f) gets there:
// measured in the 20 kHz loop |S(2f)| 0.101, |S(3f)| 0.209, ‖S‖∞ 1.74 (paper weights: 0.112,
// 0.256, 2.01), at the cost of a larger γ and controller gain above 2 kHz (1.5e7 against 1.2e7
// V/m). Bounds: the measured values plus 5 %.
TEST(StageDesigns, HarmonicChannelLowersTheSensitivityAtTheHarmonics) {
  const PaperData p;
  StageDesignSettings s;
  s.harmonic_gain = 1.0;
  const StageDesign h =
      design_stage_stabilizer(p.plant, 2.0 * std::numbers::pi * 50.0, kT, p.w1, p.w2, s);
  ASSERT_TRUE(h.synthesis.ok) << h.synthesis.reason;
  const StageDesign paper = design(50.0, Mode::kPaper);
  EXPECT_TRUE(h.nominal.stable);
  EXPECT_LE(h.nominal.slowest_time_constant_s, 0.020);
  EXPECT_LT(h.nominal.s_at_2f, paper.nominal.s_at_2f);
  EXPECT_LT(h.nominal.s_at_3f, paper.nominal.s_at_3f);
  EXPECT_LE(h.nominal.s_at_2f, 0.106);
  EXPECT_LE(h.nominal.s_at_3f, 0.22);
  EXPECT_LE(h.nominal.max_sensitivity, 1.83);
  EXPECT_LE(h.nominal.controller_max_gain_above_2khz, 1.6e7);
  EXPECT_EQ(h.rho_doublings, 0);
  std::printf(
      "[harmonic] |S(2f)| %.4f, |S(3f)| %.4f, |S|max %.3f, |C| above 2 kHz %.3g, gamma %.4g\n",
      h.nominal.s_at_2f, h.nominal.s_at_3f, h.nominal.max_sensitivity,
      h.nominal.controller_max_gain_above_2khz, h.synthesis.gamma);
}

// At 5 Hz the harmonic terms would need ζh ≥ 1.25/(τmax·2ω0) ≈ 0.99 to decay within the slowest
// mode allowed (a lightly damped weight pole becomes a closed-loop pole: with ζh = 0.1 the
// loop's slowest mode was −8.9 rad/s, τ = 112 ms); such a term is not selective and is dropped.
// So harmonic_gain changes nothing at 5 Hz, and the loop keeps τ ≤ 20 ms.
TEST(StageDesigns, HarmonicTermsTooSlowForTheTimeConstantRuleAreDropped) {
  const PaperData p;
  StageDesignSettings s;
  s.harmonic_gain = 1.0;
  const double w0 = 2.0 * std::numbers::pi * 5.0;
  EXPECT_FALSE(stage_spec(p.plant, w0, kT, p.w1, p.w2, s).harmonic_weight.has_value());
  const StageDesign h = design_stage_stabilizer(p.plant, w0, kT, p.w1, p.w2, s);
  ASSERT_TRUE(h.synthesis.ok) << h.synthesis.reason;
  EXPECT_LE(h.nominal.slowest_time_constant_s, 0.020);
  EXPECT_EQ(h.synthesis.gamma, design(5.0, Mode::kPaper).synthesis.gamma);
  // At 50 Hz both terms stay (ζh kω0 = 62.8 and 94.2 rad/s ≥ 62.5 rad/s).
  EXPECT_TRUE(stage_spec(p.plant, 10.0 * w0, kT, p.w1, p.w2, s).harmonic_weight.has_value());
}

// The robust mode: W_Δ from the set, c iterated to (1 + m)·γ. The synthesis bound is exactly
// 1/(1 + m) by construction (γ = c/(1 + m)); the discrete certificate against the unfitted
// envelope differs from it by the fit's overbound (≥ 1.01) and by continuous-vs-discrete T.
TEST(StageDesigns, RobustModeIsCertifiedOnTheGridAndByTheSmallGainBound) {
  const PaperData p;
  const double w0 = 2.0 * std::numbers::pi * 50.0;
  const StageDesign robust = design(50.0, Mode::kRobust);
  ASSERT_TRUE(robust.synthesis.ok) << robust.synthesis.reason;
  ASSERT_TRUE(robust.robust.has_value());
  const StageDesignSettings settings;
  EXPECT_NEAR(robust.robust->synthesis_bound, 1.0 / (1.0 + settings.robust_margin), 1e-12);
  EXPECT_TRUE(robust.nominal.stable);
  EXPECT_LE(robust.nominal.slowest_time_constant_s, 0.020);
  const SmallGainBound b =
      discrete_small_gain_bound(robust.discrete.controller, p.plant, w0, settings.uncertainty);
  EXPECT_LT(b.peak, 1.0);
  // The bound is not loose by accident: within 10 % of the synthesis bound.
  EXPECT_NEAR(b.peak, robust.robust->synthesis_bound, 0.1);
  const auto rr = check_robustness(robust.discrete.controller, p.plant, w0);
  EXPECT_TRUE(rr.loads_0_to_200g_stable) << rr.max_stable_load_kg;
  EXPECT_LE(rr.min_stable_resonance_scale, 0.8 + 1e-9);
  EXPECT_GE(rr.max_stable_resonance_scale, 1.2 - 1e-9);
  // The paper-weight design on the same certificate: far from robust
  // (tools/design/README.md, "Loop shape and robustness").
  const StageDesign paper = design(50.0, Mode::kPaper);
  ASSERT_TRUE(paper.synthesis.ok);
  EXPECT_GT(
      discrete_small_gain_bound(paper.discrete.controller, p.plant, w0, settings.uncertainty).peak,
      1.0);
  std::printf(
      "[robust] gamma %.4g (paper %.4g), c %.4g, synthesis bound %.4f, discrete bound "
      "%.4f @ %.0f Hz, |S|max %.3f, |S(2f)| %.3f, |S(3f)| %.3f, BW %.0f Hz, slowest %.1f\n",
      robust.synthesis.gamma, paper.synthesis.gamma, robust.robust->scale,
      robust.robust->synthesis_bound, b.peak, b.peak_hz, robust.nominal.max_sensitivity,
      robust.nominal.s_at_2f, robust.nominal.s_at_3f, robust.nominal.bandwidth_hz,
      robust.nominal.slowest_real_rad_s);
}

}  // namespace
