// Fig. 17 and Table I with the paper's loop shape (sim/README.md, "Fig. 17"): the generated
// paper_50hz_paper_shape controller (tools/designs/paper-50hz-paper-shape.toml: the printed K
// with its right-half-plane zero pair moved to -50 +- j314.8 rad/s, tools/design/README.md,
// "Paper-shape stand-in") on the unchanged scenarios, beside the shipped paper_50hz. With the
// one-sample delay its discrete loop has a 6.3 dB gain margin and |S|max 3.5, against 9.7 dB
// and 1.74 for the shipped design.
//
// The question was whether the bounded orbit of Fig17.WithoutAntiwindupF32SettlesIntoABoundedOrbit
// (no divergence at sigma2 = 6.75 V) is a property of the shipped design's larger margin. It is
// not: the paper's loop shape also settles into a bounded orbit at 6.75 V. Its smaller margin
// shows as a larger orbit and as divergence at a shallower saturation. Measured on the (31)
// stage, f32, 2 s runs:
//   sigma2 6.75 V  `none`: paper shape bounded 6.37 um, shipped bounded 4.11 um
//   f32 `none` diverges at sigma2 <= 6.695 V (paper shape, bounded at 6.70 V) and <= 6.665 V
//   (shipped, bounded at 6.67 V)
//   table1-50hz robust: paper shape e_m 451.2 nm, L2 175.7 nm (shipped 289.7 nm, 122.0 nm)
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "controller_source.hpp"
#include "run.hpp"
#include "scenario.hpp"

namespace nanoservo::sim {
namespace {

constexpr const char* kPaperShape = "paper_50hz_paper_shape";
constexpr const char* kShipped = "paper_50hz";

// The divergence limit (|e| > 20 um after t0); an orbit well inside it is bounded.
constexpr double kDivergenceLimitNm = 20000.0;

bool have_controllers() {
  try {
    (void)builtin_controller(kPaperShape);
    (void)builtin_controller(kShipped);
  } catch (const ScenarioError&) {
    return false;
  }
  return true;
}

Metrics run(const std::string& scenario_name, const std::string& controller, const std::string& aw,
            const std::string& numeric, double sigma2_v = 0.0) {
  Scenario scenario = load_scenario(scenario_name);
  scenario.controller = controller;
  if (sigma2_v > 0.0) scenario.actuator.sigma2_v = sigma2_v;
  RunRequest request;
  request.aw = aw;
  request.numeric = numeric;
  request.keep_trace = false;
  const RunResult r =
      run_case(scenario, scenario_cases(scenario).front(), request, builtin_controller(controller));
  std::printf("%s, %s, sigma2 %.3f V, aw=%s %s: e_m %.1f nm, L2 %.1f nm, sat %.4f V%s%s%s\n",
              scenario_name.c_str(), controller.c_str(), scenario.actuator.sigma2_v, aw.c_str(),
              numeric.c_str(), r.metrics.e_m_nm, r.metrics.l2_nm, r.metrics.sat_u_m_v,
              r.metrics.diverged ? ", diverged: " : "", r.metrics.divergence.c_str(),
              r.metrics.fault.empty() ? "" : (", fault " + r.metrics.fault).c_str());
  return r.metrics;
}

// Both headers are checked in (firmware/generated), so a missing one is a build defect, not a
// reason to skip.
#define REQUIRE_CONTROLLERS() \
  ASSERT_TRUE(have_controllers()) << "paper_50hz or paper_50hz_paper_shape is not built in"

// At the scenario's sigma2 = 6.75 V the paper's loop shape without antiwindup does not
// reproduce Fig. 17 either: a bounded orbit (6.37 um, 3.1 times inside the 20 um limit), larger
// than the shipped loop's 4.11 um because of the smaller margin. Robust AW keeps the same loop
// within Table II's e_m bound of 1.6 um (measured 1.43 um).
TEST(PaperLoopShape, WithoutAntiwindupStaysBoundedAtTheScenarioDepth) {
  REQUIRE_CONTROLLERS();
  const Metrics paper = run("table2-saturation", kPaperShape, "none", "f32");
  const Metrics shipped = run("table2-saturation", kShipped, "none", "f32");
  EXPECT_FALSE(paper.diverged) << paper.divergence;
  EXPECT_TRUE(paper.fault.empty()) << paper.fault;
  EXPECT_LT(paper.e_m_nm, kDivergenceLimitNm);
  ASSERT_FALSE(shipped.diverged) << shipped.divergence;
  EXPECT_GT(paper.e_m_nm, shipped.e_m_nm);
  const Metrics robust = run("table2-saturation", kPaperShape, "robust", "f32");
  EXPECT_FALSE(robust.diverged) << robust.divergence;
  EXPECT_LE(robust.e_m_nm, 1600.0);
}

// The divergence of Fig. 17 sets in at a shallower saturation with the paper's loop shape. At
// sigma2 = 6.6825 V, the middle of the measured window where the two differ (shipped bounded
// from 6.67 V, paper shape diverging up to 6.695 V; 0.0125 V on either side), the paper-shape
// loop without antiwindup winds up at the first saturated crest until the supervisor's
// encoder-jump limit stops it (0.273 s), while the shipped loop stays on a bounded orbit
// (11.05 um). Robust AW keeps the paper-shape loop bounded there (3.05 um).
TEST(PaperLoopShape, DivergesAtAShallowerSaturationThanTheShippedLoop) {
  REQUIRE_CONTROLLERS();
  constexpr double kSigma2V = 6.6825;
  const Metrics paper = run("table2-saturation", kPaperShape, "none", "f32", kSigma2V);
  EXPECT_TRUE(paper.diverged);
  EXPECT_FALSE(paper.fault.empty());  // the supervisor caught the oscillation
  const Metrics shipped = run("table2-saturation", kShipped, "none", "f32", kSigma2V);
  EXPECT_FALSE(shipped.diverged) << shipped.divergence;
  EXPECT_TRUE(shipped.fault.empty()) << shipped.fault;
  const Metrics robust = run("table2-saturation", kPaperShape, "robust", "f32", kSigma2V);
  EXPECT_FALSE(robust.diverged) << robust.divergence;
  EXPECT_TRUE(robust.fault.empty()) << robust.fault;
  EXPECT_LT(robust.e_m_nm, 0.5 * kDivergenceLimitNm);
}

// With the one-sample delay the paper's loop shape misses Table I's L2 bound, which is why the
// project ships a better K (tools/design/README.md, "Computation delay"). Measured here
// 451.2 / 175.7 nm (f32) and 450.9 / 175.4 nm (Q31): L2 10 % beyond its 160 nm bound. e_m sits
// on its 450 nm bound (0.2 % beyond), inside what the noise seed moves it, so only L2 is
// asserted. The shipped design meets both (TrackingTargets).
TEST(PaperLoopShape, MissesTableOneAt50Hz) {
  REQUIRE_CONTROLLERS();
  for (const std::string numeric : {"f32", "q31"}) {
    const Metrics m = run("table1-50hz", kPaperShape, "robust", numeric);
    EXPECT_FALSE(m.diverged) << numeric;
    EXPECT_GT(m.l2_nm, 160.0) << numeric;
  }
}

}  // namespace
}  // namespace nanoservo::sim
