#pragma once
// The shipped stabilizer designs for the piezo stage and their robustness certificate.
//
// Settings (keys for the design TOML, section [stabilizer]; why each: tools/design/README.md,
// "Synthesis", "Harmonic weight", "Resonance term"):
//   epsilon = 1e-9          ε, D12 regularization (z4 = ε u)
//   rho = 0.1               ρ, weighted input disturbance at the plant input
//   w3 = 7e-8               constant W3 on K·S (control effort / encoder noise), V⁻¹·m... (γ units)
//   zeta = 1e-4             ζ of Λ, synthesis only
//   pade_order = 2          delay model; τ = the measured delay of G_A,d (≈ 2T)
//   gamma_factor = 1.01     central controller at 1.01 γ_opt
//   mode = "paper" | "robust" | "resonance-term"
//     paper           W2 of (36) only
//     robust          W2 of (36) plus the channel c·W_Δ,fit T (uncertainty_weight.hpp): W_Δ,fit
//                     is the fitted upper bound of the discrete multiplicative error over the
//                     uncertainty set, and c is the smallest scale with c = (1 + robust_margin)·γ
//                     achievable (bisection), so the synthesis enforces
//                     ‖W_Δ,fit T‖∞ ≤ γ/c = 1/(1 + robust_margin) < 1
//     resonance-term  a hand-tuned term: W2 ← W2 + g0 s²/(s² + 2ζp ωp s + ωp²)
//   robust_g0 = 3e-5, robust_hz = 400, robust_zeta = 0.25   (resonance-term only)
//   robust_margin = 0.1, robust_fit_sections = 2             (robust only)
#include <optional>
#include <string>
#include <vector>

#include "nanoservo/design/hinf/discrete_loop.hpp"
#include "nanoservo/design/hinf/mixed_sensitivity.hpp"
#include "nanoservo/design/hinf/uncertainty_weight.hpp"

