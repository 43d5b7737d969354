// The simulated discrete plant (hysteresis off) against the ZOH equivalent of the identified
// G(s), computed independently of the matrix exponential: by partial fractions of G(s)/s,
//   H(z) = G(0) + sum_i r_i (z - 1) / (z - e^{p_i T}),  r_i = Res_{s=p_i} G(s)/s.
// The simulated response is the least-squares fit of cos/sin to the stepped core's output in
// steady state (exact for a linear time-invariant system), so the test exercises the per-sample
// code the loop runs, with its sub-steps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "nanoservo/sim/discrete_stage.hpp"
#include "nanoservo/sim/plant_setup.hpp"
#include "nanoservo/stage/stage_physics.hpp"
#include "nanoservo/testing/pinned_figures.hpp"

namespace nanoservo::sim {
namespace {

using Complex = std::complex<double>;
constexpr double kSampleTime = 5.0e-5;

std::complex<double> zoh_reference(const nanoservo::stage::StageCoefficients& g, double omega) {
  // Poles: the real root (Newton, as in the physics header) and the complex pair.
  const double pe = nanoservo::stage::detail::real_pole_magnitude(g);
  const double b = g.a2 - pe;
  const double c = g.a0 / pe;
  const Complex disc = std::sqrt(Complex(b * b - 4.0 * c, 0.0));
  const Complex poles[3] = {Complex(-pe, 0.0), (-b + disc) / 2.0, (-b - disc) / 2.0};
  const Complex z = std::exp(Complex(0.0, omega * kSampleTime));
  Complex h = g.b0 / g.a0;
  for (int i = 0; i < 3; ++i) {
    Complex denominator = poles[i];
    for (int j = 0; j < 3; ++j) {
      if (j != i) denominator *= poles[i] - poles[j];
    }
    const Complex residue = g.b0 / denominator;
    h += residue * (z - 1.0) / (z - std::exp(poles[i] * kSampleTime));
  }
  return h;
}

Complex simulated_response(int sub_steps, double omega) {
  DiscreteStage stage(discretize(nanoservo::stage::kIdentifiedPhysics, kSampleTime, sub_steps),
                      BoucWenParameters{}, StageState{});
  // Slowest plant mode: zeta wn = 388 rad/s; 4000 samples (0.2 s) leave e^-78 of the transient.
  constexpr int kSettle = 4000;
  constexpr int kFit = 4000;
  double cc = 0.0, ss = 0.0, cs = 0.0, yc = 0.0, ys = 0.0;
  for (int n = 0; n < kSettle + kFit; ++n) {
    const double phase = omega * kSampleTime * n;
    if (n >= kSettle) {
      const double y = stage.position_m();
      const double cn = std::cos(phase), sn = std::sin(phase);
      cc += cn * cn, ss += sn * sn, cs += cn * sn, yc += y * cn, ys += y * sn;
    }
    stage.step(std::cos(phase));
  }
  // y[n] = Re(H e^{j w n T}) = Hr cos - Hi sin.
  const double det = cc * ss - cs * cs;
  const double hr = (yc * ss - ys * cs) / det;
  const double minus_hi = (ys * cc - yc * cs) / det;
  return {hr, -minus_hi};
}

// The error of one frequency point, and the largest over the sweep.
struct ResponseError {
  double db = 0.0;
  double deg = 0.0;
};

ResponseError response_error(int sub_steps, double f) {
  const double omega = 2.0 * std::numbers::pi * f;
  const Complex expected = zoh_reference(nanoservo::stage::kIdentifiedStage, omega);
  const Complex got = simulated_response(sub_steps, omega);
  return {20.0 * std::log10(std::abs(got) / std::abs(expected)),
          std::arg(got / expected) * 180.0 / std::numbers::pi};
}

// Calls check(sub_steps, f, error) at every point of the sweep: 1 Hz to 5 kHz in steps of 12 %,
// with 1 and with 4 sub-steps. Returns the largest |error|.
template <typename Check>
ResponseError sweep(Check check) {
  ResponseError worst;
  for (const int sub_steps : {1, 4}) {
    for (double f = 1.0; f <= 5000.0; f *= 1.12) {
      const ResponseError e = response_error(sub_steps, f);
      check(sub_steps, f, e);
      worst.db = std::max(worst.db, std::abs(e.db));
      worst.deg = std::max(worst.deg, std::abs(e.deg));
    }
  }
  return worst;
}

TEST(PlantFrequencyResponse, MatchesZohOfIdentifiedModelUpTo5kHz) {
  // Acceptance: within 0.05 dB and 0.5 degrees up to 5 kHz (Pinned.* below holds the figure).
  static constexpr double kMaxDb = 0.05;
  static constexpr double kMaxDeg = 0.5;
  const ResponseError worst = sweep([](int sub_steps, double f, const ResponseError& e) {
    EXPECT_LT(std::abs(e.db), kMaxDb) << "f = " << f << " Hz, sub_steps = " << sub_steps;
    EXPECT_LT(std::abs(e.deg), kMaxDeg) << "f = " << f << " Hz, sub_steps = " << sub_steps;
  });
  RecordProperty("worst_db", std::to_string(worst.db));
  RecordProperty("worst_deg", std::to_string(worst.deg));
  std::printf("plant FR error up to 5 kHz: %.3e dB, %.3e deg\n", worst.db, worst.deg);
}

// The same sweep held to the numerics (tests/testing/include/nanoservo/testing/pinned_figures.hpp
// derives the bounds).
TEST(Pinned, PlantFrequencyResponseErrorUpTo5kHz) {
  const ResponseError worst = sweep([](int, double, const ResponseError&) {});
  std::printf("plant FR error up to 5 kHz: %.3e dB, %.3e deg (pinned below %.0e dB, %.0e deg)\n",
              worst.db, worst.deg, pinned::kPlantResponseMaxDb, pinned::kPlantResponseMaxDeg);
  EXPECT_LT(worst.db, pinned::kPlantResponseMaxDb);
  EXPECT_LT(worst.deg, pinned::kPlantResponseMaxDeg);
}

TEST(PlantFrequencyResponse, StaticGainIsIdentified) {
  // DC: 14.574 um/V; a constant 1 V settles to b0/a0 to the rounding of 20000 steps.
  DiscreteStage stage(discretize(nanoservo::stage::kIdentifiedPhysics, kSampleTime, 4),
                      BoucWenParameters{}, StageState{});
  for (int n = 0; n < 20000; ++n) stage.step(1.0);
  EXPECT_NEAR(stage.position_m() /
                  (nanoservo::stage::kIdentifiedStage.b0 / nanoservo::stage::kIdentifiedStage.a0),
              1.0, 1e-9);
}

}  // namespace
}  // namespace nanoservo::sim
