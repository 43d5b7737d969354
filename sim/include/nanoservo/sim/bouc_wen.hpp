#pragma once
// Rate-independent Bouc-Wen hysteresis (tools/design/README.md, "Bouc-Wen placement"), the H(q) of
// (31):
//
//   dh = A dv - B |dv| h - Gamma dv |h|          (n = 1)
//
// v is the piezo voltage (proportional to the charge q through the piezo capacitance), h is in
// volts and is subtracted from the drive ahead of the electrical pole, as in (31)
// (discrete_stage.hpp). Being rate independent, the model is an ODE in
// v, not in t. For a fixed direction of motion d = sgn(dv) and a fixed sign s = sgn(h) it is
// linear, dh/dv = A - k h with k = B d + Gamma s, so it is integrated exactly:
//
//   h(v0 + dv) = h0 + (A - k h0) dv phi1(-k dv),   phi1(x) = (e^x - 1) / x            (BW-1)
//
// An increment that takes h through zero is split at the crossing (found by Newton on (BW-1));
// after it s = d, because dh/dv = A > 0 at h = 0. There is no step-size error, so any split of
// an increment gives the same h up to rounding. phi1 and e^x are evaluated without libm
// (series after halving the argument, exp_by_halving below): host and MCU give bit-identical
// results.
#include <cstdint>

namespace nanoservo::sim {

// Two doubles in one vector (GCC/Clang vector extension), for pairs of independent operations
// of the plant step: one SSE2 register and one instruction for both lanes on x86-64. Every
// operation is elementwise IEEE double arithmetic, so each lane rounds exactly as the scalar
// operation would; where there are no double vectors (the MCU of the processor-in-the-loop
// tests) the compiler lowers each operation to those two scalar operations.
typedef double DoublePair __attribute__((vector_size(16)));

struct BoucWenParameters {
  bool enabled = false;
  double a = 0.0;      // A, dimensionless
  double b = 0.0;      // B, 1/V
  double gamma = 0.0;  // Gamma, 1/V
  // The former midpoint-rule piece length and count. The exact solution (BW-1) needs neither;
  // they stay in the struct (and in the PIL wire format, closed_loop/wire_format.hpp) unused.
  double max_piece_v = 0.02;
  std::int32_t max_pieces = 1000;
};

namespace bouc_wen_math {

// 1 / (m + 1) for the series below (multiplying by it avoids a division per term).
inline constexpr double kReciprocal[18] = {
    1.0,        1.0 / 2.0,  1.0 / 3.0,  1.0 / 4.0,  1.0 / 5.0,  1.0 / 6.0,
    1.0 / 7.0,  1.0 / 8.0,  1.0 / 9.0,  1.0 / 10.0, 1.0 / 11.0, 1.0 / 12.0,
    1.0 / 13.0, 1.0 / 14.0, 1.0 / 15.0, 1.0 / 16.0, 1.0 / 17.0, 1.0 / 18.0};

// sum_(m=0..terms-1) x^m / (m + offset)! * offset!, offset 0 (e^x) or 1 (phi1).
template <int kTerms, int kOffset>
constexpr double series(double x) {
  double term = 1.0;
  double sum = 1.0;
  for (int m = 1; m < kTerms; ++m) {
    term *= x * kReciprocal[m + kOffset - 1];
    sum += term;
  }
  return sum;
}

// e^x for |x| <= 0.5 by its Taylor series to x^16 (remainder < 0.5^17 / 17! ~ 2e-20).
constexpr double exp_series(double x) {
  return series<17, 0>(x);
}

// e^x without libm: halve x until |x| <= 0.5, then square back. Each squaring doubles the
// relative error, so |x| <= 64 (7 halvings) stays within ~1e-14; the hysteresis arguments are
// (B + Gamma) |dv| < 5 for any drive in the DAC range.
constexpr double exp_by_halving(double x) {
  int halvings = 0;
  while ((x > 0.5 || x < -0.5) && halvings < 60) {
    x *= 0.5;
    ++halvings;
  }
  double y = exp_series(x);
  for (int i = 0; i < halvings; ++i) y *= y;
  return y;
}

// phi1 for |x| <= 1/16 by its 9-term series (as series<9, 1>) in Estrin's order: the powers
// x^2, x^4, x^8 beside the pairwise sums, 4 multiply-add levels instead of 8 dependent products.
// The one-sample stage step (FS-1) has this on its loop-carried chain h -> h_end. The pairwise
// sums run as lane pairs, {c0 + c1 x, c4 + c5 x} and {c2 + c3 x, c6 + c7 x}, then
// {q0, q1} = first + second x^2: the same operations on the same values as the scalar order,
// in half the instructions and registers (without the pairs GCC spilled x^4 in the stage
// step). It differs from series<9, 1> by rounding only (test
// sim.PlantStepEquivalence.EstrinPhi1MatchesTheSeries).
[[gnu::always_inline]] constexpr double phi1_small(double x) {
  constexpr double c0 = 1.0, c1 = 1.0 / 2.0, c2 = c1 / 3.0, c3 = c2 / 4.0, c4 = c3 / 5.0,
                   c5 = c4 / 6.0, c6 = c5 / 7.0, c7 = c6 / 8.0, c8 = c7 / 9.0;
  const double x2 = x * x;
  const double x4 = x2 * x2;
  const DoublePair p01_p45 = DoublePair{c0, c4} + DoublePair{c1, c5} * x;
  const DoublePair p23_p67 = DoublePair{c2, c6} + DoublePair{c3, c7} * x;
  const DoublePair q = p01_p45 + p23_p67 * x2;  // {q0, q1}
  return (q[0] + q[1] * x4) + c8 * (x4 * x4);
}

// phi1(x) = (e^x - 1) / x, with phi1(0) = 1; the series keeps full precision near 0. The first
// term left out (the tail is below twice that): |x| <= 1/16 with 9 terms, (1/16)^9 / 10! = 4e-18;
// |x| <= 0.5 with 17 terms, 0.5^17 / 18! = 1e-21.
[[gnu::always_inline]] constexpr double phi1(double x) {
  if (x <= 0.0625 && x >= -0.0625) return series<9, 1>(x);
  if (x <= 0.5 && x >= -0.5) return series<17, 1>(x);
  return (exp_by_halving(x) - 1.0) / x;
}

}  // namespace bouc_wen_math

class BoucWen {
 public:
  constexpr BoucWen() = default;
  constexpr explicit BoucWen(const BoucWenParameters& p, double h0 = 0.0) : p_(p), h_(h0) {}

