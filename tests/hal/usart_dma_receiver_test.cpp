// USART2 reception by DMA1 channel 2 into a circular ring, and the link port that pairs it with
// the transmit sink: set-up order and registers, bytes in order across the wrap, non-blocking
// reads, overrun and line errors counted and cleared, an overwritten ring detected and dropped.
// The fake DMA (DmaModel) writes into the ring, counts CNDTR down and reloads it, and raises the
// half-transfer and transfer-complete flags as RM0440 describes them.
#include "nanoservo/hal/stm32g4/usart_dma_receiver.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "fake_register_bus.hpp"
#include "nanoservo/app/board.hpp"
#include "nanoservo/hal/stm32g4/usart_dma_port.hpp"
#include "nanoservo/hal/stm32g4/usart_dma_sink.hpp"

namespace {

using namespace nanoservo::hal;
using fake::FakeBus;
using fake::FakeRegisterFile;
namespace g4 = stm32g4;

constexpr std::size_t kRing = 64;
using Receiver = g4::UsartDmaReceiver<FakeBus, g4::kUsart2Base, g4::kDma1Base, 2,
                                      g4::dmamux::kRequestUsart2Rx, kRing>;
using Sink =
    g4::UsartDmaSink<FakeBus, g4::kUsart2Base, g4::kDma1Base, 1, g4::dmamux::kRequestUsart2Tx, 16>;
using Port = g4::UsartDmaPort<Sink, Receiver>;
static_assert(nanoservo::app::LinkPort<Port>);

constexpr std::uintptr_t kDmaIsr = 0x4002'0000U;
constexpr std::uintptr_t kDmaIfcr = 0x4002'0004U;
constexpr std::uintptr_t kCcr2 = 0x4002'001CU;
constexpr std::uintptr_t kCndtr2 = 0x4002'0020U;
constexpr std::uintptr_t kCpar2 = 0x4002'0024U;
constexpr std::uintptr_t kCmar2 = 0x4002'0028U;
constexpr std::uintptr_t kMuxChannel1 = 0x4002'0804U;  // DMAMUX1 channel 1 feeds DMA1 channel 2
constexpr std::uintptr_t kUsartCr1 = g4::kUsart2Base + 0x00;
constexpr std::uintptr_t kUsartCr3 = g4::kUsart2Base + 0x08;
constexpr std::uintptr_t kUsartIsr = g4::kUsart2Base + 0x1C;
constexpr std::uintptr_t kUsartIcr = g4::kUsart2Base + 0x20;
constexpr std::uint32_t kHt2 = 1U << 6;  // HTIF2
constexpr std::uint32_t kTc2 = 1U << 5;  // TCIF2

// The fake register file with write-1-to-clear flag registers, and the DMA channel's side.
class DmaModel {
 public:
  explicit DmaModel(Receiver& receiver) : receiver_(receiver) {
    FakeRegisterFile::active().on_write = [](std::uintptr_t address, std::uint32_t value) {
      auto& file = FakeRegisterFile::active();
      if (address == kDmaIfcr) file.values[kDmaIsr] &= ~value;
      if (address == kUsartIcr) file.values[kUsartIsr] &= ~value;
    };
  }
  // The USART received `bytes`; the DMA moves each into the ring.
  void receive(std::span<const std::uint8_t> bytes) {
    auto& file = FakeRegisterFile::active();
    for (const std::uint8_t b : bytes) {
      receiver_.ring()[position_] = std::byte{b};
      position_ = (position_ + 1) % kRing;
      if (position_ == kRing / 2) file.values[kDmaIsr] |= kHt2;
      if (position_ == 0) file.values[kDmaIsr] |= kTc2;
      file.values[kCndtr2] = static_cast<std::uint32_t>(kRing - position_);
    }
  }

