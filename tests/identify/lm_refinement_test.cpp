// The Levenberg–Marquardt step is what makes the fit exact (tools/design/README.md, "Plant
// identification", method): Levy and Sanathanan–Koerner fit a continuous G to the measurement
// divided by the sampling factor, which leaves the ZOH's aliased images in the data (1.4 % of
// |H| at 5 kHz for the paper stage at 20 kHz); the output-error step models them exactly.
// The data here are the exact sampled response of the paper stage with a constant relative
// error (an excitation shaped to the response makes every point as precise as the others),
// so the high-frequency points carry weight and the linearized fits' bias shows.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "nanoservo/identify/fit/plant_fit.hpp"
#include "nanoservo/stage/stage_physics.hpp"

namespace nanoservo::identify {
namespace {

constexpr double kRelativeSigma = 1e-4;

FrfData exact_sampled_data(const PlantCoefficients& truth) {
  FrfData data;
  std::vector<double> omega;
  for (int k = 0; k < 40; ++k)
    omega.push_back(2.0 * std::numbers::pi * 20.0 * std::pow(250.0, k / 39.0));
  const Eigen::VectorXcd h = sampled_response(truth, SamplingModel{}, omega);
  for (std::size_t k = 0; k < omega.size(); ++k) {
    FrfPoint p;
    p.frequency_hz = omega[k] / (2.0 * std::numbers::pi);
    p.amplitude_v = 1.0;
    p.u = 1.0;
    // A deterministic error of the stated size, alternating in direction.
    const Complex e = kRelativeSigma * std::polar(1.0, 2.4 * static_cast<double>(k));
    p.g = h(static_cast<Eigen::Index>(k)) * (1.0 + e);
    p.y = p.g;
    p.g_sigma = kRelativeSigma * std::abs(p.g);
    p.periods = 10;
    data.points.push_back(p);
  }
  return data;
}

double worst_relative_error(const PlantCoefficients& c, const PlantCoefficients& t) {
  double worst = 0.0;
  for (std::size_t i = 0; i < 3; ++i) worst = std::max(worst, std::abs(c.a[i] / t.a[i] - 1.0));
  return std::max(worst, std::abs(c.b[0] / t.b[0] - 1.0));
}

TEST(LmRefinement, RemovesTheAliasingBiasOfTheLinearizedFits) {
  const stage::StageCoefficients s = stage::kIdentifiedStage;
  const PlantCoefficients truth{{s.a0, s.a1, s.a2}, {s.b0}};
  const PlantFit fit = fit_plant(exact_sampled_data(truth), FitOptions{});
  const double levy = worst_relative_error(fit.levy, truth);
  const double sk = worst_relative_error(fit.sanathanan_koerner, truth);
  const double lm = worst_relative_error(fit.fitted, truth);
  std::printf(
      "worst coefficient error: Levy %.3g, SK %.3g, LM %.3g; cost Levy %.4g, SK %.4g, "
      "LM %.4g\n",
      levy, sk, lm, fit.levy_cost, fit.sanathanan_koerner_cost, fit.cost);
  // LM: the data's own error level (1e-4 per point over 40 points).
  EXPECT_LT(lm, 1e-4);
  EXPECT_GT(sk, 10.0 * lm);
  EXPECT_LT(fit.cost, 0.1 * fit.sanathanan_koerner_cost);
  // SK does improve on Levy's equation error, which weights the high frequencies by |A|.
  EXPECT_LT(fit.sanathanan_koerner_cost, fit.levy_cost);
}

// The refusal of a fit that does not converge: one LM iteration is not enough from SK's start.
TEST(LmRefinement, AFitThatDoesNotConvergeIsRefused) {
  const stage::StageCoefficients s = stage::kIdentifiedStage;
  FitOptions options;
  options.max_iterations = 1;
  try {
    (void)fit_plant(exact_sampled_data({{s.a0, s.a1, s.a2}, {s.b0}}), options);
    FAIL() << "a one-iteration fit was accepted";
  } catch (const FitRefused& e) {
    EXPECT_EQ(std::string(e.what()),
              "the fit did not converge: Levenberg-Marquardt did not converge in 1 iterations");
  }
}

}  // namespace
}  // namespace nanoservo::identify