  // Advances h along an increment dv of the drive and returns the new h.
  constexpr double advance(double dv) {
    if (!p_.enabled || dv == 0.0) return h_;
    const double d = dv < 0.0 ? -1.0 : 1.0;
    const double s = quadrant_sign(h_, d);
    const double k = rate(d, s);
    const double h_end = along(h_, k, dv);
    if (h_ == 0.0 || h_end * s >= 0.0) {
      h_ = h_end;
      return h_;
    }
    // h crosses zero within dv: advance to the crossing, then on with s = d from h = 0.
    const double to_zero = crossing(h_, k, dv);
    h_ = along(0.0, rate(d, d), dv - to_zero);
    return h_;
  }

  // h along one monotone sweep of v from h0, up to an increment `reach` (the sub-step
  // path of the stage evaluates it a dozen times per sample): the quadrant, and where h crosses
  // zero, are found once. at() then equals BoucWen(p, h0).advance(dv) for dv between 0 and reach.
  struct Sweep {
    double h0 = 0.0;
    double k_before = 0.0;
    double k_after = 0.0;
    double to_zero = 0.0;  // the increment at which h = 0
    bool crosses = false;
  };
  [[nodiscard]] constexpr Sweep sweep(double h0, double reach) const {
    Sweep w{};
    w.h0 = h0;
    const double d = reach < 0.0 ? -1.0 : 1.0;
    const double s = quadrant_sign(h0, d);
    w.k_before = rate(d, s);
    w.k_after = rate(d, d);
    if (!p_.enabled || reach == 0.0 || h0 == 0.0) return w;
    if (along(h0, w.k_before, reach) * s < 0.0) {
      w.crosses = true;
      w.to_zero = crossing(h0, w.k_before, reach);
    }
    return w;
  }
  [[nodiscard]] constexpr double at(const Sweep& w, double dv) const {
    if (!p_.enabled) return w.h0;
    if (!w.crosses || abs(dv) < abs(w.to_zero)) return along(w.h0, w.k_before, dv);
    return along(0.0, w.k_after, dv - w.to_zero);
  }

  [[nodiscard]] constexpr double h() const { return h_; }
  [[nodiscard]] constexpr const BoucWenParameters& parameters() const { return p_; }

  // dh/dv = A - k h at h, moving in `direction` (the slope the quadrant gives there).
  [[nodiscard]] constexpr double slope(double h, double direction) const {
    return p_.a - rate(direction, quadrant_sign(h, direction)) * h;
  }

  // The s of k = B d + Gamma s: sgn h, and at h = 0 the direction of motion d, since h leaves
  // zero that way (dh/dv = A > 0 there).
  [[nodiscard]] static constexpr double quadrant_sign(double h, double direction) {
    return h > 0.0 ? 1.0 : (h < 0.0 ? -1.0 : direction);
  }

  // k = B d + Gamma s of dh/dv = A - k h (header comment).
  [[nodiscard]] constexpr double rate(double direction, double sign_of_h) const {
    return p_.b * direction + p_.gamma * sign_of_h;
  }

  // (BW-1): h after dv from h0, within one quadrant. Inlined: the one-sample step (FS-1) calls
  // it once per sample, where a call costs about a quarter of its arithmetic.
  [[nodiscard, gnu::always_inline]] constexpr double along(double h0, double k, double dv) const {
    return h0 + (p_.a - k * h0) * dv * bouc_wen_math::phi1(-k * dv);
  }

 private:
  // The part of dv (same sign) after which h = 0: Newton on f(x) = along(h0, k, x), whose
  // derivative is (A - k h0) e^{-k x} > 0 along the direction of motion. Monotone and convex or
  // concave, it converges from the linear guess in a few steps; exact in one when k = 0.
  [[nodiscard]] constexpr double crossing(double h0, double k, double dv) const {
    const double c = p_.a - k * h0;
    double x = -h0 / c;
    for (int i = 0; i < 20; ++i) {
      const double f = along(h0, k, x);
      const double step = f / (c * bouc_wen_math::exp_by_halving(-k * x));
      x -= step;
      if (!(step > 1e-15 * abs(dv) || step < -1e-15 * abs(dv))) break;
    }
    // Never beyond the increment itself (rounding near its end).
    if (dv > 0.0) return x < 0.0 ? 0.0 : (x > dv ? dv : x);
    return x > 0.0 ? 0.0 : (x < dv ? dv : x);
  }

  static constexpr double abs(double x) { return x < 0.0 ? -x : x; }

  BoucWenParameters p_{};
  double h_ = 0.0;
};

}  // namespace nanoservo::sim
