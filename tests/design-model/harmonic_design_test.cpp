// The multi-mode internal model (tools/design/README.md, "Multi-mode internal model"): the two
// shipped harmonic design files are verified designs with every internal-model pole exactly
// at its frequency, the lower gain margin of the paper loop, and the refusals of bad harmonic
// sets. Figures are pinned in tests/testing/include/nanoservo/testing/pinned_figures.hpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <string>

#include "nanoservo/design/model/pipeline.hpp"
#include "nanoservo/testing/pinned_figures.hpp"

namespace nanoservo::design::model {
namespace {

std::string design_text(const std::string& file) {
  std::FILE* f = std::fopen((std::string(NANOSERVO_DESIGNS_DIR) + "/" + file).c_str(), "rb");
  std::string text;
  for (int c = std::fgetc(f); c != EOF; c = std::fgetc(f)) text.push_back(static_cast<char>(c));
  std::fclose(f);
  return text;
}

// The shipped loop, the realized internal model per harmonic and format, Lemma 2, Popov, and
// the pinned loop figures (|S(kf)| is exactly 0 at every harmonic held: the loop has its pole
// on the unit circle there).
void expect_verified_harmonic_design(const pinned::LoopFigures& pin,
                                     const pinned::LowerMargin& lower,
                                     const std::vector<int>& harmonics) {
  const DesignResult r =
      run_design(parse_design_file(std::string(NANOSERVO_DESIGNS_DIR) + "/" + pin.design_file));
  ASSERT_EQ(r.spec.reference.harmonics, harmonics);
  EXPECT_TRUE(r.loop.stable);
  EXPECT_LE(r.loop.slowest_time_constant_s, kMaxSlowestTimeConstantS);
  EXPECT_LT(r.loop.s_at_reference, 1e-9);
  for (const int k : harmonics) {
    ASSERT_LE(static_cast<std::size_t>(k), r.loop.s_at_multiples.size());
    EXPECT_LT(r.loop.s_at_multiples[k - 1], 1e-9) << "|S| at harmonic " << k;
  }
  // Each extra pair is a closed-loop pole exactly where the placement put it,
  // e^{(−σ_k + jkω0)T} (the eigenvalues of the loop's state-space model agree to about 1e-9).
  ASSERT_EQ(r.stabilizer.resonant_harmonics.size(), harmonics.size() - 1);
  const double t = 1.0 / r.spec.sampling.rate_hz;
  for (std::size_t i = 0; i < r.stabilizer.resonant_harmonics.size(); ++i) {
    const double wk =
        2.0 * M_PI * r.spec.reference.frequency_hz * r.stabilizer.resonant_harmonics[i];
    const lti::Complex target =
        std::exp(lti::Complex(-r.stabilizer.resonant_decay_rad_s[i], wk) * t);
    double nearest = 1.0;
    for (const lti::Complex& p : r.loop.poles_z) nearest = std::min(nearest, std::abs(p - target));
    EXPECT_LT(nearest, 1e-7) << "pair at harmonic " << r.stabilizer.resonant_harmonics[i];
  }
  EXPECT_LE(r.lemma1_residual, 1e-9);
  EXPECT_LE(r.discrete.lemma2_max_rel_residual, 1e-9);
  EXPECT_TRUE(r.antiwindup.popov.satisfied_numerically);
  EXPECT_TRUE(r.antiwindup.popov.satisfied_analytically);
  EXPECT_TRUE(r.realization.accepted);
  EXPECT_TRUE(r.realization.verify_f32.stable);
  EXPECT_TRUE(r.realization.verify_q31.stable);
  for (const auto* v : {&r.realization.verify_f32, &r.realization.verify_q31}) {
    const double target = v == &r.realization.verify_f32 ? 1e-3 : 1e-4;  // Hz
    ASSERT_EQ(v->harmonic_error_hz.size(), harmonics.size());
    for (std::size_t i = 0; i < harmonics.size(); ++i) {
      std::printf("%s harmonic %d: realized %.9f Hz, error %.3e mHz\n", pin.design_file,
                  r.spec.reference.harmonics[i], v->harmonic_hz[i], 1e3 * v->harmonic_error_hz[i]);
      EXPECT_LE(std::abs(v->harmonic_error_hz[i]), target);
    }
  }
  const double load_g = 1e3 * r.robustness.max_stable_load_kg;
  std::printf(
      "pinned = {\"%s\", %.6g, %.6g, %.6g, 0, %.6g, %.6g, %.6g}; lower %.6g dB at %.6g Hz\n",
      pin.design_file, r.loop.slowest_pole_real_rad_s, r.loop.max_sensitivity, r.loop.s_at_2f,
      load_g, r.robustness.resonance_scale_min, r.robustness.resonance_scale_max,
      r.loop.lower_gain_margin_db, r.loop.lower_gain_margin_hz);
  const double k = pinned::kRelative;
  EXPECT_NEAR(r.loop.slowest_pole_real_rad_s, pin.slowest_mode_rad_s,
              k * std::abs(pin.slowest_mode_rad_s));
  EXPECT_NEAR(r.loop.max_sensitivity, pin.max_sensitivity, k * pin.max_sensitivity);
  EXPECT_NEAR(r.loop.s_at_2f, pin.s_at_2f, k * pin.s_at_2f);
  EXPECT_NEAR(load_g, pin.max_stable_load_g, 1e-9);
  EXPECT_NEAR(r.robustness.resonance_scale_min, pin.resonance_scale_min, 1e-9);
  EXPECT_NEAR(r.robustness.resonance_scale_max, pin.resonance_scale_max, 1e-9);
  EXPECT_NEAR(r.loop.lower_gain_margin_db, lower.db, k * std::abs(lower.db));
  EXPECT_NEAR(r.loop.lower_gain_margin_hz, lower.hz, k * lower.hz);
}

TEST(HarmonicDesign, Paper50HzHarmonicIsVerifiedWithEveryModeOnItsFrequency) {
  expect_verified_harmonic_design(pinned::kPaper50HzHarmonic, pinned::kPaper50HzHarmonicLowerMargin,
                                  {1, 3, 5, 7, 9});
}

TEST(HarmonicDesign, Paper5HzHarmonicIsVerifiedWithEveryModeOnItsFrequency) {
  expect_verified_harmonic_design(pinned::kPaper5HzHarmonic, pinned::kPaper5HzHarmonicLowerMargin,
                                  {1, 3});
}

// The paper-50hz loop is conditionally stable: its phase crosses −180° at 76.7 Hz with
// |L| = 13.6, so a gain reduction of 22.7 dB (deep saturation) destabilizes it.
TEST(HarmonicDesign, Paper50HzLowerGainMargin) {
  const pinned::LowerMargin& pin = pinned::kPaper50HzLowerMargin;
  const DesignResult r =
      run_design(parse_design_file(std::string(NANOSERVO_DESIGNS_DIR) + "/" + pin.design_file));
  EXPECT_EQ(r.spec.reference.harmonics, (std::vector<int>{1}));
  EXPECT_NEAR(r.loop.lower_gain_margin_db, pin.db, pinned::kRelative * std::abs(pin.db));
  EXPECT_NEAR(r.loop.lower_gain_margin_hz, pin.hz, pinned::kRelative * pin.hz);
  // |L| = 13.66 at the crossing: the 13.6 quoted to its printed precision.
  EXPECT_NEAR(std::pow(10.0, -r.loop.lower_gain_margin_db / 20.0), 13.6, 0.1);
}

// Each bad set is refused by the parser with one message naming [reference] harmonics.
TEST(HarmonicDesign, BadHarmonicSetsAreRefusedWithTheKey) {
  const std::string text = design_text("paper-50hz-harmonic.toml");
  const std::string key = "harmonics = [1, 3, 5, 7, 9]";
  ASSERT_NE(text.find(key), std::string::npos);
  const struct {
    const char* set;
    const char* message;
  } cases[] = {
      {"[1, 3, 3]", "harmonic 3 is listed twice"},
      {"[0, 1]", "every entry must be an integer from 1 to 1000, got 0"},
      {"[1, 2.5]", "every entry must be an integer from 1 to 1000, got 2.5"},
      {"[3]", "must include 1"},
      {"[1, 200]", "is at or above the Nyquist frequency"},
      {"[1, 13]", "is beyond the bandwidth the plant allows"},
  };
  for (const auto& c : cases) {
    std::string bad = text;
    bad.replace(bad.find(key), key.size(), std::string("harmonics = ") + c.set);
    try {
      (void)parse_design_text(bad, "bad.toml");
      ADD_FAILURE() << c.set << " was accepted";
    } catch (const DesignInputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("bad.toml: [reference] harmonics: "), std::string::npos) << what;
      EXPECT_NE(what.find(c.message), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
}

// The numerics proofs for the other shipped multi-mode files (the two above are pinned as
// well): every pole of the internal model on its frequency in both formats, Lemma 2, the
// quantized loops, Popov, and each placed pair where the placement put it.
TEST(HarmonicDesign, EveryOtherShippedHarmonicDesignCarriesTheNumericsProofs) {
  for (const char* file :
       {"paper-50hz-harmonic-123.toml", "raster-10hz-harmonic.toml", "raster-25hz-harmonic.toml"}) {
    const DesignResult r =
        run_design(parse_design_file(std::string(NANOSERVO_DESIGNS_DIR) + "/" + file));
    const std::vector<int>& harmonics = r.spec.reference.harmonics;
    ASSERT_GE(harmonics.size(), 3U) << file;
    EXPECT_TRUE(r.loop.stable) << file;
    EXPECT_LE(r.discrete.lemma2_max_rel_residual, 1e-9) << file;
    EXPECT_TRUE(r.antiwindup.popov.satisfied_numerically) << file;
    EXPECT_TRUE(r.antiwindup.popov.satisfied_analytically) << file;
    EXPECT_TRUE(r.realization.accepted) << file;
    EXPECT_TRUE(r.realization.verify_f32.stable) << file;
    EXPECT_TRUE(r.realization.verify_q31.stable) << file;
    for (const auto* v : {&r.realization.verify_f32, &r.realization.verify_q31}) {
      const double target = v == &r.realization.verify_f32 ? 1e-3 : 1e-4;  // Hz
      ASSERT_EQ(v->harmonic_error_hz.size(), harmonics.size()) << file;
      for (const double error_hz : v->harmonic_error_hz) {
        EXPECT_LE(std::abs(error_hz), target) << file;
      }
    }
    for (const int k : harmonics) EXPECT_LT(r.loop.s_at_multiples[k - 1], 1e-9) << file << k;
  }
}

// A set the parser lets through can still be beyond what the loop holds: with 11f (550 Hz) added
// to paper-50hz-harmonic's set, placing the pairs needs a resonant factor with zeros outside the
// unit circle, and θ1 = θ̃1/IMU would be unstable. The design is refused naming the harmonic.
TEST(HarmonicDesign, ASetTheLoopCannotHoldIsRefusedNamingTheHarmonic) {
  std::string text = design_text("paper-50hz-harmonic.toml");
  const std::string key = "harmonics = [1, 3, 5, 7, 9]";
  ASSERT_NE(text.find(key), std::string::npos);
  text.replace(text.find(key), key.size(), "harmonics = [1, 3, 5, 7, 9, 11]");
  try {
    (void)run_design(parse_design_text(text, "wide.toml"));
    ADD_FAILURE() << "[1, 3, 5, 7, 9, 11] was accepted";
  } catch (const DesignRefused& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("wide.toml: harmonic internal model: harmonic "), std::string::npos)
        << what;
    EXPECT_NE(what.find("cannot be held"), std::string::npos) << what;
    EXPECT_NE(what.find("outside the unit circle"), std::string::npos) << what;
  }
}

// Without the key the design is the single model of (32), as every file before the key.
TEST(HarmonicDesign, DefaultIsTheSingleInternalModel) {
  const DesignSpec spec =
      parse_design_file(std::string(NANOSERVO_DESIGNS_DIR) + "/paper-50hz.toml");
  EXPECT_EQ(spec.reference.harmonics, (std::vector<int>{1}));
}

}  // namespace
}  // namespace nanoservo::design::model
