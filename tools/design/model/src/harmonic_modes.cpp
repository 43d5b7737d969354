#include "nanoservo/design/model/harmonic_modes.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "nanoservo/design/model/discrete_design.hpp"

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

namespace {

struct PairPlacement {
  int harmonic = 0;
  double sigma = 0.0;     // σ_k, rad/s
  double cos_term = 0.0;  // 2cos(kω0T): D_k(z) = z² − 2cos(kω0T) z + 1
  Complex target;         // the closed-loop pole placed: e^{(−σ_k + jkω0)T}
  double a = 0.0;         // N_k(z) = D_k(z) + a z + b
  double b = 0.0;
};

Complex d_value(const PairPlacement& pair, Complex z) {
  return z * z - pair.cos_term * z + 1.0;
}

Complex n_value(const PairPlacement& pair, Complex z) {
  return d_value(pair, z) + pair.a * z + pair.b;
}

// One pass over the pairs: each (a, b) solves D_k(p) + T_−k(p)(a p + b) = 0 exactly at its
// target p, with T_−k the loop's complementary sensitivity with every other pair's factor as
// it stands. Returns the largest change of a or b.
double place_once(std::vector<PairPlacement>& pairs, const Zpk& loop_without) {
  double change = 0.0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const Complex p = pairs[k].target;
    // loop_without = C_1·G·Π_j z²/D_j: the multi-mode IMU's extra poles without any factor.
    Complex loop = evaluate(loop_without, p) * d_value(pairs[k], p) / (p * p);
    for (std::size_t j = 0; j < pairs.size(); ++j) {
      if (j != k) loop *= n_value(pairs[j], p) / (p * p);
    }
    const Complex w = -d_value(pairs[k], p) * (1.0 + loop) / loop;
    const double a = w.imag() / p.imag();
    const double b = w.real() - a * p.real();
    change = std::max({change, std::abs(a - pairs[k].a), std::abs(b - pairs[k].b)});
    pairs[k].a = a;
    pairs[k].b = b;
  }
  return change;
}

void append_zeros(lti::ComplexVector& zeros, const PairPlacement& pair) {
  // N_k(z) = z² + (a − 2cos kω0T) z + (1 + b)
  const double c1 = pair.a - pair.cos_term;
  const double c0 = 1.0 + pair.b;
  const double disc = c1 * c1 - 4.0 * c0;
  if (disc < 0.0) {
    zeros.emplace_back(-0.5 * c1, 0.5 * std::sqrt(-disc));
    zeros.emplace_back(-0.5 * c1, -0.5 * std::sqrt(-disc));
  } else {
    zeros.emplace_back(-0.5 * (c1 + std::copysign(std::sqrt(disc), c1)), 0.0);
    zeros.emplace_back(c0 / zeros.back().real(), 0.0);
  }
}

// θ1 = θ̃1/IMU takes N_k's zeros as poles, so they must lie inside the unit circle.
std::string outside_unit_circle(const PairPlacement& pair, double radius, double t) {
  std::ostringstream o;
  o.precision(4);
  o << "harmonic " << pair.harmonic << " (" << std::arg(pair.target) / (2.0 * M_PI * t)
    << " Hz) cannot be held: placing its pair at -" << pair.sigma
    << " rad/s needs a resonant factor with zeros at |z| = " << radius
    << ", outside the unit circle, which theta1 = theta1~/IMU would take as unstable poles "
       "(with the set's other pairs held, the loop has too little gain left at that frequency; "
       "tools/design/README.md, "
       "\"Multi-mode internal model\")";
  return o.str();
}

}  // namespace

ResonantFactors resonant_factors(const ReferenceSpec& reference, const Zpk& loop_without,
                                 double tau_max) {
  const double t = loop_without.sample_time;
  const double omega0 = 2.0 * M_PI * reference.frequency_hz;
  std::vector<PairPlacement> pairs;
  for (const int k : reference.harmonics) {
    if (k == 1) continue;
    PairPlacement pair;
    pair.harmonic = k;
    pair.sigma = std::max(kResonantZeta * k * omega0, kResonantDecayPerTau / tau_max);
    pair.cos_term = 2.0 * std::cos(k * omega0 * t);
    pair.target = std::exp(Complex(-pair.sigma, k * omega0) * t);
    pairs.push_back(pair);
  }
  // The pairs interact only through T's value at each other's frequency, so the passes
  // contract quickly; kMaxPlacementPasses bounds a set that does not settle.
  bool settled = pairs.empty();
  for (int pass = 0; pass < kMaxPlacementPasses && !settled; ++pass) {
    settled = place_once(pairs, loop_without) <= 1e-12;
  }
  ResonantFactors r;
  if (!settled) {
    r.problem = "the internal-model pairs' placement did not settle in " +
                std::to_string(kMaxPlacementPasses) +
                " passes: the harmonics interact too strongly through the loop";
  }
  r.factors.gain = 1.0;
  r.factors.sample_time = t;
  for (const PairPlacement& pair : pairs) {
    r.harmonics.push_back(pair.harmonic);
    r.decay_rad_s.push_back(pair.sigma);
    append_zeros(r.factors.zeros, pair);
    const double radius = std::max(std::abs(r.factors.zeros.back()),
                                   std::abs(r.factors.zeros[r.factors.zeros.size() - 2]));
    if (r.problem.empty() && !(radius < 1.0)) r.problem = outside_unit_circle(pair, radius, t);
    r.factors.poles.emplace_back(0.0, 0.0);
    r.factors.poles.emplace_back(0.0, 0.0);
  }
  return r;
}

}  // namespace nanoservo::design::model
