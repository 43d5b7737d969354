#pragma once
// The link protocol's numbers: frame types, version, command ids, status and reason codes,
// limits. README.md next to this file is the protocol document (byte layouts, the load
// sequence, the watchdog); the values here are part of it: append only, never renumber.
#include <cstddef>
#include <cstdint>

#include "nanoservo/blob/coefficient_blob.hpp"

namespace nanoservo::link {

inline constexpr std::uint8_t kFrameTypeTelemetry = 0x01;  // telemetry/README.md
inline constexpr std::uint8_t kFrameTypeCommand = 0x02;    // host -> device
inline constexpr std::uint8_t kFrameTypeResponse = 0x03;   // device -> host
inline constexpr std::uint8_t kProtocolVersion = 1;

// Frame sizes (before COBS). The payload length is one byte, so a payload holds at most 255
// bytes; every frame the firmware sends, and every chunk of kMaxChunkBytes, stays below 254
// bytes so that its COBS encoding has a single block.
inline constexpr std::size_t kCommandHeaderBytes = 6;   // type, version, seq, command, length
inline constexpr std::size_t kResponseHeaderBytes = 8;  // ... command, status, reason, length
inline constexpr std::size_t kCrcBytes = 4;
inline constexpr std::size_t kMaxPayloadBytes = 255;
inline constexpr std::size_t kMaxCommandFrameBytes =
    kCommandHeaderBytes + kMaxPayloadBytes + kCrcBytes;
inline constexpr std::size_t kMaxResponseFrameBytes =
    kResponseHeaderBytes + kMaxPayloadBytes + kCrcBytes;

// Upload limits: a chunk of kMaxChunkBytes is a 214-byte frame (single COBS block); the blob
// itself is at most the largest valid coefficient blob.
inline constexpr std::size_t kMaxChunkBytes = 200;
inline constexpr std::size_t kMaxBlobBytes = blob::kMaxBlobBytes;
static_assert(kMaxBlobBytes <= 0xFFFF, "hello states the largest blob as a u16");
inline constexpr std::size_t kMaxNameBytes = 32;

// Link watchdog default: 500 ms (README.md, "Watchdog").
inline constexpr std::uint32_t kDefaultWatchdogMs = 500;
inline constexpr std::uint32_t kMaxWatchdogMs = 60'000;

enum class CommandId : std::uint8_t {
  kHello = 0x01,
  kStatus = 0x02,
  kConfigure = 0x03,
  kTelemetry = 0x04,
  kLoadBegin = 0x05,
  kLoadChunk = 0x06,
  kLoadCommit = 0x07,
  kArm = 0x08,
  kStop = 0x09,
  kDisarm = 0x0A,
  kClearFault = 0x0B,
  kIdentifyPlan = 0x0C,
  kIdentifyFrequencies = 0x0D,
  kIdentifyStart = 0x0E,
  kIdentifyRead = 0x0F,
};

constexpr const char* to_string(CommandId id) {
  switch (id) {
    case CommandId::kHello:
      return "hello";
    case CommandId::kStatus:
      return "status";
    case CommandId::kConfigure:
      return "configure";
    case CommandId::kTelemetry:
      return "telemetry";
    case CommandId::kLoadBegin:
      return "load-begin";
    case CommandId::kLoadChunk:
      return "load-chunk";
    case CommandId::kLoadCommit:
      return "load-commit";
    case CommandId::kArm:
      return "arm";
    case CommandId::kStop:
      return "stop";
    case CommandId::kDisarm:
      return "disarm";
    case CommandId::kClearFault:
      return "clear-fault";
    case CommandId::kIdentifyPlan:
      return "identify-plan";
    case CommandId::kIdentifyFrequencies:
      return "identify-frequencies";
    case CommandId::kIdentifyStart:
      return "identify-start";
    case CommandId::kIdentifyRead:
      return "identify-read";
  }
  return "unknown command";
}

// [[nodiscard]] on a declaration of its own: clang-format 14 misreads an attribute in the
// head of an enum definition.
enum class [[nodiscard]] Status : std::uint8_t;
enum class Status : std::uint8_t {
  kOk = 0,
  kRefused = 1,          // understood, not executed; the reason says why
  kBadRequest = 2,       // unknown command, or a payload that does not parse
  kVersionMismatch = 3,  // the frame's protocol version is not the firmware's
};

constexpr const char* to_string(Status status) {
  switch (status) {
    case Status::kOk:
      return "ok";
    case Status::kRefused:
      return "refused";
    case Status::kBadRequest:
      return "bad request";
    case Status::kVersionMismatch:
      return "protocol version mismatch";
  }
  return "unknown status";
}

// Why a command was not executed. Each reason has a text id (to_string) and, in the refusal
// payload, up to two numbers whose meaning README.md lists per reason.
enum class Reason : std::uint8_t {
  kNone = 0,
  kNotIdle = 1,
  kNoController = 2,
  kSampleRateMismatch = 3,
  kBlobRejected = 4,
  kFormatMissing = 5,
  kControllerRejected = 6,
  kScalingChanged = 7,
  kBadConversion = 8,
  kBadSupervisor = 9,
  kBadReference = 10,
  kBadInjection = 11,
  kNoUpload = 12,
  kUploadGap = 13,
  kUploadTooLarge = 14,
  kUploadIncomplete = 15,
  kUploadCrcMismatch = 16,
  kBadName = 17,
  kNoFault = 18,
  kStillRamping = 19,
  kUnknownCommand = 20,
  kBadPayloadLength = 21,
  kBadField = 22,
  kVersionMismatch = 23,
  kBadPlan = 24,
  kDriveRange = 25,
  kTravelRange = 26,
  kNotMeasured = 27,
  kRunAborted = 28,
};

constexpr const char* to_string(Reason reason) {
  switch (reason) {
    case Reason::kNone:
      return "none";
    case Reason::kNotIdle:
      return "not idle";
    case Reason::kNoController:
      return "no verified controller";
    case Reason::kSampleRateMismatch:
      return "controller designed for another sample rate than the loop's";
    case Reason::kBlobRejected:
      return "blob rejected";
    case Reason::kFormatMissing:
      return "blob has no controller for this firmware's numeric format";
    case Reason::kControllerRejected:
      return "controller refused the coefficients";
    case Reason::kScalingChanged:
      return "Q31 signal scaling differs and cannot change now";
    case Reason::kBadConversion:
      return "encoder or DAC parameters rejected";
    case Reason::kBadSupervisor:
      return "supervisor limits rejected";
    case Reason::kBadReference:
      return "reference rejected";
    case Reason::kBadInjection:
      return "test signal rejected";
    case Reason::kNoUpload:
      return "no upload in progress";
    case Reason::kUploadGap:
      return "chunk does not continue the upload";
    case Reason::kUploadTooLarge:
      return "blob larger than the limit";
    case Reason::kUploadIncomplete:
      return "commit before all bytes arrived";
    case Reason::kUploadCrcMismatch:
      return "uploaded bytes do not match the announced CRC-32";
    case Reason::kBadName:
      return "controller name must be 1-32 printable ASCII characters";
    case Reason::kNoFault:
      return "no fault latched";
    case Reason::kStillRamping:
      return "output still ramping to the safe code";
    case Reason::kUnknownCommand:
      return "unknown command";
    case Reason::kBadPayloadLength:
      return "payload length wrong for this command";
    case Reason::kBadField:
      return "field out of range";
    case Reason::kVersionMismatch:
      return "protocol version mismatch";
    case Reason::kBadPlan:
      return "excitation plan rejected";
    case Reason::kDriveRange:
      return "excitation would saturate the drive";
    case Reason::kTravelRange:
      return "excitation would leave the travel range";
    case Reason::kNotMeasured:
      return "point not measured yet";
    case Reason::kRunAborted:
      return "identification ended before this point";
  }
  return "unknown reason";
}

}  // namespace nanoservo::link
