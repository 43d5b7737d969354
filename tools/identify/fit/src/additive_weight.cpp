// The (40)-form bound over the residual envelope (additive_weight.hpp).
#include "nanoservo/identify/fit/additive_weight.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

#include "nanoservo/design/hinf/nelder_mead.hpp"

namespace nanoservo::identify {
namespace {

// {ln p, ln ω, ln ζ} of the denominator (s + p)(s² + 2ζω s + ω²).
struct Shape {
  std::vector<double> x;
};

struct Denominator {
  double a2, a1, a0;
  explicit Denominator(const Shape& s) {
    const double p = std::exp(s.x[0]), w = std::exp(s.x[1]), z = std::exp(s.x[2]);
    a2 = p + 2.0 * z * w;
    a1 = w * w + 2.0 * z * w * p;
    a0 = p * w * w;
  }
};

double shape_magnitude(const Denominator& d, double alpha_s, double w) {
  const std::complex<double> s(0.0, w);
  return std::abs((1.0 + alpha_s * s) / (((s + d.a2) * s + d.a1) * s + d.a0));
}

struct Objective {
  const std::vector<double>& omega;
  const std::vector<double>& envelope;
  double alpha_s;
  double overbound;

  [[nodiscard]] double gain(const Shape& s) const {
    const Denominator d(s);
    double g = 0.0;
    for (std::size_t k = 0; k < omega.size(); ++k) {
      g = std::max(g, envelope[k] / shape_magnitude(d, alpha_s, omega[k]));
    }
    return overbound * g;
  }
  // ζ within [0.02, 2] and the corners within a decade of the band, else a wall.
  [[nodiscard]] bool in_box(const Shape& s) const {
    const double z = std::exp(s.x[2]);
    const double lo = 0.1 * omega.front(), hi = 10.0 * omega.back();
    const auto inside = [&](double v) { return v >= lo && v <= hi; };
    return z >= 0.02 && z <= 2.0 && inside(std::exp(s.x[0])) && inside(std::exp(s.x[1]));
  }
  [[nodiscard]] double operator()(const Shape& s) const {
    if (!in_box(s)) return std::numeric_limits<double>::infinity();
    const Denominator d(s);
    const double g = gain(s);
    double j = 0.0, sum = 0.0;
    for (std::size_t k = 0; k < omega.size(); ++k) {
      j += envelope[k] * std::log(g * shape_magnitude(d, alpha_s, omega[k]) / envelope[k]);
      sum += envelope[k];
    }
    return j / sum;
  }
};

}  // namespace

double AdditiveWeight::magnitude(double w) const {
  const std::complex<double> s(0.0, w);
  return std::abs(k0 * (1.0 + alpha_s * s) / (((s + alpha2) * s + alpha1) * s + alpha0));
}

AdditiveWeight fit_additive_weight(const std::vector<double>& omega,
                                   const std::vector<double>& envelope, double alpha_s,
                                   double overbound) {
  const Objective f{omega, envelope, alpha_s, overbound};
  const std::size_t peak = static_cast<std::size_t>(
      std::max_element(envelope.begin(), envelope.end()) - envelope.begin());
  const double centre = std::sqrt(omega.front() * omega.back());
  Shape best;
  double best_value = std::numeric_limits<double>::infinity();
  // Deterministic starts: the resonance at the envelope's peak and at the band's centre.
  for (const double w : {omega[peak], centre}) {
    for (const double zeta : {0.1, 0.5}) {
      Shape s{{std::log(w), std::log(w), std::log(zeta)}};
      for (int round = 0; round < 3; ++round) {
        s = design::hinf::nelder_mead(f, s, round == 0 ? 0.3 : 0.1, 600);
      }
      const double v = f(s);
      if (v < best_value) {
        best_value = v;
        best = s;
      }
    }
  }
  const Denominator d(best);
  AdditiveWeight w{f.gain(best), alpha_s, d.a2, d.a1, d.a0, 0.0};
  w.overbound = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < omega.size(); ++k) {
    w.overbound = std::min(w.overbound, w.magnitude(omega[k]) / envelope[k]);
  }
  return w;
}

}  // namespace nanoservo::identify
