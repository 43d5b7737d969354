#include "nanoservo/design/lti/norms.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <stdexcept>

#include "nanoservo/design/lti/conversions.hpp"
#include "nanoservo/design/lti/discretize.hpp"
#include "nanoservo/design/lti/state_space_ops.hpp"
#include "test_support.hpp"

namespace nanoservo::design::lti {
namespace {

using testing::kPi;

StateSpace second_order(double wn, double zeta, double gain) {
  return to_state_space(
      TransferFunction::continuous_descending({gain}, {1.0, 2.0 * zeta * wn, wn * wn}));
}

StateSpace discrete_first_order(double p, double T) {
  // 1 / (1 - p z^-1)
  return to_state_space(TransferFunction::discrete_in_z_inverse({1.0}, {1.0, -p}, T));
}

TEST(HinfNorm, FirstOrderLagPeaksAtDc) {
  const PeakGain peak =
      hinf_norm(to_state_space(TransferFunction::continuous_descending({1.0}, {1.0, 1.0})));
  EXPECT_NEAR(peak.value, 1.0, 1e-12);
  EXPECT_EQ(peak.frequency, 0.0);
}

TEST(HinfNorm, ResonancePeakMatchesClosedForm) {
  // ωn²/(s² + 2ζωn s + ωn²): peak 1/(2ζ sqrt(1-ζ²)) at ωn sqrt(1 - 2ζ²).
  for (double zeta : {0.3, 0.05, 1e-3, 1e-4}) {
    const double wn = 2.0 * kPi * 400.0;
    const PeakGain peak = hinf_norm(second_order(wn, zeta, wn * wn));
    const double expected = 1.0 / (2.0 * zeta * std::sqrt(1.0 - zeta * zeta));
    EXPECT_LT(std::abs(peak.value / expected - 1.0), 1e-9) << zeta;
    // The peak is flat: a 1e-10 value tolerance pins ω to ~sqrt(1e-10) of the bandwidth.
    EXPECT_LT(std::abs(peak.frequency / (wn * std::sqrt(1.0 - 2.0 * zeta * zeta)) - 1.0),
              1e-4 * zeta + 1e-9)
        << zeta;
  }
}

TEST(HinfNorm, BiproperPeaksAtInfinityOrAtANotch) {
  // (2s + 1)/(s + 1) rises monotonically to 2 at ω = ∞.
  const PeakGain high =
      hinf_norm(to_state_space(TransferFunction::continuous_descending({2.0, 1.0}, {1.0, 1.0})));
  EXPECT_NEAR(high.value, 2.0, 1e-12);
  EXPECT_TRUE(std::isinf(high.frequency));
  // (s² + s + 1)/(s² + 0.1 s + 1): |H(j1)| = 1/0.1 = 10 exactly.
  const PeakGain mid = hinf_norm(
      to_state_space(TransferFunction::continuous_descending({1.0, 1.0, 1.0}, {1.0, 0.1, 1.0})));
  EXPECT_LT(std::abs(mid.value / 10.0 - 1.0), 1e-10);
  EXPECT_LT(std::abs(mid.frequency - 1.0), 1e-4);
}

TEST(HinfNorm, MimoTakesTheLargestSingularValue) {
  const StateSpace a = to_state_space(TransferFunction::continuous_descending({1.0}, {1.0, 1.0}));
  const StateSpace b = second_order(10.0, 0.1, 100.0);  // peak 1/(0.2 sqrt(0.99)) = 5.025
  const PeakGain peak = hinf_norm(append(a, b));
  EXPECT_LT(std::abs(peak.value / (1.0 / (0.2 * std::sqrt(0.99))) - 1.0), 1e-9);
}

TEST(HinfNorm, MimoWithFeedthroughAgreesWithDenseSweep) {
  // 2x2, six states, D != 0: exercises the R, S terms of the Hamiltonian.
  const Eigen::Index n = 6;
  StateSpace sys{Eigen::MatrixXd(n, n), Eigen::MatrixXd(n, 2), Eigen::MatrixXd(2, n),
                 Eigen::MatrixXd(2, 2), 0.0};
  // Three damped rotations (ω = 1, 5, 20 rad/s) hidden by a dense similarity.
  Eigen::MatrixXd modal = Eigen::MatrixXd::Zero(n, n);
  const double omega[3] = {1.0, 5.0, 20.0};
  const double sigma[3] = {0.05, 0.2, 1.0};
  Eigen::MatrixXd T(n, n);
  for (Eigen::Index k = 0; k < 3; ++k) {
    modal.block(2 * k, 2 * k, 2, 2) << -sigma[k], omega[k], -omega[k], -sigma[k];
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j)
      T(i, j) = (i == j ? 2.0 : 0.0) + std::sin(1.0 + 2.3 * i + 0.9 * j * j);
    sys.B.row(i) << std::cos(0.4 * i), std::sin(1.1 * i + 0.3);
    sys.C.col(i) << std::cos(0.7 * i + 0.2), std::sin(0.5 * i);
  }
  sys.A = T * modal * T.inverse();
  sys.D << 0.3, -0.2, 0.1, 0.4;
  const PeakGain peak = hinf_norm(sys);
  std::vector<double> grid = sweep_grid(sys, 1e-3, 1e3, 1000);
  grid.insert(grid.begin(), 0.0);
  const PeakGain sweep = peak_gain_on_grid(sys, grid);
  std::printf("MIMO: hinf %.12g at %.6g, sweep %.12g at %.6g\n", peak.value, peak.frequency,
              sweep.value, sweep.frequency);
  EXPECT_LE(sweep.value, peak.value * (1.0 + 1e-10));
  // Grid step h = ln(10)/1000 around a peak of relative width ~2ζ = 0.1 (σ/ω = 0.05) misses
  // the top by about (h/2)² / (2 ζ²) ≈ 3e-4.
  EXPECT_GE(sweep.value, peak.value * (1.0 - 1e-3));
  EXPECT_NEAR(max_singular_value(sys, peak.frequency), peak.value, 1e-12 * peak.value);
}

TEST(HinfNorm, DiscreteFirstOrderIsOneOverOneMinusAbsP) {
  const double T = 5e-5;
  for (double p : {0.9, -0.9, 0.5, 1.0 - 5e-7}) {
    const PeakGain peak = hinf_norm(discrete_first_order(p, T));
    const double expected = 1.0 / (1.0 - std::abs(p));
    // 1 - p = 5e-7 carries a relative rounding error of eps / 5e-7 from storing p.
    EXPECT_LT(std::abs(peak.value / expected - 1.0),
              1e-10 + 4 * testing::kEps / (1.0 - std::abs(p)))
        << p;
    EXPECT_NEAR(peak.frequency, p > 0 ? 0.0 : kPi / T, 1e-6 / T) << p;
  }
}

TEST(HinfNorm, StiffPaperSystemAgreesWithADenseSweep) {
  // W1 (poles at -0.01), G_A with ζ = 1e-4 on Λ (tools/design/README.md, "Synthesis") and a fast
  // 1e5 rad/s pole: seven decades in one system.
  const double w0 = 100.0 * kPi;
  const StateSpace w1 = to_state_space(testing::paper_w1());
  const StateSpace ga = second_order(w0, 1e-4, 5.13e5);
  const StateSpace fast =
      to_state_space(TransferFunction::continuous_descending({1e5}, {1.0, 1e5}));
  const StateSpace sys = parallel(parallel(w1, ga), fast);
  const PeakGain peak = hinf_norm(sys);
  std::vector<double> grid = sweep_grid(sys, 1e-4, 1e7, 500);
  grid.insert(grid.begin(), 0.0);
  const PeakGain sweep = peak_gain_on_grid(sys, grid);
  std::printf("stiff system: hinf %.12g at %.6g rad/s, sweep %.12g at %.6g rad/s\n", peak.value,
              peak.frequency, sweep.value, sweep.frequency);
  // W1(0) = 8.5e5 dominates the resonance peak b0/(2ζω0²) = 2.6e4: the peak is the DC sum.
  EXPECT_LT(std::abs(peak.value / (85e4 + 5.13e5 / (w0 * w0) + 1.0) - 1.0), 1e-12);
  EXPECT_EQ(peak.frequency, 0.0);
  EXPECT_LE(sweep.value, peak.value * (1.0 + 1e-10));
  EXPECT_GE(sweep.value, peak.value * (1.0 - 1e-6));
}

TEST(HinfNorm, DiscreteLightlyDampedResonanceAgreesWithSweep) {
  const double T = 5e-5;
  const double wn = 2.0 * kPi * 400.0;
  const StateSpace d = c2d_zoh(second_order(wn, 1e-3, wn * wn), T);
  const PeakGain peak = hinf_norm(d);
  std::vector<double> grid = sweep_grid(d, 1.0, kPi / T, 2000);
  grid.insert(grid.begin(), 0.0);
  const PeakGain sweep = peak_gain_on_grid(d, grid);
  std::printf("discrete resonance: hinf %.12g at %.8g rad/s, sweep %.12g at %.8g rad/s\n",
              peak.value, peak.frequency, sweep.value, sweep.frequency);
  EXPECT_LE(sweep.value, peak.value * (1.0 + 1e-10));
  EXPECT_GE(sweep.value, peak.value * (1.0 - 1e-4));
  // ZOH keeps the continuous peak to O((ωT)²): 500 (ζ = 1e-3) within 1%.
  EXPECT_NEAR(peak.value, 1.0 / (2e-3 * std::sqrt(1.0 - 1e-6)), 5.0);
  EXPECT_NEAR(peak.frequency, wn, 1e-3 * wn);
}

TEST(HinfNorm, StiffResonanceAboveTheLowFrequencyGain) {
  // Same spread, but the lightly damped pair carries the peak: b0/(2ζω0²) with ζ = 1e-4.
  const double w0 = 100.0 * kPi;
  const double zeta = 1e-4;
  const StateSpace ga = second_order(w0, zeta, 5.13e5);
  const StateSpace slow = to_state_space(
      TransferFunction::continuous_descending({1e-3}, {1.0, 0.02, 1e-4}));  // 10 at DC
  const StateSpace sys = parallel(slow, ga);
  const PeakGain peak = hinf_norm(sys);
  const double resonance = 5.13e5 / (w0 * w0 * 2.0 * zeta * std::sqrt(1.0 - zeta * zeta));
  EXPECT_LT(std::abs(peak.value / resonance - 1.0), 1e-6);  // slow term adds ~1e-9 relative
  EXPECT_NEAR(peak.frequency, w0, 1e-3 * w0 * zeta);
}

TEST(HinfNorm, RejectsUnstableAndMarginalSystems) {
  const StateSpace ga = second_order(100.0 * kPi, 0.0, 5.13e5);  // Λ: poles on the jω axis
  EXPECT_THROW((void)hinf_norm(ga), std::domain_error);
  // L∞ on a grid still works; near ω0 it follows b0/|ω0² - ω²|.
  const double w0 = 100.0 * kPi;
  const std::vector<double> grid = {0.5 * w0, 0.99 * w0, 1.01 * w0, 2.0 * w0};
  const PeakGain linf = peak_gain_on_grid(ga, grid);
  EXPECT_DOUBLE_EQ(linf.frequency, 0.99 * w0);
  EXPECT_LT(std::abs(linf.value / (5.13e5 / (w0 * w0 * (1.0 - 0.99 * 0.99))) - 1.0), 1e-12);
  EXPECT_TRUE(std::isinf(peak_gain_on_grid(ga, {w0 * 0.5, w0}).value) ||
              peak_gain_on_grid(ga, {w0}).value > 1e10);
}

TEST(H2Norm, ContinuousClosedForms) {
  // 1/(s+1): ∫|H|² dω/2π = 1/2.
  EXPECT_NEAR(h2_norm(to_state_space(TransferFunction::continuous_descending({1.0}, {1.0, 1.0}))),
              std::sqrt(0.5), 1e-14);
  // ωn²/(s² + 2ζωn s + ωn²): H2² = ωn / (4ζ).
  const double wn = 2.0 * kPi * 400.0;
  for (double zeta : {0.5, 0.01, 1e-4}) {
    EXPECT_LT(
        std::abs(h2_norm(second_order(wn, zeta, wn * wn)) / std::sqrt(wn / (4.0 * zeta)) - 1.0),
        1e-11)
        << zeta;
  }
  EXPECT_TRUE(std::isinf(
      h2_norm(to_state_space(TransferFunction::continuous_descending({1.0, 0.0}, {1.0, 1.0})))));
}

TEST(H2Norm, DiscreteNoiseGainOfFirstOrderSection) {
  // 1/(1 - p z^-1): Σ p^{2k} = 1/(1 - p²). p = 1 - 5e-7 is W1's pole at 20 kHz.
  for (double p : {0.5, -0.9, 0.999, 1.0 - 5e-7}) {
    const double noise_gain = std::pow(h2_norm(discrete_first_order(p, 5e-5)), 2);
    const double expected = 1.0 / (1.0 - p * p);
    std::printf("noise gain p=%.9g: %.12g (expected %.12g)\n", p, noise_gain, expected);
    EXPECT_LT(std::abs(noise_gain / expected - 1.0),
              1e-12 + 8 * testing::kEps / (1.0 - std::abs(p)))
        << p;
  }
}

TEST(H2Norm, DiscreteMatchesImpulseResponseEnergy) {
  const StateSpace d = c2d_zoh(to_state_space(testing::paper_plant()), 5e-5);
  double energy = 0.0;
  Eigen::VectorXd x = d.B.col(0);
  energy += d.D(0, 0) * d.D(0, 0);
  for (int k = 0; k < 20000; ++k) {  // slowest pole decays as exp(-~2000 t): gone after 1 s
    const double y = (d.C * x)(0, 0);
    energy += y * y;
    x = d.A * x;
  }
  EXPECT_LT(std::abs(std::pow(h2_norm(d), 2) / energy - 1.0), 1e-10);
}

}  // namespace
}  // namespace nanoservo::design::lti
