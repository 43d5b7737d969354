#pragma once
// The stage of (31) stepped one sample at a time: the hysteresis H(q) enters with the drive,
// ahead of the electrical pole, as in x''' + a2 x'' + a1 x' + a0 x = b0 u - b1 H(q):
//
//   states x = {v_p [V], x_o [m], x_o' [m/s]}, q proportional to v_p, h = H(v_p) in volts
//   dv_p/dt = p_e (v - h - v_p)                   (the amplifier charges the piezo through R)
//   m x_o'' + c x_o' + k x_o = kappa v_p          (the mechanics see the piezo voltage)
//
// Within a sample v is held. Then z = v - h - v_p obeys z' = -p_e (1 + dh/dv_p) z with
// dh/dv_p >= 0, so z keeps its sign: v_p moves monotonically, in one direction d. In one
// quadrant of the Bouc-Wen model (d and s = sgn h fixed) h is the closed form (BW-1) of the
// increment e = v_p - v_p,0:
//   h = h_0 + g e phi1(-k e) = h_0 + g e - (g k / 2) e^2 + O(k^2 e^3),   g = A - k h_0,
// so with w = v - v_p,0 - h_0 (the drive left over at the start of the sample)
//   e' = p_e w - alpha e + p_e (g k / 2) e^2 + O(k^2 e^3),                alpha = p_e (1 + g).
// Its solution to first order in k e, exactly in g (FS-1):
//   e(T)  = w phi_T(g) + (g k / 2) w^2 c_T(g)
//   m(T)  = P m_0 + q v_p,0 + w m_phi(g) + (g k / 2) w^2 m_c(g)          m = {x_o, x_o'}
// where phi' = p_e - alpha phi, c' = p_e phi^2 - alpha c (phi(0) = c(0) = 0) and m_phi, m_c are
// the mechanics' responses to phi and c. For each g this is a linear system (phi^2 is a state
// too: (phi^2)' = 2 p_e phi - 2 alpha phi^2), so phi_T, c_T, m_phi, m_c are entries of one matrix
// exponential; their dependence on g is analytic and plant_setup.cpp stores its Taylor series in
// t = (g - kSlopeCenter) / kSlopeHalfWidth, kSlopeTerms terms, from a block matrix exponential.
// Over g in [0, 1] the first term left out is below (p_e T / 2)^8 / 8! = 1.6e-12 of the
// increment (T = 50 us): 1e-18 m, six orders below what the curvature cut leaves (below).
// Then h_end = (BW-1) of e(T), exactly as the Bouc-Wen solution of the path v_p took.
// With hysteresis off (h = 0, g = k = 0) the stage is linear and steps by its exact ZOH matrices.
//
// What (FS-1) leaves out: the terms of order g k^2 e^3 in e' (the cubic of (BW-1) and the
// product of the first two orders), whose effect on e(T) is below
// p_e T g (k e)^2 |e| (1/6 + g/2) / 4 per sample: < 3e-6 V of v_p at the kSeriesReach
// |k e| <= 0.04 for the stress preset (g <= 0.67) and a 0.08 V increment. Against the converged
// sub-step path the position differs by at most 8.5 pm (2.5 pm on the paper preset) on a noisy
// full-stroke 50 Hz drive with steps; without the curvature term it would be 0.5-1.6 nm.
// Samples beyond that reach (steps, saturation edges, faults), with a zero crossing of h (k
// changes within the sample) or with g outside [0, 1] take the sub-step path: classical RK4 of
// the same ODE in N sub-steps with h evaluated exactly along v_p (BW-1, split at its zero
// crossing), fourth order, 0.4-0.6 pm from N = 16 at the default N = 4
// (tests sim.DiscreteStage.*, sim.SubSteps.*).
//
// Heap-free, exception-free and libm-free: the MCU runs the same code (processor in the loop).
#include <array>
#include <cstdint>

#include "nanoservo/sim/bouc_wen.hpp"

namespace nanoservo::sim {

inline constexpr std::int32_t kMaxSubSteps = 16;

namespace detail {
// Marks an arm of a choice between doubles as a branch. GCC turns such a choice into a select
// (on x86-64 cmpltsd, andpd, andnpd, orpd), which makes the chosen value wait for the test's
// operand; an arm with a volatile (empty) asm is not if-converted, so the choice stays a
// branch, which the predictor resolves ahead of the data. No instruction.
[[gnu::always_inline]] inline void keep_as_branch() {
  asm volatile("");
}
}  // namespace detail

// The Taylor series of (FS-1) in the hysteresis slope g.
inline constexpr int kSlopeTerms = 8;
inline constexpr double kSlopeCenter = 0.5;  // g in [0, 1]
inline constexpr double kSlopeHalfWidth = 0.5;
// Lanes of one series term: {phi_T, c_T}, {m_phi x_o, m_phi x_o'}, {m_c x_o, m_c x_o'}.
inline constexpr int kSlopeLanes = 6;

struct DiscreteStageMatrices {
  // One whole sample with h = 0: the exact ZOH equivalent of G (hysteresis off).
  std::array<std::array<double, 3>, 3> phi{};
  std::array<double, 3> gamma_v{};
  // (FS-1): the mechanics after one sample with v_p held at 1 V (q), and the series in t.
  std::array<double, 2> mech_from_held_vp{};
  std::array<std::array<double, kSlopeLanes>, kSlopeTerms> slope_series{};
  // The continuous cascade for the sub-step path: dx/dt = a x + b (v - h).
  std::array<std::array<double, 3>, 3> a{};
  std::array<double, 3> b{};
  std::int32_t sub_steps = 4;  // RK4 sub-steps of the sub-step path
  double sample_time_s = 5.0e-5;
};

struct StageState {
  std::array<double, 3> x{};  // {v_p, x_o, x_o'}
  double h = 0.0;             // hysteresis, volts
};

// (FS-1) as paired lanes (DoublePair, bouc_wen.hpp), built once from the matrices.
struct SlopeMap {
  static constexpr double kSeriesReach = 0.04;

