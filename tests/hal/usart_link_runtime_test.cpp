// The NUCLEO's command link end to end on the host: link::BoardRuntime over the USART2 port
// (UsartDmaPort: the receive ring and the transmit sink against the fake register file), with
// a model of both DMA channels. Commands arrive in DMA bursts, split anywhere, across the
// ring's wrap; responses and telemetry leave through the sink's two buffers, which take fewer
// bytes than offered while a transfer runs; a flood while the main loop is blocked overwrites
// the ring, and the link resynchronizes at the next frame.
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "fake_register_bus.hpp"
#include "link_runtime_bench.hpp"
#include "nanoservo/hal/stm32g4/usart_dma_port.hpp"
#include "nanoservo/hal/stm32g4/usart_dma_receiver.hpp"
#include "nanoservo/hal/stm32g4/usart_dma_sink.hpp"

namespace {

using namespace nanoservo;
using hal::fake::FakeBus;
using hal::fake::FakeRegisterFile;
namespace g4 = hal::stm32g4;

constexpr std::size_t kRing = 256;
using Receiver = g4::UsartDmaReceiver<FakeBus, g4::kUsart2Base, g4::kDma1Base, 2,
                                      g4::dmamux::kRequestUsart2Rx, kRing>;
using Sink =
    g4::UsartDmaSink<FakeBus, g4::kUsart2Base, g4::kDma1Base, 1, g4::dmamux::kRequestUsart2Tx, 64>;
using Port = g4::UsartDmaPort<Sink, Receiver>;
using Runtime = link::BoardRuntime<test::LinkApp, Port, test::MemoryStore>;

constexpr std::uintptr_t kDmaIsr = 0x4002'0000U;
constexpr std::uintptr_t kDmaIfcr = 0x4002'0004U;
constexpr std::uintptr_t kCcr1 = 0x4002'0008U;
constexpr std::uintptr_t kCndtr1 = 0x4002'000CU;
constexpr std::uintptr_t kCmar1 = 0x4002'0014U;
constexpr std::uintptr_t kCndtr2 = 0x4002'0020U;
constexpr std::uint32_t kHt2 = 1U << 6;
constexpr std::uint32_t kTc2 = 1U << 5;

// The board: ServoApp on the fake board, the runtime on the USART port; and both DMA channels.
struct UsartLink {
  test::FakeBoard board;
  std::unique_ptr<test::LinkApp> app = std::make_unique<test::LinkApp>(board);
  Port port;
  test::MemoryStore store;
  std::unique_ptr<Runtime> runtime;
  std::size_t rx_position = 0;
  std::vector<std::byte> sent;  // what the transmit DMA put on the line
  std::size_t in_flight = 0;    // bytes of the running transmit transfer, not yet on the line
  link::StreamSplitter splitter;
  std::size_t read_offset = 0;
  std::vector<link::Response> responses;
  std::size_t telemetry_frames = 0;

  explicit UsartLink(bool telemetry = true) {
    FakeRegisterFile::reset();
    port.init<170'000'000U, 921'600U>();
    FakeRegisterFile::active().on_write = [this](std::uintptr_t address, std::uint32_t value) {
      auto& file = FakeRegisterFile::active();
      if (address == kDmaIfcr) file.values[kDmaIsr] &= ~value;
      if (address == kCcr1 && (value & 1U) != 0U) start_transmit();
    };
    board.encoder_.sample = {test::kRestCount, true, false};
    runtime = std::make_unique<Runtime>(*app, port, store, "nanoservo nucleo-g474re");
    app::ServoConfig config = test::link_board_config();
    config.telemetry.enabled = telemetry;
    static_cast<void>(runtime->boot(config));
  }

  void start_transmit() {
    const std::uint32_t cmar = FakeRegisterFile::active().peek(kCmar1);
    const std::byte* buffer = port.transmitter().buffer(0);
    if (cmar != static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(buffer))) {
      buffer = port.transmitter().buffer(1);
    }
    in_flight = FakeRegisterFile::active().peek(kCndtr1);
    sent.insert(sent.end(), buffer, buffer + in_flight);
  }
  // The running transmit transfer ends (the line took its bytes).
  void transmit_done() {
    FakeRegisterFile::active().values[kCndtr1] = 0U;
    in_flight = 0;
  }

  // The host's bytes arrive on RX; the DMA moves each into the ring.
  void receive(std::span<const std::byte> bytes) {
    auto& file = FakeRegisterFile::active();
    for (const std::byte b : bytes) {
      port.receiver().ring()[rx_position] = b;
      rx_position = (rx_position + 1) % kRing;
      if (rx_position == kRing / 2) file.values[kDmaIsr] |= kHt2;
      if (rx_position == 0) file.values[kDmaIsr] |= kTc2;
      file.values[kCndtr2] = static_cast<std::uint32_t>(kRing - rx_position);
    }
  }

  // One control tick and one main-loop pass; the line takes the running transfer after it.
  void pass() {
    app->on_tick();
    runtime->service(app->sample_index());
    transmit_done();
    const std::span<const std::byte> fresh(sent.data() + read_offset, sent.size() - read_offset);
    read_offset = sent.size();
    splitter.feed(
        fresh, [&](const telemetry::DecodedFrame&) { ++telemetry_frames; },
        [&](const link::Response& r) { responses.push_back(r); });
  }

  std::vector<std::byte> command(std::uint16_t sequence, link::CommandId id) {
    return test::command_frame(sequence, id);
  }
};

