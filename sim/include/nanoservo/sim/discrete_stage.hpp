#pragma once
// The linear stage of (31) stepped exactly: ZOH of the continuous cascade over each sub-step,
// with the hysteresis H(q) entering as a second, force-side input.
//
//   states x = {v_p [V], x_o [m], x_o' [m/s]}
//   dx/dt = A x + b_v v + b_h h        b_h = -(kappa/m) e_3: the mechanics see v_p - h
//
// The scheme (Phi, gamma_v, gamma_h of one sub-step T/N from the matrix exponential, computed on
// the host at set-up by plant_setup.hpp and passed in). Per sub-step i = 0 .. N-1:
//   1. v_p at the end of the sub-step (the electrical part does not depend on the mechanics),
//   2. h along the increment of v_p (Bouc-Wen, rate independent, solved exactly: bouc_wen.hpp),
//   3. x <- Phi x + gamma_v v + gamma_h (h_i + h_{i+1})/2.
// With hysteresis off, step 3 with h = 0 is the exact ZOH equivalent of G, whatever N is.
// With hysteresis on, holding the trapezoidal mean of h over a sub-step is second-order
// accurate in T/N; N = 4 sub-steps of 12.5 us resolve the 801 Hz electrical pole.
//
// The same scheme, one sample at a time (SampleMap, built once from the sub-step matrices).
// Within a sample v is held, so v_p moves monotonically: v_p,i - v_p,0 = rho_i delta with
// delta = v_p,1 - v_p,0 and rho_i = 1 + phi_00 + ... + phi_00^(i-1). h stays in one quadrant of
// the Bouc-Wen model unless it crosses zero, so by (BW-1)
//   h_i = h_0 + (A - k h_0) delta rho_i phi1(-k delta rho_i),
// and unrolling step 3 over the sample (linear in the inputs) gives, for the mechanics m = x_{1,2},
//   m_N = P m_0 + q_p v_p,0 + q_v v + U h_0 + (A - k h_0) delta sum_j M_j (-k delta)^j     (DS-1)
// with P = Phi_m^N, U = sum_i W_i, W_i = Phi_m^(N-1-i) gamma_h,m, the trapezoid weights
// V_0 = W_0/2, V_i = (W_(i-1) + W_i)/2, V_N = W_(N-1)/2, and the moments
// M_j = sum_(i=1..N) V_i rho_i^(j+1) / (j+1)!. The series is cut after kSeriesTerms terms; it
// is used while |k delta rho_N| <= kSeriesReach, where the first term left out is below
// kSeriesReach^kSeriesTerms / (kSeriesTerms+1)! = 1.3e-14 of the increment of h over the sample.
// That increment is at most (A + k|h|) |delta| rho_N < 0.06 V there (stress preset, |h| < 1 V),
// so the cut is < 1e-15 V, a few roundings of h itself, while the encoder resolves 8e-5 V. The 50
// Hz full-stroke motion moves v_p by at most 0.054 V per sample (reach 0.013), so tracking runs
// take this path (test sim.DiscreteStage.*). Larger increments (steps, saturation edges, faults)
// and a zero crossing of h take the sub-step loop, which computes the same scheme term by term.
// Both differ by rounding only: (DS-1) is an algebraic identity of the sub-step recursion, not an
// approximation of it. Heap-free, exception-free and libm-free: the MCU runs the same code
// (processor in the loop).
#include <array>
#include <cstdint>

#include "nanoservo/sim/bouc_wen.hpp"

namespace nanoservo::sim {

inline constexpr std::int32_t kMaxSubSteps = 16;

struct DiscreteStageMatrices {
  std::array<std::array<double, 3>, 3> phi{};  // one sub-step
  std::array<double, 3> gamma_v{};
  std::array<double, 3> gamma_h{};
  std::int32_t sub_steps = 1;
  double sample_time_s = 5.0e-5;
};

struct StageState {
  std::array<double, 3> x{};  // {v_p, x_o, x_o'}
  double h = 0.0;             // hysteresis, volts
};

// One whole sample of the sub-step scheme, (DS-1).
struct SampleMap {
  static constexpr int kSeriesTerms = 6;
  static constexpr double kSeriesReach = 0.02;

  double vp_from_vp = 0.0;  // v_p,N = vp_from_vp v_p,0 + vp_from_v v
  double vp_from_v = 0.0;
  double rho_n = 0.0;
  // The mechanics coefficients of (DS-1) as (x_o, x_o') row pairs, lane 0 the x_o row and
  // lane 1 the x_o' row (DoublePair, bouc_wen.hpp), so the step updates both rows at once:
  // P's columns for x_o and x_o', q_p, q_v, U and the moments M_j.
  DoublePair p_x1{};
  DoublePair p_x2{};
  DoublePair q_p{};
  DoublePair q_v{};
  DoublePair u{};
  DoublePair moments[kSeriesTerms]{};

