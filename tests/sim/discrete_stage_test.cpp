// The one-sample form (FS-1) of the stage step (discrete_stage.hpp) against the converged
// sub-step path (RK4 of the same ODE), against the exact ZOH where the hysteresis is linear, and
// the exact Bouc-Wen solution (bouc_wen.hpp) against itself split into many small increments.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

#include "nanoservo/sim/noise.hpp"
#include "nanoservo/sim/plant_setup.hpp"

namespace nanoservo::sim {
namespace {

DiscreteStage stage(const std::string& preset, int sub_steps) {
  const BoucWenParameters bw = hysteresis_preset(preset);
  const PlantSetup setup = homed_identified_stage(bw, 5e-5, sub_steps);
  return DiscreteStage(setup.matrices, bw, setup.initial);
}

// Full-stroke 50 Hz drive with DAC-sized noise (0.3 mV RMS, what encoder noise through the
// controller puts on the command), from 1 s on with 0.3 V square steps at 100 Hz on top.
double drive(int n, Xoshiro256& rng, bool steps) {
  const double t = n * 5e-5;
  const double square = (steps && t > 1.0 && n % 200 >= 100) ? 0.3 : 0.0;
  return 3.05 * (1.0 - std::cos(2.0 * std::numbers::pi * 50.0 * t)) + 3e-4 * rng.gaussian() +
         square;
}

TEST(DiscreteStage, OneSampleFormMatchesTheConvergedSubStepPath) {
  for (const std::string preset : {"paper", "stress", "linear"}) {
    for (const bool steps : {false, true}) {
      DiscreteStage fast = stage(preset, 4);
      DiscreteStage reference = stage(preset, 16);
      Xoshiro256 rng(7);
      double worst_m = 0.0;
      double worst_h = 0.0;
      constexpr int kSamples = 40000;
      for (int n = 0; n < kSamples; ++n) {
        const double v = drive(n, rng, steps);
        fast.step(v);
        reference.sub_steps(v);
        worst_m = std::max(worst_m, std::abs(fast.position_m() - reference.position_m()));
        worst_h = std::max(worst_h, std::abs(fast.state().h - reference.state().h));
      }
      const double fast_fraction = 1.0 - static_cast<double>(fast.sub_step_samples()) / kSamples;
      std::printf("%s%s: max |dy| %.3g m, max |dh| %.3g V, one-sample form in %.2f %% of samples\n",
                  preset.c_str(), steps ? " + steps" : "", worst_m, worst_h, 100.0 * fast_fraction);
      // (FS-1) keeps the curvature of h to first order in k e; what it leaves out is of order
      // g (k e)^2 e per sample (discrete_stage.hpp). RK4 in 16 sub-steps is converged far below
      // that (sim.SubSteps.*). Measured: 2.5-8.6 pm; without the curvature term 0.5-1.6 nm, so
      // 20 pm (1/60 of an encoder count) fails if the term is lost or wrong.
      EXPECT_LT(worst_m, 2e-11) << preset;
      EXPECT_LT(worst_h, 1e-6) << preset;
      // The fast form must actually carry the tracking motion: only the zero crossings of h
      // (two per period, a few samples each under noise) and the 0.3 V steps leave it.
      if (preset != "linear") {
        EXPECT_GT(fast_fraction, steps ? 0.9 : 0.97) << preset;
      }
    }
  }
}

// With B = Gamma = 0 the Bouc-Wen model is linear, h = h_0 + A (v_p - v_p,0), so (31) is a
// linear stage whose electrical pole moves to p_e (1 + A): (FS-1) must then be that stage's
// exact ZOH, for any slope in [0, 1] (the Taylor series in g, no curvature term).
TEST(DiscreteStage, LinearHysteresisGivesTheExactZohOfTheMovedPole) {
  const nanoservo::stage::StagePhysics physics = nanoservo::stage::kIdentifiedPhysics;
  const DiscreteStageMatrices m = discretize(physics, 5e-5, 4);
  for (const double slope : {0.0, 0.1, 0.215, 0.5, 0.77, 1.0}) {
    BoucWenParameters p{};
    p.enabled = true;
    p.a = slope;
    StageState s0{};
    s0.x = {1.3, 2.0e-5, -3.0e-3};
    s0.h = 0.4;
    DiscreteStage fast(m, p, s0);
    constexpr double kDrive = 4.2;
    fast.step(kDrive);
    ASSERT_EQ(fast.sub_step_samples(), 0) << slope;
    // Exact: states {v_p, x, x', 1}; v_p' = p_e (v - h_0 + A v_p,0 - (1 + A) v_p).
    const nanoservo::stage::StageStateSpace ss = nanoservo::stage::state_space(physics);
    const double pe = physics.electrical_pole_rad_s;
    Eigen::Matrix4d a = Eigen::Matrix4d::Zero();
    a(0, 0) = -pe * (1.0 + slope);
    a(0, 3) = pe * (kDrive - s0.h + slope * s0.x[0]);
    a(1, 2) = 1.0;
    a(2, 0) = ss.a[2][0];
    a(2, 1) = ss.a[2][1];
    a(2, 2) = ss.a[2][2];
    // Exponentiated with the mechanics in units of order one (metres over the static gain,
    // velocities times T): in SI the position rows would keep only ~1e-10 relative accuracy.
    const double gain = physics.static_gain_m_per_v();
    const Eigen::Vector4d scale(1.0, gain, gain / 5e-5, 1.0);
    const Eigen::Matrix4d similar =
        scale.cwiseInverse().asDiagonal() * (a * 5e-5) * scale.asDiagonal();
    const Eigen::Vector4d x = scale.asDiagonal() * similar.exp() *
                              scale.cwiseInverse().asDiagonal() *
                              Eigen::Vector4d(s0.x[0], s0.x[1], s0.x[2], 1.0);
    // The series in g is cut after 8 terms: the first left out is 1.6e-12 of the increment
    // (discrete_stage.hpp), plus a few roundings.
    const double increment = x(0) - s0.x[0];
    const double cut = 1.6e-12 * std::abs(increment) + 1e-15;
    EXPECT_NEAR(fast.state().x[0], x(0), cut) << slope;
    EXPECT_NEAR(fast.state().x[1], x(1), 1e-19) << slope;  // 5e-15 of the 2e-5 m position
    EXPECT_NEAR(fast.state().x[2], x(2), 1e-15) << slope;
    EXPECT_NEAR(fast.state().h, s0.h + slope * increment, cut) << slope;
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

// The sub-step path evaluates h along a precomputed sweep (quadrant and zero crossing found
// once); it must be the Bouc-Wen solution itself: advance() from a fresh copy, to rounding.
TEST(DiscreteStage, SweepEqualsAFreshAdvance) {
  const BoucWenParameters p = hysteresis_preset("stress");
  const BoucWen bw(p);
  for (const double h0 : {-0.5, -0.01, 0.0, 0.01, 0.5}) {
    for (const double reach : {-3.0, -0.2, 0.2, 3.0}) {
      const BoucWen::Sweep sweep = bw.sweep(h0, reach);
      for (int i = 0; i <= 100; ++i) {
        const double dv = reach * i / 100.0;
        BoucWen fresh(p, h0);
        EXPECT_NEAR(bw.at(sweep, dv), fresh.advance(dv), 1e-14)
            << "h0 " << h0 << " reach " << reach << " dv " << dv;
      }
    }
  }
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
