// What a small-signal identification of the hysteretic stage measures (tools/design/README.md,
// "Plant identification", hysteresis): about a bias point the Bouc-Wen element acts as
// h ≈ g (v_p − v_p0) with the local slope g = A − k h in (0, A], ahead of the electrical pole
// ("Bouc-Wen placement"), so dv_p/dt = p_e (u − (1 + g) v_p): the pole moves to p_e (1 + g),
// a0 grows by (1 + g), a2 by p_e g, a1 by p_e g c/m = p_e g (a2 − p_e), b0 stays. At 0.5 V
// about 3.5 V on the paper preset the fit finds exactly that shift of the calibrated linear part,
// with one g for a0 and a2.
#include <gtest/gtest.h>

#include <cstdio>

#include "nanoservo/identify/fit/plant_fit.hpp"
#include "synthetic_frf.hpp"

namespace nanoservo::identify {
namespace {

TEST(HysteresisBias, SmallSignalFitSeesTheElectricalPoleRaisedByTheLocalSlope) {
  testing::SyntheticExcitation e;
  e.preset = "paper";
  e.bias_v = 3.5;
  e.amplitude_v = 0.5;
  const PlantFit fit = fit_plant(testing::synthetic_frf({}, e), FitOptions{});
  const stage::StageCoefficients t = sim::simulated_stage_coefficients("paper", {});
  const double pe = stage::physics_from_coefficients(t).electrical_pole_rad_s;
  const double g = fit.fitted.a[0] / t.a0 - 1.0;  // a0 (1 + g)
  const double a2_predicted = t.a2 + pe * g;
  std::printf(
      "paper preset, 0.5 V: a2 %+.3f, a1 %+.3f, a0 %+.3f, b0 %+.3f (relative to the "
      "linear part); slope g %.3f; a2 from g %.1f, fitted %.1f; residual variance %.3g\n",
      fit.fitted.a[2] / t.a2 - 1.0, fit.fitted.a[1] / t.a1 - 1.0, g, fit.fitted.b[0] / t.b0 - 1.0,
      g, a2_predicted, fit.fitted.a[2], fit.residual_variance);
  EXPECT_GT(g, 0.05);
  EXPECT_LE(g, sim::hysteresis_preset("paper").a);
  EXPECT_NEAR(fit.fitted.a[2], a2_predicted, 0.01 * t.a2);
  EXPECT_NEAR(fit.fitted.a[1], t.a1 + pe * g * (t.a2 - pe), 0.01 * t.a1);
  EXPECT_NEAR(fit.fitted.b[0], t.b0, 0.05 * t.b0);
  // The hysteresis is not a linear plant: the residual is far above the lock-in's noise.
  EXPECT_GT(fit.residual_variance, 1e4);
}

}  // namespace
}  // namespace nanoservo::identify
