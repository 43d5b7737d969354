// The sub-step path of the stage step (discrete_stage.hpp): RK4 of (31) with h exact along v_p.
// It takes the samples (FS-1) leaves (steps, saturation edges, zero crossings of h), so it must
// be converged at the default N = 4 sub-steps on a harsh drive, and its error must fall as 1/N^4.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "nanoservo/sim/plant_setup.hpp"

namespace nanoservo::sim {
namespace {

std::vector<double> trajectory(const std::string& preset, int sub_steps) {
  const BoucWenParameters bw = hysteresis_preset(preset);
  const PlantSetup setup = homed_identified_stage(bw, 5e-5, sub_steps);
  DiscreteStage stage(setup.matrices, bw, setup.initial);
  std::vector<double> y;
  // Every sample through the sub-step path: full-stroke 50 Hz, from 0.1 s on with 1 V square
  // steps at 100 Hz on top (a 1 V step moves v_p by 0.2 V in the first sample).
  for (int n = 0; n < 8000; ++n) {
    const double t = n * 5e-5;
    const double square = (t > 0.1 && n % 200 >= 100) ? 1.0 : 0.0;
    stage.sub_steps(3.05 * (1.0 - std::cos(2.0 * std::numbers::pi * 50.0 * t)) + square);
    y.push_back(stage.position_m());
  }
  return y;
}

double max_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

TEST(SubSteps, FourSubStepsAreConvergedFarBelowTheEncoderResolution) {
  for (const std::string preset : {"paper", "stress"}) {
    const std::vector<double> fine = trajectory(preset, 16);
    const double e1 = max_difference(trajectory(preset, 1), fine);
    const double e2 = max_difference(trajectory(preset, 2), fine);
    const double e4 = max_difference(trajectory(preset, 4), fine);
    std::printf("%s: |y(N) - y(16)| N = 1: %.3g m, N = 2: %.3g m, N = 4: %.3g m\n", preset.c_str(),
                e1, e2, e4);
    // RK4 at p_e (1 + g) T / N = 0.08 per sub-step: the local error is ~0.08^5 / 120 of the
    // increment; 1 pm is 1/1000 of an encoder count.
    EXPECT_LT(e4, 1e-12) << preset;
    // Fourth order: halving the sub-step divides the error by ~16.
    EXPECT_NEAR(e2 / e4, 16.0, 5.0) << preset;
  }
}

}  // namespace
}  // namespace nanoservo::sim
