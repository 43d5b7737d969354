// Floods a board's link with commands and malformed frames as fast as its port takes them, for
// a span of the board's own (simulated) time, and checks that every valid command got its one
// response and that the board's state is what it was (board_flood.sh runs it against
// `nanoservo virtual-board --speed X`).
//   valid:     hello, status, and commands the idle board without a controller refuses or that
//              change nothing: arm (no controller), clear-fault (no fault), load-commit (no
//              upload), disarm (idle), an unknown command id; and version-2 frames, which are
//              answered with the firmware's version;
//   malformed: random bytes, valid frames with one bit flipped, a wrong CRC, 300 non-zero bytes
//              (oversized), a COBS code byte that runs past the frame.
// Usage: link_flood PORT SIMULATED_SECONDS
#include <array>
#include <chrono>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "nanoservo/board/link_stream.hpp"
#include "nanoservo/board/serial_port.hpp"
#include "nanoservo/link/frame_codec.hpp"
#include "nanoservo/link/messages.hpp"
#include "nanoservo/link/stream_splitter.hpp"

namespace {

using namespace nanoservo;
using Clock = std::chrono::steady_clock;
using link::CommandId;

struct Flood {
  board::SerialPort port;
  board::LinkStream stream{nullptr, [this](std::span<const std::byte> f) { on_frame(f); }};
  std::map<std::uint16_t, bool> outstanding;     // sequence -> expects version mismatch
  std::map<std::uint16_t, link::Response> kept;  // answers to the status probes
  std::uint16_t next = 1;
  std::uint64_t valid = 0, malformed = 0, answers = 0, unexpected = 0;
  std::uint32_t latest_sample = 0;
  std::uint16_t probe_sequence = 0;

  explicit Flood(const std::string& path) : port(path, 115200) {}

  void on_frame(std::span<const std::byte> f) {
    const link::ParsedResponse p = link::parse_response(f);
    if (p.error != link::FrameError::kNone) {
      ++unexpected;
      return;
    }
    const auto it = outstanding.find(p.header.sequence);
    const bool mismatch = p.header.status == link::Status::kVersionMismatch;
    if (it == outstanding.end() || it->second != mismatch) {
      ++unexpected;
      return;
    }
    outstanding.erase(it);
    ++answers;
    link::StatusInfo s;
    if (p.header.command == static_cast<std::uint8_t>(CommandId::kStatus) &&
        link::decode_message(p.payload, s)) {
      latest_sample = s.sample_index;
      link::Response r;
      r.header = p.header;
      r.size = p.payload.size();
      std::copy(p.payload.begin(), p.payload.end(), r.bytes.begin());
      if (p.header.sequence == probe_sequence) kept[p.header.sequence] = r;
    }
  }

  std::uint16_t sequence() {
    const std::uint16_t s = next++;
    if (next == 0) next = 1;
    return s;
  }

  void append(std::vector<std::byte>& out, std::uint8_t id, std::uint8_t version = 1) {
    std::array<std::byte, link::kMaxCommandLineBytes> line{};
    const std::uint16_t s = sequence();
    const std::size_t n = link::encode_command({s, id, version}, {}, line);
    out.insert(out.end(), line.begin(), line.begin() + static_cast<std::ptrdiff_t>(n));
    outstanding[s] = version != 1;
    ++valid;
  }

  void append_malformed(std::vector<std::byte>& out, std::mt19937& rng) {
    std::array<std::byte, link::kMaxCommandLineBytes> line{};
    const auto kind = rng() % 5;
    std::size_t n = link::encode_command({0xFFFF, 2, 1}, {}, line);  // never sent whole
    if (kind == 0) {                                                 // random bytes
      n = 1 + rng() % 60;
      for (std::size_t i = 0; i < n; ++i) line[i] = static_cast<std::byte>(1 + rng() % 255);
      line[n++] = std::byte{0};
    } else if (kind == 1) {  // one bit flipped, not in the delimiter
      const std::size_t at = rng() % (n - 1);
      line[at] ^= static_cast<std::byte>(1U << (rng() % 8));
      if (line[at] == std::byte{0}) line[at] = std::byte{0x55};
    } else if (kind == 2) {  // wrong CRC
      line[n - 2] = static_cast<std::byte>(static_cast<std::uint8_t>(line[n - 2]) ^ 0x01U);
      if (line[n - 2] == std::byte{0}) line[n - 2] = std::byte{0x02};
    } else if (kind == 3) {  // oversized
      out.insert(out.end(), 300, std::byte{0x42});
      line[0] = std::byte{0};
      n = 1;
    } else {  // a code byte past the frame
      line[0] = std::byte{0x30};
      line[1] = std::byte{0x01};
      line[2] = std::byte{0};
      n = 3;
    }
    out.insert(out.end(), line.begin(), line.begin() + static_cast<std::ptrdiff_t>(n));
    ++malformed;
  }

