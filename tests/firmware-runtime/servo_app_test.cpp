// ServoApp with the real TrackingController on a fake board and a plant stub: the per-tick
// composition matches the components run by hand bit for bit, the loop tracks, and the unit
// conversions, latch timing and cycle stamps behave as documented.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "fake_board.hpp"
#include "nanoservo/app/servo_app.hpp"
#include "nanoservo/telemetry/frame_decoder.hpp"
#include "nanoservo/testing/test_loop.hpp"  // the kernels' consistent Fig. 3 test design and plant stub

namespace {

using namespace nanoservo;
using supervisor::State;

constexpr float kUmPerCount = 0.0012F;

template <class Format>
auto loop_coefficients() {
  if constexpr (std::is_same_v<Format, Q31>) {
    return nanoservo::testing::controller_q31(10.0F);
  } else {
    return nanoservo::testing::controller_f32(10.0F);
  }
}

template <class Format>
std::vector<std::byte> loop_blob() {
  std::array<std::byte, blob::kMaxBlobBytes> buffer{};
  const auto c = loop_coefficients<Format>();
  blob::BlobContents contents;
  if constexpr (std::is_same_v<Format, Q31>) {
    contents.q31 = &c;
  } else {
    contents.f32 = &c;
  }
  const auto result = blob::serialize_coefficient_blob(contents, buffer);
  EXPECT_TRUE(result.ok()) << blob::to_string(result.error);
  return {buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(result.size)};
}

app::ServoConfig loop_config(app::LatchTiming latch) {
  app::ServoConfig config;
  config.um_per_count = kUmPerCount;
  config.latch = latch;
  config.supervisor.arming_samples = 20;
  config.supervisor.travel_min_counts = -10000;
  config.supervisor.travel_max_counts = 110000;
  config.supervisor.max_encoder_step_counts = 5000;
  config.supervisor.saturation_threshold = 0;
  config.reference.amplitude_um = 45.0F;
  config.reference.offset_um = 50.0F;
  config.reference.frequency_hz = static_cast<float>(nanoservo::testing::kInternalModelHz);
  config.reference.ramp_samples = 1000;
  config.telemetry = {telemetry::kAllChannelsMask, 10, true};
  return config;
}

// The plant of the kernels' test design, driven by the latched DAC voltage, read through a
// 1.2 nm quantizing encoder.
struct Stage {
  nanoservo::testing::PlantStub plant;
  long double y = 0;
  std::int32_t count() const { return static_cast<std::int32_t>(std::llround(y / kUmPerCount)); }
  void advance(std::uint32_t latched_code) {
    const long double volts = latched_code * 10.0L / 1048575.0L;
    y = plant.output();
    plant.commit(y, volts);
  }
};

template <class Format>
class ServoAppLoop : public ::testing::Test {};
using Formats = ::testing::Types<F32, Q31>;
TYPED_TEST_SUITE(ServoAppLoop, Formats);

TYPED_TEST(ServoAppLoop, ComposesTheComponentsBitExactlyAndTracks) {
  using Format = TypeParam;
  test::FakeBoard board;
  auto app = std::make_unique<app::ServoApp<test::FakeBoard, Format>>(board);
  const auto blob = loop_blob<Format>();
  ASSERT_EQ(app->load_coefficients(blob), app::AppStatus::kOk);
  const app::ServoConfig config = loop_config(app::LatchTiming::kEndOfStep);
  ASSERT_EQ(app->configure(config), app::AppStatus::kOk);

  // The same components, run by hand in the documented order.
  auto manual = std::make_unique<TrackingController<Format>>();
  ASSERT_EQ(manual->configure(loop_coefficients<Format>()), ConfigureStatus::kOk);
  auto reference = std::make_unique<reference::ReferenceGenerator<Format>>();
  reference::ReferenceConfig rc = config.reference;
  rc.position_full_scale_um = 128.0F;
  ASSERT_EQ(reference->configure(rc), reference::ReferenceStatus::kOk);
  app::UnitConversion<Format> conversion;
  ASSERT_TRUE(conversion.configure(kUmPerCount, 10.0F, 1048575U, 128.0F, 32.0F));

  Stage stage;
  stage.y = 0.3L;  // the stage rests slightly off zero
  ASSERT_TRUE(app->arm());
  std::size_t tracking_samples = 0;
  std::size_t mismatches = 0;
  std::vector<long double> late_error_um;
  constexpr int kSamples = 20000;  // 1 s
  for (int n = 0; n < kSamples; ++n) {
    board.encoder_.sample = {stage.count(), true, false};
    const bool was_arming = app->supervisor().state() == State::kArming;
    app->on_tick();
    if (app->supervisor().state() == State::kTracking) {
      const auto y = conversion.position(stage.count());
      if (was_arming) {  // first tracking sample: reset and rest at the measured position
        manual->reset();
        reference->set_rest(y);
        reference->start();
      }
      const auto r = reference->next();
      const std::uint32_t code = conversion.dac_code(manual->step(r, y));
      mismatches += code != board.dac_.writes.back() ? 1U : 0U;
      ++tracking_samples;
      if (n >= kSamples - 4000) {
        const long double r_um = std::is_same_v<Format, Q31>
                                     ? static_cast<long double>(r) * 128.0L / 2147483648.0L
                                     : static_cast<long double>(r);
        late_error_um.push_back(r_um - stage.y);
      }
    }
    // kEndOfStep: the code of this tick is applied to the plant until the next tick.
    ASSERT_EQ(board.dac_.latched, board.dac_.writes.back());
    stage.advance(board.dac_.latched);
  }
  EXPECT_EQ(app->supervisor().state(), State::kTracking)
      << supervisor::to_string(app->supervisor().latched_fault());
  EXPECT_EQ(tracking_samples, static_cast<std::size_t>(kSamples - 19));
  EXPECT_EQ(mismatches, 0U);
  // The test design has no integrator: the loop gain at DC is L(1) = b·K(1)/Λ(1) with
  // Λ(1) = κ, so the 50 µm offset leaves e_dc = 50 µm / (1 + L(1)) (309 nm). The internal model
  // sits at the reference frequency, so the oscillating part of the error decays to the
  // quantization floor: 1.2 nm encoder steps through |T| ≈ 1, plus 0.15 nm of DAC step
  // (9.5 µV · 16 µm/V). Bounds: the mean within 2 counts of e_dc (4000 samples are 9.95
  // periods, so the mean keeps up to ±0.3 % of the residual oscillation), the rest within 4.
  namespace tl = nanoservo::testing;
  const long double loop_dc = tl::kPlantB * tl::kK * (1 - tl::kKc) / (1 - tl::kKd) / tl::kKappa;
  const long double e_dc = 50.0L / (1 + loop_dc);
  long double mean = 0;
  for (const long double e : late_error_um)
    mean += e / static_cast<long double>(late_error_um.size());
  long double worst = 0;
  for (const long double e : late_error_um) worst = std::max(worst, std::fabs(e - mean));
  EXPECT_NEAR(static_cast<double>(mean), static_cast<double>(e_dc), 2 * kUmPerCount);
  EXPECT_LT(static_cast<double>(worst), 4 * kUmPerCount);
  std::printf("%s: mean error %.2Lf nm (DC prediction %.2Lf nm), worst |e - mean| %.3Lf nm\n",
              Format::kName, mean * 1000, e_dc * 1000, worst * 1000);
}

// A configured test signal: the app steps controller.step(r, y, d) with d from its injection
// generator, restarted on the first tracking sample; the same components run by hand give the
// same DAC codes bit for bit, and last_injection() is that d. Off by default; a bad injection
// configuration is refused by name (kBadInjection).
TYPED_TEST(ServoAppLoop, InjectsTheTestSignalAheadOfTheSaturation) {
  using Format = TypeParam;
  test::FakeBoard board;
  auto app = std::make_unique<app::ServoApp<test::FakeBoard, Format>>(board);
  ASSERT_EQ(app->load_coefficients(loop_blob<Format>()), app::AppStatus::kOk);
  app::ServoConfig config = loop_config(app::LatchTiming::kEndOfStep);
  EXPECT_EQ(config.injection.shape, reference::InjectionShape::kOff);
  config.injection.shape = reference::InjectionShape::kPulse;
  config.injection.amplitude_v = 2.0F;
  config.injection.frequency_hz = 40.0F;
  config.injection.width_s = 0.3F;  // longer than the 25 ms period
  EXPECT_EQ(app->configure(config), app::AppStatus::kBadInjection);
  config.injection.width_s = 0.004F;
  config.injection.start_s = 0.05F;
  ASSERT_EQ(app->configure(config), app::AppStatus::kOk);
  EXPECT_TRUE(app->injection().enabled());

  auto manual = std::make_unique<TrackingController<Format>>();
  ASSERT_EQ(manual->configure(loop_coefficients<Format>()), ConfigureStatus::kOk);
  auto reference = std::make_unique<reference::ReferenceGenerator<Format>>();
  reference::ReferenceConfig rc = config.reference;
  rc.position_full_scale_um = 128.0F;
  ASSERT_EQ(reference->configure(rc), reference::ReferenceStatus::kOk);
  reference::InjectionConfig ic = config.injection;
  ic.voltage_full_scale_v = 32.0F;
  reference::InjectionGenerator<Format> injection;
  ASSERT_EQ(injection.configure(ic), reference::InjectionStatus::kOk);
  app::UnitConversion<Format> conversion;
  ASSERT_TRUE(conversion.configure(kUmPerCount, 10.0F, 1048575U, 128.0F, 32.0F));

  Stage stage;
  ASSERT_TRUE(app->arm());
  std::size_t mismatches = 0;
  std::size_t injected = 0;
  for (int n = 0; n < 6000; ++n) {
    board.encoder_.sample = {stage.count(), true, false};
    const bool was_arming = app->supervisor().state() == State::kArming;
    app->on_tick();
    if (app->supervisor().state() == State::kTracking) {
      const auto y = conversion.position(stage.count());
      if (was_arming) {
        manual->reset();
        reference->set_rest(y);
        reference->start();
        injection.restart();
      }
      const auto r = reference->next();
      const auto d = injection.next();
      const std::uint32_t code = conversion.dac_code(manual->step(r, y, d));
      mismatches += code != board.dac_.writes.back() ? 1U : 0U;
      mismatches += d != app->last_injection() ? 1U : 0U;
      injected += d != typename Format::Sample{} ? 1U : 0U;
    } else {
      EXPECT_EQ(app->last_injection(), typename Format::Sample{});
    }
    stage.advance(board.dac_.latched);
  }
  EXPECT_EQ(app->supervisor().state(), State::kTracking);
  EXPECT_EQ(mismatches, 0U);
  // 5980 tracking samples (after 20 of arming); pulses start at sample 1000 + 500 k of
  // tracking, k = 0 .. 9, each with 79 non-zero samples (i = 1 .. 79 of 80).
  EXPECT_EQ(injected, 10U * 79U);
}

// A controller without step(r, y, d) cannot take a test signal: configure() says so.
TEST(ServoAppInjection, ControllerWithoutInjectionInputIsRefused) {
  struct PlainController {
    ConfigureStatus configure(const ControllerF32&) { return ConfigureStatus::kOk; }
    void set_mode(AntiwindupMode) {}
    void reset() {}
    float step(float, float) { return 0.0F; }
    LoopSignals<float> signals() const { return {}; }
    std::uint32_t saturation_count() const { return 0; }
    bool nonfinite() const { return false; }
  };
  test::FakeBoard board;
  auto app = std::make_unique<app::ServoApp<test::FakeBoard, F32, PlainController>>(board);
  app::ServoConfig config = loop_config(app::LatchTiming::kEndOfStep);
  EXPECT_EQ(app->configure(config), app::AppStatus::kOk);
  config.injection.shape = reference::InjectionShape::kSine;
  config.injection.amplitude_v = 0.1F;
  EXPECT_EQ(app->configure(config), app::AppStatus::kBadInjection);
}

// Real-controller fault: an unstable stabilizer (pole at z = 3) makes the float32 state
// overflow to infinity (kNonFinite) and drives the Q31 kernels into saturation
// (kAccumulatorSaturation, threshold 0). The DAC ramps down, and after clearing, a good blob
// and re-arming the loop tracks as in the nominal test.
TYPED_TEST(ServoAppLoop, UnstableCoefficientsFaultAndTheLoopRecovers) {
  using Format = TypeParam;
  constexpr bool kQ31 = std::is_same_v<Format, Q31>;
  auto bad = loop_coefficients<Format>();
  numeric::SectionDouble unstable{SectionKind::kBiquad, {kQ31 ? 0.25 : 1.0, 0.0, 0.0, -3.0, 0.0}};
  ASSERT_EQ(numeric::quantize(unstable, bad.k.sections[0]), numeric::QuantizeStatus::kOk);
  std::array<std::byte, blob::kMaxBlobBytes> buffer{};
  blob::BlobContents contents;
  if constexpr (kQ31) {
    contents.q31 = &bad;
  } else {
    contents.f32 = &bad;
  }
  const auto sealed = blob::serialize_coefficient_blob(contents, buffer);
  ASSERT_TRUE(sealed.ok());

  test::FakeBoard board;
  auto app = std::make_unique<app::ServoApp<test::FakeBoard, Format>>(board);
  ASSERT_EQ(app->load_coefficients(std::span(buffer).first(sealed.size)), app::AppStatus::kOk);
  app::ServoConfig config = loop_config(app::LatchTiming::kEndOfStep);
  config.supervisor.fault_ramp_samples = 64;
  ASSERT_EQ(app->configure(config), app::AppStatus::kOk);
  Stage stage;
  ASSERT_TRUE(app->arm());
  int fault_sample = -1;
  std::uint32_t code_before_fault = 0;
  for (int n = 0; n < 2000 && fault_sample < 0; ++n) {
    board.encoder_.sample = {stage.count(), true, false};
    code_before_fault = board.dac_.writes.empty() ? 0U : board.dac_.writes.back();
    app->on_tick();
    if (app->supervisor().state() == State::kFault) fault_sample = n;
    // The stage is held (e.g. clamped for the test): otherwise the saturated actuator moves it
    // faster than max_encoder_step_counts and the encoder-jump check trips first.
  }
  ASSERT_GE(fault_sample, 0);
  const auto expected =
      kQ31 ? supervisor::FaultCode::kAccumulatorSaturation : supervisor::FaultCode::kNonFinite;
  EXPECT_EQ(app->supervisor().latched_fault(), expected);
  // u_lin grows as 3^n from the small error of the start ramp: float32 (3.4e38) overflows after
  // about a hundred tracking samples; Q31 saturates as soon as u_lin passes its full scale.
  std::printf("%s: fault %s at sample %d, DAC code before %u\n", Format::kName,
              supervisor::to_string(app->supervisor().latched_fault()), fault_sample,
              code_before_fault);
  const std::uint32_t step = (code_before_fault + 63U) / 64U;
  std::uint32_t previous = code_before_fault;
  int samples = 0;
  while (board.dac_.writes.back() != 0U) {
    EXPECT_LE(previous - board.dac_.writes.back(), step);
    previous = board.dac_.writes.back();
    board.encoder_.sample = {stage.count(), true, false};
    app->on_tick();
    ASSERT_LT(++samples, 64);
  }

  // Recover: good coefficients, clear, re-arm.
  ASSERT_EQ(app->load_coefficients(loop_blob<Format>()), app::AppStatus::kOk);
  ASSERT_TRUE(app->clear_fault());
  ASSERT_TRUE(app->arm());
  std::vector<long double> late;
  for (int n = 0; n < 20000; ++n) {
    board.encoder_.sample = {stage.count(), true, false};
    app->on_tick();
    if (n >= 16000) {  // r[n] against y[n], before the stage moves on
      const auto r = app->controller().signals().r;
      late.push_back((kQ31 ? static_cast<long double>(r) * 128.0L / 2147483648.0L
                           : static_cast<long double>(r)) -
                     stage.y);
    }
    stage.advance(board.dac_.latched);
  }
  ASSERT_EQ(app->supervisor().state(), State::kTracking);
  EXPECT_FALSE(app->controller().nonfinite());
  EXPECT_EQ(app->controller().saturation_count(), 0U);
  long double lo = late.front(), hi = late.front();
  for (const long double e : late) {
    lo = std::min(lo, e);
    hi = std::max(hi, e);
  }
  EXPECT_LT(static_cast<double>(hi - lo), 8 * kUmPerCount);  // the same floor as nominal
}

TEST(ServoAppLatch, NextTickLatchesThePreviousCode) {
  test::FakeBoard board;
  auto app = std::make_unique<app::ServoApp<test::FakeBoard, F32>>(board);
  ASSERT_EQ(app->load_coefficients(loop_blob<F32>()), app::AppStatus::kOk);
  ASSERT_EQ(app->configure(loop_config(app::LatchTiming::kNextTick)), app::AppStatus::kOk);
  board.encoder_.sample = {1000, true, false};
  ASSERT_TRUE(app->arm());
  for (int n = 0; n < 200; ++n) {
    board.encoder_.sample.count += 3;
    app->on_tick();
  }
  ASSERT_EQ(board.dac_.latches.size(), 200U);
  ASSERT_EQ(board.dac_.writes.size(), 200U);
  EXPECT_EQ(board.dac_.latches[0], 0U);  // nothing written before the first tick
  for (std::size_t n = 1; n < 200; ++n) ASSERT_EQ(board.dac_.latches[n], board.dac_.writes[n - 1]);
}

TEST(ServoAppCycles, StageStampsAreWrapSafeDifferences) {
  test::FakeBoard board;  // its cycle counter starts 256 counts before 2^32 and adds 17 a read
  auto app = std::make_unique<app::ServoApp<test::FakeBoard, F32>>(board);
  ASSERT_EQ(app->configure({}), app::AppStatus::kOk);
  for (int n = 0; n < 5; ++n) {
    app->on_tick();
    const app::StageCycles& c = app->last_cycles();
    EXPECT_EQ(c.encoder, 17U);
    EXPECT_EQ(c.checks, 17U);
    EXPECT_EQ(c.reference, 17U);
    EXPECT_EQ(c.control, 17U);
    EXPECT_EQ(c.output, 17U);
    EXPECT_EQ(c.telemetry, 17U);
    EXPECT_EQ(c.total, 6U * 17U);
  }
  EXPECT_EQ(app->max_cycles().total, 102U);
}

TEST(UnitConversion, DacCodeRoundingF32) {
  app::UnitConversion<F32> f;
  ASSERT_TRUE(f.configure(kUmPerCount, 10.0F, 1048575U, 128.0F, 32.0F));
  EXPECT_EQ(f.dac_code(0.0F), 0U);
  EXPECT_EQ(f.dac_code(10.0F), 1048575U);
  EXPECT_EQ(f.dac_code(-1.0F), 0U);
  EXPECT_EQ(f.dac_code(11.0F), 1048575U);
  EXPECT_EQ(f.dac_code(std::nanf("")), 0U);
  EXPECT_EQ(f.dac_code(4.0F), 419430U);
  std::size_t inexact = 0;
  for (std::uint32_t i = 0; i < 200000; ++i) {
    const float u = static_cast<float>(i) * (10.0F / 200000.0F) + 1.3e-6F;
    const long double exact = static_cast<long double>(u) * 1048575.0L / 10.0L;
    const auto want = static_cast<std::uint32_t>(std::floor(exact + 0.5L));
    const std::uint32_t got = f.dac_code(u);
    if (got != want) {
      ++inexact;
      // Only allowed within 1/32 LSB of a half code (unit_conversion.hpp).
      EXPECT_LT(std::fabs(exact - std::floor(exact) - 0.5L), 1.0L / 32.0L) << u;
    }
  }
  // At most the share of values that lie within 1/32 LSB of a half code: 1/16.
  EXPECT_LE(inexact, 200000U / 16U);
}

TEST(UnitConversion, DacCodeRoundingQ31) {
  app::UnitConversion<Q31> q;
  ASSERT_TRUE(q.configure(kUmPerCount, 10.0F, 1048575U, 128.0F, 32.0F));
  EXPECT_EQ(q.dac_code(0), 0U);
  EXPECT_EQ(q.dac_code(-5), 0U);
  EXPECT_EQ(q.dac_code(2147483647), 1048575U);  // 32 V clamps
  std::uint32_t x = 12345;
  long double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    x = x * 1664525U + 1013904223U;
    const auto u = static_cast<std::int32_t>(x % 671088640U);  // 0 .. 10 V in Q31 of 32 V
    const long double exact = u * 32.0L / 2147483648.0L * 1048575.0L / 10.0L;
    const long double got = q.dac_code(u);
    const long double frac = exact - std::floor(exact);
    if (std::fabs(frac - 0.5L) > 1e-3L) {
      ASSERT_EQ(got, std::floor(exact + 0.5L)) << u;
    }
    worst = std::max(worst, std::fabs(got - exact));
  }
  EXPECT_LE(worst, 0.5L + 1e-3L);
}