  DoublePair p_x1{};  // P's columns for x_o and x_o'
  DoublePair p_x2{};
  DoublePair q{};
  DoublePair series[kSlopeTerms][3]{};

  static constexpr SlopeMap from(const DiscreteStageMatrices& m) {
    SlopeMap s;
    s.p_x1 = DoublePair{m.phi[1][1], m.phi[2][1]};
    s.p_x2 = DoublePair{m.phi[1][2], m.phi[2][2]};
    s.q = DoublePair{m.mech_from_held_vp[0], m.mech_from_held_vp[1]};
    for (std::size_t j = 0; j < kSlopeTerms; ++j) {
      const auto& c = m.slope_series[j];
      s.series[j][0] = DoublePair{c[0], c[1]};
      s.series[j][1] = DoublePair{c[2], c[3]};
      s.series[j][2] = DoublePair{c[4], c[5]};
    }
    return s;
  }
};

class DiscreteStage {
 public:
  constexpr DiscreteStage() = default;
  constexpr DiscreteStage(const DiscreteStageMatrices& m, const BoucWenParameters& hysteresis,
                          const StageState& initial)
      : m_(m),
        map_(SlopeMap::from(m)),
        state_(initial),
        hysteresis_(hysteresis),
        hysteresis_on_(hysteresis.enabled),
        slope_at_a_((hysteresis.a - kSlopeCenter) * (1.0 / kSlopeHalfWidth)) {}

  // Advances one sample period with the drive voltage v held (ZOH). Always inlined into the
  // plant's sample, with the rare sub-step path kept out of line, so (FS-1) is one straight
  // sequence in the simulation loop.
  [[gnu::always_inline]] void step(double v) {
    if (!hysteresis_on_) {
      linear_sample(v);
      return;
    }
    const double vp0 = state_.x[0];
    const double h0 = state_.h;
    const double w = (v - h0) - vp0;
    // d and s by predicted branches, not a data-dependent table index or select, which would
    // put a compare on the loop-carried chain h_0 -> k -> t -> e -> h_end.
    const double d = w < 0.0 ? -1.0 : 1.0;
    double s = d;  // h_0 = 0: h leaves zero in the direction of motion (bouc_wen.hpp)
    if (h0 > 0.0) {
      detail::keep_as_branch();
      s = 1.0;
    } else if (h0 < 0.0) {
      detail::keep_as_branch();
      s = -1.0;
    }
    const double k = hysteresis_.rate(d, s);
    const double g = hysteresis_.parameters().a - k * h0;
    // t = (g - kSlopeCenter) / kSlopeHalfWidth with one product on the chain from h_0.
    const double t = slope_at_a_ - (k * (1.0 / kSlopeHalfWidth)) * h0;
    if (t <= 1.0 && t >= -1.0) {
      // Only the lane {phi_T, c_T} is on the chain h_0 -> e -> h_end; the mechanics lanes are
      // evaluated once the sample is known to stay on (FS-1), from the same powers of t.
      const SlopePowers powers{t, t * t, (t * t) * (t * t)};
      const DoublePair f0 = slope_lane(0, powers);
      const double curvature = 0.5 * g * k * (w * w);  // (g k / 2) w^2
      const double e = w * f0[0] + curvature * f0[1];
      const double reach = k * e;
      if (reach <= SlopeMap::kSeriesReach && reach >= -SlopeMap::kSeriesReach) {
        // |k e| <= 0.04 < 1/16: phi1 takes its 9-term series (phi1_small), (BW-1).
        static_assert(SlopeMap::kSeriesReach * (1.0 + 1e-15) < 0.0625);
        const double h_end = h0 + (g * e) * bouc_wen_math::phi1_small(-reach);
        // No zero crossing: one quadrant. From h_0 = 0 (s = d) it needs no test of its own:
        // w, the curvature term (g k / 2) w^2 c_T with k = (B + Gamma) d, and so e and
        // h_end = A e phi1 all have the sign d.
        if (h_end * s >= 0.0) {
          const DoublePair m = map_.p_x1 * state_.x[1] + map_.p_x2 * state_.x[2] + map_.q * vp0 +
                               w * slope_lane(1, powers) + curvature * slope_lane(2, powers);
          state_.x[1] = m[0];
          state_.x[2] = m[1];
          state_.x[0] = vp0 + e;
          state_.h = h_end;
          return;
        }
      }
    }
    ++sub_step_samples_;
    sub_steps(v);
  }

