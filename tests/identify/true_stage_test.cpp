// sim::simulated_stage_coefficients, the truth the identification is measured against, is the
// simulated stage's linear part: the identified stage for `linear`, the physics of a load and
// of a resonance variation, and the hysteretic presets' gain compensation in b0 alone
// (tools/design/README.md, "Bouc-Wen placement").
#include <gtest/gtest.h>

#include "nanoservo/sim/plant_setup.hpp"

namespace nanoservo::sim {
namespace {

TEST(TrueStage, LinearIsTheIdentifiedStage) {
  const stage::StageCoefficients c = simulated_stage_coefficients("linear", {});
  const stage::StageCoefficients i = stage::coefficients(stage::kIdentifiedPhysics);
  EXPECT_EQ(c.a2, i.a2);
  EXPECT_EQ(c.a1, i.a1);
  EXPECT_EQ(c.a0, i.a0);
  EXPECT_EQ(c.b0, i.b0);
  EXPECT_NEAR(c.a0, stage::kIdentifiedStage.a0, 1e-9 * c.a0);
}

TEST(TrueStage, LoadAndVariationAreTheStagePhysics) {
  const stage::StageCoefficients load = simulated_stage_coefficients("linear", {150.0, 1.0, 1.0});
  EXPECT_EQ(load.a1, stage::coefficients_with_load(0.15).a1);
  const stage::StageCoefficients v = simulated_stage_coefficients("linear", {0.0, 0.85, 0.6});
  EXPECT_EQ(v.a2, stage::coefficients_with_variation(0.85, 0.6).a2);
}

TEST(TrueStage, HystereticPresetsScaleOnlyTheGain) {
  const stage::StageCoefficients linear = simulated_stage_coefficients("linear", {});
  const stage::StageCoefficients paper = simulated_stage_coefficients("paper", {});
  const double compensation =
      calibrate_hysteresis(hysteresis_preset("paper"), stage::kIdentifiedPhysics).gain_compensation;
  EXPECT_GT(compensation, 1.1);
  EXPECT_EQ(paper.a2, linear.a2);
  EXPECT_EQ(paper.a0, linear.a0);
  EXPECT_NEAR(paper.b0, compensation * linear.b0, 1e-12 * paper.b0);
}

}  // namespace
}  // namespace nanoservo::sim
