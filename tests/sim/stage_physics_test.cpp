// The physical split of the identified stage model reproduces (31)'s coefficients and moves
// them the way a load does.
#include "nanoservo/stage/stage_physics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace nanoservo::sim {
namespace {

// The split is exact algebra on a double-precision root: 1e-12 relative leaves room for the
// rounding of a handful of operations on numbers up to 3.5e10.
constexpr double kRoundTrip = 1e-12;

TEST(StagePhysics, SplitReproducesIdentifiedCoefficients) {
  const nanoservo::stage::StageCoefficients g = coefficients(nanoservo::stage::kIdentifiedPhysics);
  EXPECT_NEAR(g.a2 / nanoservo::stage::kIdentifiedStage.a2, 1.0, kRoundTrip);
  EXPECT_NEAR(g.a1 / nanoservo::stage::kIdentifiedStage.a1, 1.0, kRoundTrip);
  EXPECT_NEAR(g.a0 / nanoservo::stage::kIdentifiedStage.a0, 1.0, kRoundTrip);
  EXPECT_NEAR(g.b0 / nanoservo::stage::kIdentifiedStage.b0, 1.0, kRoundTrip);
}

TEST(StagePhysics, DocumentedSplit) {
  // The numbers stated in the header comment, to their printed digits.
  EXPECT_NEAR(nanoservo::stage::kIdentifiedPhysics.electrical_pole_rad_s, 5033.79, 0.01);
  EXPECT_NEAR(nanoservo::stage::kIdentifiedPhysics.stiffness_n_per_m, 3.4722e6, 100.0);
  EXPECT_NEAR(nanoservo::stage::kIdentifiedPhysics.mass_kg, 0.4965, 0.0001);
  EXPECT_NEAR(nanoservo::stage::kIdentifiedPhysics.damping_n_s_per_m, 385.4, 0.1);
  EXPECT_NEAR(nanoservo::stage::kIdentifiedPhysics.force_per_volt_n_per_v, 50.60, 0.01);
  const double wn = std::sqrt(nanoservo::stage::kIdentifiedPhysics.natural_frequency_squared());
  EXPECT_NEAR(wn / (2.0 * M_PI), 420.87, 0.01);
}

TEST(StagePhysics, LoadLowersResonanceKeepsStaticGain) {
  const nanoservo::stage::StageCoefficients nominal =
      coefficients(nanoservo::stage::kIdentifiedPhysics);
  const nanoservo::stage::StageCoefficients loaded = nanoservo::stage::coefficients_with_load(0.2);
  EXPECT_NEAR(loaded.b0 / loaded.a0, nominal.b0 / nominal.a0, 1e-18);
  const double wn2_ratio =
      (loaded.a0 / nanoservo::stage::kIdentifiedPhysics.electrical_pole_rad_s) /
      (nominal.a0 / nanoservo::stage::kIdentifiedPhysics.electrical_pole_rad_s);
  // 200 g on ~0.5 kg is a resonance scale of about 0.84 (tools/design/README.md, "Loop shape and
  // robustness").
  EXPECT_NEAR(std::sqrt(wn2_ratio), 0.844, 0.001);
}

TEST(StagePhysics, VariationScalesModeAndDamping) {
  const nanoservo::stage::StagePhysics varied =
      nanoservo::stage::with_variation(nanoservo::stage::kIdentifiedPhysics, 0.9, 2.0);
  const double wn0 = std::sqrt(nanoservo::stage::kIdentifiedPhysics.natural_frequency_squared());
  const double wn = std::sqrt(varied.natural_frequency_squared());
  EXPECT_NEAR(wn / wn0, 0.9, 1e-12);
  const double zeta0 = nanoservo::stage::kIdentifiedPhysics.damping_n_s_per_m /
                       (2.0 * wn0 * nanoservo::stage::kIdentifiedPhysics.mass_kg);
  const double zeta = varied.damping_n_s_per_m / (2.0 * wn * varied.mass_kg);
  EXPECT_NEAR(zeta / zeta0, 2.0, 1e-12);
  EXPECT_NEAR(varied.static_gain_m_per_v(),
              nanoservo::stage::kIdentifiedPhysics.static_gain_m_per_v(), 1e-18);
  const nanoservo::stage::StageCoefficients g =
      nanoservo::stage::coefficients_with_variation(1.0, 1.0);
  EXPECT_NEAR(g.a1 / nanoservo::stage::kIdentifiedStage.a1, 1.0, kRoundTrip);
}

}  // namespace
}  // namespace nanoservo::sim
