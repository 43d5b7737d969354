#pragma once
// Host fixtures for the link tests: a port that records what the device wrote and can accept
// writes a few bytes at a time, a store that keeps records in RAM, and a host that frames
// commands and reads the device's answers through the host codec (StreamSplitter).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <vector>

#include "nanoservo/app/board.hpp"
#include "nanoservo/base/byte_order.hpp"
#include "nanoservo/base/crc32.hpp"
#include "nanoservo/link/controller_store.hpp"
#include "nanoservo/link/frame_codec.hpp"
#include "nanoservo/link/messages.hpp"
#include "nanoservo/link/stream_splitter.hpp"

namespace nanoservo::test {

struct FakePort {
  std::deque<std::byte> to_device;  // bytes the host sent, not yet read
  std::vector<std::byte> from_device;
  std::size_t write_limit = SIZE_MAX;     // bytes accepted per write() call
  std::size_t bytes_per_pass = SIZE_MAX;  // bytes accepted per main-loop pass (new_pass())
  std::size_t budget = SIZE_MAX;
  std::size_t reads = 0;

  void new_pass() { budget = bytes_per_pass; }

  std::size_t read(std::span<std::byte> into) {
    ++reads;
    const std::size_t n = std::min(into.size(), to_device.size());
    for (std::size_t i = 0; i < n; ++i) {
      into[i] = to_device.front();
      to_device.pop_front();
    }
    return n;
  }
  std::size_t write(std::span<const std::byte> bytes) {
    const std::size_t n = std::min({bytes.size(), write_limit, budget});
    budget -= n;
    from_device.insert(from_device.end(), bytes.begin(), bytes.begin() + static_cast<long>(n));
    return n;
  }
  void send(std::span<const std::byte> bytes) {
    to_device.insert(to_device.end(), bytes.begin(), bytes.end());
  }
};
static_assert(app::LinkPort<FakePort>);

// Keeps the saved records (the last one is the latest); load_latest can be told to fail.
struct MemoryStore {
  static constexpr std::size_t kMaxRecordBytes = link::kMaxRecordBytes;
  std::vector<std::vector<std::byte>> records;
  bool save_result = true;
  bool save(std::span<const std::byte> record) {
    if (save_result) records.emplace_back(record.begin(), record.end());
    return save_result;
  }
  std::size_t load_latest(std::span<std::byte> out) {
    if (records.empty() || records.back().size() > out.size()) return 0;
    std::copy(records.back().begin(), records.back().end(), out.begin());
    return records.back().size();
  }
};
static_assert(link::ControllerStore<MemoryStore>);

inline std::vector<std::byte> command_frame(std::uint16_t sequence, link::CommandId id,
                                            std::span<const std::byte> payload = {}) {
  std::vector<std::byte> line(link::kMaxCommandLineBytes);
  line.resize(link::encode_command(sequence, id, payload, line));
  return line;
}

template <class Message>
std::vector<std::byte> payload_of(const Message& m) {
  std::vector<std::byte> bytes(link::kMaxPayloadBytes);
  bytes.resize(link::encode_message(m, bytes).size());
  return bytes;
}

inline std::vector<std::byte> chunk_payload(std::uint32_t offset,
                                            std::span<const std::byte> bytes) {
  std::vector<std::byte> out(4 + bytes.size());
  ByteWriter w(out);
  encode(w, link::LoadChunk{offset, bytes});
  return out;
}

inline link::LoadBeginRequest begin_request(std::span<const std::byte> blob, const char* name) {
  link::LoadBeginRequest begin;
  begin.total_bytes = static_cast<std::uint32_t>(blob.size());
  begin.blob_crc = crc32(blob);
  begin.name.assign(name);
  return begin;
}

// The host's end of the line: sends one command, services the runtime (without control ticks)
// until its response is complete, and returns it.
template <class Runtime, class App>
struct Host {
  Host(Runtime& r, App& a, FakePort& p) : runtime(r), app(a), port(p) {}

  Runtime& runtime;
  App& app;
  FakePort& port;
  link::StreamSplitter splitter{};
  std::size_t read_offset = 0;
  std::uint16_t sequence = 100;
  std::vector<link::Response> responses;
  std::size_t telemetry_frames = 0;

  // Feeds what the device wrote since the last call to the splitter.
  void drain() {
    const std::span<const std::byte> fresh(port.from_device.data() + read_offset,
                                           port.from_device.size() - read_offset);
    read_offset = port.from_device.size();
    splitter.feed(
        fresh, [&](const telemetry::DecodedFrame&) { ++telemetry_frames; },
        [&](const link::Response& r) { responses.push_back(r); });
  }

  std::optional<link::Response> await_response(std::size_t max_calls = 64) {
    const std::size_t before = responses.size();
    for (std::size_t i = 0; i < max_calls && responses.size() == before; ++i) {
      port.new_pass();
      runtime.service(app.sample_index());
      drain();
    }
    if (responses.size() == before) return std::nullopt;
    return responses[before];
  }

  link::Response send(link::CommandId id, std::span<const std::byte> payload = {}) {
    ++sequence;
    port.send(command_frame(sequence, id, payload));
    const std::optional<link::Response> r = await_response();
    EXPECT_TRUE(r.has_value()) << "no response to " << link::to_string(id);
    if (!r) return {};
    EXPECT_EQ(r->header.sequence, sequence);
    EXPECT_EQ(r->header.command, static_cast<std::uint8_t>(id));
    return *r;
  }

  link::Response send(link::CommandId id, const std::vector<std::byte>& payload) {
    return send(id, std::span<const std::byte>(payload));
  }

  template <class Message>
  link::Response send(link::CommandId id, const Message& m) {
    return send(id, payload_of(m));
  }

  // The chunks of `blob` from `from` on, `chunk` bytes each; the first refusal or the last ok.
  link::Response send_chunks(std::span<const std::byte> blob, std::size_t from = 0,
                             std::size_t chunk = link::kMaxChunkBytes) {
    link::Response r;
    for (std::size_t offset = from; offset < blob.size(); offset += chunk) {
      const std::size_t n = std::min(chunk, blob.size() - offset);
      r = send(link::CommandId::kLoadChunk,
               chunk_payload(static_cast<std::uint32_t>(offset), blob.subspan(offset, n)));
      if (r.header.status != link::Status::kOk) return r;
    }
    return r;
  }

  // begin + chunks of `chunk` bytes + commit; the commit's response.
  link::Response upload(std::span<const std::byte> blob, const char* name,
                        std::size_t chunk = link::kMaxChunkBytes) {
    const link::Response begun = send(link::CommandId::kLoadBegin, begin_request(blob, name));
    if (begun.header.status != link::Status::kOk) return begun;
    const link::Response chunks = send_chunks(blob, 0, chunk);
    if (chunks.header.status != link::Status::kOk) return chunks;
    return send(link::CommandId::kLoadCommit);
  }

  link::StatusInfo status() {
    link::StatusInfo s;
    const link::Response r = send(link::CommandId::kStatus);
    EXPECT_TRUE(link::decode_message(r.payload(), s));
    return s;
  }
};

inline link::Refusal refusal_of(const link::Response& r) {
  link::Refusal f;
  EXPECT_TRUE(link::decode_message(r.payload(), f));
  return f;
}

}  // namespace nanoservo::test
