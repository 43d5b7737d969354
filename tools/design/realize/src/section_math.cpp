#include "nanoservo/design/realize/section_math.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "nanoservo/design/realize/section_plan.hpp"

namespace nanoservo::design::realize {
namespace {

// Coefficients of Π(x + r_i) · (x + 1)^extra, ascending powers of x, real result.
std::vector<double> monic_from_offsets(const std::vector<Complex>& offsets, int extra) {
  std::vector<Complex> poly{Complex(1.0, 0.0)};
  auto multiply = [&](Complex r) {
    std::vector<Complex> next(poly.size() + 1, Complex(0.0, 0.0));
    for (std::size_t k = 0; k < poly.size(); ++k) {
      next[k] += r * poly[k];
      next[k + 1] += poly[k];
    }
    poly = next;
  };
  for (Complex r : offsets) multiply(r);
  for (int i = 0; i < extra; ++i) multiply(Complex(1.0, 0.0));
  std::vector<double> out(poly.size());
  for (std::size_t k = 0; k < poly.size(); ++k) out[k] = poly[k].real();
  return out;
}

// Roots of x² + b x + c (real coefficients) without cancellation.
std::vector<Complex> quadratic_roots(double b, double c) {
  const double disc = b * b - 4.0 * c;
  if (disc >= 0.0) {
    const double s = std::sqrt(disc);
    const double q = -0.5 * (b + (b >= 0.0 ? s : -s));
    if (q == 0.0) return {Complex(0.0, 0.0), Complex(0.0, 0.0)};
    return {Complex(q, 0.0), Complex(c / q, 0.0)};
  }
  const double im = 0.5 * std::sqrt(-disc);
  return {Complex(-0.5 * b, im), Complex(-0.5 * b, -im)};
}

Complex delta_at(double omega) {  // e^{jω} − 1
  const double half = std::sin(0.5 * omega);
  return Complex(-2.0 * half * half, std::sin(omega));
}

}  // namespace

numeric::SectionDouble section_coefficients(const SectionPlan& s, SectionKind kind) {
  numeric::SectionDouble out;
  out.kind = kind;
  const int slots = static_cast<int>(s.zeros.size()) + s.delays;
  if (s.poles.size() > 2 || slots > 2) throw std::invalid_argument("section has too many roots");
  if (kind == SectionKind::kBiquad) {
    // z^-1 polynomials: Π(1 − q w) · w^delays, w = z^-1.
    std::vector<Complex> num{Complex(1.0, 0.0)};
    for (Complex q : s.zeros) {
      std::vector<Complex> next(num.size() + 1, Complex(0.0, 0.0));
      for (std::size_t k = 0; k < num.size(); ++k) {
        next[k] += num[k];
        next[k + 1] -= q * num[k];
      }
      num = next;
    }
    std::vector<Complex> den{Complex(1.0, 0.0)};
    for (Complex p : s.poles) {
      std::vector<Complex> next(den.size() + 1, Complex(0.0, 0.0));
      for (std::size_t k = 0; k < den.size(); ++k) {
        next[k] += den[k];
        next[k + 1] -= p * den[k];
      }
      den = next;
    }
    for (std::size_t k = 0; k < num.size(); ++k) {
      out.c[k + static_cast<std::size_t>(s.delays)] = s.gain * num[k].real();
    }
    for (std::size_t k = 1; k < den.size(); ++k) out.c[2 + k] = den[k].real();
    return out;
  }
  // δ forms: multiply numerator and denominator by z^order, z = 1 + δ.
  const int order = kind == SectionKind::kDelta1 ? 1 : 2;
  if (static_cast<int>(s.poles.size()) > order || slots > order) {
    throw std::invalid_argument("section does not fit a first-order δ section");
  }
  std::vector<Complex> pole_offsets;  // δ − (p − 1) = δ + (1 − p)
  for (Complex p : s.poles) pole_offsets.push_back(Complex(1.0, 0.0) - p);
  // Missing poles sit at z = 0, i.e. δ + 1.
  const std::vector<double> den =
      monic_from_offsets(pole_offsets, order - static_cast<int>(s.poles.size()));
  std::vector<Complex> zero_offsets;
  for (Complex q : s.zeros) zero_offsets.push_back(Complex(1.0, 0.0) - q);
  // z^order · z^-delays · Π(1 − q z^-1) = Π(z − q) · z^(order − slots).
  std::vector<double> num = monic_from_offsets(zero_offsets, order - slots);
  for (double& v : num) v *= s.gain;
  // Its degree is order − delays: a delayed section has no δ^order (and, with two delays, no δ)
  // term, whose coefficients are zero.
  num.resize(static_cast<std::size_t>(order) + 1, 0.0);
  if (kind == SectionKind::kDelta1) {
    out.c = {num[1], num[0], den[0], 0.0, 0.0};  // {d1, d0, c0}
  } else {
    out.c = {num[2], num[1], num[0], den[1], den[0]};  // {d2, d1, d0, c1, c0}
    if (s.zeros.size() == 2 && s.zeros[0].imag() != 0.0 &&
        std::abs(std::abs(s.zeros[0]) - 1.0) <= kUnitCircleTolerance) {
      // Zeros exactly on the unit circle: d1 = d0 = gain · 4 sin²(θ/2).
      const double half = std::sin(0.5 * std::abs(std::arg(s.zeros[0])));
      out.c[1] = out.c[2] = s.gain * 4.0 * half * half;
    }
    if (s.internal_model) {
      // Poles exactly on the unit circle: c1 = c0 = 4 sin²(θ/2), θ = arg p.
      const double half = std::sin(0.5 * std::abs(std::arg(s.poles[0])));
      out.c[3] = out.c[4] = 4.0 * half * half;
    }
  }
  return out;
}

Complex section_response(const numeric::SectionDouble& s, double omega) {
  const auto& c = s.c;
  switch (s.kind) {
    case SectionKind::kBiquad: {
      const Complex w = std::polar(1.0, -omega);
      return (c[0] + w * (c[1] + w * c[2])) / (1.0 + w * (c[3] + w * c[4]));
    }
    case SectionKind::kDelta1: {
      const Complex d = delta_at(omega);
      return (c[0] * d + c[1]) / (d + c[2]);
    }
    case SectionKind::kDelta2: {
      const Complex d = delta_at(omega);
      return ((c[0] * d + c[1]) * d + c[2]) / ((d + c[3]) * d + c[4]);
    }
  }
  return Complex(0.0, 0.0);
}

std::vector<Complex> section_poles(const numeric::SectionDouble& s) {
  const auto& c = s.c;
  switch (s.kind) {
    case SectionKind::kBiquad:
      if (c[4] == 0.0) return c[3] == 0.0 ? std::vector<Complex>{} : std::vector<Complex>{-c[3]};
      return quadratic_roots(c[3], c[4]);
    case SectionKind::kDelta1:
      return {Complex(1.0 - c[2], 0.0)};
    case SectionKind::kDelta2: {
      std::vector<Complex> r = quadratic_roots(c[3], c[4]);
      for (Complex& x : r) x += 1.0;
      return r;
    }
  }
  return {};
}

std::vector<Complex> section_zeros(const numeric::SectionDouble& s) {
  const auto& c = s.c;
  switch (s.kind) {
    case SectionKind::kBiquad: {
      // b0 + b1 w + b2 w² with w = 1/z: zeros of b0 z² + b1 z + b2; leading zeros are delays.
      if (c[0] != 0.0) {
        if (c[2] == 0.0)
          return c[1] == 0.0 ? std::vector<Complex>{} : std::vector<Complex>{-c[1] / c[0]};
        return quadratic_roots(c[1] / c[0], c[2] / c[0]);
      }
      if (c[1] != 0.0 && c[2] != 0.0) return {Complex(-c[2] / c[1], 0.0)};
      return {};
    }
    case SectionKind::kDelta1:
      if (c[0] == 0.0) return {};
      return {Complex(1.0 - c[1] / c[0], 0.0)};
    case SectionKind::kDelta2: {
      if (c[0] != 0.0) {
        std::vector<Complex> r = quadratic_roots(c[1] / c[0], c[2] / c[0]);
        for (Complex& x : r) x += 1.0;
        return r;
      }
      if (c[1] != 0.0) return {Complex(1.0 - c[2] / c[1], 0.0)};
      return {};
    }
  }
  return {};
}

DeltaStateSpace section_state_space(const numeric::SectionDouble& s) {
  const auto& c = s.c;
  DeltaStateSpace ss;
  switch (s.kind) {
    case SectionKind::kBiquad: {
      // Observable form of DF2T: A = [[-a1, 1], [-a2, 0]].
      ss.a_delta.resize(2, 2);
      ss.a_delta << -c[3] - 1.0, 1.0, -c[4], -1.0;
      ss.b.resize(2, 1);
      ss.b << c[1] - c[3] * c[0], c[2] - c[4] * c[0];
      ss.c.resize(1, 2);
      ss.c << 1.0, 0.0;
      ss.d.resize(1, 1);
      ss.d << c[0];
      break;
    }
    case SectionKind::kDelta1: {
      ss.a_delta.resize(1, 1);
      ss.a_delta << -c[2];
      ss.b = Eigen::MatrixXd::Ones(1, 1);
      ss.c.resize(1, 1);
      ss.c << c[1] - c[0] * c[2];
      ss.d.resize(1, 1);
      ss.d << c[0];
      break;
    }
    case SectionKind::kDelta2: {
      // δ x1 = −c1 x1 − c0 x2 + u, δ x2 = x1, scaled by √c0 so both rows have the size of the
      // poles' distance to 1 (well conditioned for the eigenvalue solver).
      const double k = c[4] > 0.0 ? std::sqrt(c[4]) : 1.0;
      ss.a_delta.resize(2, 2);
      ss.a_delta << -c[3], -c[4] / k, k, 0.0;
      ss.b.resize(2, 1);
      ss.b << 1.0, 0.0;
      ss.c.resize(1, 2);
      ss.c << c[1] - c[0] * c[3], (c[2] - c[0] * c[4]) / k;
      ss.d.resize(1, 1);
      ss.d << c[0];
      break;
    }
  }
  return ss;
}

Complex log_of_pole(Complex p) {
  const Complex e = p - 1.0;  // exact for p in [0.5, 2] (Sterbenz)
  const double re = 0.5 * std::log1p(2.0 * e.real() + std::norm(e));
  return Complex(re, std::atan2(p.imag(), p.real()));
}

double relative_pole_error(Complex realized, Complex designed) {
  if (designed == Complex(0.0, 0.0)) return std::abs(realized);
  if (realized == Complex(0.0, 0.0)) return 1.0;
  const Complex ld = log_of_pole(designed);
  return std::abs(log_of_pole(realized) - ld) / std::max(std::abs(ld), 1e-300);
}

double delta2_unit_circle_frequency_hz(double c0, double sample_rate_hz) {
  return 2.0 * std::asin(0.5 * std::sqrt(c0)) * sample_rate_hz / (2.0 * std::numbers::pi);
}

}  // namespace nanoservo::design::realize
