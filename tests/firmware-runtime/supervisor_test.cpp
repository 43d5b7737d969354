// Supervisor state machine in isolation: configuration checks, transitions, the ramp bound as a
// property over many distances and ramp lengths, wrap-safe encoder steps.
#include "nanoservo/supervisor/supervisor.hpp"

#include <gtest/gtest.h>

#include <random>

namespace {

using namespace nanoservo::supervisor;

SensorObservation at(std::int32_t count) {
  return {count, count, true, 0};
}

TEST(Supervisor, RejectsBadConfigurations) {
  Supervisor s;
  SupervisorConfig c;
  c.fault_ramp_samples = 0;
  EXPECT_EQ(s.configure(c), ConfigStatus::kBadRamp);
  c = {};
  c.travel_min_counts = c.travel_max_counts;
  EXPECT_EQ(s.configure(c), ConfigStatus::kBadTravel);
  c = {};
  c.safe_dac_code = c.dac_max_code + 1;
  EXPECT_EQ(s.configure(c), ConfigStatus::kBadSafeCode);
  EXPECT_EQ(s.configure({}), ConfigStatus::kOk);
  ASSERT_TRUE(s.arm(true));
  EXPECT_EQ(s.configure({}), ConfigStatus::kNotIdle);
  EXPECT_FALSE(s.arm(true));  // already arming
}

TEST(Supervisor, TransitionsAndArmingLength) {
  Supervisor s;
  SupervisorConfig c;
  c.arming_samples = 3;
  ASSERT_EQ(s.configure(c), ConfigStatus::kOk);
  EXPECT_FALSE(s.arm(false));  // no coefficients
  EXPECT_FALSE(s.clear_fault());
  ASSERT_TRUE(s.arm(true));
  EXPECT_FALSE(s.begin_sample(at(10)).run_controller);
  EXPECT_FALSE(s.begin_sample(at(10)).run_controller);
  const TickPlan third = s.begin_sample(at(10));
  EXPECT_TRUE(third.entered_tracking);
  EXPECT_TRUE(third.run_controller);
  EXPECT_FALSE(s.begin_sample(at(10)).entered_tracking);
  EXPECT_EQ(s.state(), State::kTracking);
  s.disarm();
  EXPECT_EQ(s.state(), State::kIdle);
  EXPECT_EQ(s.latched_fault(), FaultCode::kNone);
}

// For any distance and ramp length the command reaches the safe code in at most
// fault_ramp_samples calls, moves monotonically and never overshoots.
TEST(Supervisor, RampBoundHoldsForAnyDistanceAndLength) {
  std::mt19937 rng(8);
  for (int trial = 0; trial < 3000; ++trial) {
    SupervisorConfig c;
    c.fault_ramp_samples = 1 + static_cast<std::uint32_t>(rng() % 400);
    c.safe_dac_code = static_cast<std::uint32_t>(rng() % (c.dac_max_code + 1));
    c.arming_samples = 1;
    Supervisor s;
    ASSERT_EQ(s.configure(c), ConfigStatus::kOk);
    ASSERT_TRUE(s.arm(true));
    ASSERT_TRUE(s.begin_sample(at(0)).run_controller);
    const std::uint32_t start = static_cast<std::uint32_t>(rng() % (c.dac_max_code + 1));
    ASSERT_EQ(s.dac_code(start), start);
    s.report_bad_blob();  // any fault
    ASSERT_EQ(s.state(), State::kFault);
    std::uint32_t previous = start;
    std::uint32_t samples = 0;
    std::uint32_t code = start;
    do {
      code = s.dac_code(12345);  // the controller's code is ignored in fault
      ++samples;
      const bool toward = start >= c.safe_dac_code ? code <= previous && code >= c.safe_dac_code
                                                   : code >= previous && code <= c.safe_dac_code;
      ASSERT_TRUE(toward) << trial;
      previous = code;
    } while (code != c.safe_dac_code && samples <= c.fault_ramp_samples);
    ASSERT_LE(samples, c.fault_ramp_samples) << "start " << start << " safe " << c.safe_dac_code;
  }
}

TEST(Supervisor, EncoderStepIsWrapSafe) {
  Supervisor s;
  SupervisorConfig c;
  c.arming_samples = 100;
  c.max_encoder_step_counts = 10;
  c.travel_min_counts = -2147483647 - 1;
  c.travel_max_counts = 2147483647;
  ASSERT_EQ(s.configure(c), ConfigStatus::kOk);
  ASSERT_TRUE(s.arm(true));
  std::int32_t count = 2147483640;
  for (int i = 0; i < 20; ++i) {  // crosses INT32_MAX → INT32_MIN in steps of 10
    EXPECT_FALSE(s.begin_sample({count, 0, true, 0}).run_controller) << "sample " << i;
    count = static_cast<std::int32_t>(static_cast<std::uint32_t>(count) + 10U);
  }
  EXPECT_EQ(s.state(), State::kArming);
  const TickPlan jump = s.begin_sample(
      {static_cast<std::int32_t>(static_cast<std::uint32_t>(count) + 1U), 0, true, 0});
  EXPECT_FALSE(jump.run_controller);
  EXPECT_EQ(s.latched_fault(), FaultCode::kEncoderJump);  // step 11 across the wrap
}

TEST(Supervisor, FirstSampleAfterBootSetsTheBaseline) {
  Supervisor s;
  ASSERT_EQ(s.configure({}), ConfigStatus::kOk);
  ASSERT_TRUE(s.arm(true));
  // A large count and a non-zero overrun count on the very first sample are not a jump or an
  // overrun: there is nothing to compare them with yet.
  EXPECT_FALSE(s.begin_sample({90000, 90000, true, 7}).run_controller);
  EXPECT_EQ(s.state(), State::kArming);
  EXPECT_FALSE(s.begin_sample({90000, 90000, true, 8}).run_controller);
  EXPECT_EQ(s.latched_fault(), FaultCode::kDeadlineOverrun);
}

}  // namespace