  // RK4 of the continuous ODE in matrices().sub_steps sub-steps, h exact along v_p (header
  // comment): any increment, any quadrant change.
  [[gnu::noinline]] constexpr void sub_steps(double v) {
    if (!hysteresis_on_) {
      linear_sample(v);
      return;
    }
    const double vp_start = state_.x[0];
    // v_p moves towards v - h and h with it (dh/dv_p >= 0), so |v_p - v_p,0| <= |w| within the
    // sample: the sweep covers it.
    const BoucWen::Sweep sweep = hysteresis_.sweep(state_.h, (v - state_.h) - vp_start);
    const auto h_at = [&](double vp) { return hysteresis_.at(sweep, vp - vp_start); };
    const auto& a = m_.a;
    const auto& b = m_.b;
    struct Rate {
      double vp, x1, x2;
    };
    const auto rate = [&](double vp, double x1, double x2) {
      return Rate{a[0][0] * vp + b[0] * (v - h_at(vp)), x2,
                  a[2][0] * vp + a[2][1] * x1 + a[2][2] * x2};
    };
    const double dt = m_.sample_time_s / static_cast<double>(m_.sub_steps);
    double vp = vp_start;
    double x1 = state_.x[1];
    double x2 = state_.x[2];
    for (std::int32_t i = 0; i < m_.sub_steps; ++i) {
      const Rate k1 = rate(vp, x1, x2);
      const Rate k2 = rate(vp + 0.5 * dt * k1.vp, x1 + 0.5 * dt * k1.x1, x2 + 0.5 * dt * k1.x2);
      const Rate k3 = rate(vp + 0.5 * dt * k2.vp, x1 + 0.5 * dt * k2.x1, x2 + 0.5 * dt * k2.x2);
      const Rate k4 = rate(vp + dt * k3.vp, x1 + dt * k3.x1, x2 + dt * k3.x2);
      vp += dt / 6.0 * (k1.vp + 2.0 * k2.vp + 2.0 * k3.vp + k4.vp);
      x1 += dt / 6.0 * (k1.x1 + 2.0 * k2.x1 + 2.0 * k3.x1 + k4.x1);
      x2 += dt / 6.0 * (k1.x2 + 2.0 * k2.x2 + 2.0 * k3.x2 + k4.x2);
    }
    state_.x = {vp, x1, x2};
    state_.h = h_at(vp);
  }

  [[nodiscard]] constexpr double position_m() const { return state_.x[1]; }
  [[nodiscard]] constexpr const StageState& state() const { return state_; }
  [[nodiscard]] constexpr const DiscreteStageMatrices& matrices() const { return m_; }
  // Samples that took the sub-step path instead of (FS-1).
  [[nodiscard]] constexpr std::int64_t sub_step_samples() const { return sub_step_samples_; }

 private:
  // The exact ZOH of the linear cascade (h = 0).
  constexpr void linear_sample(double v) {
    const auto& p = m_.phi;
    const auto& x = state_.x;
    state_.x = {p[0][0] * x[0] + m_.gamma_v[0] * v,
                p[1][0] * x[0] + p[1][1] * x[1] + p[1][2] * x[2] + m_.gamma_v[1] * v,
                p[2][0] * x[0] + p[2][1] * x[1] + p[2][2] * x[2] + m_.gamma_v[2] * v};
  }

  // t, t^2 and t^4 for Estrin's scheme, shared by the three lanes.
  struct SlopePowers {
    double t, t2, t4;
  };

  // One lane pair of (FS-1) at t by Estrin's scheme: the powers t^2, t^4 run beside the
  // pairwise sums, so the chain from t is 3 multiply-add levels, not 7. The coefficients are
  // read where they are used (memory operands), not copied ahead of the branches.
  [[gnu::always_inline]] DoublePair slope_lane(std::size_t lane, const SlopePowers& p) const {
    static_assert(kSlopeTerms == 8);
    const auto& c = map_.series;
    const DoublePair a0 = c[0][lane] + c[1][lane] * p.t;
    const DoublePair a1 = c[2][lane] + c[3][lane] * p.t;
    const DoublePair a2 = c[4][lane] + c[5][lane] * p.t;
    const DoublePair a3 = c[6][lane] + c[7][lane] * p.t;
    return (a0 + a1 * p.t2) + (a2 + a3 * p.t2) * p.t4;
  }

  DiscreteStageMatrices m_{};
  SlopeMap map_{};
  StageState state_{};
  BoucWen hysteresis_{};  // the model's functions (rate, sweep); h itself lives in state_
  bool hysteresis_on_ = false;
  double slope_at_a_ = 0.0;  // t at g = A
  std::int64_t sub_step_samples_ = 0;
};

}  // namespace nanoservo::sim
