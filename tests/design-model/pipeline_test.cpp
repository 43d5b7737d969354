// The whole design for the two paper files: what is shipped, and that it is verified.
#include <gtest/gtest.h>

#include <cmath>

#include "nanoservo/design/model/pipeline.hpp"
#include "nanoservo/design/model/report.hpp"

namespace nanoservo::design::model {
namespace {

DesignResult design(const std::string& file) {
  return run_design(parse_design_file(std::string(NANOSERVO_DESIGNS_DIR) + "/" + file));
}

void expect_verified(const DesignResult& r) {
  // The shipped loop (double precision, ZOH plant, computation delay).
  EXPECT_TRUE(r.loop.stable);
  EXPECT_LT(r.loop.max_pole_radius, 1.0);
  // Slowest mode decays with τ ≤ 20 ms (tools/design/README.md, "Acceptance bounds"; the printed
  // K's slow pair near ω0 is gone).
  EXPECT_LE(r.loop.slowest_time_constant_s, 0.020);
  // Exact internal model: S vanishes at ω0 up to the rounding of e^{±jω0T}.
  EXPECT_LT(r.loop.s_at_reference, 1e-9);
  // Lemma 2 (13) in double precision.
  EXPECT_LE(r.discrete.lemma2_max_rel_residual, 1e-9);
  EXPECT_LE(r.discrete.augmented_max_rel_residual, 1e-9);
  // After quantization: realize re-verified both formats.
  EXPECT_TRUE(r.realization.accepted);
  EXPECT_TRUE(r.realization.verify_f32.stable);
  EXPECT_TRUE(r.realization.verify_q31.stable);
  EXPECT_LT(r.realization.verify_q31.max_section_pole_radius, 1.0 + 1e-12);
  EXPECT_LE(std::abs(r.realization.verify_q31.internal_model_error_hz), 1e-4);  // 0.1 mHz
  EXPECT_LE(std::abs(r.realization.verify_f32.internal_model_error_hz), 1e-3);  // 1 mHz
  // The printed K is never what ships.
  if (r.printed_k.present) {
    EXPECT_FALSE(r.printed_k.stable);
  }
  // Noise figures are finite and positive: the encoder LSB reaches the DAC through C.
  EXPECT_GT(r.noise.dac_rms_v_per_lsb, 0.0);
  EXPECT_TRUE(std::isfinite(r.noise.dac_rms_v_per_lsb));
}

// The shipped paper-weight loop is at least as good as the loop the paper intended (the printed
// K with its right-half-plane zero pair moved into the left half plane: |S(j2ω0)| ≈ 0.111,
// |S(j3ω0)| ≈ 0.256), measured on the discrete loop with the delay (tools/design/README.md,
// "Acceptance bounds").
void expect_paper_loop_shape(const DesignResult& r) {
  EXPECT_LE(r.loop.max_sensitivity, 2.2);
  EXPECT_LE(r.loop.s_at_2f, 0.12);
  EXPECT_LE(r.loop.s_at_3f, 0.26);
}

TEST(Pipeline, Paper50HzShipsAVerifiedDesign) {
  const DesignResult r = design("paper-50hz.toml");
  expect_verified(r);
  expect_paper_loop_shape(r);
  std::printf(
      "paper-50hz: %s%s; slowest %.2f rad/s, |S|max %.3f @ %.0f Hz, BW %.0f Hz, GM %.2f dB,"
      " PM %.1f deg, |S(2f)| %.4f, |S(3f)| %.4f, noise %.3e V/LSB, |C(10k)| %.3e,"
      " max load %.0f g, r in [%.3f, %.3f], small-gain %.3f; rejected hinf: %s\n",
      r.stabilizer.method.c_str(), r.stabilizer.fallback ? " (fallback)" : "",
      r.loop.slowest_pole_real_rad_s, r.loop.max_sensitivity, r.loop.max_sensitivity_hz,
      r.loop.bandwidth_hz, r.loop.gain_margin_db, r.loop.phase_margin_deg, r.loop.s_at_2f,
      r.loop.s_at_3f, r.noise.dac_rms_v_per_lsb, r.noise.controller_gain_at_10khz_v_per_m,
      1e3 * r.robustness.max_stable_load_kg, r.robustness.resonance_scale_min,
      r.robustness.resonance_scale_max, r.robustness.small_gain_peak,
      r.rejected_hinf_reason.c_str());
  // A fallback is only ever shipped with the reason that made it necessary.
  if (r.stabilizer.fallback) {
    EXPECT_FALSE(r.stabilizer.fallback_reason.empty());
    EXPECT_FALSE(r.rejected_hinf_reason.empty());
  }
  // An honest negative result (tools/design/README.md, "Loop shape and robustness"): the paper
  // weights ask for no robustness, and the paper-mode design does not hold the 0-200 g set
  // (measured 110 g; 5 g grid steps).
  EXPECT_GE(r.robustness.max_stable_load_kg, 0.0);
  EXPECT_LT(r.robustness.max_stable_load_kg, 0.2);
  EXPECT_FALSE(r.robustness.certified);
  EXPECT_GT(r.robustness.small_gain_peak, 1.0);
}

TEST(Pipeline, Paper5HzShipsAVerifiedDesign) {
  const DesignResult r = design("paper-5hz.toml");
  expect_verified(r);
  expect_paper_loop_shape(r);
  std::printf(
      "paper-5hz: %s%s; slowest %.2f rad/s, |S|max %.3f, BW %.0f Hz, |S(2f)| %.4g, "
      "|S(3f)| %.4g, max load %.0f g\n",
      r.stabilizer.method.c_str(), r.stabilizer.fallback ? " (fallback)" : "",
      r.loop.slowest_pole_real_rad_s, r.loop.max_sensitivity, r.loop.bandwidth_hz, r.loop.s_at_2f,
      r.loop.s_at_3f, 1e3 * r.robustness.max_stable_load_kg);
}

// The robust mode (tools/designs/*-robust.toml): W_Δ from the 0-200 g / ±20 % set.
//   - the dense grid (41 loads × 41 resonance scales here, the discrete loop with the ZOH plant
//     and the computation delay) is stable everywhere;
//   - the analytic bound sup |T_d| W_Δ < 1 against the unfitted envelope. The synthesis enforces
//     1/(1 + margin) = 0.909 on its continuous loop (Padé delay); the discrete T differs from it
//     by a few per cent where the bound peaks (300-600 Hz: Tustin and ZOH terms of order ωT/2 ≈
//     0.08 that the Padé-2 model of the 2T delay carries to 1e-4), and the fit overbounds W_Δ
//     by ≥ 1 %. So the discrete bound must lie within 0.05 of the synthesis bound, which keeps
//     it ≤ 0.96 with headroom to 1 (measured 0.882 at 50 Hz, 0.885 at 5 Hz);
//   - the slowest mode is at least as fast as −50 rad/s (τ ≤ 20 ms).
void expect_robust(const DesignResult& r) {
  expect_verified(r);
  ASSERT_TRUE(r.stabilizer.robust.has_value());
  EXPECT_FALSE(r.stabilizer.fallback);
  EXPECT_TRUE(r.robustness.certified);
  EXPECT_GE(r.robustness.max_stable_load_kg, 0.2 - 1e-12);
  EXPECT_LE(r.robustness.resonance_scale_min, 0.8 + 1e-12);
  EXPECT_GE(r.robustness.resonance_scale_max, 1.2 - 1e-12);
  EXPECT_LT(r.robustness.grid_max_pole_radius, 1.0);
  EXPECT_LE(r.robustness.grid_max_real_rad_s, -50.0);
  const double synthesis_bound = r.stabilizer.robust->synthesis_bound;
  EXPECT_NEAR(synthesis_bound, 1.0 / (1.0 + r.spec.stabilizer.hinf.robust_margin), 1e-9);
  EXPECT_LT(r.robustness.small_gain_peak, 1.0);
  EXPECT_NEAR(r.robustness.small_gain_peak, synthesis_bound, 0.05);
  EXPECT_EQ(r.robustness.small_gain_points, kSmallGainPoints);
  EXPECT_EQ(r.robustness.small_gain_set_members, 402);
  // With K's realized (f32/Q31) coefficients as an extra multiplicative error (≈ 1e-5).
  EXPECT_LT(r.robustness.k_quantization_rel_error, 1e-3);
  EXPECT_GE(r.robustness.small_gain_peak_with_k_quantization, r.robustness.small_gain_peak);
  EXPECT_LT(r.robustness.small_gain_peak_with_k_quantization, 1.0);
  EXPECT_LE(r.loop.slowest_pole_real_rad_s, -50.0);
  // The comparison with the paper-weight design is computed, and that design is not robust.
  ASSERT_TRUE(r.paper_mode_loop.has_value() && r.paper_mode_robustness.has_value());
  EXPECT_LT(r.paper_mode_robustness->max_stable_load_kg, 0.2);
  EXPECT_GT(r.paper_mode_robustness->small_gain_peak, 1.0);
  const nlohmann::json j = design_json(r);
  for (const char* key :
       {"/robust_design/gives_up/s_at_3f/robust", "/robust_design/gives_up/s_at_3f/paper_mode",
        "/robust_design/analytic_bound/robust", "/robustness/analytic_bound/value",
        "/robustness/grid/max_pole_radius", "/robustness/set/loads_g", "/hinf/robust/scale_c",
        "/hinf/robust/w_delta_fit/numerator_s", "/hinf/mode"}) {
    EXPECT_TRUE(j.contains(nlohmann::json::json_pointer(key))) << key;
  }
  EXPECT_EQ(j["hinf"]["mode"], "robust");
  std::printf(
      "%s: gamma %.4g (paper mode %.4g), c %.4g, analytic bound %.4f @ %.0f Hz (paper "
      "mode %.3f), grid max |z| %.6f, max Re %.1f rad/s, max load %.0f g (paper mode %.0f "
      "g); |S|max %.3f (%.3f), |S(2f)| %.4f (%.4f), |S(3f)| %.4f (%.4f), BW %.0f Hz (%.0f), "
      "slowest %.1f rad/s (%.1f)\n",
      r.spec.name.c_str(), r.stabilizer.gamma, r.stabilizer.robust->paper_mode.gamma,
      r.stabilizer.robust->scale, r.robustness.small_gain_peak, r.robustness.small_gain_peak_hz,
      r.paper_mode_robustness->small_gain_peak, r.robustness.grid_max_pole_radius,
      r.robustness.grid_max_real_rad_s, 1e3 * r.robustness.max_stable_load_kg,
      1e3 * r.paper_mode_robustness->max_stable_load_kg, r.loop.max_sensitivity,
      r.paper_mode_loop->max_sensitivity, r.loop.s_at_2f, r.paper_mode_loop->s_at_2f,
      r.loop.s_at_3f, r.paper_mode_loop->s_at_3f, r.loop.bandwidth_hz,
      r.paper_mode_loop->bandwidth_hz, r.loop.slowest_pole_real_rad_s,
      r.paper_mode_loop->slowest_pole_real_rad_s);
}

TEST(Pipeline, Robust50HzHoldsTheWholeSet) {
  const DesignResult r = design("paper-50hz-robust.toml");
  expect_robust(r);
  // What it gives up at 50 Hz (the loop-shape bounds are for the paper-mode design):
  // the harmonics' sensitivity roughly doubles, bounded here so that a regression shows.
  EXPECT_GT(r.loop.s_at_3f, r.paper_mode_loop->s_at_3f);
  EXPECT_LT(r.loop.s_at_3f, 0.55);
}

TEST(Pipeline, Robust5HzHoldsTheWholeSet) {
  expect_robust(design("paper-5hz-robust.toml"));
}

// A robust-mode file never ships a loop that is not certified over its set: the paper-shape
// stand-in (45 g, tools/design/README.md, "Paper-shape stand-in") is refused with the reason
// instead of shipped as a fallback.
TEST(Pipeline, RobustModeRefusesAnUncertifiedStabilizer) {
  DesignSpec spec =
      parse_design_file(std::string(NANOSERVO_DESIGNS_DIR) + "/paper-50hz-robust.toml");
  spec.stabilizer.method = StabilizerMethod::kPaperShape;
  spec.robustness.load_points = 9;
  spec.robustness.resonance_points = 9;
  try {
    (void)run_design(spec);
    ADD_FAILURE() << "an uncertified stabilizer was shipped in robust mode";
  } catch (const DesignRefused& refused) {
    EXPECT_NE(std::string(refused.what()).find("robust mode: not certified"), std::string::npos)
        << refused.what();
  }
}

// tools/design/README.md, "Paper-shape stand-in", in the discrete loop: the stand-in keeps the
// printed K's loop shape. The continuous figures are |S(2f)| = 0.111, |S(3f)| = 0.254 and a slowest
// mode of −51 rad/s; the 20 kHz loop adds 1.5 samples of lag (4° at 150 Hz), which moves |S| there
// by about |T|·4°·|S| ≈ 0.01, the tolerance used.
TEST(Pipeline, PaperShapeFallbackKeepsThePrintedLoopShape) {
  DesignSpec spec = parse_design_file(std::string(NANOSERVO_DESIGNS_DIR) + "/paper-50hz.toml");
  spec.stabilizer.method = StabilizerMethod::kPaperShape;
  spec.robustness.load_points = 9;
  spec.robustness.resonance_points = 9;
  const DesignResult r = run_design(spec);
  EXPECT_TRUE(r.stabilizer.fallback);
  EXPECT_EQ(r.stabilizer.method, "paper-shape-fallback");
  EXPECT_NEAR(r.loop.s_at_2f, 0.111, 0.01);
  EXPECT_NEAR(r.loop.s_at_3f, 0.254, 0.01);
  EXPECT_NEAR(r.loop.slowest_pole_real_rad_s, -51.0, 1.0);
  // This loop shape fails once the resonance drops by a few per cent (0.96 on the design grid).
  EXPECT_GT(r.robustness.resonance_scale_min, 0.85);
  EXPECT_LT(r.robustness.max_stable_load_kg, 0.2);
  const nlohmann::json j = design_json(r);
  EXPECT_EQ(j["stabilizer"]["method"], "paper-shape-fallback");
  EXPECT_TRUE(j["stabilizer"]["fallback"].get<bool>());
}

// Every key of the interface the other tools read is in design.json.
TEST(Pipeline, DesignJsonHasEveryInterfaceKey) {
  DesignSpec spec = parse_design_file(std::string(NANOSERVO_DESIGNS_DIR) + "/paper-50hz.toml");
  spec.robustness.load_points = 5;
  spec.robustness.resonance_points = 5;
  const nlohmann::json j = design_json(run_design(spec));
  const char* keys[] = {"/closed_loop/stable",
                        "/closed_loop/slowest_pole_real_rad_s",
                        "/closed_loop/max_sensitivity",
                        "/closed_loop/bandwidth_hz",
                        "/closed_loop/gain_margin_db",
                        "/closed_loop/phase_margin_deg",
                        "/hinf/gamma",
                        "/hinf/achieved_norm",
                        "/hinf/sweep_norm",
                        "/printed_k/stable",
                        "/printed_k/poles",
                        "/popov/satisfied",
                        "/antiwindup/gamma",
                        "/antiwindup/beta",
                        "/antiwindup/f_min",
                        "/internal_model/frequency_hz",
                        "/internal_model/realized_hz/f32",
                        "/internal_model/realized_hz/q31",
                        "/lemma2/max_rel_residual",
                        "/noise/dac_rms_v_per_lsb",
                        "/noise/controller_gain_at_10khz_v_per_m",
                        "/loop_shape/s_at_2f",
                        "/loop_shape/s_at_3f",
                        "/robustness/max_stable_load_g",
                        "/robustness/resonance_scale_range",
                        "/quantized/f32/stable",
                        "/quantized/q31/stable",
                        "/quantized/f32/max_pole_radius",
                        "/quantized/q31/max_pole_radius",
                        "/blocks"};
  for (const char* key : keys) {
    EXPECT_TRUE(j.contains(nlohmann::json::json_pointer(key))) << key;
  }
  EXPECT_FALSE(j["printed_k"]["stable"].get<bool>());
  EXPECT_EQ(j["printed_k"]["poles"].size(), 8u);
}

}  // namespace
}  // namespace nanoservo::design::model
