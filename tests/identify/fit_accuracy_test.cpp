// The fit against the simulator's linear stage (tools/design/README.md, "Plant
// identification", accuracy): 40 points 20 Hz..5 kHz measured as the board measures them
// (synthetic_frf.hpp), each coefficient within 0.5 % of the simulated stage's true one
// (sim::simulated_stage_coefficients), on the paper stage and on two others.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "nanoservo/identify/fit/plant_fit.hpp"
#include "synthetic_frf.hpp"

namespace nanoservo::identify {
namespace {

struct Truth {
  const char* name;
  sim::StageVariation variation;
};

double relative_error(double fitted, double truth) {
  return (fitted - truth) / truth;
}

void expect_within(const PlantCoefficients& c, const stage::StageCoefficients& t, double bound,
                   const std::string& what) {
  const double e[4] = {relative_error(c.a[2], t.a2), relative_error(c.a[1], t.a1),
                       relative_error(c.a[0], t.a0), relative_error(c.b[0], t.b0)};
  std::printf("%s: a2 %+.2e, a1 %+.2e, a0 %+.2e, b0 %+.2e (relative)\n", what.c_str(), e[0], e[1],
              e[2], e[3]);
  for (const double x : e) EXPECT_LT(std::abs(x), bound) << what;
}

class FitAccuracy : public ::testing::TestWithParam<Truth> {};

TEST_P(FitAccuracy, EachCoefficientWithinHalfAPercent) {
  const Truth& t = GetParam();
  const FrfData data = testing::synthetic_frf(t.variation);
  const PlantFit fit = fit_plant(data, FitOptions{});
  const stage::StageCoefficients truth = sim::simulated_stage_coefficients("linear", t.variation);
  expect_within(fit.fitted, truth, 0.005, t.name);
  // The intervals are honest: the truth lies within about three of them.
  const double truths[4] = {truth.a2, truth.a1, truth.a0, truth.b0};
  for (int i = 0; i < 4; ++i) {
    const CoefficientEstimate& c = fit.coefficients[static_cast<std::size_t>(i)];
    EXPECT_LT(std::abs(c.value - truths[i]), 3.0 * c.half_width_95) << t.name << " " << c.name;
  }
  std::printf("%s: s2 %.3f, LM %d iterations, cost Levy %.3g, SK %.3g, LM %.3g\n", t.name,
              fit.residual_variance, fit.lm_iterations, fit.levy_cost, fit.sanathanan_koerner_cost,
              fit.cost);
}

INSTANTIATE_TEST_SUITE_P(Stages, FitAccuracy,
                         ::testing::Values(Truth{"paper", {}},
                                           Truth{"resonance_0_85_damping_0_6", {0.0, 0.85, 0.6}},
                                           Truth{"load_150g", {150.0, 1.0, 1.0}}),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

}  // namespace
}  // namespace nanoservo::identify

namespace nanoservo::identify {
namespace {

// The virtual board's latency is what the model says: the same measurement fitted as if the
// code acted in the tick it was computed (no computation delay) misses by far more than 0.5 %
// (24 %, with a residual variance ~1e8 times the delayed model's).
TEST(SamplingModel, WithoutTheComputationDelayTheFitMisses) {
  const FrfData data = testing::synthetic_frf({});
  FitOptions options;
  options.sampling.delay_samples = 0;
  const stage::StageCoefficients t = sim::simulated_stage_coefficients("linear", {});
  const PlantFit fit = fit_plant(data, options);
  const double worst = std::max({std::abs(relative_error(fit.fitted.a[2], t.a2)),
                                 std::abs(relative_error(fit.fitted.a[1], t.a1)),
                                 std::abs(relative_error(fit.fitted.a[0], t.a0)),
                                 std::abs(relative_error(fit.fitted.b[0], t.b0))});
  std::printf("without the delay: worst coefficient error %.3g, s2 %.3g\n", worst,
              fit.residual_variance);
  EXPECT_GT(worst, 0.005);
  EXPECT_GT(fit.residual_variance, 1e4);
}

}  // namespace
}  // namespace nanoservo::identify
