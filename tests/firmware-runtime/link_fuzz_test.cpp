// The command path under 10^6 random and mutated frames (firmware/link/README.md, "Frames"):
// random bytes, bit flips and truncations of valid frames, frames whose CRC no longer matches,
// and runs of 253 or more non-zero bytes (the COBS 0xFF block path and the oversized path).
// None may crash, answer, or change anything: the app's configuration, state, controller and
// the upload in progress are the same after each. Frames with a good CRC and random contents
// must each get exactly one answer with their sequence number. Also built with AddressSanitizer
// and UndefinedBehaviorSanitizer (tests/firmware-runtime/CMakeLists.txt).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "link_runtime_bench.hpp"

namespace {

using namespace nanoservo;
using link::CommandId;
using test::LinkBench;

constexpr std::size_t kInvalidFrames = 1'000'000;
constexpr std::size_t kResealedFrames = 100'000;

// Everything a command could change.
struct Snapshot {
  std::vector<std::byte> config;
  std::uint16_t channel_mask = 0;
  std::uint32_t decimation = 0;
  bool telemetry_enabled = false;
  supervisor::State state{};
  supervisor::FaultCode fault{};
  std::uint32_t fault_count = 0;
  std::uint32_t generation = 0;
  std::uint32_t rejected = 0;
  bool upload_active = false;
  std::uint32_t upload_received = 0;
  std::uint32_t uploads_abandoned = 0;
  std::uint32_t frames_ok = 0;
  std::uint32_t crc = 0;
  std::size_t device_bytes = 0;

  bool operator==(const Snapshot&) const = default;
};

Snapshot snapshot(const LinkBench& bench) {
  Snapshot s;
  const app::ServoConfig& c = bench.app->config();
  s.config = test::payload_of(link::request_from(c, bench.runtime->watchdog_ms()));
  s.channel_mask = c.telemetry.channel_mask;
  s.decimation = c.telemetry.decimation;
  s.telemetry_enabled = c.telemetry.enabled;
  s.state = bench.app->supervisor().state();
  s.fault = bench.app->supervisor().latched_fault();
  s.fault_count = bench.app->supervisor().fault_count();
  s.generation = bench.app->coefficient_generation();
  s.rejected = bench.app->rejected_blobs();
  s.upload_active = bench.runtime->upload_active();
  s.upload_received = bench.runtime->upload_received();
  s.uploads_abandoned = bench.runtime->uploads_abandoned();
  s.frames_ok = bench.runtime->counters().frames_ok;
  s.crc = bench.runtime->controller_crc();
  s.device_bytes = bench.port.from_device.size();
  return s;
}

// Valid lines of every command, the seeds of the mutations.
std::vector<std::vector<std::byte>> valid_lines(const LinkBench& bench,
                                                std::span<const std::byte> blob) {
  std::vector<std::vector<std::byte>> lines;
  std::uint16_t seq = 1;
  for (const CommandId id : {CommandId::kHello, CommandId::kStatus, CommandId::kArm,
                             CommandId::kStop, CommandId::kDisarm, CommandId::kClearFault,
                             CommandId::kLoadCommit, CommandId::kIdentifyStart}) {
    lines.push_back(test::command_frame(seq++, id));
  }
  link::ConfigureRequest c = link::request_from(bench.app->config(), 0);
  c.amplitude_um = 1.0F;
  lines.push_back(test::command_frame(seq++, CommandId::kConfigure, test::payload_of(c)));
  lines.push_back(test::command_frame(seq++, CommandId::kTelemetry,
                                      test::payload_of(link::TelemetryRequest{0xFFFF, 1, 0})));
  lines.push_back(test::command_frame(seq++, CommandId::kLoadBegin,
                                      test::payload_of(test::begin_request(blob, "fuzz"))));
  const identify::PlanHeader plan{0, 2.0F, 0.5F, 0.25F, 15.0F, 30.0F, 0.03F, 2, 0.02F, 8, 0.05F, 2};
  lines.push_back(test::command_frame(seq++, CommandId::kIdentifyPlan,
                                      test::payload_of(link::IdentifyPlanRequest{plan})));
  link::IdentifyFrequencies hz;
  hz.count = 2;
  hz.hz[0] = 20.0F;
  hz.hz[1] = 5000.0F;
  lines.push_back(
      test::command_frame(seq++, CommandId::kIdentifyFrequencies, test::payload_of(hz)));
  lines.push_back(test::command_frame(seq++, CommandId::kIdentifyRead,
                                      test::payload_of(link::IdentifyReadRequest{0})));
  lines.push_back(test::command_frame(
      seq++, CommandId::kLoadChunk,
      test::chunk_payload(
          200, blob.subspan(200, std::min<std::size_t>(link::kMaxChunkBytes, blob.size() - 200)))));
  return lines;
}

class Mutator {
 public:
  Mutator(std::vector<std::vector<std::byte>> seeds) : seeds_(std::move(seeds)) {}

