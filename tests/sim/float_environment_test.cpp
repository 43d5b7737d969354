// The float environment SimBoard gives the firmware loop (hal/float_environment.hpp): the scope
// sets and restores the flush mode, flushing acts on results and operands, a θ-like decaying
// section ends at exactly 0 under the board and in a subnormal limit cycle without it, and the
// closed loop's θ outputs are never subnormal after clip events.
#include <gtest/gtest.h>

#include <bit>
#include <cfenv>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "controller_source.hpp"
#include "nanoservo/app/servo_app.hpp"
#include "nanoservo/hal/float_environment.hpp"
#include "nanoservo/numeric/section_f32.hpp"
#include "nanoservo/sim/plant_setup.hpp"
#include "nanoservo/sim/sim_board.hpp"
#include "scenario.hpp"

namespace nanoservo {
namespace {

using hal::ScopedFloatEnvironment;
using hal::Underflow;

constexpr float kMinNormal = 0x1p-126F;  // FLT_MIN

bool subnormal(float v) {
  return std::fpclassify(v) == FP_SUBNORMAL;
}

// Operands come through volatile so the compiler cannot fold the operations at compile time
// (constant folding knows nothing of the run-time flush mode).
float half_of_min_normal() {
  volatile float x = kMinNormal;
  return x * 0.5F;  // exact result 2^-127: subnormal, or 0 when results are flushed
}
float scaled_subnormal() {
  volatile float x = 0x1p-140F;  // a subnormal operand
  return x * 0x1p30F;            // exact result 2^-110: normal, or 0 when operands are flushed
}

class FloatEnvironment : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!hal::kCanFlushToZero) GTEST_SKIP() << "no flush-to-zero control on this host";
    // The process starts with IEEE gradual underflow (C and C++ runtime default).
    ASSERT_EQ(hal::current_underflow(), Underflow::kGradual);
  }
};

TEST_F(FloatEnvironment, ScopeSetsAndRestoresTheMode) {
  {
    const ScopedFloatEnvironment flush(Underflow::kFlushToZero);
    EXPECT_EQ(hal::current_underflow(), Underflow::kFlushToZero);
    {
      const ScopedFloatEnvironment gradual(Underflow::kGradual);
      EXPECT_EQ(hal::current_underflow(), Underflow::kGradual);
    }
    EXPECT_EQ(hal::current_underflow(), Underflow::kFlushToZero);
  }
  EXPECT_EQ(hal::current_underflow(), Underflow::kGradual);
}

TEST_F(FloatEnvironment, FlushesResultsAndOperandsOnlyInsideTheScope) {
  EXPECT_EQ(half_of_min_normal(), 0x1p-127F);
  EXPECT_EQ(scaled_subnormal(), 0x1p-110F);
  {
    const ScopedFloatEnvironment flush(Underflow::kFlushToZero);
    EXPECT_EQ(half_of_min_normal(), 0.0F);
    EXPECT_EQ(scaled_subnormal(), 0.0F);
  }
  EXPECT_EQ(half_of_min_normal(), 0x1p-127F);
  EXPECT_EQ(scaled_subnormal(), 0x1p-110F);
}

TEST_F(FloatEnvironment, RestoringKeepsTheExceptionFlagsRaisedInside) {
  std::feclearexcept(FE_ALL_EXCEPT);
  {
    const ScopedFloatEnvironment flush(Underflow::kFlushToZero);
    EXPECT_EQ(half_of_min_normal(), 0.0F);  // a flushed result raises underflow
  }
  EXPECT_NE(std::fetestexcept(FE_UNDERFLOW), 0);
}

TEST_F(FloatEnvironment, SimBoardHoldsTheTargetModeForItsLifetime) {
  {
    const auto board = std::make_unique<sim::SimBoard>(sim::PlantSetup{}, false);
    EXPECT_EQ(hal::current_underflow(), Underflow::kFlushToZero);
    {
      // The processor-in-the-loop host's board for a soft-float core.
      const sim::SimBoard soft_float(sim::PlantSetup{}, false, Underflow::kGradual);
      EXPECT_EQ(hal::current_underflow(), Underflow::kGradual);
    }
    EXPECT_EQ(hal::current_underflow(), Underflow::kFlushToZero);
  }
  EXPECT_EQ(hal::current_underflow(), Underflow::kGradual);
}

