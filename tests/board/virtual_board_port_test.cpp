// The virtual board's side of the link: its pty port as the link runtime uses it, and the
// command link's work per batch (command_link.hpp).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <concepts>
#include <memory>
#include <span>
#include <vector>

#include "board_loop.hpp"
#include "command_link.hpp"
#include "nanoservo/app/servo_app.hpp"
#include "nanoservo/closed_loop/loop_setup.hpp"
#include "nanoservo/link/frame_codec.hpp"
#include "nanoservo/link/stream_splitter.hpp"
#include "nanoservo/telemetry/frame_decoder.hpp"
#include "pty_port.hpp"
#include "virtual_stage.hpp"

namespace nanoservo::sim {
namespace {

// The board link's port shape (the link contract's app::LinkPort).
template <class T>
concept LinkPortShape = requires(T port, std::span<std::byte> in, std::span<const std::byte> out) {
  { port.read(in) } -> std::same_as<std::size_t>;
  { port.write(out) } -> std::same_as<std::size_t>;
};
static_assert(LinkPortShape<PtyPort>);

// Nobody on the line: the bytes go nowhere, as from a UART, and are not queued for the next
// client (who would read stale frames, then a gap).
TEST(PtyPort, DropsWhatItSendsWhileNoClientIsConnected) {
  PtyPort port;
  EXPECT_FALSE(port.client_connected());
  const std::array<std::byte, 100> bytes{};
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(port.write(bytes), bytes.size());
  EXPECT_EQ(port.discarded_bytes(), 100000U);
  const int client = ::open(port.path().c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  ASSERT_GE(client, 0);
  EXPECT_TRUE(port.client_connected());
  std::array<std::byte, 64> got{};
  EXPECT_LT(::read(client, got.data(), got.size()), 1);  // nothing queued
  ::close(client);
}

TEST(PtyPort, PassesBytesBothWaysWithAClient) {
  PtyPort port;
  const int client = ::open(port.path().c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  ASSERT_GE(client, 0);
  const std::array<std::byte, 3> hello{std::byte{0}, std::byte{'\n'}, std::byte{0xFF}};
  EXPECT_EQ(port.write(hello), 3U);
  std::array<std::byte, 8> got{};
  ::usleep(10000);
  ASSERT_EQ(::read(client, got.data(), got.size()), 3);
  EXPECT_TRUE(std::equal(hello.begin(), hello.end(), got.begin()));
  ASSERT_EQ(::write(client, hello.data(), hello.size()), 3);
  ::usleep(10000);
  EXPECT_EQ(port.read(got), 3U);
  EXPECT_EQ(port.discarded_bytes(), 0U);
  ::close(client);
  EXPECT_FALSE(port.client_connected());
}

// A port that takes at most `chunk` bytes a call, none while `blocked`; `input` is what the
// host sent.
struct SlowPort {
  std::size_t chunk = 7;
  bool blocked = false;
  std::vector<std::byte> line;
  std::vector<std::byte> input;
  std::size_t read(std::span<std::byte> into) {
    const std::size_t n = std::min(into.size(), input.size());
    std::copy_n(input.begin(), n, into.begin());
    input.erase(input.begin(), input.begin() + static_cast<std::ptrdiff_t>(n));
    return n;
  }
  std::size_t write(std::span<const std::byte> b) {
    if (blocked) return 0;
    const std::size_t n = std::min(chunk, b.size());
    line.insert(line.end(), b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n));
    return n;
  }
};

struct IdleBoard {
  VirtualStage stage = describe_virtual_stage({});
  SimBoard board{stage.loop.plant_setup(), false, hal::kFirmwareUnderflow,
                 closed_loop::dac_latch(stage.loop.input)};
  std::unique_ptr<app::ServoApp<SimBoard, F32>> servo =
      std::make_unique<app::ServoApp<SimBoard, F32>>(board);
  using Link = CommandLink<app::ServoApp<SimBoard, F32>, SlowPort>;
  std::unique_ptr<Link> boot(SlowPort& port) {
    auto link = std::make_unique<Link>(*servo, port, "test");
    EXPECT_EQ(link->boot(closed_loop::servo_config(stage.loop.input)).configure,
              app::AppStatus::kOk);
    return link;
  }
  void batch() {
    for (std::int64_t i = 0; i < kTicksPerBatch; ++i) {
      board.begin_tick();
      servo->on_tick();
      board.end_tick();
    }
  }
};

// The idle board offers a record every 20 ticks (the telemetry channel's default decimation):
// 1 kHz, the rate the virtual-board test expects. A port that takes frames in pieces gets them
// whole and in order; one that takes nothing makes the firmware's ring count what it drops.
TEST(CommandLink, NeverCutsAFrameAndCountsWhatAFullLineDrops) {
  IdleBoard b;
  SlowPort port;
  auto link = b.boot(port);
  for (int i = 0; i < 200; ++i) {
    b.batch();
    link->service();
  }
  telemetry::FrameDecoder decoder;
  std::vector<std::uint32_t> samples;
  decoder.feed(port.line, [&](const telemetry::DecodedFrame& f) {
    samples.push_back(f.sample_index);
    EXPECT_EQ(f.state, 0) << "idle";
  });
  EXPECT_EQ(decoder.stats().bad_cobs + decoder.stats().bad_crc + decoder.stats().bad_format, 0U);
  ASSERT_EQ(samples.size(), 200U);
  EXPECT_EQ(decoder.stats().missing_records, 0U);
  port.blocked = true;
  for (int i = 0; i < 100; ++i) {
    b.batch();
    link->service();
  }
  // 100 records offered: the 64 of the ring and the frame in progress wait, the rest dropped.
  EXPECT_GT(b.servo->telemetry().overflow_count(), 0U);
  EXPECT_LE(b.servo->telemetry().overflow_count(), 100U - 64U);
}

// kServicesPerBatch (command_link.hpp): a largest load-chunk frame (214 bytes, 4 reads of 64)
// is read, executed and answered within the 1 ms batch it arrived in, so an upload of the
// largest blob takes one batch per chunk, not four; and 20 records a batch at decimation 1 go
// out without the ring overflowing.
TEST(CommandLink, AnswersALargestChunkWithinOneBatch) {
  IdleBoard b;
  SlowPort port;
  port.chunk = 4096;
  auto link = b.boot(port);
  std::array<std::byte, link::kMaxCommandLineBytes> line{};
  const std::array<std::byte, link::kMaxChunkBytes> blob{};
  link::LoadBeginRequest begin{static_cast<std::uint32_t>(link::kMaxBlobBytes), 0, {}};
  begin.name.assign("test");
  std::size_t n = link::encode_request(1, link::CommandId::kLoadBegin, begin, line);
  port.input.assign(line.begin(), line.begin() + static_cast<std::ptrdiff_t>(n));
  n = link::encode_request(2, link::CommandId::kLoadChunk, link::LoadChunk{0, blob}, line);
  ASSERT_EQ(n, 214U + 2U);
  port.input.insert(port.input.end(), line.begin(), line.begin() + static_cast<std::ptrdiff_t>(n));
  b.batch();
  link->service();
  link::StreamSplitter splitter;
  std::vector<std::uint16_t> answered;
  splitter.feed(
      port.line, [](const telemetry::DecodedFrame&) {},
      [&](const link::Response& r) {
        EXPECT_EQ(r.header.status, link::Status::kOk) << r.header.sequence;
        answered.push_back(r.header.sequence);
      });
  EXPECT_EQ(answered, (std::vector<std::uint16_t>{1, 2}));
  EXPECT_EQ(link->runtime().upload_received(), link::kMaxChunkBytes);
}

}  // namespace
}  // namespace nanoservo::sim
