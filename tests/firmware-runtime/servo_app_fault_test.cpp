// Fault injection through the whole per-tick path (ServoApp on a fake board), for every fault
// code: the fault latches with its reason, the DAC command ramps to the safe code within the
// configured bound, the coefficients and counters are not corrupted, and after clearing the
// fault the servo re-arms and tracks again.
#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <vector>

#include "blob_test_support.hpp"
#include "fake_board.hpp"
#include "nanoservo/app/servo_app.hpp"
#include "nanoservo/telemetry/frame_decoder.hpp"
#include "scripted_controller.hpp"
#include "test_controllers.hpp"

namespace {

using namespace nanoservo;
using supervisor::FaultCode;
using supervisor::State;

constexpr std::uint32_t kRampSamples = 50;
constexpr std::uint32_t kArmingSamples = 10;
constexpr std::int32_t kStartCount = 41667;  // 50 µm at 1.2 nm
constexpr std::uint32_t kCodeAt4V = 419430;  // 4/10 · (2^20 − 1), exact

template <class Format>
struct Harness {
  using App = app::ServoApp<test::FakeBoard, Format, test::ScriptedController<Format>>;
  using Sample = typename Format::Sample;

  test::FakeBoard board;
  std::unique_ptr<App> app = std::make_unique<App>(board);
  ControllerF32 f32 = test::sample_controller_f32();
  ControllerQ31 q31 = test::sample_controller_q31();
  std::vector<std::byte> blob;

  static Sample volts(float v) {
    if constexpr (std::is_same_v<Format, Q31>) {
      return static_cast<std::int32_t>(v / 16.0F *
                                       2147483648.0F);  // sample_controller_q31: 16 V fs
    } else {
      return v;
    }
  }

  Harness() {
    q31.scaling = {128.0F, 8.0F, 16.0F};
    q31.sigma1_v = 0.0F;
    blob = test::serialize({&f32, &q31});
    app::ServoConfig config;
    config.supervisor.arming_samples = kArmingSamples;
    config.supervisor.fault_ramp_samples = kRampSamples;
    config.supervisor.max_encoder_step_counts = 500;
    config.supervisor.travel_min_counts = -1000;
    config.supervisor.travel_max_counts = 100000;
    config.supervisor.saturation_threshold = 5;
    config.reference.amplitude_um = 10.0F;
    config.reference.offset_um = 50.0F;
    config.reference.frequency_hz = 50.0F;
    config.reference.ramp_samples = 100;
    config.telemetry = {telemetry::kAllChannelsMask, 1, true};
    EXPECT_EQ(app->load_coefficients(blob), app::AppStatus::kOk);
    EXPECT_EQ(app->configure(config), app::AppStatus::kOk);
    board.encoder_.sample = {kStartCount, true, false};
  }

  void ticks(std::uint32_t n) {
    for (std::uint32_t i = 0; i < n; ++i) {
      app->on_tick();
      static_cast<void>(app->service_telemetry(4));  // the consumer keeps up
    }
  }

  void arm_and_track() {
    ASSERT_TRUE(app->arm());
    ticks(kArmingSamples - 1);
    EXPECT_EQ(app->supervisor().state(), State::kArming);
    ticks(1);
    ASSERT_EQ(app->supervisor().state(), State::kTracking);
    app->controller().output = volts(4.0F);
    ticks(100);
    ASSERT_EQ(board.dac_.writes.back(), kCodeAt4V);
  }

