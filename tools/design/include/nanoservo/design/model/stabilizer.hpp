#pragma once
// The stabilizer K for G_A: H∞ mixed sensitivity (10) by tools/design/hinf, discretized by
// Tustin prewarped at ω0; or, only when asked for or when the synthesis fails, the paper-shape
// fallback of tools/design/README.md, "Paper-shape stand-in" (the printed K with its
// right-half-plane zero pair mirrored).
#include <optional>
#include <string>
#include <vector>

#include "nanoservo/design/hinf/stage_designs.hpp"

#include "nanoservo/design/model/continuous_design.hpp"
#include "nanoservo/design/model/design_spec.hpp"
#include "nanoservo/design/model/discrete_design.hpp"

namespace nanoservo::design::model {

// The paper's printed K (Sec. IV), three significant figures.
[[nodiscard]] PrintedStabilizer printed_stabilizer();

struct StabilizerResult {
  std::string method;           // "hinf-mixed-sensitivity" or "paper-shape-fallback"
  bool fallback = false;        // true: NOT a synthesis result (the paper-shape stand-in)
  std::string fallback_reason;  // why the fallback is used ("requested" or hinf's reason)
  Zpk continuous;               // K(s)
  // K_d in front of the IMU A_d/Λ_d: hinf: Tustin(K)/gain_ratio (design_stage_stabilizer);
  // fallback: Tustin(K·A/Λ)·Λ_d/A_d (discretize_stabilizer).
  Zpk discrete;
  StateSpace discrete_state_space;  // hinf's K_d (hinf only; empty for the fallback)
  int continuous_order = 0;
  // Synthesis figures (hinf only; zero for the fallback).
  double gamma = 0.0;      // γ of the central controller
  double gamma_opt = 0.0;  // bisection upper bound on γ_opt
  double gamma_opt_lower = 0.0;
  double achieved_norm = 0.0;  // ‖T_zw‖∞ of the synthesis problem, by sweep (≤ γ)
  double sweep_norm = 0.0;     // ‖[W1 S; W2 T]‖∞ of (10) on the undamped G_A, by sweep
  double gamma_factor = 0.0;
  double loop_delay_s = 0.0;     // delay model used in the synthesis (measured delay of G_A,d)
  int snapped_double_poles = 0;  // numerically split double real poles of K made real again
  double gain_ratio = 0.0;       // G_A,d(1)/G_A(0): K_d = Tustin(K)/gain_ratio
  double prewarp_rad_s = 0.0;    // Tustin prewarp (continuous gain crossover)
  std::string w2_used;           // which W2 / robustness channel the synthesis used
  std::optional<hinf::RobustWeighting> robust;  // mode = "robust": W_Δ,fit, c, the iteration
  // mode = "robust": K_d of the paper-weight design (same settings, no W_Δ channel), for the
  // comparison in the report.
  std::optional<Zpk> paper_mode_discrete;
  // ρ the synthesis used: the file's, doubled rho_doublings times when the slowest mode missed
  // τ ≤ 20 ms (hinf::design_stage_stabilizer).
  double rho_used = 0.0;
  int rho_doublings = 0;
  // [reference] harmonics beyond 1: the harmonics whose closed-loop pair the resonant factors
  // place, and each pair's decay σ_k (harmonic_modes.hpp). Empty for one mode.
  std::vector<int> resonant_harmonics;
  std::vector<double> resonant_decay_rad_s;
  // Π_k N_k(z)/z², which the internal-model unit takes on (with_internal_model_factors,
  // discrete_design.hpp); unset for one mode.
  std::optional<Zpk> internal_model_factors;
};

// The time constant the resonant factors are sized for: the shipped loop's bound
// (kMaxSlowestTimeConstantS, pipeline.hpp).
inline constexpr double kResonantMaxTimeConstantS = 0.020;

// tools/design/README.md, "Multi-mode internal model": K for several modes.
[[nodiscard]] StabilizerResult multi_mode_stabilizer(const DesignSpec& spec,
                                                     const DiscreteDesign& discrete);

// The [robustness] set as hinf's uncertainty set, sampled densely (1 g and 0.002 steps) for
// W_Δ and the analytic bound, independently of the grid's point counts.
[[nodiscard]] hinf::StageUncertaintySet uncertainty_set(const RobustnessSpec& set);

// Throws DesignInputError with the reason when no stabilizer can be produced.
[[nodiscard]] StabilizerResult design_stabilizer(const DesignSpec& spec,
                                                 const ContinuousDesign& design,
                                                 const DiscreteDesign& discrete);

}  // namespace nanoservo::design::model
