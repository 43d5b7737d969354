#pragma once
// The mixed-sensitivity problem (10) for the augmented plant G_A = b0 / Λ and its synthesis.
//
// Generalized plant (all SISO blocks, SI units: y in m, u in V):
//
//        r ──►(+)── e ──► W1 ──► z1            z1 = W1 S r
//              ▲ −   │                          z2 = W2 T r
//              │     └──────────► y = e         z3 = W3 K S r       (optional)
//        y_p ──┘                                z4 = ε u            (D12 regularization)
//        y_p = G_A,ζ (P_τ u + ρ d) ──► W2 ──► z2
//        u ──► W3 ──► z3
//        y_p ──► W_Δ ──► z5                    z5 = W_Δ T r   (robust mode, optional)
//
//   G_A,ζ = b0 / (s² + 2ζω0 s + ω0²): ζ > 0 moves the internal-model poles off the jω axis for
//          synthesis only (the Riccati equations have no stabilizing solution otherwise).
//   P_τ   = Padé approximant of e^{−τs}: the ZOH (T/2) plus the one-sample computation delay (T)
//          of the 20 kHz loop, τ = 1.5 T, so that K is designed with the delay in the loop.
//   ρ d   = a weighted input disturbance at the plant input (tools/design/README.md,
//          "Synthesis"). Without it, the filter Riccati equation cancels the lightly damped G_A
//          poles and the closed loop keeps a mode at −ζω0; with it, those poles must be actively
//          damped.
//
//   W_Δ   = a robust-stability weight on T (uncertainty_weight.hpp), its own output channel so that
//          ‖W_Δ T‖∞ ≤ γ holds separately from W2 (a sum W2 + W_Δ could cancel in phase). Its
//          states and its output row come last, so a spec without it builds exactly the plant
//          it always did.
//
// W1 must be strictly proper (D11 = 0). W2, W3 and W_Δ may be biproper.
#include <optional>
#include <string>

#include "nanoservo/design/hinf/synthesis.hpp"
#include "nanoservo/design/lti/transfer_function.hpp"
#include "nanoservo/design/state_space.hpp"

namespace nanoservo::design::hinf {

struct MixedSensitivitySpec {
  double plant_gain = 0.0;                  // b0 of G_A = b0/Λ, m/V·s⁻²
  double reference_omega = 0.0;             // ω0, rad/s
  double synthesis_damping = 1e-4;          // ζ of Λ, synthesis only
  lti::TransferFunction w1;                 // on S, strictly proper
  lti::TransferFunction w2;                 // on T
  std::optional<lti::TransferFunction> w3;  // on K S: control effort / sensor noise
  std::optional<lti::TransferFunction> robust_stability_weight;  // W_Δ on T (channel z5)
  // W_h on S (channel z6, strictly proper, states and row after W_Δ's): extra weight at the
  // hysteresis harmonics 2f, 3f (stage_designs.hpp harmonic_gain), its own channel like W_Δ.
  std::optional<lti::TransferFunction> harmonic_weight;
  double input_disturbance_weight = 0.0;  // ρ; 0 removes the channel
  double control_regularization = 1e-9;   // ε (V⁻¹ scaling of u in z4)
  double loop_delay_s = 0.0;              // τ; 0 means no delay model
  int pade_order = 2;
  // The central controller is built at γ = gamma_factor · γ_opt (γ_opt from bisection).
  // Slightly above 1 keeps I − γ⁻²YX well conditioned.
  double gamma_factor = 1.01;
  // When > 0, the central controller is built at exactly this γ instead (γ_opt is still
  // computed and reported); used to reproduce a published design at its stated γ.
  double fixed_gamma = 0.0;
  GammaIterationOptions gamma_options{.relative_tolerance = 1e-4};
};

struct StabilizerDesign {
  bool ok = false;
  std::string reason;
  StateSpace controller_continuous;  // K(s): u_lin = K e, V/m
  double gamma = 0.0;                // γ the central controller was built at
  double gamma_opt = 0.0;            // smallest achievable γ found (bisection upper bound)
  double gamma_opt_lower = 0.0;      // largest γ proven not achievable
  // ‖T_zw‖ of the synthesis closed loop (ζ-damped G_A, Padé delay, all channels) by sweep; ≤ γ.
  double achieved_norm_sweep = 0.0;
  // ‖[W1 S; W2 T]‖ of (10) on the undamped G_A without delay model, by sweep.
  double original_norm_sweep = 0.0;
  std::string method;
  GeneralizedPlant plant;  // the generalized plant used for synthesis
  int riccati_pairs_solved = 0;
};

// Padé approximant of e^{−τs} of the given order (biproper, all-pass).
[[nodiscard]] lti::TransferFunction pade_delay(double tau, int order);

// G_A,ζ = b0 / (s² + 2ζω0 s + ω0²).
[[nodiscard]] lti::TransferFunction augmented_plant(double b0, double omega0, double zeta);

// The generalized plant for the spec; throws std::invalid_argument with the reason on a bad spec.
[[nodiscard]] GeneralizedPlant build_mixed_sensitivity_plant(const MixedSensitivitySpec& spec);

// γ-iteration to γ_opt, central controller at gamma_factor · γ_opt, norm checks by sweep.
[[nodiscard]] StabilizerDesign synthesize_stabilizer(const MixedSensitivitySpec& spec);

// Sweep of ‖[W1 S; W2 T]‖ (and W3 K S when given) for K on the undamped G_A, no delay.
[[nodiscard]] double mixed_sensitivity_norm_sweep(const MixedSensitivitySpec& spec,
                                                  const StateSpace& controller);

}  // namespace nanoservo::design::hinf