namespace nanoservo::design::hinf {

struct StageDesignSettings {
  double epsilon = 1e-9;
  double rho = 0.1;
  double w3 = 7e-8;
  double zeta = 1e-4;
  int pade_order = 2;
  double gamma_factor = 1.01;
  enum class Mode { kPaper, kRobust, kResonanceTerm } mode = Mode::kPaper;
  double robust_g0 = 3e-5;
  double robust_hz = 400.0;
  double robust_zeta = 0.25;
  StageUncertaintySet uncertainty;  // robust: the set W_Δ is taken over
  double robust_margin = 0.1;      // robust: synthesis bound ‖W_Δ,fit T‖∞ ≤ 1/(1 + margin)
  int robust_fit_sections = 2;     // robust: second-order factors of W_Δ,fit
  int robust_max_iterations = 12;  // robust: doublings of c while bracketing
  // tools/design/README.md, "Acceptance bounds": the slowest closed-loop mode decays with τ ≤ 20
  // ms. When the discrete loop misses it, ρ is doubled and the design repeated, at most
  // max_rho_doublings times.
  double max_time_constant_s = 0.020;
  int max_rho_doublings = 5;
  // > 0: the channel W_h S with W_h = Σ_{k=2,3} g_k 2ζh kω0 s/(s² + 2ζh kω0 s + (kω0)²),
  // g_k = harmonic_gain·|W1(jkω0)|: asks the synthesis for |S(kω0)| ≤ γ/(harmonic_gain·|W1|) at
  // the hysteresis harmonics (tools/design/README.md, "Harmonic weight"). Each term decays at ≥
  // max(ζh kω0, 1.25/τmax) and is dropped where that exceeds 0.5 kω0 (stage_designs.cpp). Off by
  // default; paper-50hz.toml sets 1.
  double harmonic_gain = 0.0;
  double harmonic_zeta = 0.1;
};

// One step of the robust mode's search for c (one Riccati pair per step).
struct RobustScaleStep {
  double scale = 0.0;  // c
  double gamma = 0.0;  // c/(1 + margin) when that γ (/γ_factor) is achievable, else 0
};

struct RobustWeighting {
  UncertaintyWeightFit fit;                 // W_Δ,fit
  ErrorEnvelope envelope;                   // the discrete W_Δ it was fitted to
  double scale = 0.0;                       // c of the shipped synthesis
  double synthesis_bound = 0.0;             // γ/c ≥ ‖W_Δ,fit T‖∞ of the synthesis loop
  std::vector<RobustScaleStep> iterations;  // the bisection's tests, in order
  // The paper-weight design the search starts from (same settings, no W_Δ channel), for the
  // report of what the robust design gives up.
  StabilizerDesign paper_mode;
  DiscreteStabilizer paper_mode_discrete;
};

// g0 s² / (s² + 2ζ ωp s + ωp²), ωp = 2π·hz: the extra W2 term that covers the stage's
// resonance moving down under load (multiplicative error peaks near the shifted resonance).
[[nodiscard]] lti::TransferFunction resonance_uncertainty_term(double g0, double hz, double zeta);

// The mixed-sensitivity spec for G_A = b0/Λ of `plant` at ω0, sampled at T, weights W1 and W2.
[[nodiscard]] MixedSensitivitySpec stage_spec(const lti::TransferFunction& plant, double omega0,
                                              double sample_time, const lti::TransferFunction& w1,
                                              const lti::TransferFunction& w2,
                                              const StageDesignSettings& settings);

struct StageDesign {
  StabilizerDesign synthesis;
  std::optional<RobustWeighting> robust;  // robust mode only
  double rho_used = 0.0;                  // ρ of this design (settings.rho · 2^rho_doublings)
  int rho_doublings = 0;
  DiscreteStabilizer discrete;
  DiscreteLoopReport nominal;
  AugmentedPlantMatch match;
};

// Synthesis, discretization and the nominal discrete-loop figures. synthesis.ok == false (with
// the reason) when any step fails.
[[nodiscard]] StageDesign design_stage_stabilizer(const lti::TransferFunction& plant, double omega0,
                                                  double sample_time,
                                                  const lti::TransferFunction& w1,
                                                  const lti::TransferFunction& w2,
                                                  const StageDesignSettings& settings);

struct RobustnessReport {
  // Dense grid (5 g steps from 0 up to 400 g, physical model of sim/stage_physics.hpp).
  double max_stable_load_kg = 0.0;
  bool loads_0_to_200g_stable = false;
  // Resonance scale r (mass m/r², damping ratio kept), 0.01 steps outward from 1.
  double min_stable_resonance_scale = 1.0;
  double max_stable_resonance_scale = 1.0;
  // Small-gain bound sup_ω |T_d(e^{jωT})| · max_p |G_p,d/G_d − 1| over the set {0–200 g in
  // 10 g steps} ∪ {r ∈ [0.8, 1.2] in 0.02 steps}: < 1 certifies robust stability against every
  // multiplicative perturbation whose magnitude stays inside this envelope.
  double small_gain_bound = 0.0;
  double small_gain_frequency_hz = 0.0;
};

[[nodiscard]] RobustnessReport check_robustness(const StateSpace& k_discrete,
                                                const lti::TransferFunction& nominal_plant,
                                                double omega0);

// The analytic certificate of the discrete loop: sup_ω |T_d(e^{jωT})| · W_Δ(ω) by a dense sweep
// (envelope_grid, 4000 points) against the unfitted envelope of the (densely sampled) set.
struct SmallGainBound {
  double peak = 0.0;  // < 1 certifies robust stability over the set
  double peak_hz = 0.0;
  double t_at_peak = 0.0;
  double envelope_at_peak = 0.0;
};
[[nodiscard]] SmallGainBound discrete_small_gain_bound(const StateSpace& k_discrete,
                                                       const lti::TransferFunction& nominal_plant,
                                                       double omega0,
                                                       const StageUncertaintySet& set,
                                                       int points = 4000);

}  // namespace nanoservo::design::hinf
