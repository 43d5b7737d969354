#pragma once
// The stage's model uncertainty as a multiplicative error, and a rational upper bound of it for
// the robust design mode (tools/design/README.md, "Loop shape and robustness").
//
// THE SET. Rigid loads 0..load_max on the platform and resonance shifts r in [r_min, r_max]
// (the union of the two families, each the physical model of sim/stage_physics.hpp: a load adds
// to the 0.4965 kg effective mass at 3.47 N/µm; a shift r scales the mass by 1/r² and the
// damping coefficient by 1/r, keeping the static gain and the electrical pole). Every member is
// a stable third-order stage with the nominal one's number of unstable poles (none).
//
// THE ERROR. W_Δ(ω) = max over the set of |G_r/G − 1|, on e^{jωT} with the ZOH plants when
// sample_time > 0 (the loop the firmware runs), on jω otherwise. Small gain on the Nyquist
// homotopy L(1 + τΔ), τ ∈ [0, 1] (every member of the path has the same open-loop poles): the
// discrete loop is stable for every member when sup_ω |T_d(e^{jωT})| · W_Δ(ω) < 1.
//
// THE FIT. W(s) = g · Π_i (s² + 2ζz,i ωz,i s + ωz,i²)/(s² + 2ζp,i ωp,i s + ωp,i²), biproper,
// stable and minimum phase by construction (every ζ, ω > 0). The shape minimizes the
// envelope-weighted mean log excess Σ W_Δ log(|W|/W_Δ) / Σ W_Δ (the excess costs robustness
// only where W_Δ is large enough to constrain T), by Nelder–Mead from deterministic starts; then
// g is set so that |W(jω)| ≥ overbound · W_Δ(ω) at every grid point, which makes W an upper
// bound on the grid by construction.
#include <vector>

#include "nanoservo/design/lti/transfer_function.hpp"

namespace nanoservo::design::hinf {

struct StageUncertaintySet {
  double load_max_kg = 0.2;
  double resonance_scale_min = 0.8;
  double resonance_scale_max = 1.2;
  // Sampling of the two families (uniform, ends included): 1 g and 0.002 steps by default.
  int load_points = 201;
  int resonance_points = 201;
};

// The perturbed stages b0/(s³ + a2 s² + a1 s + a0) of the set, loads first, for the given nominal
// stage (its physical split is recomputed from the nominal coefficients).
[[nodiscard]] std::vector<lti::TransferFunction> uncertainty_members(
    const lti::TransferFunction& nominal_plant, const StageUncertaintySet& set);

struct ErrorEnvelope {
  std::vector<double> omega_rad_s;
  std::vector<double> magnitude;  // W_Δ(ω)
  double sample_time = 0.0;       // 0: continuous; > 0: ZOH plants on the unit circle
};

// W_Δ on the given frequencies (rad/s; discrete: below the Nyquist frequency).
[[nodiscard]] ErrorEnvelope multiplicative_error_envelope(
    const lti::TransferFunction& nominal_plant, const StageUncertaintySet& set, double sample_time,
    const std::vector<double>& omega_rad_s);

// The frequency grid for envelopes and fits (the default 400 points are the fit grid, 2.3 %
// steps): 1 Hz to 0.999 Nyquist (discrete) or
// 100 kHz (continuous), log spaced.
[[nodiscard]] std::vector<double> envelope_grid(double sample_time, int points = 400);

struct UncertaintyWeightFit {
  lti::TransferFunction weight;  // W(s), continuous, biproper
  int sections = 0;
  double overbound = 1.0;            // min over the grid of |W|/W_Δ (= the requested factor)
  double weighted_log_excess = 0.0;  // the minimized objective at the result
  double envelope_peak = 0.0;        // max W_Δ and where
  double envelope_peak_hz = 0.0;
  double weight_high_frequency_gain = 0.0;  // |W(j∞)| = g
};

// sections: 1 to 3 second-order factors. overbound ≥ 1: |W| ≥ overbound · W_Δ on the grid, the
// headroom for W_Δ between grid points (its narrowest feature is a load resonance of damping
// ratio ≥ 0.12, several grid steps wide on the default grid).
[[nodiscard]] UncertaintyWeightFit fit_uncertainty_weight(const ErrorEnvelope& envelope,
                                                          int sections, double overbound = 1.01);

}  // namespace nanoservo::design::hinf
