#pragma once
// The multi-mode internal model (tools/design/README.md, "Multi-mode internal model"): the
// frequencies k·ω0 of [reference] harmonics, Λ over them, and the resonant factors that give
// the single-model stabilizer the gain of the extra modes.
//   Λ(s)      = Π_k (s² + (kω0)²)                      (32), one factor per harmonic
//   Λ_d(z⁻¹)  = Π_k (1 − 2cos(kω0T) z⁻¹ + z⁻²)         zeros exactly at e^{±jkω0T}
//   R_k(z)    = N_k(z) / (z² − 2cos(kω0T) z + 1),      k ≥ 2, N_k the ZOH-mapped zeros of
//               s² + 2σ_k s + (kω0)²: |R_k| → 1 away from kω0, and a closed-loop pair near
//               kω0 decays at about σ_k·Re T(jkω0)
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

struct ResonantFactors {
  std::vector<int> harmonics;       // the k ≥ 2 the factors serve
  std::vector<double> decay_rad_s;  // σ_k
  // Π_k N_k(z)/z², gain 1: K_multi = K_single · factors in front of A_d/Λ_d, so that the
  // controller C = K_multi·A_d/Λ_d is C_single·Π_k R_k exactly (Λ_d's extra factors cancel).
  lti::ZeroPoleGain factors;
};
[[nodiscard]] ResonantFactors resonant_factors(const ReferenceSpec& reference, double sample_time,
                                               double max_time_constant_s);

}  // namespace nanoservo::design::model
