#pragma once
// Command and response frames (README.md, "Frames"): the header, the CRC-32 and the COBS
// framing, both directions, for the firmware and the host tools alike. No heap; the encoders
// write into the caller's buffer and return 0 when it is too small.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "nanoservo/base/byte_order.hpp"
#include "nanoservo/base/crc32.hpp"
#include "nanoservo/link/messages.hpp"
#include "nanoservo/link/protocol.hpp"
#include "nanoservo/telemetry/cobs.hpp"

namespace nanoservo::link {

namespace cobs = telemetry::cobs;

// Bytes a frame of `payload_bytes` (CRC included) takes on the line: COBS plus the delimiter.
constexpr std::size_t line_bytes(std::size_t payload_bytes) {
  return cobs::max_encoded_size(payload_bytes) + 1;
}
inline constexpr std::size_t kMaxCommandLineBytes = line_bytes(kMaxCommandFrameBytes);
inline constexpr std::size_t kMaxResponseLineBytes = line_bytes(kMaxResponseFrameBytes);

// Appends the CRC-32 to `body` (header and fields of one frame), COBS-encodes it into `out`
// and terminates it with 0x00. Returns the line size, or 0 if `out` is too small or `body` is
// longer than any frame. The typed encoders below use it; tests use it to write any frame.
constexpr std::size_t seal_frame(std::span<const std::byte> body, std::span<std::byte> out) {
  std::array<std::byte, kMaxResponseFrameBytes> frame{};
  if (body.size() + kCrcBytes > frame.size() || out.empty()) return 0;
  ByteWriter w(frame);
  for (const std::byte b : body) w.u8(static_cast<std::uint8_t>(b));
  w.u32(crc32(body));
  const std::size_t encoded = cobs::encode(w.written(), out.first(out.size() - 1));
  if (encoded == 0) return 0;
  out[encoded] = std::byte{0};
  return encoded + 1;
}

struct CommandHeader {
  std::uint16_t sequence = 0;
  std::uint8_t command = 0;  // a CommandId, or any byte (unknown ids are answered, not dropped)
  std::uint8_t version = kProtocolVersion;
};

struct ResponseHeader {
  std::uint16_t sequence = 0;  // the command's, echoed
  std::uint8_t command = 0;    // the command's id, echoed
  Status status = Status::kOk;
  Reason reason = Reason::kNone;
  std::uint8_t version = kProtocolVersion;
};

// One command frame onto the line. 0 if `payload` exceeds kMaxPayloadBytes or `out` is small.
constexpr std::size_t encode_command(const CommandHeader& h, std::span<const std::byte> payload,
                                     std::span<std::byte> out) {
  if (payload.size() > kMaxPayloadBytes) return 0;
  std::array<std::byte, kCommandHeaderBytes + kMaxPayloadBytes> body{};
  ByteWriter w(body);
  w.u8(kFrameTypeCommand);
  w.u8(h.version);
  w.u16(h.sequence);
  w.u8(h.command);
  w.u8(static_cast<std::uint8_t>(payload.size()));
  for (const std::byte b : payload) w.u8(static_cast<std::uint8_t>(b));
  return seal_frame(w.written(), out);
}

constexpr std::size_t encode_command(std::uint16_t sequence, CommandId id,
                                     std::span<const std::byte> payload, std::span<std::byte> out) {
  return encode_command({sequence, static_cast<std::uint8_t>(id), kProtocolVersion}, payload, out);
}

// One command with its typed payload (a request struct of messages.hpp) onto the line. 0 if
// the payload exceeds kMaxPayloadBytes (a chunk of more than 251 bytes) or `out` is too small.
template <class Request>
constexpr std::size_t encode_request(std::uint16_t sequence, CommandId id, const Request& request,
                                     std::span<std::byte> out) {
  std::array<std::byte, kMaxPayloadBytes> payload{};
  const std::span<const std::byte> bytes = encode_message(request, payload);
  return bytes.empty() ? 0 : encode_command(sequence, id, bytes, out);
}

constexpr std::size_t encode_response(const ResponseHeader& h, std::span<const std::byte> payload,
                                      std::span<std::byte> out) {
  if (payload.size() > kMaxPayloadBytes) return 0;
  std::array<std::byte, kResponseHeaderBytes + kMaxPayloadBytes> body{};
  ByteWriter w(body);
  w.u8(kFrameTypeResponse);
  w.u8(h.version);
  w.u16(h.sequence);
  w.u8(h.command);
  w.u8(static_cast<std::uint8_t>(h.status));
  w.u8(static_cast<std::uint8_t>(h.reason));
  w.u8(static_cast<std::uint8_t>(payload.size()));
  for (const std::byte b : payload) w.u8(static_cast<std::uint8_t>(b));
  return seal_frame(w.written(), out);
}

// Why a COBS-decoded frame is not a valid command or response, in the order checked.
enum class FrameError : std::uint8_t {
  kNone = 0,
  kTooShort,    // shorter than a header and its CRC
  kBadCrc,      // CRC-32 over the frame does not match its last four bytes
  kBadType,     // not the frame type expected here
  kBadVersion,  // CRC good, another protocol version: header readable (bytes 0-4 are frozen)
  kBadLength,   // the length byte disagrees with the frame's size
};

struct ParsedCommand {
  FrameError error = FrameError::kTooShort;
  CommandHeader header{};
  std::span<const std::byte> payload{};  // into the decoded frame
};

struct ParsedResponse {
  FrameError error = FrameError::kTooShort;
  ResponseHeader header{};
  std::span<const std::byte> payload{};
};

namespace detail {

constexpr bool crc_matches(std::span<const std::byte> frame) {
  const std::size_t body = frame.size() - kCrcBytes;
  ByteReader crc(frame.subspan(body));
  return crc32(frame.first(body)) == crc.u32();
}

// The checks every frame type shares; `header_bytes` ends with the length byte.
constexpr FrameError check_frame(std::span<const std::byte> frame, std::uint8_t type,
                                 std::size_t header_bytes) {
  if (frame.size() < header_bytes + kCrcBytes) return FrameError::kTooShort;
  if (!crc_matches(frame)) return FrameError::kBadCrc;
  if (static_cast<std::uint8_t>(frame[0]) != type) return FrameError::kBadType;
  if (static_cast<std::uint8_t>(frame[1]) != kProtocolVersion) return FrameError::kBadVersion;
  const auto length = static_cast<std::size_t>(frame[header_bytes - 1]);
  if (frame.size() != header_bytes + length + kCrcBytes) return FrameError::kBadLength;
  return FrameError::kNone;
}

}  // namespace detail

// Parses one COBS-decoded command frame. The header is filled whenever the CRC is good.
constexpr ParsedCommand parse_command(std::span<const std::byte> frame) {
  ParsedCommand parsed;
  parsed.error = detail::check_frame(frame, kFrameTypeCommand, kCommandHeaderBytes);
  if (parsed.error == FrameError::kTooShort || parsed.error == FrameError::kBadCrc) return parsed;
  ByteReader r(frame);
  static_cast<void>(r.u8());
  parsed.header.version = r.u8();
  parsed.header.sequence = r.u16();
  parsed.header.command = r.u8();
  if (parsed.error == FrameError::kNone) {
    parsed.payload =
        frame.subspan(kCommandHeaderBytes, frame.size() - kCommandHeaderBytes - kCrcBytes);
  }
  return parsed;
}

constexpr ParsedResponse parse_response(std::span<const std::byte> frame) {
  ParsedResponse parsed;
  parsed.error = detail::check_frame(frame, kFrameTypeResponse, kResponseHeaderBytes);
  if (parsed.error == FrameError::kTooShort || parsed.error == FrameError::kBadCrc) return parsed;
  ByteReader r(frame);
  static_cast<void>(r.u8());
  parsed.header.version = r.u8();
  parsed.header.sequence = r.u16();
  parsed.header.command = r.u8();
  parsed.header.status = static_cast<Status>(r.u8());
  parsed.header.reason = static_cast<Reason>(r.u8());
  if (parsed.error == FrameError::kNone) {
    parsed.payload =
        frame.subspan(kResponseHeaderBytes, frame.size() - kResponseHeaderBytes - kCrcBytes);
  }
  return parsed;
}

// What one byte did to a FrameAssembler.
enum class Assembly : std::uint8_t {
  kPending = 0,  // inside a frame
  kFrame,        // a delimiter ended a COBS-valid frame: frame() holds it
  kEmpty,        // a delimiter right after a delimiter (idle line, resynchronization)
  kOversized,    // a delimiter ended more bytes than MaxFrameBytes can encode to
  kBadCobs,      // a delimiter ended bytes that are not a COBS encoding
};

// Collects the bytes between delimiters and COBS-decodes them. Bytes past the largest frame's
// encoding are dropped and the frame reported oversized at its delimiter, so a stream without
// delimiters costs a fixed buffer and resynchronizes at the next 0x00.
template <std::size_t MaxFrameBytes>
class FrameAssembler {
 public:
  static constexpr std::size_t kMaxEncodedBytes = cobs::max_encoded_size(MaxFrameBytes);

  constexpr Assembly feed(std::byte b) {
    if (b != std::byte{0}) {
      if (size_ < encoded_.size()) {
        encoded_[size_++] = b;
      } else {
        overflowed_ = true;
      }
      return Assembly::kPending;
    }
    const Assembly result = finish();
    size_ = 0;
    overflowed_ = false;
    return result;
  }

  constexpr std::span<const std::byte> frame() const {
    return std::span<const std::byte>(decoded_.data(), decoded_size_);
  }

 private:
  constexpr Assembly finish() {
    decoded_size_ = 0;
    if (overflowed_) return Assembly::kOversized;
    if (size_ == 0) return Assembly::kEmpty;
    const std::ptrdiff_t n =
        cobs::decode(std::span<const std::byte>(encoded_.data(), size_), decoded_);
    if (n < 0) return Assembly::kBadCobs;
    decoded_size_ = static_cast<std::size_t>(n);
    return Assembly::kFrame;
  }

  std::array<std::byte, kMaxEncodedBytes> encoded_{};
  std::array<std::byte, kMaxEncodedBytes> decoded_{};  // COBS never expands on decode
  std::size_t size_ = 0;
  std::size_t decoded_size_ = 0;
  bool overflowed_ = false;
};

}  // namespace nanoservo::link
