#pragma once
// The device's side of the line: bytes in, command frames out, every other frame counted by
// reason and never executed (README.md, "Frames").
#include <cstddef>
#include <cstdint>
#include <span>

#include "nanoservo/link/frame_codec.hpp"
#include "nanoservo/link/messages.hpp"

namespace nanoservo::link {

enum class Received : std::uint8_t {
  kNothing = 0,      // no frame completed, or one that gets no answer (counted)
  kCommand,          // a valid command: command() holds it
  kVersionMismatch,  // CRC good, other version: command().header is readable, no payload
};

class CommandDecoder {
 public:
  // Feeds one byte; at a delimiter, says what the frame was.
  constexpr Received feed(std::byte b) {
    switch (assembler_.feed(b)) {
      case Assembly::kPending:
      case Assembly::kEmpty:
        return Received::kNothing;
      case Assembly::kOversized:
        ++counters_.oversized;
        return Received::kNothing;
      case Assembly::kBadCobs:
        ++counters_.bad_cobs;
        return Received::kNothing;
      case Assembly::kFrame:
        break;
    }
    return classify(parse_command(assembler_.frame()));
  }

  const ParsedCommand& command() const { return command_; }
  const LinkCounters& counters() const { return counters_; }

 private:
  constexpr Received classify(const ParsedCommand& parsed) {
    command_ = parsed;
    switch (parsed.error) {
      case FrameError::kNone:
        ++counters_.frames_ok;
        return Received::kCommand;
      case FrameError::kBadVersion:
        ++counters_.bad_version;
        return Received::kVersionMismatch;
      case FrameError::kTooShort:
      case FrameError::kBadCrc:
        ++counters_.bad_crc;
        return Received::kNothing;
      case FrameError::kBadType:
      case FrameError::kBadLength:
        break;
    }
    ++counters_.bad_format;
    return Received::kNothing;
  }

  FrameAssembler<kMaxCommandFrameBytes> assembler_{};
  ParsedCommand command_{};
  LinkCounters counters_{};
};

}  // namespace nanoservo::link
