// TIM2 quadrature encoder: set-up sequence, wrap-around across 2^32, index and error flags.
#include "nanoservo/hal/stm32g4/quadrature_encoder.hpp"

#include <gtest/gtest.h>

#include "fake_register_bus.hpp"
#include "nanoservo/hal/stm32g4/gpio.hpp"

namespace {

using namespace nanoservo::hal;
using fake::Access;
using fake::FakeBus;
using fake::FakeRegisterFile;

using ErrorInput = stm32g4::GpioPin<FakeBus, stm32g4::kGpioBBase, 4>;
using Encoder = stm32g4::QuadratureEncoder<FakeBus, stm32g4::kTim2Base, ErrorInput>;
constexpr std::uintptr_t kTim = stm32g4::kTim2Base;
constexpr std::uintptr_t kIdrB = stm32g4::kGpioBBase + 0x10;

TEST(QuadratureEncoder, CountDeltaIsExactAcrossTheTwoToTheThirtyTwoWrap) {
  EXPECT_EQ(stm32g4::count_delta(0xFFFF'FFFEU, 0x0000'0001U), 3);
  EXPECT_EQ(stm32g4::count_delta(0x0000'0001U, 0xFFFF'FFFEU), -3);
  EXPECT_EQ(stm32g4::count_delta(0x7FFF'FFFFU, 0x8000'0000U), 1);
  EXPECT_EQ(stm32g4::count_delta(0U, 0x7FFF'FFFFU), 2147483647);
  EXPECT_EQ(stm32g4::count_delta(0U, 0x8000'0000U), -2147483647 - 1);
  EXPECT_EQ(stm32g4::to_signed_count(0xFFFF'FFFFU), -1);
}

TEST(QuadratureEncoder, AccumulatedPositionSurvivesManyWrapsWhileMovingForward) {
  // 5 wraps of the counter in steps of 2^30 - 7 counts: the sum of deltas is the true motion.
  std::uint32_t counter = 0xFFFF'FF00U;
  std::int64_t position = 0;
  std::uint32_t previous = counter;
  const std::uint32_t step = (1U << 30) - 7U;
  for (int i = 0; i < 20; ++i) {
    counter += step;
    position += stm32g4::count_delta(previous, counter);
    previous = counter;
  }
  EXPECT_EQ(position, 20LL * step);
}

TEST(QuadratureEncoder, InitWritesEncoderModeFullRangeAndIndexThenEnablesLast) {
  FakeRegisterFile::reset();
  Encoder::init();
  const auto writes = FakeRegisterFile::active().writes();
  ASSERT_FALSE(writes.empty());
  EXPECT_EQ(writes.front(), (Access{Access::Kind::kWrite, kTim + 0x00, 0U}));  // disabled first
  EXPECT_EQ(writes.back(), (Access{Access::Kind::kWrite, kTim + 0x00, stm32g4::tim::kCr1Cen}));
  const auto& file = FakeRegisterFile::active();
  EXPECT_EQ(file.peek(kTim + 0x08) & 0x0001'0007U, 0x3U);  // SMS = 0011 (x4 on TI1 and TI2)
  EXPECT_EQ(file.peek(kTim + 0x18) & 0x0303U, 0x0101U);    // CC1S = TI1, CC2S = TI2
  EXPECT_EQ(file.peek(kTim + 0x2C), 0xFFFF'FFFFU);         // ARR: full 32 bits
  EXPECT_EQ(file.peek(kTim + 0x58) & 1U, 1U);              // ECR.IE: index enabled
  EXPECT_EQ(file.peek(kTim + 0x24), 0U);
}

TEST(QuadratureEncoder, ReadReturnsTwosComplementCountAndHealth) {
  FakeRegisterFile::reset();
  auto& file = FakeRegisterFile::active();
  file.values[kIdrB] = 1U << 4;  // error line high: encoder healthy
  file.values[kTim + 0x24] = 0xFFFF'FFF6U;
  Encoder encoder;
  const nanoservo::app::EncoderSample sample = encoder.read();
  EXPECT_EQ(sample.count, -10);
  EXPECT_TRUE(sample.signal_ok);
  EXPECT_FALSE(sample.index_seen);
}

TEST(QuadratureEncoder, IndexFlagIsReportedOnceAndCleared) {
  FakeRegisterFile::reset();
  auto& file = FakeRegisterFile::active();
  file.values[kIdrB] = 1U << 4;
  file.values[kTim + 0x10] = stm32g4::tim::kSrIdxf;
  Encoder encoder;
  EXPECT_TRUE(encoder.read().index_seen);
  EXPECT_EQ(file.values[kTim + 0x10], ~stm32g4::tim::kSrIdxf);  // rc_w0 clear of IDXF only
  file.values[kTim + 0x10] = 0U;
  EXPECT_FALSE(encoder.read().index_seen);
}

TEST(QuadratureEncoder, ErrorInputOrTransitionErrorMeansSignalLost) {
  FakeRegisterFile::reset();
  auto& file = FakeRegisterFile::active();
  Encoder encoder;
  file.values[kIdrB] = 0U;  // error line pulled low by the encoder
  EXPECT_FALSE(encoder.read().signal_ok);
  file.values[kIdrB] = 1U << 4;
  file.values[kTim + 0x10] = stm32g4::tim::kSrTerrf;
  EXPECT_FALSE(encoder.read().signal_ok);
  file.values[kTim + 0x10] = 0U;
  EXPECT_TRUE(encoder.read().signal_ok);
}

}  // namespace