  // Ticks until the DAC reaches the safe code; returns the number of fault-state samples it
  // took (the fault sample included) and checks the ramp is monotone with a bounded step.
  std::uint32_t samples_to_safe(std::uint32_t from_code) {
    const std::uint32_t step = (from_code + kRampSamples - 1) / kRampSamples;
    std::uint32_t previous = from_code;
    std::uint32_t n = 0;
    while (board.dac_.writes.back() != 0U && n < 10 * kRampSamples) {
      const std::uint32_t code = board.dac_.writes.back();
      EXPECT_LE(code, previous);
      EXPECT_LE(previous - code, step);
      previous = code;
      ticks(1);
      ++n;
    }
    return n + 1;  // the write of the fault sample itself was the first ramp step
  }
};

template <class Format>
class ServoAppFaults : public ::testing::Test {};
using Formats = ::testing::Types<F32, Q31>;
TYPED_TEST_SUITE(ServoAppFaults, Formats);

// The common check for one injected fault. `inject` puts the fault in before the next tick;
// `remove` takes the cause away again (a fault is latched: it stays until cleared).
template <class Format, class Inject, class Remove>
void check_fault(Harness<Format>& h, FaultCode expected, Inject inject, Remove remove) {
  h.arm_and_track();
  const std::uint32_t configure_calls = h.app->controller().configure_calls;
  const std::uint32_t generation = h.app->coefficient_generation();
  const std::uint32_t resets = h.app->controller().reset_calls;
  const std::uint32_t index = h.app->sample_index();
  const std::size_t writes_before = h.board.dac_.writes.size();

  inject(h);
  h.ticks(1);
  ASSERT_EQ(h.app->supervisor().state(), State::kFault) << supervisor::to_string(expected);
  EXPECT_EQ(h.app->supervisor().latched_fault(), expected);
  EXPECT_EQ(h.app->supervisor().fault_mask(), supervisor::fault_bit(expected));
  EXPECT_TRUE(h.board.fault_.level);
  // The sample that detected the fault already wrote the first ramp step, not a controller
  // code: the controller's output of that sample never reaches the DAC.
  EXPECT_EQ(h.board.dac_.writes.size(), writes_before + 1);
  EXPECT_EQ(h.board.dac_.writes.back(), kCodeAt4V - (kCodeAt4V + kRampSamples - 1) / kRampSamples);

  // Clearing is refused while the ramp runs.
  EXPECT_FALSE(h.app->clear_fault());
  const std::uint32_t samples = h.samples_to_safe(kCodeAt4V);
  EXPECT_LE(samples, kRampSamples);
  EXPECT_GE(samples, kRampSamples - 1);  // a linear ramp uses (nearly) the whole bound
  EXPECT_EQ(h.board.dac_.latched, h.board.dac_.writes[h.board.dac_.writes.size() - 2]);
  h.ticks(5);
  EXPECT_EQ(h.board.dac_.writes.back(), 0U);              // stays safe
  EXPECT_EQ(h.app->supervisor().state(), State::kFault);  // latched, even if the cause is gone

  // No state corrupted: same coefficients, no reconfiguration, counters consistent.
  EXPECT_EQ(h.app->controller().configure_calls, configure_calls);
  EXPECT_EQ(h.app->coefficient_generation(), generation);
  const float sigma2 = std::is_same_v<Format, Q31> ? h.q31.sigma2_v : h.f32.sigma2_v;
  EXPECT_EQ(h.app->active_coefficients().sigma2_v, sigma2);
  EXPECT_EQ(h.app->sample_index(), index + 1 + (samples - 1) + 5);
  EXPECT_EQ(h.board.tick_.begun, h.board.tick_.ended);
  EXPECT_EQ(h.app->telemetry().overflow_count(), 0U);

  // Clear and restart.
  remove(h);
  EXPECT_TRUE(h.app->clear_fault());
  EXPECT_EQ(h.app->supervisor().state(), State::kIdle);
  EXPECT_EQ(h.app->supervisor().latched_fault(), FaultCode::kNone);
  h.ticks(1);
  EXPECT_FALSE(h.board.fault_.level);
  h.arm_and_track();
  EXPECT_EQ(h.app->controller().reset_calls, resets + 1);  // fresh controller state
  EXPECT_EQ(h.app->supervisor().state(), State::kTracking);
  EXPECT_EQ(h.board.dac_.writes.back(), kCodeAt4V);
  EXPECT_EQ(h.app->reference().state(), reference::EnvelopeState::kRunning);
}

TYPED_TEST(ServoAppFaults, EncoderSignalLost) {
  Harness<TypeParam> h;
  check_fault(
      h, FaultCode::kEncoderSignalLost, [](auto& x) { x.board.encoder_.sample.signal_ok = false; },
      [](auto& x) { x.board.encoder_.sample.signal_ok = true; });
}

TYPED_TEST(ServoAppFaults, EncoderJump) {
  Harness<TypeParam> h;
  check_fault(
      h, FaultCode::kEncoderJump, [](auto& x) { x.board.encoder_.sample.count += 501; },
      [](auto&) {});
}

TYPED_TEST(ServoAppFaults, EncoderStepAtTheLimitIsNoFault) {
  Harness<TypeParam> h;
  h.arm_and_track();
  for (int i = 0; i < 20; ++i) {
    h.board.encoder_.sample.count += i % 2 == 0 ? 500 : -500;
    h.ticks(1);
  }
  EXPECT_EQ(h.app->supervisor().state(), State::kTracking);
}

TYPED_TEST(ServoAppFaults, TravelLimit) {
  Harness<TypeParam> h;
  h.board.encoder_.sample.count = 99600;  // 400 counts below the upper limit
  check_fault(
      h, FaultCode::kTravelLimit, [](auto& x) { x.board.encoder_.sample.count += 401; },
      [](auto& x) { x.board.encoder_.sample.count = kStartCount; });
}

TYPED_TEST(ServoAppFaults, TravelLimitsAreInclusive) {
  Harness<TypeParam> h;
  h.board.encoder_.sample.count = 99600;
  h.arm_and_track();
  h.board.encoder_.sample.count = 100000;  // exactly at the upper limit
  h.ticks(1);
  EXPECT_EQ(h.app->supervisor().state(), State::kTracking);
  while (h.board.encoder_.sample.count > -1000) {  // creep to the lower limit, 250 per sample
    h.board.encoder_.sample.count = std::max(h.board.encoder_.sample.count - 250, -1000);
    h.ticks(1);
  }
  EXPECT_EQ(h.board.encoder_.sample.count, -1000);
  EXPECT_EQ(h.app->supervisor().state(), State::kTracking);
  h.board.encoder_.sample.count = -1001;
  h.ticks(1);
  EXPECT_EQ(h.app->supervisor().latched_fault(), FaultCode::kTravelLimit);
}

TYPED_TEST(ServoAppFaults, DeadlineOverrun) {
  Harness<TypeParam> h;
  check_fault(
      h, FaultCode::kDeadlineOverrun, [](auto& x) { ++x.board.tick_.overruns; }, [](auto&) {});
}

TYPED_TEST(ServoAppFaults, BadCoefficientBlobWhileTracking) {
  Harness<TypeParam> h;
  check_fault(
      h, FaultCode::kBadCoefficientBlob,
      [](auto& x) {
        auto bad = x.blob;
        bad[100] ^= std::byte{0x01};
        EXPECT_EQ(x.app->load_coefficients(bad), app::AppStatus::kBlobRejected);
        EXPECT_EQ(x.app->last_blob_result().error, blob::BlobError::kBadCrc);
      },
      [](auto&) {});
}

// A CRC-valid blob whose last controller's sigma1 is a subnormal float (still below sigma2, so
// no other rule objects) latches kBadCoefficientBlob and ramps to safe in both formats.
TYPED_TEST(ServoAppFaults, SubnormalFloatInABlobWhileTracking) {
  Harness<TypeParam> h;
  check_fault(
      h, FaultCode::kBadCoefficientBlob,
      [](auto& x) {
        auto bad = x.blob;
        // The q31 controller's sigma1_v: its six scalars precede its adaptive parameters.
        test::put_u32(bad, bad.size() - 24 - blob::kAdaptiveBytes, 0x00000001U);
        test::reseal(bad);
        EXPECT_EQ(x.app->load_coefficients(bad), app::AppStatus::kBlobRejected);
        EXPECT_EQ(x.app->last_blob_result().error, blob::BlobError::kSubnormalFloat);
      },
      [](auto&) {});
}

TYPED_TEST(ServoAppFaults, BadBlobVersionKeepsThePreviousCoefficients) {
  Harness<TypeParam> h;
  check_fault(
      h, FaultCode::kBadCoefficientBlob,
      [](auto& x) {
        auto bad = x.blob;
        test::put_u32(bad, 4, kCoefficientLayoutVersion + 1);
        test::reseal(bad);
        EXPECT_EQ(x.app->load_coefficients(bad), app::AppStatus::kBlobRejected);
        EXPECT_EQ(x.app->last_blob_result().error, blob::BlobError::kBadVersion);
      },
      [](auto&) {});
  // A good blob afterwards is accepted and reaches the controller.
  const auto calls = h.app->controller().configure_calls;
  h.app->disarm();
  EXPECT_EQ(h.app->load_coefficients(h.blob), app::AppStatus::kOk);
  EXPECT_EQ(h.app->controller().configure_calls, calls + 1);
}

// A valid blob that load_coefficients refuses: the status, the latched fault, and the running
// coefficients untouched (the controller not reconfigured, the generation still the first).
template <class Format>
void expect_blob_refused(Harness<Format>& h, const std::vector<std::byte>& bytes,
                         app::AppStatus status) {
  const auto calls = h.app->controller().configure_calls;
  EXPECT_EQ(h.app->load_coefficients(bytes), status);
  EXPECT_EQ(h.app->supervisor().latched_fault(), FaultCode::kBadCoefficientBlob);
  EXPECT_EQ(h.app->controller().configure_calls, calls);
  EXPECT_EQ(h.app->coefficient_generation(), 1U);
}

TYPED_TEST(ServoAppFaults, BlobWithoutThisFormatIsRejected) {
  Harness<TypeParam> h;
  const auto other = std::is_same_v<TypeParam, Q31> ? test::serialize({&h.f32, nullptr})
                                                    : test::serialize({nullptr, &h.q31});
  expect_blob_refused(h, other, app::AppStatus::kFormatMissing);
}

// A controller discretized at another rate than the loop runs at has every pole and zero in
// the wrong place (the internal model at 10 kHz tracks 25 Hz, not 50 Hz): refused both ways.
TYPED_TEST(ServoAppFaults, BlobDesignedForAnotherSampleRateIsRejected) {
  Harness<TypeParam> h;
  auto f32 = h.f32;
  auto q31 = h.q31;
  f32.sample_rate_hz = 10000.0F;
  q31.sample_rate_hz = 10000.0F;
  expect_blob_refused(h, test::serialize({&f32, &q31}), app::AppStatus::kSampleRateMismatch);
  // 1 ppm off is the same rate (float32 round trips of 20 kHz differ by far less).
  f32.sample_rate_hz = q31.sample_rate_hz = 20000.01F;
  h.app->disarm();
  EXPECT_EQ(h.app->load_coefficients(test::serialize({&f32, &q31})), app::AppStatus::kOk);
}

TYPED_TEST(ServoAppFaults, ConfigureAtAnotherSampleRateIsRefused) {
  Harness<TypeParam> h;
  app::ServoConfig config = h.app->config();
  config.reference.sample_rate_hz = 10000.0F;
  EXPECT_EQ(h.app->configure(config), app::AppStatus::kSampleRateMismatch);
  config.reference.sample_rate_hz = 20000.0F;
  EXPECT_EQ(h.app->configure(config), app::AppStatus::kOk);
}

TEST(ServoAppFaultsF32, NonFiniteControllerFlag) {
  Harness<F32> h;
  check_fault(
      h, FaultCode::kNonFinite, [](auto& x) { x.app->controller().nonfinite_flag = true; },
      [](auto& x) { x.app->controller().nonfinite_flag = false; });
}

TEST(ServoAppFaultsF32, NonFiniteCommandCaughtByTheApp) {
  Harness<F32> h;
  check_fault(
      h, FaultCode::kNonFinite,
      [](auto& x) { x.app->controller().output = std::numeric_limits<float>::quiet_NaN(); },
      [](auto& x) { x.app->controller().output = 4.0F; });
  Harness<F32> g;
  check_fault(
      g, FaultCode::kNonFinite,
      [](auto& x) { x.app->controller().output = std::numeric_limits<float>::infinity(); },
      [](auto& x) { x.app->controller().output = 4.0F; });
}

TEST(ServoAppFaultsQ31, AccumulatorSaturationAboveThreshold) {
  Harness<Q31> h;
  h.arm_and_track();
  h.app->controller().saturations = 5;  // at the threshold: allowed
  h.ticks(3);
  EXPECT_EQ(h.app->supervisor().state(), State::kTracking);
  Harness<Q31> g;
  check_fault(
      g, FaultCode::kAccumulatorSaturation, [](auto& x) { x.app->controller().saturations = 6; },
      [](auto&) {});
}

TEST(ServoAppFaultsQ31, TelemetryCarriesTheFaultState) {
  Harness<Q31> h;
  h.arm_and_track();
  ++h.board.tick_.overruns;
  h.ticks(kRampSamples + 5);
  telemetry::FrameDecoder decoder;
  std::vector<telemetry::DecodedFrame> frames;
  decoder.feed(h.board.sink_.bytes, [&](const telemetry::DecodedFrame& f) { frames.push_back(f); });
  ASSERT_EQ(frames.size(), h.app->sample_index());
  EXPECT_EQ(decoder.stats().missing_records, 0U);
  const auto& last = frames.back();
  EXPECT_EQ(last.state, static_cast<std::uint8_t>(State::kFault));
  EXPECT_EQ(last.fault, static_cast<std::uint8_t>(FaultCode::kDeadlineOverrun));
  EXPECT_EQ(last.dac_code, 0U);
  EXPECT_EQ(last.numeric, telemetry::NumericTag::kQ31);
  EXPECT_EQ(last.as_int(telemetry::Channel::kEncoderCount), kStartCount);
  // Find the fault sample: the last tracking record is followed by the first fault record.
  std::size_t first_fault = 0;
  while (frames[first_fault].state != static_cast<std::uint8_t>(State::kFault)) ++first_fault;
  EXPECT_EQ(frames[first_fault - 1].dac_code, kCodeAt4V);
  EXPECT_LT(frames[first_fault].dac_code, kCodeAt4V);
}

TEST(ServoAppSupervisor, FaultDuringArmingAndSecondFaultsKeepTheFirstReason) {
  Harness<F32> h;
  ASSERT_TRUE(h.app->arm());
  h.ticks(3);
  h.board.encoder_.sample.signal_ok = false;
  h.ticks(1);
  EXPECT_EQ(h.app->supervisor().state(), State::kFault);
  EXPECT_EQ(h.app->supervisor().latched_fault(), FaultCode::kEncoderSignalLost);
  ++h.board.tick_.overruns;
  h.ticks(1);
  EXPECT_EQ(h.app->supervisor().latched_fault(), FaultCode::kEncoderSignalLost);
  EXPECT_EQ(h.app->supervisor().fault_mask(),
            supervisor::fault_bit(FaultCode::kEncoderSignalLost) |
                supervisor::fault_bit(FaultCode::kDeadlineOverrun));
  EXPECT_EQ(h.app->controller().steps, 0U);  // the controller never ran while arming
  EXPECT_TRUE(h.app->clear_fault());         // DAC was at safe throughout
}

TEST(ServoAppSupervisor, ArmNeedsCoefficients) {
  test::FakeBoard board;
  auto app =
      std::make_unique<app::ServoApp<test::FakeBoard, F32, test::ScriptedController<F32>>>(board);
  ASSERT_EQ(app->configure({}), app::AppStatus::kOk);
  EXPECT_FALSE(app->arm());
  EXPECT_EQ(app->supervisor().state(), State::kIdle);
}

TEST(ServoAppSupervisor, StopRampsTheReferenceThenTheDac) {
  Harness<F32> h;
  h.arm_and_track();
  h.app->stop();
  h.ticks(99);
  EXPECT_EQ(h.app->supervisor().state(), State::kTracking);  // reference ramping down (100)
  h.ticks(2);
  EXPECT_EQ(h.app->supervisor().state(), State::kIdle);
  EXPECT_LE(h.samples_to_safe(kCodeAt4V), kRampSamples + 1);
  EXPECT_EQ(h.app->supervisor().latched_fault(), FaultCode::kNone);
}

}  // namespace
