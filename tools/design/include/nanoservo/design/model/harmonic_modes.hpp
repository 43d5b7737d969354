#pragma once
// The multi-mode internal model (tools/design/README.md, "Multi-mode internal model"): the
// frequencies k·ω0 of [reference] harmonics, Λ over them, and the resonant factors that give
// the single-model stabilizer the gain of the extra modes.
//   Λ(s)      = Π_k (s² + (kω0)²)                      (32), one factor per harmonic
//   Λ_d(z⁻¹)  = Π_k (1 − 2cos(kω0T) z⁻¹ + z⁻²)         zeros exactly at e^{±jkω0T}
//   R_k(z)    = N_k(z) / (z² − 2cos(kω0T) z + 1),      k ≥ 2, N_k = D_k + a_k z + b_k with
//               (a_k, b_k) placing a closed-loop pole exactly at e^{(−σ_k + jkω0)T}: R_k → 1
//               away from kω0, and the internal-model unit carries Π_k N_k(z)/z²
#include <string>
#include <vector>

#include "nanoservo/design/lti/polynomial.hpp"
#include "nanoservo/design/lti/transfer_function.hpp"
#include "nanoservo/design/model/design_spec.hpp"

namespace nanoservo::design::model {

// k·ω0 for every harmonic held, ascending (rad/s).
[[nodiscard]] std::vector<double> harmonic_omegas(const ReferenceSpec& reference);

// Λ(s), descending powers; Λ_d in z⁻¹, ascending powers with constant term 1. For the single
// model exactly the coefficients {1, 0, ω0²} and {1, −2cos ω0T, 1}.
[[nodiscard]] lti::Polynomial lambda_polynomial(const std::vector<double>& omegas);
[[nodiscard]] lti::Polynomial lambda_d_polynomial(const std::vector<double>& omegas,
                                                  double sample_time);

// σ_k = max(kResonantZeta·kω0, kResonantDecayPerTau / τmax): a pair near kω0 decays at least
// as fast as the time-constant rule asks (tools/design/README.md, "Acceptance bounds"), with
// the margin the harmonic weight's terms use ("Harmonic weight").
inline constexpr double kResonantZeta = 0.1;
inline constexpr double kResonantDecayPerTau = 2.0;

inline constexpr int kMaxPlacementPasses = 200;

struct ResonantFactors {
  std::vector<int> harmonics;       // the k ≥ 2 the factors serve
  std::vector<double> decay_rad_s;  // σ_k
  // Why the set cannot be held (empty when it can): the placement did not settle, or a
  // factor's zeros lie on or outside the unit circle.
  std::string problem;
  // Π_k N_k(z)/z², gain 1: the internal-model unit is A_d/Λ_d·factors, so that the controller
  // K_single·IMU is C_single·Π_k R_k exactly (Λ_d's extra factors are the R_k's poles).
  lti::ZeroPoleGain factors;
};
// loop_without: K_single·A_d/Λ_d·G (the multi-mode A_d/Λ_d, the computation delay and the
// plant, without any factor). Each N_k = D_k + a_k z + b_k is chosen so that the closed loop has
// a pole exactly at e^{(−σ_k + jkω0)T} for every k at once: D_k(p) + T_−k(p)(a_k p + b_k) = 0,
// linear in (a_k, b_k), with T_−k the complementary sensitivity with the other factors.
[[nodiscard]] ResonantFactors resonant_factors(const ReferenceSpec& reference,
                                               const lti::ZeroPoleGain& loop_without,
                                               double max_time_constant_s);

}  // namespace nanoservo::design::model