  // One invalid line (ending with a delimiter), of one of the five kinds in turn.
  std::vector<std::byte> next(std::size_t i) {
    switch (i % 5) {
      case 0:
        return random_bytes();
      case 1:
        return flipped();
      case 2:
        return truncated();
      case 3:
        return long_run();
      default:
        return bad_crc();
    }
  }

 private:
  std::size_t below(std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_);
  }
  std::byte any_byte() { return static_cast<std::byte>(below(256)); }
  std::byte non_zero() { return static_cast<std::byte>(1 + below(255)); }
  const std::vector<std::byte>& seed() { return seeds_[below(seeds_.size())]; }

  std::vector<std::byte> random_bytes() {
    std::vector<std::byte> line(1 + below(300));
    for (std::byte& b : line) b = any_byte();
    line.push_back(std::byte{0});
    return line;
  }
  std::vector<std::byte> flipped() {
    std::vector<std::byte> line = seed();
    // 1 to 3 flips at distinct bytes (two flips of one bit would give the valid frame back).
    const std::size_t first = below(line.size());
    const std::size_t flips = 1 + below(3);
    for (std::size_t f = 0; f < flips; ++f) {
      line[(first + f) % line.size()] ^= static_cast<std::byte>(1U << below(8));
    }
    line.push_back(std::byte{0});  // a flipped delimiter must not swallow the next case
    return line;
  }
  std::vector<std::byte> truncated() {
    std::vector<std::byte> line = seed();
    line.resize(below(line.size() - 1));  // at least the delimiter and one byte go
    line.push_back(std::byte{0});
    return line;
  }
  std::vector<std::byte> long_run() {
    std::vector<std::byte> line(253 + below(400));
    for (std::byte& b : line) b = non_zero();
    if (below(2) == 0) line[0] = std::byte{0xFF};  // a full COBS block, then whatever follows
    line.push_back(std::byte{0});
    return line;
  }
  // A COBS-valid frame whose CRC no longer matches: one payload byte changed, re-encoded.
  std::vector<std::byte> bad_crc() {
    const std::vector<std::byte>& line = seed();
    std::vector<std::byte> frame(line.size());
    const std::ptrdiff_t n =
        telemetry::cobs::decode(std::span<const std::byte>(line).first(line.size() - 1), frame);
    frame.resize(static_cast<std::size_t>(n));
    frame[below(frame.size())] ^= non_zero();
    std::vector<std::byte> out(telemetry::cobs::max_encoded_size(frame.size()) + 1);
    out.resize(telemetry::cobs::encode(frame, out));
    out.push_back(std::byte{0});
    return out;
  }

  std::vector<std::vector<std::byte>> seeds_;
  std::mt19937_64 rng_{20260101};
};

