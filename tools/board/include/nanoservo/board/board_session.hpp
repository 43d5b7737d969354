#pragma once
// A host's session with a board over its serial link (firmware/link/README.md): commands out,
// each answered by one response that echoes its sequence number, telemetry frames interleaved
// on the same stream. One LinkStream splits the device's stream for the whole session, so a
// frame that straddles a command's wait and a capture is never lost.
//
// Failures, as the CLI answers them (tools/board/README.md, "Errors"):
//   PortError        the port cannot be opened (exit 2)
//   VersionMismatch  the firmware speaks another protocol version (exit 2)
//   NoResponse       no response within the timeout, naming the command (exit 3)
//   PortLost         the port went away (exit 3)
#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "nanoservo/board/link_stream.hpp"
#include "nanoservo/board/serial_port.hpp"
#include "nanoservo/board/telemetry_capture.hpp"
#include "nanoservo/link/frame_codec.hpp"
#include "nanoservo/link/messages.hpp"
#include "nanoservo/link/protocol.hpp"
#include "nanoservo/link/stream_splitter.hpp"

namespace nanoservo::board {

class VersionMismatch : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class NoResponse : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::chrono::milliseconds kResponseTimeout{2000};

class BoardSession {
 public:
  // Throws PortError.
  BoardSession(const std::string& path, unsigned baud);

  // Sends one command and waits for its response; telemetry read meanwhile is dropped. Throws
  // NoResponse, VersionMismatch, PortLost.
  link::Response request(link::CommandId id, std::span<const std::byte> payload = {},
                         std::chrono::milliseconds timeout = kResponseTimeout);
  template <class Request>
  link::Response request(link::CommandId id, const Request& r,
                         std::chrono::milliseconds timeout = kResponseTimeout) {
    std::array<std::byte, link::kMaxPayloadBytes> payload{};
    return request(id, link::encode_message(r, payload), timeout);
  }

  // Sends one command without waiting; returns its sequence number. Its response comes to
  // await() or, during a capture, to the keepalive's bookkeeping.
  std::uint16_t send(link::CommandId id, std::span<const std::byte> payload = {});
  // Sends commands without payload in one write, so that they reach the board together (one
  // read of its port, executed one after the other); returns their sequence numbers.
  std::vector<std::uint16_t> send_together(std::span<const link::CommandId> ids);
  // Waits for the response to `sequence` (sent with send()).
  link::Response await(std::uint16_t sequence, link::CommandId id,
                       std::chrono::milliseconds timeout = kResponseTimeout);

  // Captures telemetry (telemetry_capture.hpp) and keeps the link watchdog fed while the board
  // is armed: a status command every 100 ms of wall time, or of the board's own time (the
  // records' sample indices) when that runs faster (a virtual board at --speed X), the
  // responses routed from the stream. Throws PortLost, CaptureError, VersionMismatch.
  CaptureResult capture(CaptureSettings settings, double loop_rate_hz);

  [[nodiscard]] SerialPort& port() { return port_; }
  [[nodiscard]] const std::string& path() const { return port_.path(); }
  // The latest status a keepalive brought back during a capture.
  [[nodiscard]] const link::StatusInfo& last_keepalive_status() const { return keepalive_; }
  [[nodiscard]] std::uint32_t keepalives_sent() const { return keepalives_sent_; }
  [[nodiscard]] std::uint32_t keepalives_answered() const { return keepalives_answered_; }

 private:
  void on_frame(std::span<const std::byte> frame);

  SerialPort port_;
  LinkStream stream_;
  std::uint16_t next_sequence_ = 1;
  std::map<std::uint16_t, link::Response> responses_;  // arrived, not yet awaited
  link::StatusInfo keepalive_{};
  std::uint32_t keepalives_sent_ = 0;
  std::uint32_t keepalives_answered_ = 0;
};

// "firmware speaks protocol version N, this host speaks 1", or empty for a response of this
// host's version.
std::string version_mismatch(const link::Response& r);

}  // namespace nanoservo::board
