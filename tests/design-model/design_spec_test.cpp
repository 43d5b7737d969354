// The design file: the shipped paper designs parse to the paper's numbers, and every kind of
// bad input is refused with one message that names the offending item.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "nanoservo/design/model/design_spec.hpp"

namespace nanoservo::design::model {
namespace {

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const std::string kPaper50 = std::string(NANOSERVO_DESIGNS_DIR) + "/paper-50hz.toml";

TEST(DesignSpec, Paper50HzRestatesThePaper) {
  const DesignSpec spec = parse_design_file(kPaper50);
  EXPECT_EQ(spec.name, "paper-50hz");
  EXPECT_EQ(spec.source_name, "paper-50hz.toml");
  EXPECT_DOUBLE_EQ(spec.plant.a2, 5810.0);
  EXPECT_DOUBLE_EQ(spec.plant.a1, 1.09e7);
  EXPECT_DOUBLE_EQ(spec.plant.a0, 3.52e10);
  EXPECT_DOUBLE_EQ(spec.plant.b0, 5.13e5);
  EXPECT_DOUBLE_EQ(spec.reference.frequency_hz, 50.0);
  EXPECT_DOUBLE_EQ(spec.sampling.rate_hz, 20000.0);
  EXPECT_TRUE(spec.sampling.computation_delay);
  EXPECT_DOUBLE_EQ(spec.actuator.sigma2_v, 10.0);
  EXPECT_NEAR(spec.uncertainty.alpha_s, 1.0 / (200.0 * M_PI), 1e-18);
  ASSERT_TRUE(spec.printed_k.has_value());
  EXPECT_EQ(spec.printed_k->denominator.size(), 7u);
  ASSERT_TRUE(spec.printed_theta.has_value());
  EXPECT_EQ(spec.stabilizer.method, StabilizerMethod::kHinf);
}

TEST(DesignSpec, Paper5HzDiffersOnlyInTheReference) {
  const DesignSpec spec = parse_design_file(std::string(NANOSERVO_DESIGNS_DIR) + "/paper-5hz.toml");
  EXPECT_DOUBLE_EQ(spec.reference.frequency_hz, 5.0);
  EXPECT_FALSE(spec.printed_k.has_value());
}

// The robust design files restate the same paper data; only the name and the stabilizer mode
// (with its margin and fit order) differ, and paper-50hz's harmonic weight (harmonic_gain),
// which the robust 50 Hz design cannot carry through Q31 realization yet.
TEST(DesignSpec, RobustFilesAreThePaperDataInRobustMode) {
  for (const std::string hz : {"50hz", "5hz"}) {
    const std::string dir = std::string(NANOSERVO_DESIGNS_DIR) + "/";
    const DesignSpec paper = parse_design_file(dir + "paper-" + hz + ".toml");
    const DesignSpec robust = parse_design_file(dir + "paper-" + hz + "-robust.toml");
    EXPECT_EQ(robust.name, "paper-" + hz + "-robust");
    EXPECT_EQ(robust.stabilizer.hinf.mode, RobustnessMode::kRobust);
    EXPECT_EQ(paper.stabilizer.hinf.mode, RobustnessMode::kPaper);
    EXPECT_DOUBLE_EQ(robust.stabilizer.hinf.robust_margin, 0.1);
    EXPECT_EQ(robust.stabilizer.hinf.robust_fit_sections, 2);
    const auto same_weight = [](const RationalWeight& a, const RationalWeight& b) {
      return a.gain == b.gain && a.numerator == b.numerator && a.denominator == b.denominator;
    };
    EXPECT_TRUE(same_weight(paper.w1, robust.w1) && same_weight(paper.w2, robust.w2)) << hz;
    EXPECT_EQ(paper.plant.a0, robust.plant.a0);
    EXPECT_EQ(paper.plant.b0, robust.plant.b0);
    EXPECT_EQ(paper.reference.frequency_hz, robust.reference.frequency_hz);
    EXPECT_EQ(paper.sampling.rate_hz, robust.sampling.rate_hz);
    EXPECT_EQ(paper.actuator.sigma2_v, robust.actuator.sigma2_v);
    EXPECT_EQ(paper.antiwindup.alpha_s, robust.antiwindup.alpha_s);
    EXPECT_EQ(paper.stabilizer.hinf.rho, robust.stabilizer.hinf.rho);
    EXPECT_EQ(paper.stabilizer.hinf.w3, robust.stabilizer.hinf.w3);
    EXPECT_EQ(paper.stabilizer.hinf.epsilon, robust.stabilizer.hinf.epsilon);
    EXPECT_EQ(paper.robustness.load_max_kg, robust.robustness.load_max_kg);
    EXPECT_EQ(paper.robustness.resonance_scale_min, robust.robustness.resonance_scale_min);
    EXPECT_EQ(paper.robustness.resonance_scale_max, robust.robustness.resonance_scale_max);
  }
}

// [adaptive] is optional: without it the law is AdaptiveModelParameters' defaults (the shipped
// designs' blobs and headers carry those), with it each key replaces its default.
TEST(DesignSpec, AdaptiveTableDefaultsAndOverrides) {
  std::string text = read(kPaper50);
  const AdaptiveModelParameters defaults{};
  const DesignSpec plain = parse_design_text(text, "a.toml");
  EXPECT_EQ(plain.adaptive.forgetting_rate, defaults.forgetting_rate);
  EXPECT_EQ(plain.adaptive.power_floor_um2, defaults.power_floor_um2);
  EXPECT_EQ(plain.adaptive.gain_max, defaults.gain_max);
  text += "\n[adaptive]\nstep_size = 0.25\nforgetting_rate = 0.000244140625\ngain_max = 1.75\n";
  const DesignSpec tuned = parse_design_text(text, "a.toml");
  EXPECT_EQ(tuned.adaptive.step_size, 0.25F);
  EXPECT_EQ(tuned.adaptive.forgetting_rate, 0x1p-12F);
  EXPECT_EQ(tuned.adaptive.gain_max, 1.75F);
  EXPECT_EQ(tuned.adaptive.gain_min, defaults.gain_min);
  EXPECT_EQ(tuned.adaptive.max_gain_step, defaults.max_gain_step);
}

TEST(DesignSpec, HashIsOfTheBytes) {
  const std::string text = read(kPaper50);
  EXPECT_EQ(parse_design_text(text, "a.toml").source_hash, fnv1a64(text));
  EXPECT_NE(fnv1a64(text), fnv1a64(text + " "));
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cULL);  // FNV-1a 64 test vector
}

struct BadInput {
  std::string label;
  std::string find;     // text in the paper file to replace
  std::string replace;  // replacement
  std::string expect;   // substring the message must contain (names the item)
};

class DesignSpecRejects : public ::testing::TestWithParam<BadInput> {};

TEST_P(DesignSpecRejects, WithOneMessageNamingTheItem) {
  const BadInput& bad = GetParam();
  std::string text = read(kPaper50);
  const auto at = text.find(bad.find);
  ASSERT_NE(at, std::string::npos) << bad.find;
  text.replace(at, bad.find.size(), bad.replace);
  try {
    (void)parse_design_text(text, "bad.toml");
    FAIL() << bad.label << ": accepted";
  } catch (const DesignInputError& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.rfind("bad.toml", 0), 0u) << message;
    EXPECT_NE(message.find(bad.expect), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "one line: " << message;
  }
}

INSTANTIATE_TEST_SUITE_P(
    BadFiles, DesignSpecRejects,
    ::testing::Values(
        BadInput{"unstable plant", "a0 = 3.52e10", "a0 = 3.52e12", "[plant] a0: unstable plant"},
        BadInput{"negative a2", "a2 = 5810.0", "a2 = -5810.0", "[plant] a2: unstable plant"},
        BadInput{"reference at Nyquist", "frequency_hz = 50.0", "frequency_hz = 10000.0",
                 "[reference] frequency_hz: 10000 Hz is at or above the Nyquist"},
        BadInput{"reference above 0.2 fs", "frequency_hz = 50.0", "frequency_hz = 4500.0",
                 "outside the supported range"},
        BadInput{"sigma1 >= sigma2", "sigma1_v = 0.0", "sigma1_v = 10.0", "[actuator] sigma1_v"},
        BadInput{"improper weight", "numerator = [1.0]\n", "numerator = [1.0, 0.0, 0.0, 0.0]\n",
                 "[weights.w1] numerator: improper weight"},
        BadInput{"weight pole on the jw axis", "denominator = [1.0, 0.02, 1.0e-4]",
                 "denominator = [1.0, 0.0, 1.0e-4]",
                 "[weights.w1] denominator: pole on the jω axis"},
        BadInput{"weight pole at the origin", "denominator = [1.0, 0.02, 1.0e-4]",
                 "denominator = [1.0, 0.02, 0.0]", "[weights.w1] denominator: pole on the jω axis"},
        BadInput{"unstable weight", "denominator = [1.0, 722.57, 5.22e7]",
                 "denominator = [1.0, -722.57, 5.22e7]", "[weights.w2] denominator: unstable pole"},
        BadInput{"unknown key", "b0 = 5.13e5", "b0 = 5.13e5\nb1 = 1.0", "[plant] b1: unknown key"},
        BadInput{"unknown table", "[sensor]", "[sensors]", "sensors: unknown table"},
        BadInput{"missing key", "b0 = 5.13e5", "", "[plant] b0: missing"},
        BadInput{"string for number", "rate_hz = 20000.0", "rate_hz = \"fast\"",
                 "[sampling] rate_hz: must be a number"},
        BadInput{"negative rate", "rate_hz = 20000.0", "rate_hz = -1.0", "[sampling] rate_hz"},
        BadInput{"nan", "k0 = 75920.0", "k0 = nan", "[uncertainty] k0: must be finite"},
        BadInput{"popov impossible", "gamma_min = 0.0", "gamma_min = -2.0",
                 "[antiwindup] gamma_min"},
        BadInput{"alpha mismatch", "[antiwindup]\nalpha_s = 1.5915494309189533e-3",
                 "[antiwindup]\nalpha_s = 2.0e-3", "[antiwindup] alpha_s: must equal"},
        BadInput{"unknown method", "method = \"hinf\"", "method = \"lqg\"",
                 "[stabilizer] method: 'lqg'"},
        BadInput{"unknown stabilizer key", "zeta = 1.0e-4", "zeta = 1.0e-4\nsigma = 1",
                 "[stabilizer] sigma: unknown key"},
        BadInput{"unknown stabilizer mode", "mode = \"paper\"", "mode = \"fast\"",
                 "[stabilizer] mode: 'fast'"},
        BadInput{"gamma below optimum", "gamma_factor = 1.01", "gamma_factor = 0.9",
                 "[stabilizer] gamma_factor"},
        BadInput{"pade order", "pade_order = 2", "pade_order = 0", "[stabilizer] pade_order"},
        BadInput{"pade order real", "pade_order = 2", "pade_order = 2.5",
                 "[stabilizer] pade_order: must be an integer"},
        BadInput{"negative w3", "w3 = 7.0e-8", "w3 = -7.0e-8", "[stabilizer] w3"},
        BadInput{"zero epsilon", "epsilon = 1.0e-9", "epsilon = 0.0", "[stabilizer] epsilon"},
        BadInput{"robust above nyquist", "robust_hz = 400.0", "robust_hz = 12000.0",
                 "[stabilizer] robust_hz"},
        BadInput{"mode list named", "mode = \"paper\"", "mode = \"Robust\"",
                 "[stabilizer] mode: 'Robust' is not one of: paper, robust, resonance-term"},
        BadInput{"robust margin zero", "robust_zeta = 0.25",
                 "robust_zeta = 0.25\nrobust_margin = 0.0",
                 "[stabilizer] robust_margin: must be positive"},
        BadInput{"robust margin large", "robust_zeta = 0.25",
                 "robust_zeta = 0.25\nrobust_margin = 1.5",
                 "[stabilizer] robust_margin: must be in (0, 1]"},
        BadInput{"robust margin string", "robust_zeta = 0.25",
                 "robust_zeta = 0.25\nrobust_margin = \"wide\"",
                 "[stabilizer] robust_margin: must be a number"},
        BadInput{"robust fit sections", "robust_zeta = 0.25",
                 "robust_zeta = 0.25\nrobust_fit_sections = 4",
                 "[stabilizer] robust_fit_sections: must be between 1 and 3"},
        BadInput{"harmonic gain negative", "harmonic_gain = 1.0", "harmonic_gain = -1.0",
                 "[stabilizer] harmonic_gain: must be in [0, 100]"},
        BadInput{"adaptive rate not a power of two", "[robustness]\n",
                 "[adaptive]\nforgetting_rate = 0.001\n[robustness]\n",
                 "[adaptive] forgetting_rate: must be a power of two"},
        BadInput{"adaptive gain order", "[robustness]\n",
                 "[adaptive]\ngain_min = 1.2\n[robustness]\n",
                 "[adaptive] gain_initial: must lie in [gain_min, gain_max]"},
        BadInput{"adaptive step too large", "[robustness]\n",
                 "[adaptive]\nmax_gain_step = 0.1\n[robustness]\n",
                 "[adaptive] max_gain_step: must be in"},
        BadInput{"adaptive unknown key", "[robustness]\n", "[adaptive]\nmu = 0.5\n[robustness]\n",
                 "[adaptive] mu: unknown key"},
        BadInput{"robust fit sections real", "robust_zeta = 0.25",
                 "robust_zeta = 0.25\nrobust_fit_sections = 2.0",
                 "[stabilizer] robust_fit_sections: must be an integer"},
        BadInput{"zero gain", "gain = 85.0", "gain = 0", "[weights.w1] gain"},
        BadInput{"bad name", "name = \"paper-50hz\"", "name = \"9 lives\"", "[design] name"},
        BadInput{"syntax", "[plant]", "[plant", "TOML syntax error"},
        BadInput{"damping ratio dac bits", "dac_bits = 20", "dac_bits = 40",
                 "[actuator] dac_bits"}),
    [](const ::testing::TestParamInfo<BadInput>& param_info) {
      std::string name;
      for (char c : param_info.param.label)
        name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
      return name;
    });

}  // namespace
}  // namespace nanoservo::design::model
