// [antiwindup] method = "optimized" (tools/design/README.md, "Optimized antiwindup"): the
// certificate of the θ̃1 it ships, its determinism, and the dead-zone cost against Prop. 1's θ̃1
// and W-P.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "nanoservo/design/model/antiwindup.hpp"
#include "nanoservo/design/model/antiwindup_search.hpp"
#include "nanoservo/design/model/continuous_design.hpp"
#include "nanoservo/design/model/discrete_design.hpp"

namespace nanoservo::design::model {
namespace {

std::string optimized_file() {
  return std::string(NANOSERVO_DESIGNS_DIR) + "/paper-50hz-optimized.toml";
}

struct Search {
  DesignSpec spec;
  ContinuousDesign continuous;
  AntiwindupDesign prop1;
  AntiwindupDesign design;
  OptimizedAntiwindup result;
};

Search run_search() {
  Search s;
  s.spec = parse_design_file(optimized_file());
  s.continuous = make_continuous_design(s.spec);
  s.prop1 = design_antiwindup(s.spec, s.continuous);
  s.result = optimize_antiwindup(s.spec, s.continuous, s.prop1, &s.design);
  return s;
}

const Search& shipped() {
  static const Search s = run_search();
  return s;
}

TEST(OptimizedAntiwindup, PopovHoldsOnAnIndependentDenseGrid) {
  const Search& s = shipped();
  const lti::TransferFunction& t = s.design.theta1_tilde;
  for (const lti::Complex& p : t.poles()) EXPECT_LT(p.real(), 0.0);
  const double q = s.design.popov.multiplier_s;
  EXPECT_GE(q, 0.0);
  // 2000 points per decade over 12 decades, 25 times the certificate's grid and two decades
  // wider on each side: between the certificate's points a second-order θ̃1 moves by at most
  // its relative step (1.2 %) times its peak gain, so the dense grid may find the margin lower
  // by that much of the certified value, never below zero.
  double dense = 1.0e300;
  for (int i = 0; i <= 24000; ++i) {
    const double omega = std::pow(10.0, -4.0 + 12.0 * i / 24000.0);
    const lti::Complex h = t.frequency_response(omega);
    dense = std::min(dense, (lti::Complex(1.0, q * omega) * h).real() + 1.0);
  }
  EXPECT_GT(dense, 0.0);
  EXPECT_GE(dense, kPopovMarginFloor - 0.012 * s.design.popov.min_margin);
  EXPECT_NEAR(dense, s.design.popov.min_margin, 0.012 * s.design.popov.min_margin);
  // The limits the grid cannot reach: ω → 0 gives 1 + γ0, ω → ∞ gives 1 + q g ω_θ (θ̃1 → g ω_θ/s).
  const Theta1Parameters& p = s.result.parameters;
  EXPECT_GE(1.0 + p.gamma0, kPopovMarginFloor);
  EXPECT_GE(1.0 + q * p.mid_gain * p.omega_rad_s, kPopovMarginFloor);
  // The ZOH image the firmware runs satisfies the circle criterion (q = 0) in discrete time.
  EXPECT_GT(s.result.discrete_circle_margin, 0.0);
  EXPECT_TRUE(s.design.popov.satisfied_numerically);
}

TEST(OptimizedAntiwindup, SearchIsDeterministic) {
  const Search again = run_search();
  const Search& s = shipped();
  EXPECT_EQ(again.result.parameters.gamma0, s.result.parameters.gamma0);
  EXPECT_EQ(again.result.parameters.mid_gain, s.result.parameters.mid_gain);
  EXPECT_EQ(again.result.parameters.omega_rad_s, s.result.parameters.omega_rad_s);
  EXPECT_EQ(again.result.parameters.zeta, s.result.parameters.zeta);
  EXPECT_EQ(again.result.evaluations, s.result.evaluations);
  EXPECT_EQ(again.result.cost.total, s.result.cost.total);
}

TEST(OptimizedAntiwindup, CostIsBelowProp1AndWpWithinTheDeadZoneConstraint) {
  const Search& s = shipped();
  // W-P is J = 1 by construction; Prop. 1's θ̃1 is one of the start points, so the search
  // cannot end above it.
  EXPECT_LT(s.result.cost.total, s.result.prop1_cost.total);
  EXPECT_LT(s.result.cost.total, 1.0);
  EXPECT_LE(s.result.cost.dead_zone_ratio, s.spec.antiwindup.dead_zone_ratio_max);
  // Prop. 1 is the one (37) by f (39); in this cost it is worse than W-P.
  EXPECT_GT(s.result.prop1_cost.total, 1.0);
}

TEST(OptimizedAntiwindup, ErrorPeakIsSetWhileTheCommandIsClipped) {
  // Lemma 2 splits e − e_L = G_m(1 + θ̃1)ũ; during the clip the deficit u_L − u_m is u_L − σ2
  // whatever θ̃1 is. At sinusoidal overdrives of 2 % and deeper the deviation peaks before θ̃1
  // can change it: the optimized θ̃1 and Prop. 1's leave its peak within 1 % of W-P's or above
  // (tools/design/README.md, "Optimized antiwindup", what bounds e_m).
  const Search& s = shipped();
  for (std::size_t i = 0; i < s.result.events.size(); ++i) {
    const SaturationEvent& e = s.result.events[i];
    if (e.kind != SaturationEventKind::kSinusoid || e.depth < 0.02) continue;
    EXPECT_GE(s.result.cost.events[i].error_peak, 0.99 * s.result.wp[i].error_peak) << e.label;
    EXPECT_GE(s.result.prop1_cost.events[i].error_peak, 0.99 * s.result.wp[i].error_peak)
        << e.label;
  }
}

TEST(OptimizedAntiwindup, UnknownMethodIsRefusedNamingTheKey) {
  std::ifstream in(optimized_file());
  std::stringstream text;
  text << in.rdbuf();
  std::string bad = text.str();
  const std::string key = "\nmethod = \"optimized\"";  // the key, not the comment above it
  bad.replace(bad.find(key), key.size(), "\nmethod = \"best\"");
  try {
    (void)parse_design_text(bad, "bad.toml");
    FAIL() << "accepted an unknown method";
  } catch (const DesignInputError& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find("[antiwindup]"), std::string::npos) << what;
    EXPECT_NE(what.find("method"), std::string::npos) << what;
  }
}

TEST(OptimizedAntiwindup, Prop1IsTheDefault) {
  const DesignSpec spec =
      parse_design_file(std::string(NANOSERVO_DESIGNS_DIR) + "/paper-50hz.toml");
  EXPECT_EQ(spec.antiwindup.method, AntiwindupMethod::kProp1);
}

}  // namespace
}  // namespace nanoservo::design::model
