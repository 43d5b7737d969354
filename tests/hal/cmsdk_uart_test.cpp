// CMSDK UART (QEMU mps2 console, telemetry and command link): divider, transmit-full handshake,
// non-blocking receive and transmit.
#include "nanoservo/hal/cmsdk/uart.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstddef>
#include <vector>

#include "fake_register_bus.hpp"

namespace {

using namespace nanoservo::hal;
using fake::Access;
using fake::FakeBus;
using fake::FakeRegisterFile;
using Uart = cmsdk::Uart<FakeBus, 0x4000'4000U>;

TEST(CmsdkUart, InitProgramsDividerAndEnablesTransmitter) {
  FakeRegisterFile::reset();
  Uart::init(25'000'000U, 115'200U);
  EXPECT_EQ(FakeRegisterFile::active().peek(0x4000'4010U), 217U);
  EXPECT_EQ(FakeRegisterFile::active().peek(0x4000'4008U), 1U);
  Uart::init(25'000'000U, 25'000'000U);
  EXPECT_EQ(FakeRegisterFile::active().peek(0x4000'4010U), 16U);  // clamped to the minimum
}

TEST(CmsdkUart, WaitsForTransmitterSpaceBeforeEachByte) {
  FakeRegisterFile::reset();
  auto& file = FakeRegisterFile::active();
  file.values[0x4000'4004U] = 1U;  // TX full
  int full_polls = 2;
  file.on_read = [&](std::uintptr_t address) {
    if (address == 0x4000'4004U && full_polls > 0 && --full_polls == 0) file.values[address] = 0;
  };
  Uart::put('A');
  ASSERT_GE(file.log.size(), 3U);
  EXPECT_EQ(file.log.back(), (Access{Access::Kind::kWrite, 0x4000'4000U, 'A'}));
  EXPECT_EQ(file.log[file.log.size() - 2].value & 1U, 0U);  // last poll saw space
}

TEST(CmsdkUart, InitWithReceiveEnablesBothDirections) {
  FakeRegisterFile::reset();
  Uart::init(25'000'000U, 115'200U, true);
  EXPECT_EQ(FakeRegisterFile::active().peek(0x4000'4008U), 3U);  // TX and RX enable
}

// The model of the receiver: a queue of bytes behind the one-byte buffer; reading DATA takes
// the byte and lets the next one in, as the QEMU model does (RXFULL set while one is waiting).
struct ReceiverModel {
  std::vector<std::uint8_t> pending;
  void install(FakeRegisterFile& file) {
    file.on_read = [this, &file](std::uintptr_t address) {
      if (address == 0x4000'4000U && !pending.empty()) {
        file.values[0x4000'4000U] = pending.front();
        pending.erase(pending.begin());
      }
      file.values[0x4000'4004U] = pending.empty() ? 0U : 2U;  // RXFULL
    };
    file.values[0x4000'4004U] = pending.empty() ? 0U : 2U;
  }
};

TEST(CmsdkUart, ReadTakesTheBytesReceivedSoFarAndNeverWaits) {
  FakeRegisterFile::reset();
  auto& file = FakeRegisterFile::active();
  ReceiverModel rx{{0x11, 0x00, 0xFF}};
  rx.install(file);
  std::array<std::byte, 2> two{};
  EXPECT_EQ(Uart::read(two), 2U);  // stops at the span's end
  EXPECT_EQ(two[0], std::byte{0x11});
  EXPECT_EQ(two[1], std::byte{0x00});
  std::array<std::byte, 8> more{};
  EXPECT_EQ(Uart::read(more), 1U);  // stops when RXFULL is clear
  EXPECT_EQ(more[0], std::byte{0xFF});
  file.log.clear();
  EXPECT_EQ(Uart::read(more), 0U);
  ASSERT_EQ(file.log.size(), 1U);  // one STATE poll, DATA never read when nothing is there
  EXPECT_EQ(file.log[0], (Access{Access::Kind::kRead, 0x4000'4004U, 0U}));
}

TEST(CmsdkUart, WriteSomeStopsWhenTheTransmitterIsFull) {
  FakeRegisterFile::reset();
  auto& file = FakeRegisterFile::active();
  int room = 2;  // the transmitter takes two bytes, then reports full
  file.on_write = [&](std::uintptr_t address, std::uint32_t) {
    if (address == 0x4000'4000U && --room == 0) file.values[0x4000'4004U] = 1U;
  };
  const std::array<std::byte, 4> bytes{std::byte{1}, std::byte{2}, std::byte{3}, std::byte{4}};
  EXPECT_EQ(Uart::write_some(bytes), 2U);
  std::vector<std::uint32_t> sent;
  for (const Access& a : file.writes())
    if (a.address == 0x4000'4000U) sent.push_back(a.value);
  EXPECT_EQ(sent, (std::vector<std::uint32_t>{1, 2}));
  EXPECT_EQ(Uart::write_some(bytes), 0U);  // still full: nothing taken, no wait
}

}  // namespace
