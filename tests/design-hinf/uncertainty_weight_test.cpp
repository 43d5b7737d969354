// The stage's multiplicative model error over the uncertainty set and its fitted upper bound.
#include "nanoservo/design/hinf/uncertainty_weight.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

#include "nanoservo/design/hinf/discrete_loop.hpp"
#include "nanoservo/stage/stage_physics.hpp"

namespace {

using namespace nanoservo::design;
using namespace nanoservo::design::hinf;
using Complex = std::complex<double>;

constexpr double kPi = std::numbers::pi;
constexpr double kT = 1.0 / 20000.0;

lti::TransferFunction paper_plant() {
  return third_order_plant(5810.0, 1.09e7, 3.52e10, 5.13e5);
}

// Closed form of one member's error from the mechanical mode alone (the electrical pole and the
// force constant cancel in G_r/G): Δ = (m s² + c s + k)/(m_r s² + c_r s + k) − 1.
double closed_form_error(double w, double mass, double damping) {
  const auto& p = nanoservo::stage::kIdentifiedPhysics;
  const Complex s(0.0, w);
  const Complex nominal = p.mass_kg * s * s + p.damping_n_s_per_m * s + p.stiffness_n_per_m;
  const Complex member = mass * s * s + damping * s + p.stiffness_n_per_m;
  return std::abs(nominal / member - 1.0);
}

TEST(UncertaintyWeight, ContinuousEnvelopeIsTheMaxOfTheClosedFormOverTheSet) {
  const auto& p = nanoservo::stage::kIdentifiedPhysics;
  StageUncertaintySet set;
  set.load_points = 21;  // 10 g steps
  set.resonance_points = 21;
  const std::vector<double> w = {2 * kPi * 50, 2 * kPi * 337, 2 * kPi * 421, 2 * kPi * 505,
                                 2 * kPi * 3000};
  const ErrorEnvelope e = multiplicative_error_envelope(paper_plant(), set, 0.0, w);
  for (std::size_t i = 0; i < w.size(); ++i) {
    double expected = 0.0;
    for (int k = 0; k < 21; ++k) {
      expected =
          std::max(expected, closed_form_error(w[i], p.mass_kg + 0.01 * k, p.damping_n_s_per_m));
      const double r = 0.8 + 0.02 * k;
      expected =
          std::max(expected, closed_form_error(w[i], p.mass_kg / (r * r), p.damping_n_s_per_m / r));
    }
    // The split reproduces the identified cubic to rounding (stage_physics.hpp).
    EXPECT_NEAR(e.magnitude[i], expected, 1e-9 * (1.0 + expected)) << w[i] / (2 * kPi) << " Hz";
  }
  // The worst case is about 1.25 near 350 Hz and 1.49 near 500 Hz (r = 0.8 and 1.2;
  // tools/design/README.md, "Loop shape and robustness").
  EXPECT_NEAR(e.magnitude[1], 1.25, 0.05);
  EXPECT_NEAR(e.magnitude[3], 1.49, 0.05);
}

TEST(UncertaintyWeight, DiscreteEnvelopeAgreesWithContinuousWellBelowNyquist) {
  // ZOH preserves the plant's response to within ωT/2-order terms in the ratio G_r,d/G_d; at
  // 500 Hz (ωT = 0.157) the two envelopes agree to a few per cent, not exactly.
  StageUncertaintySet set;
  set.load_points = 11;
  set.resonance_points = 11;
  const std::vector<double> w = {2 * kPi * 100, 2 * kPi * 500};
  const ErrorEnvelope c = multiplicative_error_envelope(paper_plant(), set, 0.0, w);
  const ErrorEnvelope d = multiplicative_error_envelope(paper_plant(), set, kT, w);
  for (std::size_t i = 0; i < w.size(); ++i)
    EXPECT_NEAR(d.magnitude[i] / c.magnitude[i], 1.0, 0.05) << w[i] / (2 * kPi);
}

TEST(UncertaintyWeight, FitIsAStableMinimumPhaseUpperBound) {
  const StageUncertaintySet set;  // 0-200 g, r in [0.8, 1.2], dense
  const ErrorEnvelope e = multiplicative_error_envelope(paper_plant(), set, kT, envelope_grid(kT));
  for (const int sections : {1, 2}) {
    const UncertaintyWeightFit fit = fit_uncertainty_weight(e, sections, 1.01);
    EXPECT_EQ(fit.weight.denominator().degree(), 2 * sections);
    EXPECT_EQ(fit.weight.numerator().degree(), 2 * sections);
    for (const auto& p : fit.weight.poles()) EXPECT_LT(p.real(), 0.0) << sections;
    for (const auto& z : fit.weight.zeros()) EXPECT_LT(z.real(), 0.0) << sections;
    EXPECT_NEAR(fit.overbound, 1.01, 1e-9) << sections;
    // Between the fit's grid points too: a 10x denser grid stays above the envelope.
    const std::vector<double> dense = envelope_grid(kT, 4000);
    const ErrorEnvelope ed = multiplicative_error_envelope(paper_plant(), set, kT, dense);
    double worst = 1e300;
    for (std::size_t i = 0; i < dense.size(); ++i)
      worst = std::min(worst, std::abs(fit.weight.frequency_response(dense[i])) / ed.magnitude[i]);
    EXPECT_GE(worst, 1.0) << sections;
    std::printf(
        "[fit] %d section(s): log excess %.3f, HF gain %.3f, peak %.3f @ %.0f Hz, "
        "dense-grid min |W|/W_D %.4f\n",
        sections, fit.weighted_log_excess, fit.weight_high_frequency_gain, fit.envelope_peak,
        fit.envelope_peak_hz, worst);
  }
}

TEST(UncertaintyWeight, RefusesADegenerateSet) {
  StageUncertaintySet set;
  set.load_max_kg = 0.0;
  set.resonance_scale_min = 1.0;
  set.resonance_scale_max = 1.0;
  const ErrorEnvelope e =
      multiplicative_error_envelope(paper_plant(), set, kT, envelope_grid(kT, 50));
  EXPECT_THROW((void)fit_uncertainty_weight(e, 2), std::invalid_argument);
  set.resonance_scale_min = 1.1;  // an empty range
  set.resonance_scale_max = 1.0;
  EXPECT_THROW((void)uncertainty_members(paper_plant(), set), std::invalid_argument);
}

}  // namespace
