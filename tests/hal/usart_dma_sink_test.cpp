// USART2 + DMA1 channel 1 telemetry sink: set-up, the compile-time baud check, DMA programming
// order, double buffering and counting of bytes that did not fit.
#include "nanoservo/hal/stm32g4/usart_dma_sink.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "fake_register_bus.hpp"

namespace {

using namespace nanoservo::hal;
using fake::Access;
using fake::FakeBus;
using fake::FakeRegisterFile;

using Sink = stm32g4::UsartDmaSink<FakeBus, stm32g4::kUsart2Base, stm32g4::kDma1Base, 1,
                                   stm32g4::dmamux::kRequestUsart2Tx, 16>;
constexpr std::uintptr_t kCcr1 = 0x4002'0008U;
constexpr std::uintptr_t kCndtr1 = 0x4002'000CU;
constexpr std::uintptr_t kCpar1 = 0x4002'0010U;
constexpr std::uintptr_t kCmar1 = 0x4002'0014U;

std::array<std::byte, 8> bytes(std::uint8_t first) {
  std::array<std::byte, 8> b{};
  for (std::size_t i = 0; i < b.size(); ++i) b[i] = std::byte(first + i);
  return b;
}

TEST(UsartDmaSink, InitSetsBaudDmaRequestAndPeripheralAddress) {
  FakeRegisterFile::reset();
  Sink sink;
  sink.init<170'000'000U, 921'600U>();
  const auto& file = FakeRegisterFile::active();
  EXPECT_EQ(file.peek(stm32g4::kUsart2Base + 0x0C), 184U);  // round(170e6 / 921600)
  EXPECT_EQ(file.peek(stm32g4::kUsart2Base + 0x08), stm32g4::usart::kCr3Dmat);
  EXPECT_EQ(file.peek(stm32g4::kUsart2Base + 0x00), 0x9U);  // UE | TE
  EXPECT_EQ(file.peek(0x4002'0800U), 27U);                  // DMAMUX1 ch0 <- USART2_TX
  EXPECT_EQ(file.peek(kCpar1), 0x4000'4428U);               // USART2_TDR
}

// init() refuses at compile time (static_assert) every configuration UsartBaud rejects, so a
// rejected one cannot be built to watch it fail; these tests pin the predicate instead.
template <std::uint32_t kClockHz, std::uint32_t kBaud>
using Baud = stm32g4::UsartBaud<kClockHz, kBaud>;

// A configuration init() accepts (it compiles only then).
template <std::uint32_t kClockHz, std::uint32_t kBaud>
concept BaudConfigurable = Baud<kClockHz, kBaud>::kValid;

TEST(UsartDmaSink, TheTelemetryBaudFromOneSeventyMegahertzIsWithinTolerance) {
  // BRR 184 sends 923 913 baud, 0.25 % above 921 600.
  EXPECT_TRUE((BaudConfigurable<170'000'000U, 921'600U>));
  EXPECT_EQ((Baud<170'000'000U, 921'600U>::kBrrValue), 184U);
}

TEST(UsartDmaSink, ADividerOutsideSixteenTo65535IsRejected) {
  // 12 Mbaud at 170 MHz needs BRR 14, below 16x oversampling's minimum of 16.
  EXPECT_FALSE((Baud<170'000'000U, 12'000'000U>::kBrrInRange));
  EXPECT_FALSE((BaudConfigurable<170'000'000U, 12'000'000U>));
  EXPECT_TRUE((BaudConfigurable<170'000'000U, 10'625'000U>));  // BRR 16 exactly
  // 1200 baud at 170 MHz needs BRR 141 667, more than 16 bits.
  EXPECT_FALSE((BaudConfigurable<170'000'000U, 1'200U>));
  EXPECT_FALSE((BaudConfigurable<170'000'000U, 0U>));
}

TEST(UsartDmaSink, ABaudMoreThanOnePercentOffIsRejected) {
  // 921 600 baud from 16 MHz: BRR 17 sends 941 176 baud, 2.1 % fast.
  EXPECT_TRUE((Baud<16'000'000U, 921'600U>::kBrrInRange));
  EXPECT_FALSE((Baud<16'000'000U, 921'600U>::kBaudWithinTolerance));
  // 1 Mbaud with BRR 16 (an exact 16 MHz): 1 % fast at 16.16 MHz is the bound, 16.17 MHz beyond.
  EXPECT_TRUE((BaudConfigurable<16'160'000U, 1'000'000U>));
  EXPECT_FALSE((BaudConfigurable<16'170'000U, 1'000'000U>));
}

TEST(UsartDmaSink, FirstWriteStartsATransferOfExactlyThoseBytes) {
  FakeRegisterFile::reset();
  Sink sink;
  sink.init<170'000'000U, 921'600U>();
  FakeRegisterFile::active().log.clear();
  const auto data = bytes(1);
  EXPECT_EQ(sink.write(data), data.size());
  const auto writes = FakeRegisterFile::active().writes();
  ASSERT_EQ(writes.size(), 5U);
  EXPECT_EQ(writes[0], (Access{Access::Kind::kWrite, kCcr1, 0U}));  // channel off
  EXPECT_EQ(writes[1].address, 0x4002'0004U);                       // IFCR: clear ch1 flags
  EXPECT_EQ(writes[1].value, 0xFU);
  EXPECT_EQ(writes[2].address, kCmar1);
  EXPECT_EQ(writes[3], (Access{Access::Kind::kWrite, kCndtr1, 8U}));
  EXPECT_EQ(writes[4].address, kCcr1);
  EXPECT_EQ(writes[4].value & 0x91U, 0x91U);  // EN, DIR = memory to peripheral, MINC
  const std::byte* sent = sink.buffer(0);
  EXPECT_EQ(writes[2].value, static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(sent)));
  for (std::size_t i = 0; i < data.size(); ++i) EXPECT_EQ(sent[i], data[i]);
}

TEST(UsartDmaSink, WhileDmaIsBusyBytesQueueAndOverflowIsReportedNotHidden) {
  FakeRegisterFile::reset();
  Sink sink;
  sink.init<170'000'000U, 921'600U>();
  sink.write(bytes(1));  // DMA now busy: CNDTR = 8, EN set
  auto& file = FakeRegisterFile::active();
  EXPECT_FALSE(sink.dma_idle());
  file.log.clear();
  EXPECT_EQ(sink.write(bytes(10)), 8U);
  EXPECT_EQ(sink.write(bytes(20)), 8U);
  EXPECT_EQ(sink.write(bytes(30)), 0U);  // 16-byte buffer full: nothing accepted
  for (const Access& a : file.writes()) EXPECT_NE(a.address, kCcr1);  // no restart while busy
  // The DMA finishes: the queued 16 bytes go out from the second buffer.
  file.values[kCndtr1] = 0U;
  sink.service();
  EXPECT_EQ(file.peek(kCndtr1), 16U);
  EXPECT_EQ(file.peek(kCmar1),
            static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(sink.buffer(1))));
  EXPECT_EQ(sink.buffer(1)[0], std::byte{10});
  EXPECT_EQ(sink.buffer(1)[8], std::byte{20});
}

}  // namespace
