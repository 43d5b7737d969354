// ServoApp's identify mode with its main-loop half (identify_run.hpp) on a fake board whose
// "plant" is an exact static gain behind the DAC latch: counts = code / 8, one sample late. The
// measured G is that gain times e^{-jωT} within the encoder's rounding, at both amplitudes; a
// fault mid-run ends the excitation through the supervisor's ramp, at the point it reached.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <memory>
#include <numbers>

#include "fake_board.hpp"
#include "nanoservo/app/servo_app.hpp"
#include "nanoservo/identify/identify_run.hpp"

namespace {

using namespace nanoservo;
using App = app::ServoApp<test::FakeBoard, F32>;

constexpr double kFs = 20000.0;
constexpr double kUmPerCount = 0.0012;
constexpr std::uint32_t kMaxCode = (1U << 20) - 1U;
// µm per volt of counts = code / 8.
constexpr double kGain = kMaxCode / 10.0 / 8.0 * kUmPerCount;

identify::Plan two_point_plan() {
  identify::Plan p;
  p.header = {0, 2.5F, 0.5F, 0.25F, 16.0F, 16.0F, 0.01F, 2, 0.02F, 4, 0.01F, 2};
  p.frequency_hz[0] = 100.0F;
  p.frequency_hz[1] = 450.0F;
  p.received = 2;
  return p;
}

struct Bench {
  test::FakeBoard board;
  std::unique_ptr<App> app = std::make_unique<App>(board);
  identify::IdentifyRun<App> run;
  std::uint32_t ticks = 0;

  Bench() {
    app::ServoConfig c;
    c.um_per_count = static_cast<float>(kUmPerCount);
    c.supervisor.arming_samples = 20;
    c.supervisor.fault_ramp_samples = 200;
    c.telemetry.enabled = false;
    EXPECT_EQ(c.supervisor.safe_dac_code, 0U);
    EXPECT_EQ(app->configure(c), app::AppStatus::kOk);
  }
  void start(const identify::Plan& plan) {
    ASSERT_TRUE(app->arm_identification(false));
    run.start(plan, identify::run_scales(plan.header, {kFs, 10.0, kMaxCode, kUmPerCount, 0, 32.0}));
  }
  // One control tick, then `passes` main-loop passes (a main loop may run several times
  // between two ticks, as the virtual board's does).
  void tick(int passes = 1) {
    board.encoder_.sample.count = static_cast<std::int32_t>(board.dac_.pending / 8U);
    app->on_tick();
    for (int i = 0; i < passes; ++i) run.service(*app);
    ++ticks;
  }
};

class IdentifyMode : public ::testing::TestWithParam<int> {};

TEST_P(IdentifyMode, OpenLoopMeasuresAStaticGainBehindTheLatch) {
  Bench b;
  const identify::Plan plan = two_point_plan();
  b.start(plan);
  while (b.run.active() && b.ticks < 200000) b.tick(GetParam());
  ASSERT_EQ(b.run.state(), identify::RunState::kDone);
  ASSERT_EQ(b.run.results(), 4U);
  EXPECT_EQ(b.app->supervisor().state(), supervisor::State::kIdle);
  // The board time the plan announces is the time it took (plus arming and a tick a segment
  // for the main loop's handover).
  const std::uint64_t planned = identify::plan_samples(plan, kFs);
  EXPECT_GE(b.ticks, planned);
  EXPECT_LE(b.ticks, planned + 20 + 8);
  for (std::uint32_t i = 0; i < b.run.results(); ++i) {
    const identify::PointResult& r = b.run.result(i);
    const std::complex<double> g =
        std::complex<double>(r.y_re, r.y_im) / std::complex<double>(r.u_re, r.u_im);
    const double omega_t = 2.0 * std::numbers::pi * static_cast<double>(r.frequency_hz) / kFs;
    const std::complex<double> exact = kGain * std::polar(1.0, -omega_t);
    // The encoder's rounding: up to 1 count a sample, at most 2 counts on a bin, against the
    // response amplitude in counts.
    const double amplitude_counts = static_cast<double>(r.amplitude_v) * kMaxCode / 10.0 / 8.0;
    EXPECT_LE(std::abs(g / exact - 1.0), 2.0 / amplitude_counts) << "result " << i;
    EXPECT_NEAR(std::abs(std::complex<double>(r.u_re, r.u_im)), static_cast<double>(r.amplitude_v),
                1e-5);
    EXPECT_EQ(r.point, i / 2);
    EXPECT_EQ(r.amplitude, i % 2);
    EXPECT_EQ(r.periods % 4U, 0U);
    EXPECT_LT(r.distortion, 2e-3F);
  }
  // The drive returned to the safe code by the identify ramp, never beyond the DAC range.
  EXPECT_EQ(b.board.dac_.writes.back(), 0U);
  std::uint32_t most = 0;
  for (const std::uint32_t code : b.board.dac_.writes) most = code > most ? code : most;
  EXPECT_LE(most, static_cast<std::uint32_t>((2.5 + 0.5) / 10.0 * kMaxCode) + 1U);
}

// One main-loop pass per tick, and three (the handover of each segment takes a tick).
INSTANTIATE_TEST_SUITE_P(MainLoopPasses, IdentifyMode, ::testing::Values(1, 3));

TEST(IdentifyModeFault, AFaultMidRunStopsTheExcitationThroughTheSupervisorsRamp) {
  Bench b;
  b.start(two_point_plan());
  while (b.run.results() < 2 && b.ticks < 200000) b.tick();
  ASSERT_EQ(b.run.results(), 2U);
  for (int i = 0; i < 500; ++i) b.tick();
  std::printf("ticks %u state %d results %u\n", b.ticks, int(b.run.state()),
              b.run.results());  // into the second point
  b.board.encoder_.sample.signal_ok = false;
  b.tick();
  EXPECT_EQ(b.run.state(), identify::RunState::kAborted);
  EXPECT_EQ(b.run.cause(), identify::AbortCause::kSupervisor);
  EXPECT_EQ(b.run.point_reached(), 1U);
  EXPECT_EQ(b.app->supervisor().state(), supervisor::State::kFault);
  EXPECT_FALSE(b.app->identifying());
  const std::size_t fault_at = b.board.dac_.writes.size() - 1;
  for (int i = 0; i < 200; ++i) b.tick();
  // Monotone to the safe code within fault_ramp_samples.
  const auto& w = b.board.dac_.writes;
  EXPECT_EQ(w.back(), 0U);
  for (std::size_t k = fault_at + 1; k < w.size(); ++k) EXPECT_LE(w[k], w[k - 1]);
}

}  // namespace