// A first-order θ-like section: the kBiquad kernel with b = {0, 1, 0}, a = {-a, 0} is
// y[n] = s1[n], s1[n+1] = x[n] + a y[n]; after the impulse x[0] = 1 it is y[n] = a^(n-1). With
// a = 0.75 the state a^k passes below FLT_MIN = 2^-126 at k* = ceil(126 ln 2 / ln(1/a)) = 304
// (126 ln 2 / ln(4/3) = 303.6; the accumulated rounding, <= 304 ulps relative, moves that by
// 1e-4 samples). Flushed, that product (0.89 FLT_MIN, not within one rounding of FLT_MIN, so
// x86 and ARM tininess agree) is 0, so the output is 0 from n = k* + 1 = 305 on. Gradual, the state
// enters the subnormals where round-to-nearest maps k ulps to round(0.75 k): 4 -> 3 -> 2 -> 2 (1.5
// ties to even), so it sits at 2 ulps = 2^-148 for good.
struct DecayRun {
  int first_zero = -1;  // sample index of the first y == 0, -1 if none
  float final_output = 0.0F;
  bool zero_after_first_zero = true;
};

DecayRun run_decay(int samples) {
  volatile float pole = 0.75F;
  numeric::PreparedSectionF32 s{};
  s.p1 = 1.0F;
  s.q1 = -pole;
  DecayRun run;
  for (int n = 0; n < samples; ++n) {
    const float y = numeric::step_section(s, n == 0 ? 1.0F : 0.0F);
    if (y == 0.0F && n > 0 && run.first_zero < 0) run.first_zero = n;
    if (run.first_zero >= 0 && y != 0.0F) run.zero_after_first_zero = false;
    run.final_output = y;
  }
  return run;
}

TEST_F(FloatEnvironment, DecayingSectionEndsAtZeroUnderTheBoard) {
  constexpr int kFirstZero = 305;  // k* + 1, comment above
  constexpr int kSamples = 10 * kFirstZero;
  {
    const sim::SimBoard board(sim::PlantSetup{}, false);
    const DecayRun flushed = run_decay(kSamples);
    EXPECT_EQ(flushed.first_zero, kFirstZero);
    EXPECT_TRUE(flushed.zero_after_first_zero);
  }
  const DecayRun gradual = run_decay(kSamples);
  EXPECT_EQ(gradual.first_zero, -1);
  EXPECT_EQ(gradual.final_output, 0x1p-148F);
}

// The closed loop of table1-50hz (paper stage with hysteresis, paper_50hz design, σ = [0, 10] V)
// started without the reference ramp: r(0) = 100 µm with the stage at rest, so the command
// clips at σ2 during the start transient (the clip event) and never again. Afterwards ũ = 0, so
// the θ outputs u_d = θ1 ũ, y_d = θ2 ũ (robust) and y_d = G_m ũ (W-P) are zero-input responses
// of the θ states. Under the board's flush-to-zero no sample has a subnormal θ output; the same
// loop on a kGradual board has subnormal outputs from about 330 samples after the clip on, and
// never reaches 0 (the limit cycle of the decay test above).
// What flushing does not give (measured, 2026-12-16): exact zeros for the robust θ filters.
// Their lightly damped sections and the δ2 section of θ1 settle into a zero-input limit cycle of
// normal floats around 2^-119 .. 2^-116 (1e-36 .. 1e-35 V), because increments below FLT_MIN
// flush to 0 instead of continuing the decay. Physically nothing, and normal operands cost no
// assist. G_m of W-P decays to exactly 0.
struct ThetaDecay {
  long clipped_samples = 0;
  long last_clip = -1;
  long subnormal_outputs = 0;  // u_d and y_d, counted separately, over the run
  long zero_from = -1;         // first sample from which u_d = y_d = 0 to the end, -1 if none
};

