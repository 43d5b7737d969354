// Sec. IV of the paper: internal-model units, the printed K, θ1/θ2 and the Fig. 10 minimum.
#include <gtest/gtest.h>

#include <cmath>

#include "nanoservo/design/model/antiwindup.hpp"
#include "nanoservo/design/model/continuous_design.hpp"

namespace nanoservo::design::model {
namespace {

const DesignSpec& paper50() {
  static const DesignSpec spec =
      parse_design_file(std::string(NANOSERVO_DESIGNS_DIR) + "/paper-50hz.toml");
  return spec;
}

TEST(InternalModel, Lemma1HoldsWithOneMinusFEqualToLambdaOverA) {
  const ContinuousDesign d = make_continuous_design(paper50());
  // 1 − F is formed as 1 − F1·F2 where F1·F2 → 1: near 1e5 rad/s |A/Λ| ≈ 1e5, so rounding is
  // amplified by that much; 1e3 ulps of headroom on top.
  EXPECT_LT(lemma1_residual(d), 1e3 * 2.2e-16 * 1e5);
  // F2 = (Λ − A)/B: degree 3 (improper, tools/design/README.md, "Improper F2"), leading coefficient
  // −1/b0.
  EXPECT_EQ(d.f2_polynomial.degree(), 3);
  EXPECT_NEAR(d.f2_polynomial.leading_coefficient(), -1.0 / 5.13e5, 1e-20);
  // F(∞) = 1: biproper with unit feedthrough.
  EXPECT_NEAR(d.f.frequency_response(1e9).real(), 1.0, 1e-6);
}

TEST(PrintedK, ClosedLoopIsUnstable) {
  const ContinuousDesign d = make_continuous_design(paper50());
  const PrintedKCheck check = check_printed_k(paper50(), d);
  ASSERT_TRUE(check.present);
  EXPECT_FALSE(check.stable);
  ASSERT_EQ(check.closed_loop_poles.size(), 8u);
  // The unstable pair +0.1746 ± j314.80 (tools/design/README.md, "Printed K"). Double precision
  // with polished roots of a degree-8 polynomial spanning 1e29: the pair is simple and separated,
  // so 1e-3 rad/s.
  EXPECT_NEAR(check.closed_loop_poles[0].real(), 0.1746, 1e-3);
  EXPECT_NEAR(std::abs(check.closed_loop_poles[0].imag()), 314.80, 5e-3);
  for (std::size_t i = 2; i < check.closed_loop_poles.size(); ++i) {
    EXPECT_LT(check.closed_loop_poles[i].real(), -1000.0);
  }
}

TEST(Antiwindup, PopovHoldsForTheForm37) {
  const PopovCheck ok = check_popov(3.78, 1.0 / (200 * M_PI), 1.0 / (400 * M_PI));
  EXPECT_TRUE(ok.satisfied_numerically);
  EXPECT_TRUE(ok.satisfied_analytically);
  // (38): the margin is γ/(1 + β²ω²) + 1 ≥ 1 for γ ≥ 0.
  EXPECT_GT(ok.min_margin, 1.0 - 1e-9);
  // γ < −1 violates it at DC, both ways.
  const PopovCheck bad = check_popov(-1.5, 1.0 / (200 * M_PI), 1.0 / (400 * M_PI));
  EXPECT_FALSE(bad.satisfied_numerically);
  EXPECT_FALSE(bad.satisfied_analytically);
}

// Fig. 10: among the β drawn, 1/(400π) gives the smallest f, at γ ≈ 3.78.
// MEASURED: γ* = 3.815 with the printed W (40); the minimum is the kink where the DC value
// k0(1+γ)/α0 meets the resonance peak, so it is sharp. Rounding of W's printed coefficients
// (α1 = 6.83e6, α0 = 6.27e9 to 3 figures) moves γ* by only ≈ 0.005, so the paper's 3.78 is
// 0.9 % off what (39) gives and rounding does not explain it. The test asserts the β choice
// exactly and γ* within 1 % of the paper (the resolution we claim, not the rounding spread),
// and that the paper's point is within 1 % of the optimal f.
TEST(Antiwindup, Fig10MinimumIsReproduced) {
  const ContinuousDesign d = make_continuous_design(paper50());
  const AntiwindupDesign aw = design_antiwindup(paper50(), d);
  EXPECT_NEAR(aw.beta_s, 1.0 / (400 * M_PI), 1e-15);
  double spread = 0.0;
  for (double d1 : {-0.005e6, 0.005e6}) {
    for (double d0 : {-0.005e9, 0.005e9}) {
      AdditiveUncertaintySpec w = paper50().uncertainty;
      w.alpha1 += d1;
      w.alpha0 += d0;
      const double g = minimize_over_gamma(w, paper50().antiwindup, aw.beta_s, nullptr);
      spread = std::max(spread, std::abs(g - aw.gamma));
    }
  }
  std::printf(
      "Fig. 10: gamma* = %.4f at beta = 1/(400 pi), f_min = %.5e; rounding spread %.4f; "
      "unrestricted optimum gamma %.4f beta %.4e f %.5e\n",
      aw.gamma, aw.f_min, spread, aw.continuous_gamma, aw.continuous_beta_s, aw.continuous_f_min);
  EXPECT_LT(spread, 0.01);  // the rounding of W's inputs barely moves γ*
  EXPECT_NEAR(aw.gamma, 3.78, 0.01 * 3.78);
  const double f_paper = robustness_objective(paper50().uncertainty, 3.78, aw.beta_s);
  EXPECT_LT(f_paper, 1.01 * aw.f_min);
  EXPECT_TRUE(aw.popov.satisfied_numerically);
  // The Fig. 10 minimum is a true minimum: f is larger on both sides in γ and at the
  // neighbouring β values drawn.
  const auto& w = paper50().uncertainty;
  EXPECT_LT(aw.f_min, robustness_objective(w, aw.gamma - 0.2, aw.beta_s));
  EXPECT_LT(aw.f_min, robustness_objective(w, aw.gamma + 0.2, aw.beta_s));
  EXPECT_LT(aw.f_min, robustness_objective(w, aw.gamma, 2.0 * aw.beta_s));
  EXPECT_LT(aw.f_min, robustness_objective(w, aw.gamma, 0.5 * aw.beta_s));
  // The unrestricted optimum can only be better.
  EXPECT_LE(aw.continuous_f_min, aw.f_min * (1.0 + 1e-9));
}

// (26) with (37) at the paper's γ = 3.78, β = 1/(400π) against the printed θ1, θ2 (Sec. IV).
// "3 significant figures": every printed coefficient within half a unit of its third digit
// relative to a leading digit of 1, i.e. 5e-3 relative. The plant coefficients the paper used
// were themselves rounded to 3 figures before printing (the printed s⁴ coefficient 7692.01
// implies a2 = 5807.05 rather than 5810), which this tolerance covers.
TEST(Antiwindup, ThetaMatchesThePrintedCoefficients) {
  const ContinuousDesign d = make_continuous_design(paper50());
  const AntiwindupDesign aw =
      antiwindup_at(paper50().uncertainty, d, 3.78, 1.0 / (200 * M_PI), 1.0 / (400 * M_PI));
  const PrintedThetaComparison cmp = compare_printed_theta(paper50(), aw);
  ASSERT_TRUE(cmp.present);
  ASSERT_EQ(cmp.theta1_numerator.size(), 3u);
  ASSERT_EQ(cmp.theta2_numerator.size(), 3u);
  ASSERT_EQ(cmp.denominator.size(), 6u);
  std::printf("theta comparison: max relative difference %.3e\n", cmp.max_relative_difference);
  EXPECT_LT(cmp.max_relative_difference, 5e-3);
}

}  // namespace
}  // namespace nanoservo::design::model