 private:
  Receiver& receiver_;
  std::size_t position_ = 0;
};

std::vector<std::uint8_t> counting(std::size_t n, std::uint8_t first) {
  std::vector<std::uint8_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::uint8_t>(first + i);
  return v;
}

std::vector<std::uint8_t> read_all(Receiver& rx, std::size_t chunk) {
  std::vector<std::uint8_t> out;
  std::array<std::byte, kRing> buffer{};
  for (;;) {
    const std::size_t n = rx.read(std::span<std::byte>(buffer.data(), chunk));
    for (std::size_t i = 0; i < n; ++i) out.push_back(static_cast<std::uint8_t>(buffer[i]));
    if (n == 0) return out;
  }
}

TEST(UsartDmaReceiver, InitProgramsACircularChannelFromRdrBeforeEnablingReception) {
  FakeRegisterFile::reset();
  Sink sink;
  sink.init<170'000'000U, 921'600U>();
  Receiver rx;
  rx.init();
  const auto& file = FakeRegisterFile::active();
  EXPECT_EQ(file.peek(kMuxChannel1), 26U);     // USART2_RX (RM0440 Table 91)
  EXPECT_EQ(file.peek(kCpar2), 0x4000'4424U);  // USART2_RDR
  EXPECT_EQ(file.peek(kCmar2),
            static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(rx.ring())));
  EXPECT_EQ(file.peek(kCndtr2), kRing);
  const std::uint32_t ccr = file.peek(kCcr2);
  EXPECT_EQ(ccr & 0x1U, 0x1U);                             // EN
  EXPECT_EQ(ccr & 0x10U, 0U);                              // DIR = 0: peripheral to memory
  EXPECT_EQ(ccr & 0xA0U, 0xA0U);                           // CIRC, MINC
  EXPECT_EQ(ccr & 0xF00U, 0U);                             // 8-bit peripheral and memory
  EXPECT_EQ(file.peek(kUsartCr3), (1U << 6) | (1U << 7));  // DMAR added, DMAT kept
  EXPECT_EQ(file.peek(kUsartCr3) & (3U << 12), 0U);        // OVRDIS = DDRE = 0
  EXPECT_EQ(file.peek(kUsartCr1), 0xDU);                   // UE | RE | TE
  // The channel is enabled before the receiver: no byte can arrive without its channel.
  std::size_t channel_on = 0;
  std::size_t receiver_on = 0;
  for (std::size_t i = 0; i < file.log.size(); ++i) {
    const auto& a = file.log[i];
    if (a.kind == fake::Access::Kind::kRead) continue;
    if (a.address == kCcr2 && (a.value & 1U) != 0U) channel_on = i;
    if (a.address == kUsartCr1 && (a.value & (1U << 2)) != 0U) receiver_on = i;
  }
  EXPECT_LT(channel_on, receiver_on);
}

TEST(UsartDmaReceiver, ReadIsNonBlockingAndEmptyBeforeAnyByte) {
  FakeRegisterFile::reset();
  Receiver rx;
  rx.init();
  std::array<std::byte, 8> buffer{};
  EXPECT_EQ(rx.read(buffer), 0U);
  EXPECT_EQ(rx.overruns() + rx.line_errors() + rx.ring_overruns(), 0U);
}

TEST(UsartDmaReceiver, BytesComeOutInOrderAcrossTheWrapInChunksOfTheCallersSize) {
  FakeRegisterFile::reset();
  Receiver rx;
  rx.init();
  DmaModel dma(rx);
  const auto first = counting(40, 1);
  dma.receive(first);
  EXPECT_EQ(read_all(rx, 7), first);
  const auto second = counting(50, 100);  // ends past the wrap: positions 40..63, 0..25
  dma.receive(second);
  EXPECT_EQ(read_all(rx, 64), second);
  EXPECT_EQ(rx.ring_overruns(), 0U);
}

TEST(UsartDmaReceiver, AReaderThatKeepsUpLosesNothingOverManyLaps) {
  FakeRegisterFile::reset();
  Receiver rx;
  rx.init();
  DmaModel dma(rx);
  std::mt19937 random(7);
  std::vector<std::uint8_t> sent;
  std::vector<std::uint8_t> got;
  for (int round = 0; round < 400; ++round) {
    // Up to a quarter ring between reads, taken out by one read of 1..64 bytes and a full
    // drain every third round: the backlog stays below the ring's 63 usable bytes.
    const auto bytes = counting(random() % (kRing / 4), static_cast<std::uint8_t>(sent.size()));
    dma.receive(bytes);
    sent.insert(sent.end(), bytes.begin(), bytes.end());
    std::array<std::byte, kRing> buffer{};
    const std::size_t chunk = 1 + random() % kRing;
    const std::size_t n = rx.read(std::span<std::byte>(buffer.data(), chunk));
    for (std::size_t i = 0; i < n; ++i) got.push_back(static_cast<std::uint8_t>(buffer[i]));
    if (round % 3 == 0) {
      const auto rest = read_all(rx, kRing);
      got.insert(got.end(), rest.begin(), rest.end());
    }
  }
  const auto rest = read_all(rx, kRing);
  got.insert(got.end(), rest.begin(), rest.end());
  EXPECT_GT(sent.size(), 20 * kRing);
  EXPECT_EQ(got, sent);
  EXPECT_EQ(rx.ring_overruns(), 0U);
}

TEST(UsartDmaReceiver, AWholeLapUnreadIsCountedAndTheStaleBacklogDropped) {
  FakeRegisterFile::reset();
  Receiver rx;
  rx.init();
  DmaModel dma(rx);
  dma.receive(counting(10, 1));
  EXPECT_EQ(read_all(rx, 64).size(), 10U);
  // 74 bytes while the main loop is blocked: CNDTR alone says 10 arrived, the flags say more.
  dma.receive(counting(kRing + 10, 50));
  std::array<std::byte, kRing> buffer{};
  EXPECT_EQ(rx.read(buffer), 0U);
  EXPECT_EQ(rx.ring_overruns(), 1U);
  // Reception resumes with the next byte.
  const auto after = counting(5, 200);
  dma.receive(after);
  EXPECT_EQ(read_all(rx, 64), after);
  EXPECT_EQ(rx.ring_overruns(), 1U);
}

TEST(UsartDmaReceiver, ABacklogOverwrittenWithoutAFullLapIsDetected) {
  FakeRegisterFile::reset();
  Receiver rx;
  rx.init();
  DmaModel dma(rx);
  dma.receive(counting(40, 1));
  std::array<std::byte, 8> small{};
  EXPECT_EQ(rx.read(small), 8U);   // 32 bytes left unread
  dma.receive(counting(40, 100));  // 32 + 40 > 64: the oldest unread bytes are overwritten
  EXPECT_EQ(rx.read(small), 0U);
  EXPECT_EQ(rx.ring_overruns(), 1U);
}

TEST(UsartDmaReceiver, AFullRingWithNothingOverwrittenStillFitsOneByteLess) {
  FakeRegisterFile::reset();
  Receiver rx;
  rx.init();
  DmaModel dma(rx);
  const auto bytes = counting(kRing - 1, 1);  // the ring holds kRing - 1 unread bytes
  dma.receive(bytes);
  EXPECT_EQ(read_all(rx, 64), bytes);
  EXPECT_EQ(rx.ring_overruns(), 0U);
}

TEST(UsartDmaReceiver, OverrunAndLineErrorsAreCountedAndCleared) {
  FakeRegisterFile::reset();
  Receiver rx;
  rx.init();
  DmaModel dma(rx);
  auto& file = FakeRegisterFile::active();
  file.values[kUsartIsr] = (1U << 3) | (1U << 7);  // ORE, and TXE which is not an error
  std::array<std::byte, 8> buffer{};
  rx.read(buffer);
  EXPECT_EQ(rx.overruns(), 1U);
  EXPECT_EQ(rx.line_errors(), 0U);
  EXPECT_EQ(file.peek(kUsartIsr), 1U << 7);        // ORECF written, TXE untouched
  file.values[kUsartIsr] = (1U << 1) | (1U << 2);  // FE and NE in one byte
  rx.read(buffer);
  EXPECT_EQ(rx.line_errors(), 1U);
  EXPECT_EQ(file.peek(kUsartIsr), 0U);
  rx.read(buffer);  // cleared: not counted again
  EXPECT_EQ(rx.overruns(), 1U);
  EXPECT_EQ(rx.line_errors(), 1U);
}

TEST(UsartDmaPort, WritesGoToTheTransmitSinkPartlyAndReadsKickItsNextBuffer) {
  FakeRegisterFile::reset();
  Port port;
  port.init<170'000'000U, 921'600U>();
  DmaModel dma(port.receiver());
  auto& file = FakeRegisterFile::active();
  std::array<std::byte, 24> out{};
  EXPECT_EQ(port.write(out), 16U);  // the DMA takes buffer 0; 8 of 24 did not fit
  EXPECT_EQ(port.write(std::span<const std::byte>(out.data(), 8)), 8U);  // queued in buffer 1
  constexpr std::uintptr_t kCndtr1 = 0x4002'000CU;
  EXPECT_EQ(file.peek(kCndtr1), 16U);
  file.values[kCndtr1] = 0U;  // the first transfer ends
  const auto in = counting(3, 9);
  dma.receive(in);
  std::array<std::byte, 8> buffer{};
  EXPECT_EQ(port.read(buffer), 3U);
  EXPECT_EQ(buffer[2], std::byte{11});
  EXPECT_EQ(file.peek(kCndtr1), 8U);  // read() started the queued 8 bytes
}

}  // namespace