ThetaDecay run_clip_then_decay(AntiwindupMode mode, hal::Underflow underflow) {
  using App = app::ServoApp<sim::SimBoard, F32>;
  const sim::Scenario scenario = sim::load_scenario("table1-50hz");
  const sim::BoucWenParameters hysteresis = sim::hysteresis_preset(scenario.stage.preset);
  sim::PlantSetup setup = sim::homed_identified_stage(hysteresis, 1.0 / scenario.sample_rate_hz,
                                                      scenario.stage.sub_steps);

  const sim::ControllerSet controllers = sim::builtin_controller(scenario.controller);
  std::vector<std::byte> blob(blob::kMaxBlobBytes);
  const blob::BlobContents contents{&controllers.coefficients.f32, &controllers.coefficients.q31};
  blob.resize(blob::serialize_coefficient_blob(contents, blob).size);

  auto board = std::make_unique<sim::SimBoard>(setup, false, underflow);
  auto servo = std::make_unique<App>(*board);
  app::ServoConfig config;
  config.mode = mode;
  config.reference.amplitude_um = static_cast<float>(scenario.reference.amplitude_um);
  config.reference.offset_um = static_cast<float>(scenario.reference.offset_um);
  config.reference.frequency_hz = static_cast<float>(scenario.reference.frequency_hz);
  config.reference.phase_rad = static_cast<float>(scenario.reference.phase_rad);
  EXPECT_EQ(servo->load_coefficients(blob), app::AppStatus::kOk);
  EXPECT_EQ(servo->configure(config), app::AppStatus::kOk);
  EXPECT_TRUE(servo->arm());

  ThetaDecay run;
  const long samples = std::lround(0.5 * scenario.sample_rate_hz);
  for (long n = 0; n < samples; ++n) {
    board->begin_tick();
    servo->on_tick();
    board->end_tick();
    const LoopSignals<float> s = servo->controller().signals();
    if (s.u_tilde != 0.0F) {
      ++run.clipped_samples;
      run.last_clip = n;
    }
    run.subnormal_outputs += subnormal(s.u_d) + subnormal(s.y_d);
    const bool zero = s.u_d == 0.0F && s.y_d == 0.0F;
    if (!zero) run.zero_from = -1;
    if (zero && run.zero_from < 0) run.zero_from = n;
  }
  return run;
}

class ClosedLoopFloatEnvironment : public FloatEnvironment,
                                   public ::testing::WithParamInterface<AntiwindupMode> {};

TEST_P(ClosedLoopFloatEnvironment, ThetaOutputsAreNeverSubnormalAfterAClipEvent) {
  const ThetaDecay flushed = run_clip_then_decay(GetParam(), Underflow::kFlushToZero);
  ASSERT_GT(flushed.clipped_samples, 0) << "no clip event: the test checks nothing";
  EXPECT_EQ(flushed.subnormal_outputs, 0);

  const ThetaDecay gradual = run_clip_then_decay(GetParam(), Underflow::kGradual);
  // Up to the end of the clip event the states are far from FLT_MIN: the runs agree there.
  EXPECT_EQ(gradual.clipped_samples, flushed.clipped_samples);
  EXPECT_EQ(gradual.last_clip, flushed.last_clip);
  EXPECT_GT(gradual.subnormal_outputs, 0);
  EXPECT_EQ(gradual.zero_from, -1);
}

TEST_F(FloatEnvironment, WestonPostlethwaiteFilterDecaysToExactlyZero) {
  const ThetaDecay flushed =
      run_clip_then_decay(AntiwindupMode::kWestonPostlethwaite, Underflow::kFlushToZero);
  ASSERT_GT(flushed.clipped_samples, 0);
  EXPECT_GT(flushed.zero_from, flushed.last_clip);
}

INSTANTIATE_TEST_SUITE_P(ThetaModes, ClosedLoopFloatEnvironment,
                         ::testing::Values(AntiwindupMode::kWestonPostlethwaite,
                                           AntiwindupMode::kRobust),
                         [](const ::testing::TestParamInfo<AntiwindupMode>& mode) {
                           return mode.param == AntiwindupMode::kRobust ? "Robust"
                                                                        : "WestonPostlethwaite";
                         });

}  // namespace
}  // namespace nanoservo
