#include "nanoservo/design/model/harmonic_modes.hpp"

#include <algorithm>
#include <cmath>

namespace nanoservo::design::model {

using lti::Complex;
using lti::Polynomial;

std::vector<double> harmonic_omegas(const ReferenceSpec& reference) {
  std::vector<double> out;
  const double omega0 = 2.0 * M_PI * reference.frequency_hz;
  for (const int k : reference.harmonics) out.push_back(k == 1 ? omega0 : k * omega0);
  return out;
}

Polynomial lambda_polynomial(const std::vector<double>& omegas) {
  Polynomial out = Polynomial::from_descending({1.0, 0.0, omegas.front() * omegas.front()});
  for (std::size_t i = 1; i < omegas.size(); ++i) {
    out = out * Polynomial::from_descending({1.0, 0.0, omegas[i] * omegas[i]});
  }
  return out;
}

Polynomial lambda_d_polynomial(const std::vector<double>& omegas, double t) {
  Polynomial out = Polynomial::from_ascending({1.0, -2.0 * std::cos(omegas.front() * t), 1.0});
  for (std::size_t i = 1; i < omegas.size(); ++i) {
    out = out * Polynomial::from_ascending({1.0, -2.0 * std::cos(omegas[i] * t), 1.0});
  }
  return out;
}

ResonantFactors resonant_factors(const ReferenceSpec& reference, double t, double tau_max) {
  ResonantFactors r;
  r.factors.gain = 1.0;
  r.factors.sample_time = t;
  const double omega0 = 2.0 * M_PI * reference.frequency_hz;
  for (const int k : reference.harmonics) {
    if (k == 1) continue;
    const double wk = k * omega0;
    const double sigma = std::max(kResonantZeta * wk, kResonantDecayPerTau / tau_max);
    r.harmonics.push_back(k);
    r.decay_rad_s.push_back(sigma);
    // Roots of s² + 2σ s + ωk², mapped by z = e^{sT}: a conjugate pair, or two real roots once
    // σ ≥ ωk (low references, where the time-constant rule sets σ).
    const double disc = sigma * sigma - wk * wk;
    if (disc < 0.0) {
      const Complex zero = std::exp(Complex(-sigma, std::sqrt(-disc)) * t);
      r.factors.zeros.push_back(zero);
      r.factors.zeros.push_back(std::conj(zero));
    } else {
      r.factors.zeros.emplace_back(std::exp((-sigma + std::sqrt(disc)) * t), 0.0);
      r.factors.zeros.emplace_back(std::exp((-sigma - std::sqrt(disc)) * t), 0.0);
    }
    r.factors.poles.emplace_back(0.0, 0.0);
    r.factors.poles.emplace_back(0.0, 0.0);
  }
  return r;
}

}  // namespace nanoservo::design::model
