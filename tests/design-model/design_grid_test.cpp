// Plants, references and sample rates nobody tuned the tool for (tools/design/README.md,
// "Acceptance bounds"): a stage with a 20 % lower resonance, references 5-200 Hz, fs 10/20/50 kHz.
// The tool must either ship a design that is verified, or refuse with one clear reason.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>

#include "nanoservo/design/model/pipeline.hpp"
#include "nanoservo/stage/stage_physics.hpp"

namespace nanoservo::design::model {
namespace {

struct GridCase {
  double resonance_scale;
  double reference_hz;
  double rate_hz;
};

std::string paper_text() {
  std::ifstream in(std::string(NANOSERVO_DESIGNS_DIR) + "/paper-50hz.toml");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string replace_line(std::string text, const std::string& key, const std::string& value) {
  const std::regex line("\n" + key + " = [^\n]*");
  return std::regex_replace(text, line, "\n" + key + " = " + value,
                            std::regex_constants::format_first_only);
}

std::string number(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  std::string t = s.str();
  if (t.find_first_of(".e") == std::string::npos) t += ".0";
  return t;
}

class DesignGrid : public ::testing::TestWithParam<GridCase> {};

TEST_P(DesignGrid, ShipsAVerifiedDesignOrRefusesWithAReason) {
  const GridCase c = GetParam();
  const stage::StageCoefficients g = stage::coefficients_with_variation(
      c.resonance_scale, 1.0, stage::physics_from_coefficients(stage::kIdentifiedStage));
  std::string text = paper_text();
  text = replace_line(text, "a2", number(g.a2));
  text = replace_line(text, "a1", number(g.a1));
  text = replace_line(text, "a0", number(g.a0));
  text = replace_line(text, "b0", number(g.b0));
  text = replace_line(text, "frequency_hz", number(c.reference_hz));
  text = replace_line(text, "rate_hz", number(c.rate_hz));
  text = replace_line(text, "load_points", "5");
  text = replace_line(text, "resonance_points", "5");
  DesignSpec spec = parse_design_text(text, "grid.toml");
  ASSERT_DOUBLE_EQ(spec.reference.frequency_hz, c.reference_hz);
  ASSERT_DOUBLE_EQ(spec.sampling.rate_hz, c.rate_hz);
  ASSERT_NEAR(spec.plant.a0, g.a0, 1e-6 * g.a0);
  try {
    const DesignResult r = run_design(spec);
    // Shipped: the claims that make it shippable hold, each measured independently of the
    // acceptance flag: poles inside the circle, exact internal model, Lemma 2, both formats.
    EXPECT_TRUE(r.loop.stable);
    EXPECT_LT(r.loop.max_pole_radius, 1.0);
    // No shipped loop keeps a mode slower than τ = 20 ms (−50 rad/s).
    EXPECT_LE(r.loop.slowest_time_constant_s, kMaxSlowestTimeConstantS);
    EXPECT_LE(r.loop.slowest_pole_real_rad_s, -50.0);
    EXPECT_LT(r.loop.s_at_reference, 1e-6);
    EXPECT_LE(r.discrete.lemma2_max_rel_residual, 1e-9);
    EXPECT_TRUE(r.realization.accepted);
    EXPECT_TRUE(r.realization.verify_f32.stable && r.realization.verify_q31.stable);
    EXPECT_LE(std::abs(r.realization.verify_q31.internal_model_error_hz), 1e-4);
    if (r.stabilizer.fallback) {
      EXPECT_FALSE(r.stabilizer.fallback_reason.empty());
    }
    std::printf("[grid] r=%.1f f=%g Hz fs=%g: SHIPPED %s%s slowest %.1f rad/s |S|max %.2f\n",
                c.resonance_scale, c.reference_hz, c.rate_hz, r.stabilizer.method.c_str(),
                r.stabilizer.fallback ? " (fallback)" : "", r.loop.slowest_pole_real_rad_s,
                r.loop.max_sensitivity);
  } catch (const DesignRefused& refused) {
    const std::string message = refused.what();
    std::printf("[grid] r=%.1f f=%g Hz fs=%g: REFUSED %s\n", c.resonance_scale, c.reference_hz,
                c.rate_hz, message.c_str());
    // The 50 and 200 Hz cases were refused only for Q31 realization of K (a near-DC section at
    // a normalized gain of 4 or more after its pole pair was split); realize appends a gain
    // section for that now, so they must ship.
    EXPECT_NE(c.reference_hz, 50.0) << "must ship: " << message;
    EXPECT_NE(c.reference_hz, 200.0) << "must ship: " << message;
    EXPECT_EQ(message.rfind("grid.toml: ", 0), 0u) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_GT(message.size(), 30u) << "a reason, not just a word: " << message;
  }
}

std::string grid_text(double reference_hz) {
  return replace_line(replace_line(replace_line(paper_text(), "frequency_hz", number(reference_hz)),
                                   "load_points", "5"),
                      "resonance_points", "5");
}

// A K whose slowest mode is slower than τ = 20 ms is refused with that reason: the paper-shape
// stand-in (tools/design/README.md, "Paper-shape stand-in", a 50 Hz K) at 200 Hz keeps a mode at
// about −41 rad/s.
TEST(DesignGridAnchor, TooSlowAModeIsRefusedWithTheReason) {
  DesignSpec spec = parse_design_text(grid_text(200.0), "grid.toml");
  spec.stabilizer.method = StabilizerMethod::kPaperShape;
  try {
    (void)run_design(spec);
    ADD_FAILURE() << "a loop with a mode slower than 20 ms was shipped";
  } catch (const DesignRefused& refused) {
    const std::string message = refused.what();
    EXPECT_NE(message.find("slowest closed-loop time constant"), std::string::npos) << message;
    EXPECT_NE(message.find("exceeds 20 ms"), std::string::npos) << message;
  }
}

// The H∞ design at 200 Hz: ρ = 0.1 leaves the internal-model pair at about −20 rad/s; the tool
// doubles ρ until the mode meets τ ≤ 20 ms (ρ = 0.4, about −81 rad/s), before realization.
TEST(DesignGridAnchor, HinfAt200HzRaisesRhoUntilTheSlowModeIsFastEnough) {
  const DesignSpec spec = parse_design_text(grid_text(200.0), "grid.toml");
  const ContinuousDesign continuous = make_continuous_design(spec);
  const DiscreteDesign discrete = discretize(spec, continuous, design_antiwindup(spec, continuous));
  const StabilizerResult k = design_stabilizer(spec, continuous, discrete);
  ASSERT_FALSE(k.fallback) << k.fallback_reason;
  EXPECT_EQ(k.rho_doublings, 2);
  EXPECT_DOUBLE_EQ(k.rho_used, 0.4);
  const LoopFigures loop =
      analyze_loop(loop_transfer(k.discrete, discrete, discrete.plant), continuous.omega0_rad_s);
  EXPECT_TRUE(loop.stable);
  EXPECT_LE(loop.slowest_time_constant_s, kMaxSlowestTimeConstantS);
  // The shipped 50 Hz file needs no remedy: its ρ is used as written.
  const DesignSpec paper = parse_design_text(grid_text(50.0), "grid.toml");
  const ContinuousDesign c50 = make_continuous_design(paper);
  const StabilizerResult k50 =
      design_stabilizer(paper, c50, discretize(paper, c50, design_antiwindup(paper, c50)));
  EXPECT_EQ(k50.rho_doublings, 0);
  EXPECT_DOUBLE_EQ(k50.rho_used, 0.1);
}

std::vector<GridCase> grid() {
  std::vector<GridCase> cases;
  for (double scale : {1.0, 0.8}) {
    for (double f : {5.0, 50.0, 200.0}) {
      for (double fs : {10000.0, 20000.0, 50000.0}) cases.push_back({scale, f, fs});
    }
  }
  return cases;
}

INSTANTIATE_TEST_SUITE_P(Untuned, DesignGrid, ::testing::ValuesIn(grid()),
                         [](const ::testing::TestParamInfo<GridCase>& p) {
                           char name[64];
                           std::snprintf(
                               name, sizeof name, "r%02d_f%g_fs%gk",
                               static_cast<int>(std::lround(p.param.resonance_scale * 10)),
                               p.param.reference_hz, p.param.rate_hz / 1000.0);
                           return std::string(name);
                         });

// The nominal stage at the paper's 50 Hz and 20 kHz must not be refused: the grid test above
// would otherwise pass with every case refused.
TEST(DesignGridAnchor, NominalPaperCaseIsShipped) {
  DesignSpec spec = parse_design_text(
      replace_line(replace_line(paper_text(), "load_points", "5"), "resonance_points", "5"),
      "grid.toml");
  EXPECT_NO_THROW((void)run_design(spec));
}

}  // namespace
}  // namespace nanoservo::design::model
