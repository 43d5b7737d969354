#pragma once
// The discrete closed loop of Fig. 3 without saturation (ũ = 0): e = r − y,
// u = IMU·K(e), y = G_true,m(u) with the ZOH plant and the computation delay. Closed-loop poles
// come from a state-space cascade of first/second-order sections (eigenvalues exact per block),
// frequency responses from the zero-pole-gain models.
#include <limits>
#include <string>
#include <vector>

#include "nanoservo/design/model/design_spec.hpp"
#include "nanoservo/design/model/discrete_design.hpp"

namespace nanoservo::design::model {

struct LoopFigures {
  bool stable = false;
  std::vector<lti::Complex> poles_z;  // closed-loop poles, z-plane
  double max_pole_radius = 0.0;
  double slowest_pole_real_rad_s = 0.0;  // max Re(ln z / T) over poles with z ≠ 0
  double slowest_time_constant_s = 0.0;  // −1 / slowest_pole_real (inf if unstable)
  double max_sensitivity = 0.0;          // ‖S‖∞ on the unit circle
  double max_sensitivity_hz = 0.0;
  double max_complementary = 0.0;  // ‖T‖∞
  double bandwidth_hz = 0.0;       // first frequency where |T| < 1/√2
  double gain_margin_db = 0.0;     // smallest |GM| over phase crossovers (+inf if none)
  double gain_margin_hz = 0.0;
  // The gain reduction that destabilizes a conditionally stable loop: −20 log10 of the smallest
  // |L| > 1 at a −180° crossing (dB, negative); −inf when no such crossing exists
  // (tools/design/README.md, "Lower gain margin").
  double lower_gain_margin_db = -std::numeric_limits<double>::infinity();
  double lower_gain_margin_hz = 0.0;
  double phase_margin_deg = 0.0;  // smallest PM over gain crossovers
  double phase_margin_hz = 0.0;
  double s_at_reference = 0.0;  // |S(e^{jω0T})|: 0 with an exact internal model
  double s_at_2f = 0.0;
  double s_at_3f = 0.0;
  double s_at_100hz = 0.0;
  double s_at_150hz = 0.0;
  // |S| at k·f for k = 1 … 10: where the hysteresis harmonics the internal model does not hold
  // meet the loop (tools/design/README.md, "Multi-mode internal model").
  std::vector<double> s_at_multiples;
};

// The loop transfer L = K·IMU·G_true,m for a given discrete plant (ZOH of the true stage).
[[nodiscard]] Zpk loop_transfer(const Zpk& k, const DiscreteDesign& design, const Zpk& true_plant);

// Closed-loop poles only (for the robustness grid).
[[nodiscard]] std::vector<lti::Complex> closed_loop_poles(const Zpk& loop);

[[nodiscard]] LoopFigures analyze_loop(const Zpk& loop, double omega0_rad_s);

// Sensor noise through the controller: u = −C/(1 + L) n with C = IMU·K.
struct NoiseFigures {
  double dac_rms_v_per_lsb = 0.0;   // RMS at the DAC per encoder LSB of uniform quantization
                                    // noise (variance LSB²/12), here LSB = resolution_m
  double dac_rms_v_total = 0.0;     // with the encoder's white noise added
  double dac_rms_in_dac_lsb = 0.0;  // the same RMS in DAC steps ((σ2 − σ1)/2^bits)
  double controller_gain_at_10khz_v_per_m = 0.0;  // |C| at min(10 kHz, 0.999·Nyquist)
  double controller_max_gain_above_2khz_v_per_m = 0.0;
};
[[nodiscard]] NoiseFigures analyze_noise(const DesignSpec& spec, const Zpk& k,
                                         const DiscreteDesign& design);

// Robust stability over the uncertainty set: loads 0..load_max (stage_physics mass split) and
// resonance scales, each on a grid; plus the small-gain bound ‖W_Δ T‖∞ < 1 with W_Δ the
// envelope of |G_r/G − 1| over the grid.
struct RobustnessFigures {
  std::vector<double> loads_kg;
  std::vector<double> load_max_real_rad_s;  // largest Re of closed-loop poles (s-plane equiv.)
  std::vector<double> scales;
  std::vector<double> scale_max_real_rad_s;
  double max_stable_load_kg = 0.0;   // all loads ≤ this on the grid are stable (−1: none)
  double resonance_scale_min = 0.0;  // the stable interval around 1 on the grid
  double resonance_scale_max = 0.0;
  bool certified = false;               // every grid point stable
  double grid_max_pole_radius = 0.0;    // worst closed-loop |z| over the whole grid
  double grid_max_real_rad_s = -1e300;  // worst ln|z|/T over the whole grid
  // sup_ω |T| · W_Δ: < 1 is the analytic certificate. W_Δ = the unfitted max over the set
  // (uncertainty_set(): 201 loads and 201 resonance scales) of |G_r,d/G_d − 1|, swept on
  // kSmallGainPoints log-spaced frequencies from 1 Hz to 0.999·Nyquist.
  double small_gain_peak = 0.0;
  double small_gain_peak_hz = 0.0;
  double small_gain_t_at_peak = 0.0;
  double small_gain_envelope_at_peak = 0.0;
  int small_gain_points = 0;
  int small_gain_set_members = 0;
  bool small_gain_certified = false;
  // The sweep itself (|T| and W_Δ per frequency), for the bound with quantized K below.
  std::vector<double> small_gain_t;
  std::vector<double> small_gain_envelope;
  // sup |T| · ((1 + W_Δ)(1 + e_K) − 1), e_K = the realized K's largest relative error (f32 or
  // Q31, realize): the set and K's quantization together as one multiplicative perturbation.
  // Set by the pipeline after realization; −1 until then.
  double small_gain_peak_with_k_quantization = -1.0;
  double k_quantization_rel_error = 0.0;
};
inline constexpr int kSmallGainPoints = 4000;
[[nodiscard]] RobustnessFigures analyze_robustness(const DesignSpec& spec, const Zpk& k,
                                                   const DiscreteDesign& design);

// Fine log grid on (0, Nyquist) used by every frequency-domain figure, in rad/s.
[[nodiscard]] std::vector<double> analysis_grid(double sample_time, int points = 4000);

}  // namespace nanoservo::design::model
