#include "link_client.hpp"

#include <algorithm>
#include <array>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "nanoservo/base/crc32.hpp"

namespace nanoservo::qemu_board {

using Clock = std::chrono::steady_clock;

void LinkClient::feed(std::span<const std::byte> bytes) {
  // The board streams telemetry from boot, so a client that opens the pty later starts inside a
  // frame: what comes before the first delimiter is the tail of a frame whose start it never
  // saw (firmware/link/README.md, "Frames"), not a frame the board sent wrong.
  if (!synced_) {
    const auto delimiter = std::find(bytes.begin(), bytes.end(), std::byte{0});
    if (delimiter == bytes.end()) return;
    bytes = bytes.subspan(static_cast<std::size_t>(delimiter - bytes.begin()) + 1);
    synced_ = true;
  }
  splitter_.feed(
      bytes, [](const telemetry::DecodedFrame&) {},
      [this](const link::Response& r) {
        if (r.header.sequence == awaited_sequence_) awaited_ = r;
      });
}

std::optional<link::Response> LinkClient::request(link::CommandId id,
                                                  std::span<const std::byte> payload,
                                                  std::chrono::milliseconds timeout) {
  // The first command waits until the board has been heard (its telemetry streams from boot, so
  // a delimiter arrives within a frame's time once the image runs its link), bounded by the same
  // timeout: nothing is written to an image that is still booting.
  const Clock::time_point heard_by = Clock::now() + timeout;
  while (!synced_ && Clock::now() < heard_by) drain(std::chrono::milliseconds(20));
  std::array<std::byte, link::kMaxCommandLineBytes> line{};
  awaited_sequence_ = sequence_++;
  awaited_.reset();
  const std::size_t n = link::encode_command(awaited_sequence_, id, payload, line);
  if (n == 0) throw std::runtime_error("a command that does not encode");
  write_raw(std::span<const std::byte>(line.data(), n));
  const Clock::time_point deadline = Clock::now() + timeout;
  while (!awaited_ && Clock::now() < deadline) drain(std::chrono::milliseconds(20));
  return awaited_;
}

void LinkClient::write_raw(std::span<const std::byte> bytes) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    sent += port_.write(bytes.subspan(sent), std::chrono::milliseconds(20));
    drain(std::chrono::milliseconds(0));
  }
}

void LinkClient::drain(std::chrono::milliseconds timeout) {
  std::array<std::byte, 4096> in{};
  std::size_t n = port_.read(in, timeout);
  while (n > 0) {
    feed(std::span<const std::byte>(in.data(), n));
    n = port_.read(in, std::chrono::milliseconds(0));
  }
}

std::optional<link::Response> upload(LinkClient& client, std::span<const std::byte> blob,
                                     const std::string& name,
                                     const std::function<void(const char*)>& before_step) {
  constexpr auto kTimeout = std::chrono::seconds(10);
  const auto step = [&](const char* what) {
    if (before_step) before_step(what);
  };
  step("load-begin");
  link::LoadBeginRequest begin;
  begin.total_bytes = static_cast<std::uint32_t>(blob.size());
  begin.blob_crc = crc32(blob);
  begin.name.assign(name);
  const auto begun = client.request(link::CommandId::kLoadBegin, begin, kTimeout);
  if (!begun || begun->header.status != link::Status::kOk) return begun;
  step("load-chunk");
  for (std::size_t offset = 0; offset < blob.size(); offset += link::kMaxChunkBytes) {
    const std::size_t size = std::min(link::kMaxChunkBytes, blob.size() - offset);
    const link::LoadChunk chunk{static_cast<std::uint32_t>(offset), blob.subspan(offset, size)};
    const auto acked = client.request(link::CommandId::kLoadChunk, chunk, kTimeout);
    if (!acked || acked->header.status != link::Status::kOk) return acked;
  }
  step("load-commit");
  return client.request(link::CommandId::kLoadCommit, std::span<const std::byte>{}, kTimeout);
}

std::vector<std::byte> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
  std::vector<std::byte> out(bytes.size());
  for (std::size_t i = 0; i < bytes.size(); ++i) out[i] = static_cast<std::byte>(bytes[i]);
  return out;
}

}  // namespace nanoservo::qemu_board
