// TIM6 control tick: 20 kHz set-up at 170 MHz, the compile-time timing check, NVIC priority,
// overrun detection.
#include "nanoservo/hal/stm32g4/control_tick.hpp"

#include <gtest/gtest.h>

#include <cstdint>

#include "fake_register_bus.hpp"

namespace {

using namespace nanoservo::hal;
using fake::Access;
using fake::FakeBus;
using fake::FakeRegisterFile;

using Tick = stm32g4::BasicTimerTick<FakeBus, stm32g4::kTim6Base>;
constexpr std::uintptr_t kTim = stm32g4::kTim6Base;

TEST(ControlTick, StartProgramsTwentyKilohertzFromOneSeventyMegahertz) {
  FakeRegisterFile::reset();
  Tick tick;
  tick.start<170'000'000U, 20'000U>(stm32g4::kIrqTim6Dac);
  const auto& file = FakeRegisterFile::active();
  EXPECT_EQ(file.peek(kTim + 0x28), 0U);     // PSC
  EXPECT_EQ(file.peek(kTim + 0x2C), 8499U);  // ARR: 170e6 / 20e3 - 1
  EXPECT_EQ(file.peek(kTim + 0x0C), 1U);     // DIER.UIE
  // IRQ 54: priority byte 54 (IPR word 13, byte 2) = 0 (highest); ISER1 bit 22.
  EXPECT_EQ((file.peek(0xE000'E400U + 4U * 13U) >> 16) & 0xFFU, 0U);
  EXPECT_EQ(file.peek(0xE000'E104U), 1U << 22);
  const auto writes = file.writes();
  EXPECT_EQ(writes.back(),
            (Access{Access::Kind::kWrite, kTim, stm32g4::tim::kCr1Urs | stm32g4::tim::kCr1Cen}));
}

// start() refuses at compile time (static_assert) every configuration BasicTimerTiming rejects,
// so a rejected one cannot be built to watch it fail; these tests pin the predicate instead.
template <std::uint32_t kClockHz, std::uint32_t kRateHz>
using Timing = stm32g4::BasicTimerTiming<kClockHz, kRateHz>;

// A configuration start() accepts (it compiles only then).
template <std::uint32_t kClockHz, std::uint32_t kRateHz>
concept TickConfigurable = Timing<kClockHz, kRateHz>::kValid;

TEST(ControlTick, TheBoardsTwentyKilohertzFromOneSeventyMegahertzIsExact) {
  EXPECT_TRUE((TickConfigurable<170'000'000U, 20'000U>));
  EXPECT_EQ((Timing<170'000'000U, 20'000U>::kReload), 8499U);
  EXPECT_EQ((Timing<170'000'000U, 20'000U>::kDivisionErrorHz), 0U);
}

TEST(ControlTick, AReloadOutsideTheSixteenBitArrIsRejected) {
  // 1 kHz at 170 MHz takes 170 000 clocks per tick: ARR 169 999 does not fit 16 bits.
  EXPECT_FALSE((Timing<170'000'000U, 1'000U>::kReloadInRange));
  EXPECT_FALSE((TickConfigurable<170'000'000U, 1'000U>));
  // The longest tick is 2^16 clocks (ARR 65 535); one clock more does not fit.
  EXPECT_TRUE((TickConfigurable<65'536U * 20'000U, 20'000U>));
  EXPECT_EQ((Timing<65'536U * 20'000U, 20'000U>::kReload), 65'535U);
  EXPECT_FALSE((TickConfigurable<65'537U * 20'000U, 20'000U>));
  // ARR = 0 blocks the counter: a tick of one clock is rejected, two clocks (ARR 1) are not.
  EXPECT_FALSE((TickConfigurable<170'000'000U, 170'000'000U>));
  EXPECT_TRUE((TickConfigurable<170'000'000U, 85'000'000U>));
  EXPECT_FALSE((TickConfigurable<170'000'000U, 0U>));
}

TEST(ControlTick, ARateMoreThanOnePpmOffIsRejected) {
  // 30 kHz at 170 MHz: 5666.7 clocks per tick, the nearest reload gives 29 998.2 Hz (59 ppm).
  EXPECT_TRUE((Timing<170'000'000U, 30'000U>::kReloadInRange));
  EXPECT_FALSE((Timing<170'000'000U, 30'000U>::kRateWithinTolerance));
  // 8500 clocks per tick are exact at 170 MHz; the bound is 170 clocks per second either way.
  EXPECT_TRUE((TickConfigurable<170'000'170U, 20'000U>));
  EXPECT_FALSE((TickConfigurable<170'000'171U, 20'000U>));
  EXPECT_TRUE((TickConfigurable<169'999'830U, 20'000U>));
  EXPECT_FALSE((TickConfigurable<169'999'829U, 20'000U>));
}

TEST(ControlTick, PriorityIsWrittenIntoTheTopFourBitsWithoutTouchingNeighbours) {
  FakeRegisterFile::reset();
  auto& file = FakeRegisterFile::active();
  file.values[0xE000'E400U + 4U * 13U] = 0xAA00'BBCCU;
  cortex_m::nvic_enable<FakeBus>(54, 3, 4);
  EXPECT_EQ(file.peek(0xE000'E400U + 4U * 13U), 0xAA30'BBCCU);
}

TEST(ControlTick, NoOverrunWhenTheStepEndsBeforeTheNextTick) {
  FakeRegisterFile::reset();
  Tick tick;
  for (int i = 0; i < 5; ++i) {
    FakeRegisterFile::active().values[kTim + 0x10] = stm32g4::tim::kSrUif;  // tick arrives
    tick.begin_step();
    tick.end_step();
  }
  EXPECT_EQ(tick.overrun_count(), 0U);
}

TEST(ControlTick, TickArrivingDuringTheStepIsCountedAsOverrun) {
  FakeRegisterFile::reset();
  auto& file = FakeRegisterFile::active();
  Tick tick;
  file.values[kTim + 0x10] = stm32g4::tim::kSrUif;
  tick.begin_step();
  EXPECT_EQ(file.peek(kTim + 0x10) & stm32g4::tim::kSrUif, 0U);  // acknowledged
  file.values[kTim + 0x10] |= stm32g4::tim::kSrUif;              // next tick, step still running
  tick.end_step();
  EXPECT_EQ(tick.overrun_count(), 1U);
  // The following step, on time, adds nothing.
  tick.begin_step();
  tick.end_step();
  EXPECT_EQ(tick.overrun_count(), 1U);
}

}  // namespace
