#pragma once
// A host end of the command link for the QEMU board tests, on the host serial layer
// (tools/board, SerialPort) and the link codec (firmware/link: encode_request, StreamSplitter):
// one command at a time, the response matched by its sequence number, the telemetry frames
// that arrive meanwhile counted.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "nanoservo/board/serial_port.hpp"
#include "nanoservo/link/frame_codec.hpp"
#include "nanoservo/link/messages.hpp"
#include "nanoservo/link/protocol.hpp"
#include "nanoservo/link/stream_splitter.hpp"

namespace nanoservo::qemu_board {

class LinkClient {
 public:
  explicit LinkClient(const std::string& port) : port_(port, 115'200) {}

  // Sends one command, waits for its response (the sequence number it echoes) up to `timeout`
  // of wall time; nothing if none came.
  std::optional<link::Response> request(link::CommandId id, std::span<const std::byte> payload,
                                        std::chrono::milliseconds timeout);
  template <class Request>
  std::optional<link::Response> request(link::CommandId id, const Request& r,
                                        std::chrono::milliseconds timeout) {
    std::array<std::byte, link::kMaxPayloadBytes> payload{};
    return request(id, link::encode_message(r, payload), timeout);
  }

  // Writes raw bytes (a flood), reading and splitting whatever the board sends meanwhile.
  void write_raw(std::span<const std::byte> bytes);
  // Reads and splits what the board sent, waiting up to `timeout` for the first byte.
  void drain(std::chrono::milliseconds timeout);

  [[nodiscard]] const link::StreamCounters& counters() const { return splitter_.counters(); }
  [[nodiscard]] std::uint16_t next_sequence() const { return sequence_; }

 private:
  void feed(std::span<const std::byte> bytes);

  board::SerialPort port_;
  link::StreamSplitter splitter_;
  std::uint16_t sequence_ = 1;
  bool synced_ = false;  // a delimiter seen: the splitter starts at a frame boundary
  std::optional<link::Response> awaited_;
  std::uint16_t awaited_sequence_ = 0;
};

// One decoded message of an ok response; nothing if the status is not ok or it does not decode.
template <class Message>
std::optional<Message> ok_payload(const std::optional<link::Response>& r) {
  Message m{};
  if (!r || r->header.status != link::Status::kOk || !link::decode_message(r->payload(), m)) {
    return std::nullopt;
  }
  return m;
}

// The host's controller upload: load-begin, 200-byte chunks, load-commit; the commit's answer.
// `before_step("load-begin" | "load-chunk" | "load-commit")`, if given, runs before each.
std::optional<link::Response> upload(LinkClient& client, std::span<const std::byte> blob,
                                     const std::string& name,
                                     const std::function<void(const char*)>& before_step = {});

std::vector<std::byte> read_file(const std::string& path);

}  // namespace nanoservo::qemu_board