  static constexpr SampleMap from(const DiscreteStageMatrices& m) {
    SampleMap s;
    const auto n = m.sub_steps;
    // Mechanics after the remaining sub-steps, for an input that enters in sub-step `first`
    // (v_p,0 and v through the electrical state; a unit h mean in sub-step `first` alone).
    struct Mech {
      double x1 = 0.0, x2 = 0.0;
    };
    auto run = [&](double x1, double x2, double vp, double v, int h_at) {
      Mech r{x1, x2};
      for (int i = 0; i < n; ++i) {
        const double h_mean = i == h_at ? 1.0 : 0.0;
        const double a = m.phi[1][0] * vp + m.phi[1][1] * r.x1 + m.phi[1][2] * r.x2 +
                         m.gamma_v[1] * v + m.gamma_h[1] * h_mean;
        const double b = m.phi[2][0] * vp + m.phi[2][1] * r.x1 + m.phi[2][2] * r.x2 +
                         m.gamma_v[2] * v + m.gamma_h[2] * h_mean;
        vp = m.phi[0][0] * vp + m.gamma_v[0] * v;
        r = {a, b};
      }
      return r;
    };
    const Mech from_x1 = run(1.0, 0.0, 0.0, 0.0, -1);
    const Mech from_x2 = run(0.0, 1.0, 0.0, 0.0, -1);
    const Mech from_vp = run(0.0, 0.0, 1.0, 0.0, -1);
    const Mech from_v = run(0.0, 0.0, 0.0, 1.0, -1);
    s.p_x1 = DoublePair{from_x1.x1, from_x1.x2};
    s.p_x2 = DoublePair{from_x2.x1, from_x2.x2};
    s.q_p = DoublePair{from_vp.x1, from_vp.x2};
    s.q_v = DoublePair{from_v.x1, from_v.x2};
    std::array<Mech, kMaxSubSteps> w{};
    for (int i = 0; i < n; ++i) w[static_cast<std::size_t>(i)] = run(0.0, 0.0, 0.0, 0.0, i);
    double vp_from_vp = 1.0;
    double vp_from_v = 0.0;
    for (int i = 0; i < n; ++i) {
      vp_from_vp *= m.phi[0][0];
      vp_from_v = m.phi[0][0] * vp_from_v + m.gamma_v[0];
    }
    s.vp_from_vp = vp_from_vp;
    s.vp_from_v = vp_from_v;
    double rho = 0.0;
    double power = 1.0;  // phi_00^(i-1)
    for (int i = 1; i <= n; ++i) {
      rho += power;
      power *= m.phi[0][0];
      const auto prev = static_cast<std::size_t>(i - 1);
      const Mech vi =
          i < n ? Mech{0.5 * (w[prev].x1 + w[prev + 1].x1), 0.5 * (w[prev].x2 + w[prev + 1].x2)}
                : Mech{0.5 * w[prev].x1, 0.5 * w[prev].x2};
      double rho_power = rho;  // rho_i^(j+1) / (j+1)!
      for (int j = 0; j < kSeriesTerms; ++j) {
        const auto jj = static_cast<std::size_t>(j);
        s.moments[jj][0] += vi.x1 * rho_power;
        s.moments[jj][1] += vi.x2 * rho_power;
        rho_power *= rho / static_cast<double>(j + 2);
      }
    }
    s.rho_n = rho;
    for (int i = 0; i < n; ++i) {
      s.u[0] += w[static_cast<std::size_t>(i)].x1;
      s.u[1] += w[static_cast<std::size_t>(i)].x2;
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
        map_(SampleMap::from(m)),
        state_(initial),
        hysteresis_(hysteresis, initial.h),
        hysteresis_on_(hysteresis.enabled) {}

  // Advances one sample period with the drive voltage v held (ZOH). Always inlined into the
  // plant's sample, with the rare sub-step path kept out of line, so the (DS-1) path is one
  // straight sequence in the simulation loop.
  [[gnu::always_inline]] void step(double v) {
    const double vp0 = state_.x[0];
    const double h0 = state_.h;
    const double delta = (m_.phi[0][0] * vp0 + m_.gamma_v[0] * v) - vp0;
    if (!hysteresis_on_ || delta == 0.0) {
      whole_sample(v, h0, 0.0, 0.0, h0);
      return;
    }
    // d and s by predicted branches, not a data-dependent table index: a selected k would put
    // the compare of h_0 on the loop-carried chain h_0 -> k -> phi1 -> h_end (BM_PlantSample
    // measured 20 -> 25 ns with a table, at 7 fewer instructions).
    const double d = delta < 0.0 ? -1.0 : 1.0;
    const double s = h0 > 0.0 ? 1.0 : (h0 < 0.0 ? -1.0 : d);
    const double k = hysteresis_.rate(d, s);
    const double x = -k * delta;
    const double reach = x * map_.rho_n;
    if (reach <= SampleMap::kSeriesReach && reach >= -SampleMap::kSeriesReach) {
      // |k delta rho_N| is |reach| to within two roundings, so <= 0.02 (1 + 2^-51) < 1/16:
      // phi1 takes its 9-term series, which along_small evaluates without the range tests.
      static_assert(SampleMap::kSeriesReach * (1.0 + 1e-15) < 0.0625);
      const double h_end = hysteresis_.along_small(h0, k, delta * map_.rho_n);
      if (h0 == 0.0 || h_end * s >= 0.0) {  // no zero crossing: one quadrant (DS-1)
        whole_sample(v, h0, (hysteresis_.parameters().a - k * h0) * delta, x, h_end);
        return;
      }
    }
    ++sub_step_samples_;
    sub_steps(v);
  }

  // The sub-step recursion term by term (header comment), for any increment.
  [[gnu::noinline]] constexpr void sub_steps(double v) {
    hysteresis_.reset(state_.h);
    for (std::int32_t i = 0; i < m_.sub_steps; ++i) {
      const double vp_start = state_.x[0];
      const double vp_end = m_.phi[0][0] * vp_start + m_.gamma_v[0] * v;
      const double h_start = state_.h;
      const double h_end = hysteresis_.advance(vp_end - vp_start);
      const double h_mean = 0.5 * (h_start + h_end);
      const double x1 = state_.x[1];
      const double x2 = state_.x[2];
      // Row 0 is the electrical pole alone (structural zeros elsewhere): vp_end above.
      state_.x[1] = m_.phi[1][0] * vp_start + m_.phi[1][1] * x1 + m_.phi[1][2] * x2 +
                    m_.gamma_v[1] * v + m_.gamma_h[1] * h_mean;
      state_.x[2] = m_.phi[2][0] * vp_start + m_.phi[2][1] * x1 + m_.phi[2][2] * x2 +
                    m_.gamma_v[2] * v + m_.gamma_h[2] * h_mean;
      state_.x[0] = vp_end;
      state_.h = h_end;
    }
  }

  [[nodiscard]] constexpr double position_m() const { return state_.x[1]; }
  [[nodiscard]] constexpr const StageState& state() const { return state_; }
  [[nodiscard]] constexpr const DiscreteStageMatrices& matrices() const { return m_; }
  [[nodiscard]] constexpr const SampleMap& sample_map() const { return map_; }
  // Samples that took the sub-step recursion instead of (DS-1).
  [[nodiscard]] constexpr std::int64_t sub_step_samples() const { return sub_step_samples_; }

 private:
  // (DS-1), with scale = (A - k h_0) delta and x = -k delta (0 and 0 without hysteresis motion).
  // Both mechanics rows at once, lane 0 x_o and lane 1 x_o' (DoublePair): each lane performs
  // the scalar row's operations in the scalar row's order, Horner's rule for the series and
  // then P m_0 + q_p v_p,0 + q_v v + U h_0 + scale series added left to right.
  void whole_sample(double v, double h0, double scale, double x, double h_end) {
    const SampleMap& r = map_;
    DoublePair series = r.moments[SampleMap::kSeriesTerms - 1];
    for (int j = SampleMap::kSeriesTerms - 2; j >= 0; --j) {
      series = series * x + r.moments[static_cast<std::size_t>(j)];
    }
    const double vp0 = state_.x[0];
    const DoublePair m = r.p_x1 * state_.x[1] + r.p_x2 * state_.x[2] + r.q_p * vp0 + r.q_v * v +
                         r.u * h0 + scale * series;
    state_.x[1] = m[0];
    state_.x[2] = m[1];
    state_.x[0] = map_.vp_from_vp * vp0 + map_.vp_from_v * v;
    state_.h = h_end;
  }

  DiscreteStageMatrices m_{};
  SampleMap map_{};
  StageState state_{};
  BoucWen hysteresis_{};
  bool hysteresis_on_ = false;
  std::int64_t sub_step_samples_ = 0;
};

}  // namespace nanoservo::sim
