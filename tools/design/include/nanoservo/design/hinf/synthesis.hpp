#pragma once
// H∞ output-feedback synthesis by γ-iteration with the Glover–Doyle two-Riccati formulas.
//
// Generalized plant P: inputs [w; u], outputs [z; y]:
//   ẋ = A x + B1 w + B2 u,   z = C1 x + D12 u,   y = C2 x + D21 w + (D22 = 0).
// Requirements (checked, with a reason on failure): D11 = 0, D22 = 0, D12 full column rank,
// D21 full row rank. D12 and D21 are normalized internally (u = (D12ᵀD12)^{-1/2} ũ,
// ỹ = (D21D21ᵀ)^{-1/2} y); the cross terms D12ᵀC1 and B1D21ᵀ need not vanish. The plant state is
// balanced by a diagonal similarity before the Riccati equations are formed.
//
// For the normalized problem (Zhou, Doyle & Glover, Robust and Optimal Control, ch. 14/17):
//   X = Ric[A − B2D12ᵀC1,  B2B2ᵀ − γ⁻²B1B1ᵀ,  C1ᵀ(I − D12D12ᵀ)C1]
//   Y = Ric[(A − B1D21ᵀC2)ᵀ,  C2ᵀC2 − γ⁻²C1ᵀC1,  B1(I − D21ᵀD21)B1ᵀ]
//   γ is achievable iff both stabilizing solutions exist, X ≥ 0, Y ≥ 0 and ρ(XY) < γ².
//   F = −(B2ᵀX + D12ᵀC1),  L = −(YC2ᵀ + B1D21ᵀ),  Z = (I − γ⁻²YX)⁻¹
//   central controller: Â = A + γ⁻²B1B1ᵀX + B2F + ZL(C2 + γ⁻²D21B1ᵀX),  B̂ = −ZL,  Ĉ = F,  D̂ = 0.
#include <Eigen/Dense>
#include <string>

#include "nanoservo/design/state_space.hpp"

namespace nanoservo::design::hinf {

struct GeneralizedPlant {
  StateSpace system;          // continuous; inputs [w; u], outputs [z; y]
  Eigen::Index disturbances;  // dim w
  Eigen::Index performances;  // dim z
  [[nodiscard]] Eigen::Index controls() const { return system.inputs() - disturbances; }
  [[nodiscard]] Eigen::Index measurements() const { return system.outputs() - performances; }
};

struct GammaTest {
  bool feasible = false;
  std::string reason;  // why γ is not achievable (empty when feasible)
  Eigen::MatrixXd X;   // in the coordinates of the balanced plant
  Eigen::MatrixXd Y;
  double spectral_radius_xy = 0.0;  // ρ(XY)
  double x_residual = 0.0;
  double y_residual = 0.0;
  double x_min_eigenvalue_ratio = 0.0;  // λ_min/max|λ| of balanced X (see RiccatiSolution)
  double y_min_eigenvalue_ratio = 0.0;
};

struct CentralController {
  bool ok = false;
  std::string reason;
  StateSpace controller;  // u = K y, same order as P
  GammaTest test;
  double gamma = 0.0;
};

// X ≥ 0 and Y ≥ 0 are judged by λ_min/max|λ| ≥ −semidefinite_tolerance in balanced
// coordinates. kDefaultSemidefiniteTolerance (1e-11) is what the shipped paper designs were
// built with. Y has exact zero eigenvalues on the states no disturbance reaches (four of twelve
// in the robust 50 Hz plant, e.g. the Padé delay's, driven by u alone: well resolved they come
// out at ±1e-16); near γ_opt of the robust mode's larger plants their rounding reached
// −1e-10…−2e-9 and flipped the verdict back and forth over a 10 % range of γ. The Riccati
// solutions are only accepted to a relative residual of 1e-8 (RiccatiOptions), so eigenvalue
// ratios below that are not resolved: kResolvedSemidefiniteTolerance = 1e-8 matches it (the
// robust mode uses it; the synthesized loop is then checked by sweep against γ as always).
inline constexpr double kDefaultSemidefiniteTolerance = 1e-11;
inline constexpr double kResolvedSemidefiniteTolerance = 1e-8;

struct GammaIterationOptions {
  double relative_tolerance = 1e-3;  // bisection stops when γ_hi / γ_lo − 1 ≤ this
  double initial_gamma = 1.0;        // starting guess for bracketing (any positive value)
  int max_bracketing_steps = 60;     // factors of 10 each way
  int max_bisections = 60;
  double semidefinite_tolerance = kDefaultSemidefiniteTolerance;  // see test_gamma
};

struct GammaIteration {
  bool ok = false;
  std::string reason;
  double gamma_feasible = 0.0;    // smallest γ found achievable (upper bound on γ_opt)
  double gamma_infeasible = 0.0;  // largest γ found not achievable (lower bound on γ_opt)
  int riccati_pairs_solved = 0;
};

// Checks the structural assumptions; returns an empty string when P is admissible.
[[nodiscard]] std::string check_generalized_plant(const GeneralizedPlant& plant);

[[nodiscard]] GammaTest test_gamma(const GeneralizedPlant& plant, double gamma,
                                   double semidefinite_tolerance = kDefaultSemidefiniteTolerance);

[[nodiscard]] CentralController central_controller(
    const GeneralizedPlant& plant, double gamma,
    double semidefinite_tolerance = kDefaultSemidefiniteTolerance);

[[nodiscard]] GammaIteration iterate_gamma(const GeneralizedPlant& plant,
                                           const GammaIterationOptions& options = {});

// Lower linear fractional transformation F_l(P, K) with u = K y: the closed loop from w to z.
[[nodiscard]] StateSpace close_loop(const GeneralizedPlant& plant, const StateSpace& controller);

}  // namespace nanoservo::design::hinf