  std::vector<std::byte> burst(std::mt19937& rng) {
    static constexpr std::array<std::uint8_t, 8> kIds{0x01, 0x02, 0x02, 0x08,
                                                      0x0B, 0x07, 0x0A, 0x55};  // 0x55: unknown
    std::vector<std::byte> out;
    for (int i = 0; i < 16; ++i) {
      if (rng() % 2 == 0) {
        append_malformed(out, rng);
      } else if (rng() % 16 == 0) {
        append(out, 0x02, 2);
      } else {
        append(out, kIds[rng() % kIds.size()]);
      }
    }
    return out;
  }

  void pump(std::chrono::milliseconds timeout) {
    std::array<std::byte, 8192> in{};
    const std::size_t n = port.read(in, timeout);
    stream.feed(std::span<const std::byte>(in.data(), n));
  }

  link::StatusInfo probe() {
    std::vector<std::byte> out;
    append(out, 0x02);
    const std::uint16_t s = static_cast<std::uint16_t>(next - 1);
    kept.clear();  // sequence numbers wrap at 2^16: an old answer of this number is not it
    probe_sequence = s;
    port.write(out, std::chrono::milliseconds(2000));
    const auto end = Clock::now() + std::chrono::seconds(3);
    while (kept.find(s) == kept.end() && Clock::now() < end) pump(std::chrono::milliseconds(50));
    link::StatusInfo st;
    if (kept.find(s) == kept.end() || !link::decode_message(kept[s].payload(), st)) {
      std::fprintf(stderr, "FAIL: no status answer\n");
      std::exit(1);
    }
    return st;
  }
};

// Everything but the counters (frames, sample index, telemetry, cycles).
bool same_state(const link::StatusInfo& a, const link::StatusInfo& b) {
  return a.state == b.state && a.latched_fault == b.latched_fault && a.fault_mask == b.fault_mask &&
         a.boot_load == b.boot_load && a.boot_app_status == b.boot_app_status &&
         a.boot_blob_error == b.boot_blob_error && a.upload_active == b.upload_active &&
         a.upload_received == b.upload_received && a.rejected_blobs == b.rejected_blobs &&
         a.coefficient_generation == b.coefficient_generation &&
         a.uploads_abandoned == b.uploads_abandoned && a.watchdog_trips == b.watchdog_trips &&
         a.watchdog_ms == b.watchdog_ms && a.fault_count == b.fault_count &&
         a.overruns == b.overruns;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: link_flood PORT SIMULATED_SECONDS\n");
    return 2;
  }
  Flood f(argv[1]);
  const double seconds = std::stod(argv[2]);
  const link::StatusInfo before = f.probe();
  const auto target = static_cast<std::uint32_t>(before.sample_index + seconds * 20000.0);
  std::mt19937 rng(16);
  const Clock::time_point start = Clock::now();
  while (f.latest_sample < target) {
    const std::vector<std::byte> b = f.burst(rng);
    // The board answers only while its responses get out: read between writes, never block.
    for (std::size_t written = 0; written < b.size();) {
      written += f.port.write(std::span(b).subspan(written), std::chrono::milliseconds(1));
      f.pump(std::chrono::milliseconds(0));
    }
    while (f.outstanding.size() > 256) f.pump(std::chrono::milliseconds(50));
  }
  const auto drain_end = Clock::now() + std::chrono::seconds(3);
  while (!f.outstanding.empty() && Clock::now() < drain_end) f.pump(std::chrono::milliseconds(50));
  const link::StatusInfo after = f.probe();
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  const link::LinkCounters& c = after.link;
  std::printf(
      "flood: %.1f s simulated in %.1f s wall: %llu valid commands, %llu answered, %llu "
      "malformed frames; board counted frames ok %u, bad COBS %u, CRC %u, version %u, "
      "format %u, oversized %u; unanswered %zu, unexpected answers %llu\n",
      (after.sample_index - before.sample_index) / 20000.0, wall,
      static_cast<unsigned long long>(f.valid), static_cast<unsigned long long>(f.answers),
      static_cast<unsigned long long>(f.malformed), c.frames_ok, c.bad_cobs, c.bad_crc,
      c.bad_version, c.bad_format, c.oversized, f.outstanding.size(),
      static_cast<unsigned long long>(f.unexpected));
  bool ok = f.outstanding.empty() && f.unexpected == 0 && f.answers == f.valid;
  if (!same_state(before, after)) {
    std::printf("FAIL: the board's state changed under the flood\n");
    ok = false;
  }
  if (c.frames_ok - before.link.frames_ok + c.bad_version - before.link.bad_version !=
      f.valid - 1) {  // the first probe was counted in `before` already
    std::printf("FAIL: the board counted %u valid frames, %llu were sent\n",
                c.frames_ok - before.link.frames_ok, static_cast<unsigned long long>(f.valid - 1));
    ok = false;
  }
  std::printf("%s\n", ok ? "ok" : "FAIL");
  return ok ? 0 : 1;
}
