// The one-sample form (DS-1) of the stage step (discrete_stage.hpp) against the sub-step
// recursion it unrolls, and the exact Bouc-Wen solution (bouc_wen.hpp) against itself split
// into many small increments. Both pairs must agree to rounding: (DS-1) is an identity of the
// recursion and (BW-1) has no step-size error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "nanoservo/sim/noise.hpp"
#include "nanoservo/sim/plant_setup.hpp"

namespace nanoservo::sim {
namespace {

struct Stages {
  DiscreteStage fast;
  DiscreteStage reference;
};

Stages stages(const std::string& preset) {
  const BoucWenParameters bw = hysteresis_preset(preset);
  const HysteresisCalibration cal = calibrate_hysteresis(bw, kIdentifiedPhysics);
  StageState initial{};
  initial.h = cal.h_at_zero_v;
  initial.x[1] = cal.zero_offset_m;
  const DiscreteStageMatrices m = discretize(calibrated_physics(kIdentifiedPhysics, cal), 5e-5, 4);
  return {DiscreteStage(m, bw, initial), DiscreteStage(m, bw, initial)};
}

// Full-stroke 50 Hz drive with DAC-sized noise (0.3 mV RMS, what encoder noise through the
// controller puts on the command), from 1 s on with 0.3 V square steps at 100 Hz on top.
double drive(int n, Xoshiro256& rng, bool steps) {
  const double t = n * 5e-5;
  const double square = (steps && t > 1.0 && n % 200 >= 100) ? 0.3 : 0.0;
  return 3.41 * (1.0 - std::cos(2.0 * std::numbers::pi * 50.0 * t)) + 3e-4 * rng.gaussian() +
         square;
}

TEST(DiscreteStage, OneSampleFormEqualsTheSubStepRecursion) {
  for (const std::string preset : {"paper", "stress", "linear"}) {
    for (const bool steps : {false, true}) {
      Stages s = stages(preset);
      Xoshiro256 rng(7);
      double worst_m = 0.0;
      double worst_h = 0.0;
      constexpr int kSamples = 40000;
      for (int n = 0; n < kSamples; ++n) {
        const double v = drive(n, rng, steps);
        s.fast.step(v);
        s.reference.sub_steps(v);
        worst_m = std::max(worst_m, std::abs(s.fast.position_m() - s.reference.position_m()));
        worst_h = std::max(worst_h, std::abs(s.fast.state().h - s.reference.state().h));
      }
      const double fast_fraction = 1.0 - static_cast<double>(s.fast.sub_step_samples()) / kSamples;
      std::printf("%s%s: max |dy| %.3g m, max |dh| %.3g V, one-sample form in %.2f %% of samples\n",
                  preset.c_str(), steps ? " + steps" : "", worst_m, worst_h, 100.0 * fast_fraction);
      // Rounding only. Positions are ~1e-4 m (ulp 1.4e-20 m) and the stable stage forgets a
      // rounding difference. h (ulp 2.2e-16 V) is marginal, like an integrator: a difference
      // persists, so over 40 000 samples they random-walk to ~sqrt(n) ulp = 4e-14 V.
      EXPECT_LT(worst_m, 1e-16) << preset;
      EXPECT_LT(worst_h, 1e-13) << preset;
      // The fast form must actually carry the tracking motion: only the zero crossings of h
      // (two per period, a few samples each under noise) and the 0.3 V steps leave it.
      EXPECT_GT(fast_fraction, steps ? 0.9 : 0.97) << preset;
    }
  }
}

TEST(DiscreteStage, ExactHysteresisIsSplitInvariantAcrossAZeroCrossing) {
  const BoucWenParameters p = hysteresis_preset("stress");
  // From h < 0 up through h = 0 and back down through it, in one increment each way and in
  // 10 000 pieces: (BW-1) with the crossing split must give the same h up to rounding.
  BoucWen one(p, -0.5), many(p, -0.5);
  one.advance(4.0);
  for (int i = 0; i < 10000; ++i) many.advance(4.0e-4);
  EXPECT_GT(one.h(), 0.0);
  EXPECT_NEAR(one.h(), many.h(), 1e-13);
  one.advance(-6.0);
  for (int i = 0; i < 10000; ++i) many.advance(-6.0e-4);
  EXPECT_LT(one.h(), 0.0);
  EXPECT_NEAR(one.h(), many.h(), 1e-13);
}

TEST(DiscreteStage, ExactHysteresisSolvesTheOdeInEachQuadrant) {
  // dh/dv = A - k h with k = B d + Gamma s: compare with e^x from the library, quadrant by
  // quadrant (paper preset, B = Gamma: two quadrants are linear, two exponential).
  const BoucWenParameters p = hysteresis_preset("paper");
  for (const double h0 : {0.3, -0.3}) {
    for (const double dv : {0.5, -0.5}) {
      BoucWen bw(p, h0);
      const double d = dv < 0.0 ? -1.0 : 1.0;
      const double s = h0 < 0.0 ? -1.0 : 1.0;
      const double k = p.b * d + p.gamma * s;
      // Stay within the quadrant: no crossing for these cases.
      const double expected =
          k == 0.0 ? h0 + p.a * dv : p.a / k + (h0 - p.a / k) * std::exp(-k * dv);
      if (expected * s <= 0.0) continue;
      EXPECT_NEAR(bw.advance(dv), expected, 1e-15) << "h0 " << h0 << " dv " << dv;
    }
  }
}

}  // namespace
}  // namespace nanoservo::sim