TEST(UnitConversion, PositionIsWrapSafeAndAccurate) {
  // A zero position just below 2^31 and counts that wrap through INT32_MIN.
  const std::int32_t zero = 2147483000;
  for (std::int64_t offset : {-5000LL, -1LL, 0LL, 647LL, 648LL, 649LL, 90000LL}) {
    const auto raw = static_cast<std::int32_t>(
        static_cast<std::uint32_t>(static_cast<std::int64_t>(zero) + offset));
    EXPECT_EQ(app::position_counts(raw, zero), offset);
  }
  app::UnitConversion<F32> f;
  app::UnitConversion<Q31> q;
  ASSERT_TRUE(f.configure(kUmPerCount, 10.0F, 1048575U, 128.0F, 32.0F));
  ASSERT_TRUE(q.configure(kUmPerCount, 10.0F, 1048575U, 128.0F, 32.0F));
  for (std::int32_t counts : {-83333, -1, 0, 1, 41667, 100000}) {
    const long double exact = counts * static_cast<long double>(kUmPerCount);
    const auto e = static_cast<double>(exact);
    EXPECT_NEAR(f.position(counts), e, std::fabs(e) * 6e-8 + 1e-12);
    // Q31: the rounding of the result (half an LSB = 3e-8 µm) plus the multiplier's 2^-30.
    EXPECT_NEAR(q.position(counts) * 128.0 / 2147483648.0, e, 3.0e-8 + std::fabs(e) * 1e-9);
  }
  EXPECT_EQ(q.position(2147483647), 2147483647);  // saturates far outside any travel
  EXPECT_EQ(q.position(-2147483647 - 1), -2147483647 - 1);
}

}  // namespace