TEST(UsartLinkRuntime, HelloTravelsThroughTheReceiveRingAndTheTransmitSink) {
  UsartLink link;
  link.receive(link.command(7, link::CommandId::kHello));
  for (int i = 0; i < 20 && link.responses.empty(); ++i) link.pass();
  ASSERT_EQ(link.responses.size(), 1U);
  EXPECT_EQ(link.responses[0].header.sequence, 7);
  EXPECT_EQ(link.responses[0].header.status, link::Status::kOk);
  link::HelloInfo hello;
  ASSERT_TRUE(link::decode_message(link.responses[0].payload(), hello));
  EXPECT_EQ(hello.firmware_id.view(), "nanoservo nucleo-g474re");
  EXPECT_EQ(hello.controller_loaded, 0);
  EXPECT_EQ(link.app->supervisor().state(), supervisor::State::kIdle);
  EXPECT_EQ(link.port.receiver().ring_overruns() + link.port.receiver().overruns(), 0U);
}

TEST(UsartLinkRuntime, AResponseLongerThanOneTransmitBufferLeavesWithNothingElseToWrite) {
  UsartLink link(false);  // no telemetry: nothing but the response is ever written
  link.receive(link.command(3, link::CommandId::kStatus));
  // The 118-byte status fills both 64-byte buffers; the second leaves when the first is done,
  // started by the runtime's next read.
  for (int i = 0; i < 20 && link.responses.empty(); ++i) link.pass();
  ASSERT_EQ(link.responses.size(), 1U);
  EXPECT_EQ(link.responses[0].header.sequence, 3);
  EXPECT_EQ(link.telemetry_frames, 0U);
}

TEST(UsartLinkRuntime, CommandsSplitIntoBurstsAcrossTheWrapAreEachAnsweredOnceInOrder) {
  UsartLink link;
  std::vector<std::byte> stream;
  for (std::uint16_t s = 1; s <= 100; ++s) {
    const auto frame = link.command(s, s % 2 ? link::CommandId::kStatus : link::CommandId::kHello);
    stream.insert(stream.end(), frame.begin(), frame.end());
  }
  ASSERT_GT(stream.size(), 4 * kRing);  // the ring wraps several times
  // Bursts of 1..9 bytes between main-loop passes, cutting frames anywhere: about as fast as
  // the runtime answers (one command a pass, a 118-byte status takes two 64-byte buffers).
  std::size_t at = 0;
  for (std::size_t burst = 1; at < stream.size(); burst = burst % 9 + 1) {
    const std::size_t n = std::min(burst, stream.size() - at);
    link.receive(std::span<const std::byte>(stream.data() + at, n));
    at += n;
    link.pass();
  }
  for (int i = 0; i < 200 && link.responses.size() < 100; ++i) link.pass();
  ASSERT_EQ(link.responses.size(), 100U);
  for (std::uint16_t s = 1; s <= 100; ++s) EXPECT_EQ(link.responses[s - 1].header.sequence, s);
  EXPECT_EQ(link.runtime->counters().frames_ok, 100U);
  EXPECT_EQ(link.port.receiver().ring_overruns(), 0U);
}

TEST(UsartLinkRuntime, ResponsesAndTelemetryLeaveWholeThroughTheBusyTransmitBuffers) {
  UsartLink link;
  // Telemetry on (link_board_config: every 20th sample), the transmit DMA slow: it takes a
  // buffer only every third pass, so the port accepts fewer bytes than the runtime offers.
  std::size_t statuses = 0;
  for (int i = 0; i < 3000; ++i) {
    if (i % 100 == 0) {
      link.receive(link.command(static_cast<std::uint16_t>(i), link::CommandId::kStatus));
      ++statuses;
    }
    link.app->on_tick();
    link.runtime->service(link.app->sample_index());
    if (i % 3 == 0) link.transmit_done();
    const std::span<const std::byte> fresh(link.sent.data() + link.read_offset,
                                           link.sent.size() - link.read_offset);
    link.read_offset = link.sent.size();
    link.splitter.feed(
        fresh, [&](const telemetry::DecodedFrame&) { ++link.telemetry_frames; },
        [&](const link::Response& r) { link.responses.push_back(r); });
  }
  EXPECT_EQ(link.responses.size(), statuses);
  EXPECT_GT(link.telemetry_frames, 100U);
  // No frame was cut: the host's decoder saw no bad frame.
  EXPECT_EQ(link.splitter.counters().bad_cobs + link.splitter.counters().bad_crc, 0U);
}

TEST(UsartLinkRuntime, AFloodWhileTheMainLoopIsBlockedIsDroppedAndTheLinkResynchronizes) {
  UsartLink link;
  // More than a ring of frames arrives while the main loop does not read (a flash save).
  std::vector<std::byte> flood;
  for (std::uint16_t s = 1; flood.size() < kRing + 40; ++s) {
    const auto frame = link.command(s, link::CommandId::kStatus);
    flood.insert(flood.end(), frame.begin(), frame.end());
  }
  link.receive(flood);
  for (int i = 0; i < 50; ++i) link.pass();
  EXPECT_EQ(link.port.receiver().ring_overruns(), 1U);
  const std::size_t answered = link.responses.size();
  EXPECT_EQ(answered, 0U);  // the whole overwritten backlog is dropped, nothing half-read runs
  // The next command after the flood is answered.
  link.receive(link.command(999, link::CommandId::kHello));
  for (int i = 0; i < 20 && link.responses.size() == answered; ++i) link.pass();
  ASSERT_EQ(link.responses.size(), answered + 1);
  EXPECT_EQ(link.responses.back().header.sequence, 999);
  EXPECT_EQ(link.app->supervisor().state(), supervisor::State::kIdle);
}

}  // namespace
