// The flood: commands and malformed frames written as fast as the pty takes them (QEMU delivers
// a byte whenever the UART has read the last one, hal/include/nanoservo/hal/cmsdk/uart.hpp) for
// 3 s of simulated time while the board tracks; the supervisor records no overrun, the board
// keeps answering and keeps tracking, and every malformed frame is counted where it belongs.
#include <cstdio>
#include <vector>

#include "board_session.hpp"
#include "checks.hpp"
#include "nanoservo/telemetry/cobs.hpp"

namespace nanoservo::qemu_board {
namespace {

constexpr std::uint8_t kTracking = 2;
constexpr std::uint32_t kFloodSamples = 60'000;  // 3 s at 20 kHz: some 270 bursts, 100 kB

void append_command(std::vector<std::byte>& out, std::uint16_t sequence, std::uint8_t id,
                    std::uint8_t version) {
  std::array<std::byte, link::kMaxCommandLineBytes> line{};
  const std::size_t n =
      link::encode_command({sequence, id, version}, std::span<const std::byte>{}, line);
  out.insert(out.end(), line.begin(), line.begin() + static_cast<std::ptrdiff_t>(n));
}

// A status command whose CRC has one bit flipped, COBS-encoded again.
void append_corrupt_crc(std::vector<std::byte>& out, std::uint16_t sequence) {
  std::vector<std::byte> line;
  append_command(line, sequence, static_cast<std::uint8_t>(link::CommandId::kStatus), 1);
  std::array<std::byte, link::kMaxCommandFrameBytes> frame{};
  const std::ptrdiff_t n =
      telemetry::cobs::decode(std::span<const std::byte>(line.data(), line.size() - 1), frame);
  frame[static_cast<std::size_t>(n) - 1] ^= std::byte{0x01};
  std::array<std::byte, link::kMaxCommandLineBytes> encoded{};
  const std::size_t m = telemetry::cobs::encode(
      std::span<const std::byte>(frame.data(), static_cast<std::size_t>(n)), encoded);
  out.insert(out.end(), encoded.begin(), encoded.begin() + static_cast<std::ptrdiff_t>(m));
  out.push_back(std::byte{0});
}

// One burst: what each part of it must be counted as (README.md of firmware/link, "Frames").
struct Burst {
  std::vector<std::byte> bytes;
  std::uint32_t valid = 0, bad_crc = 0, bad_cobs = 0, bad_version = 0, oversized = 0;
};

Burst make_burst(std::uint16_t sequence) {
  Burst b;
  append_command(b.bytes, sequence, static_cast<std::uint8_t>(link::CommandId::kStatus), 1);
  append_command(b.bytes, sequence + 1, static_cast<std::uint8_t>(link::CommandId::kHello), 1);
  append_command(b.bytes, sequence + 2, 0x7F, 1);  // unknown id: a bad request, answered
  b.valid = 3;
  append_command(b.bytes, sequence + 3, static_cast<std::uint8_t>(link::CommandId::kStatus), 2);
  b.bad_version = 1;
  append_corrupt_crc(b.bytes, sequence + 4);
  b.bad_crc = 1;
  for (const int x : {0x10, 0x01, 0x00})
    b.bytes.push_back(static_cast<std::byte>(x));  // code runs past
  b.bad_cobs = 1;
  for (int i = 0; i < 300; ++i) b.bytes.push_back(static_cast<std::byte>(1 + i % 255));
  b.bytes.push_back(std::byte{0});
  b.oversized = 1;
  return b;
}

bool arm_tracking(LinkClient& client, const Options& o) {
  bool ok = check(load_controller(client, o.controller.string()), "paper-50hz accepted");
  const auto configured =
      client.request(link::CommandId::kConfigure,
                     scenario_configuration(numeric_of(o.launch.machine)), kAnswerTimeout);
  ok = check(configured && configured->header.status == link::Status::kOk, "configure") && ok;
  const auto armed =
      client.request(link::CommandId::kArm, std::span<const std::byte>{}, kAnswerTimeout);
  ok = check(armed && armed->header.status == link::Status::kOk, "arm") && ok;
  const auto s = wait_samples(client, 20'000, kTracking);
  return check(s && s->state == kTracking, "tracking before the flood") && ok;
}

}  // namespace

int run_flood(const Options& o) {
  QemuProcess qemu(o.launch);
  LinkClient client(qemu.pty());
  if (!arm_tracking(client, o)) return 1;
  const auto before = status(client);
  if (!check(before.has_value(), "status before the flood")) return 1;
  print_status("before", *before);
  Burst burst = make_burst(0xF000);  // apart from the client's own sequence numbers
  std::uint64_t bytes = 0, bursts = 0;
  std::optional<link::StatusInfo> now = before;
  while (now && now->sample_index - before->sample_index < kFloodSamples) {
    for (int i = 0; i < 16; ++i, ++bursts) client.write_raw(burst.bytes);
    bytes += 16 * burst.bytes.size();
    now = status(client);  // also the flood's clock: the board's sample index
  }
  if (!check(now.has_value(), "the board answers status after the flood")) return 1;
  print_status("after", *now);
  const double seconds = (now->sample_index - before->sample_index) / kLoopRateHz;
  std::printf(
      "flood: %llu bursts, %llu bytes in %.2f s of simulated time = %.0f bytes/s "
      "(115200 baud carries 11520)\n",
      static_cast<unsigned long long>(bursts), static_cast<unsigned long long>(bytes), seconds,
      static_cast<double>(bytes) / seconds);
  const link::LinkCounters& a = before->link;
  const link::LinkCounters& b = now->link;
  bool ok = check(now->overruns == before->overruns, "no overrun during the flood");
  ok = check(now->state == kTracking && now->fault_count == 0, "still tracking, no fault") && ok;
  ok = check(b.bad_crc - a.bad_crc == bursts * burst.bad_crc, "every corrupt CRC counted") && ok;
  ok = check(b.bad_cobs - a.bad_cobs == bursts * burst.bad_cobs, "every bad COBS counted") && ok;
  ok = check(b.bad_version - a.bad_version == bursts * burst.bad_version,
             "every other-version frame counted") &&
       ok;
  ok =
      check(b.oversized - a.oversized == bursts * burst.oversized, "every oversized counted") && ok;
  // + the status requests between the flood's rounds (one per round, the last one included).
  ok = check(b.frames_ok - a.frames_ok >= bursts * burst.valid, "every valid frame executed") && ok;
  ok = check(bytes >= static_cast<std::uint64_t>(11520.0 * seconds),
             "flooded at least at the 115200-baud line rate") &&
       ok;
  return ok ? 0 : 1;
}

}  // namespace nanoservo::qemu_board