// Services until the runtime has read everything the host sent.
void drain_port(LinkBench& bench) {
  for (int i = 0; i < 64 && !bench.port.to_device.empty(); ++i) {
    bench.runtime->service(bench.app->sample_index());
  }
  bench.runtime->service(bench.app->sample_index());
}

TEST(LinkFuzz, InvalidFramesChangeNothing) {
  LinkBench bench;
  const std::vector<std::byte> blob = test::link_blob();
  bench.load(blob, "loaded");
  // An upload in progress, so that a chunk or commit that got through would show.
  ASSERT_EQ(
      bench.host->send(CommandId::kLoadBegin, test::begin_request(blob, "next")).header.status,
      link::Status::kOk);
  ASSERT_EQ(bench.host
                ->send(CommandId::kLoadChunk,
                       test::chunk_payload(0, std::span<const std::byte>(blob).first(200)))
                .header.status,
            link::Status::kOk);
  Mutator mutator(valid_lines(bench, blob));
  const Snapshot before = snapshot(bench);
  std::size_t changed = 0;
  for (std::size_t i = 0; i < kInvalidFrames; ++i) {
    bench.port.send(mutator.next(i));
    drain_port(bench);
    if (!(snapshot(bench) == before)) {
      ++changed;
      ADD_FAILURE() << "case " << i << " (kind " << i % 5 << ") changed the board";
      if (changed > 5) break;
    }
  }
  const link::LinkCounters& c = bench.runtime->counters();
  const std::uint64_t rejected =
      std::uint64_t{c.bad_cobs} + c.bad_crc + c.bad_format + c.bad_version + c.oversized;
  EXPECT_GE(rejected, kInvalidFrames * 9 / 10);  // random cases may split into several frames
  EXPECT_GT(c.oversized, kInvalidFrames / 20);   // the long runs
  EXPECT_GT(c.bad_cobs, 0U);
  // Still answering, with the state of before.
  const link::StatusInfo status = bench.host->status();
  EXPECT_EQ(status.upload_received, 200U);
  EXPECT_EQ(status.coefficient_generation, before.generation);
}

// Frames with a good CRC and random header and payload: the parser and the commands see every
// kind of nonsense. Each gets one answer with its sequence; arming never happens without a
// verified controller, except the open-loop identify mode (which needs none).
TEST(LinkFuzz, ResealedRandomCommandsEachGetOneAnswer) {
  LinkBench bench;
  std::mt19937_64 rng(42);
  auto below = [&](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  const std::array<std::size_t, 8> lengths = {
      0, 2, 5, 7, 9, link::kIdentifyPlanBytes, link::kConfigureRequestBytes, 255};
  std::size_t answered = 0;
  for (std::size_t i = 0; i < kResealedFrames; ++i) {
    const auto sequence = static_cast<std::uint16_t>(i);
    std::vector<std::byte> payload(below(4) == 0 ? below(256) : lengths[below(lengths.size())]);
    for (std::byte& b : payload) b = static_cast<std::byte>(below(4) == 0 ? 0 : below(256));
    const auto command = static_cast<std::uint8_t>(below(4) == 0 ? below(256) : 1 + below(15));
    std::vector<std::byte> line(link::kMaxCommandLineBytes);
    line.resize(link::encode_command({sequence, command, link::kProtocolVersion}, payload, line));
    bench.port.send(line);
    const auto r = bench.host->await_response(16);
    ASSERT_TRUE(r.has_value()) << "case " << i;
    ASSERT_EQ(r->header.sequence, sequence);
    ASSERT_EQ(r->header.command, command);
    ++answered;
    bench.tick();
    const supervisor::State s = bench.app->supervisor().state();
    if (s == supervisor::State::kArming || s == supervisor::State::kTracking) {
      ASSERT_TRUE(bench.app->coefficients_loaded() || bench.app->identifying());
    }
  }
  EXPECT_EQ(answered, kResealedFrames);
  EXPECT_EQ(bench.runtime->counters().frames_ok, kResealedFrames);
}

}  // namespace
