#include "nanoservo/board/board_session.hpp"

#include <array>

#include "nanoservo/board/link_budget.hpp"
#include "nanoservo/link/frame_codec.hpp"
#include "nanoservo/supervisor/supervisor.hpp"

namespace nanoservo::board {
namespace {

using Clock = std::chrono::steady_clock;

bool armed(std::uint8_t state) {
  return state == static_cast<std::uint8_t>(supervisor::State::kArming) ||
         state == static_cast<std::uint8_t>(supervisor::State::kTracking);
}

}  // namespace

std::string version_mismatch(const link::Response& r) {
  const link::ResponseHeader& h = r.header;
  if (h.version == link::kProtocolVersion && h.status != link::Status::kVersionMismatch) return "";
  // Bytes 0-7 of a response mean the same in every version; the mismatch payload is one byte.
  std::uint32_t version = h.version;
  if (h.status == link::Status::kVersionMismatch && r.size == 1) {
    version = static_cast<std::uint8_t>(r.bytes[0]);
  }
  return "firmware speaks protocol version " + std::to_string(version) + ", this host speaks " +
         std::to_string(link::kProtocolVersion);
}

BoardSession::BoardSession(const std::string& path, unsigned baud)
    : port_(path, baud), stream_(nullptr, nullptr) {}

void BoardSession::on_frame(std::span<const std::byte> frame) {
  const link::ParsedResponse parsed = link::parse_response(frame);
  if (parsed.error != link::FrameError::kNone && parsed.error != link::FrameError::kBadVersion) {
    return;  // a damaged answer: its command times out, by name
  }
  link::Response r;
  r.header = parsed.header;
  r.size = parsed.payload.size();
  std::copy(parsed.payload.begin(), parsed.payload.end(), r.bytes.begin());
  if (const std::string mismatch = version_mismatch(r); !mismatch.empty()) {
    throw VersionMismatch(mismatch);
  }
  // A response nobody awaits any more (its command timed out) would stay forever: the map
  // keeps the latest few.
  if (responses_.size() > 64) responses_.clear();
  responses_[r.header.sequence] = r;
}

std::uint16_t BoardSession::send(link::CommandId id, std::span<const std::byte> payload) {
  std::array<std::byte, link::kMaxCommandLineBytes> line{};
  const std::uint16_t sequence = next_sequence_++;
  if (next_sequence_ == 0) next_sequence_ = 1;
  const std::size_t n = link::encode_command(sequence, id, payload, line);
  if (port_.write(std::span<const std::byte>(line.data(), n), kResponseTimeout) != n) {
    throw NoResponse(std::string("the board does not take the command `") + link::to_string(id) +
                     "` (nothing written for " + std::to_string(kResponseTimeout.count()) + " ms)");
  }
  return sequence;
}

std::vector<std::uint16_t> BoardSession::send_together(std::span<const link::CommandId> ids) {
  std::vector<std::byte> lines;
  std::vector<std::uint16_t> sequences;
  for (const link::CommandId id : ids) {
    std::array<std::byte, link::kMaxCommandLineBytes> line{};
    const std::uint16_t sequence = next_sequence_++;
    if (next_sequence_ == 0) next_sequence_ = 1;
    const std::size_t n = link::encode_command(sequence, id, {}, line);
    lines.insert(lines.end(), line.begin(), line.begin() + static_cast<std::ptrdiff_t>(n));
    sequences.push_back(sequence);
  }
  if (port_.write(lines, kResponseTimeout) != lines.size()) {
    throw NoResponse(std::string("the board does not take the command `") +
                     link::to_string(ids.front()) + "` (nothing written for " +
                     std::to_string(kResponseTimeout.count()) + " ms)");
  }
  return sequences;
}

link::Response BoardSession::await(std::uint16_t sequence, link::CommandId id,
                                   std::chrono::milliseconds timeout) {
  stream_.set_on_telemetry(nullptr);
  stream_.set_on_other_frame([this](std::span<const std::byte> f) { on_frame(f); });
  const Clock::time_point end = Clock::now() + timeout;
  std::array<std::byte, 4096> buffer{};
  for (auto it = responses_.find(sequence); it == responses_.end();
       it = responses_.find(sequence)) {
    const Clock::time_point now = Clock::now();
    if (now >= end) {
      throw NoResponse(std::string("no response to `") + link::to_string(id) + "` within " +
                       std::to_string(timeout.count()) +
                       " ms: is a nanoservo board with the command link on " + port_.path() + "?");
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - now);
    const std::size_t n = port_.read(buffer, std::min(left, std::chrono::milliseconds(50)));
    stream_.feed(std::span<const std::byte>(buffer.data(), n));
  }
  stream_.set_on_other_frame(nullptr);
  const auto it = responses_.find(sequence);
  const link::Response r = it->second;
  responses_.erase(it);
  return r;
}

link::Response BoardSession::request(link::CommandId id, std::span<const std::byte> payload,
                                     std::chrono::milliseconds timeout) {
  return await(send(id, payload), id, timeout);
}

CaptureResult BoardSession::capture(CaptureSettings settings, double loop_rate_hz) {
  const auto interval = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(kKeepaliveIntervalS));
  const auto interval_samples = static_cast<std::int64_t>(kKeepaliveIntervalS * loop_rate_hz);
  Clock::time_point last_wall = Clock::now();
  std::int64_t last_sample = -1;
  std::uint16_t outstanding = 0;
  auto user_between = settings.between_reads;
  settings.on_other_frame = [&](std::span<const std::byte> frame) {
    on_frame(frame);
    const auto it = responses_.find(outstanding);
    if (outstanding == 0 || it == responses_.end()) return;
    link::StatusInfo s;
    if (link::decode_message(it->second.payload(), s)) {
      keepalive_ = s;
      ++keepalives_answered_;
    }
    responses_.erase(it);
  };
  settings.between_reads = [&](const CaptureResult& r) {
    if (user_between) user_between(r);
    if (r.records.empty() || !armed(r.records.back().frame.state)) return;
    const std::int64_t sample = r.records.back().sample;
    if (last_sample < 0) last_sample = sample;
    const Clock::time_point now = Clock::now();
    if (now - last_wall < interval && sample - last_sample < interval_samples) return;
    outstanding = send(link::CommandId::kStatus);
    ++keepalives_sent_;
    last_wall = now;
    last_sample = sample;
  };
  return capture_telemetry(port_, stream_, settings);
}

}  // namespace nanoservo::board
