#pragma once
// Host-only: one readable sentence for a response, for the host tools ("refused: controller
// designed for 10000 Hz, loop runs at 20000 Hz"). Not for the firmware (uses std::string).
#include <bit>
#include <cstdint>
#include <cstdio>
#include <string>

#include "nanoservo/blob/coefficient_blob.hpp"
#include "nanoservo/identify/identify_plan.hpp"
#include "nanoservo/link/messages.hpp"
#include "nanoservo/link/protocol.hpp"
#include "nanoservo/link/stream_splitter.hpp"
#include "nanoservo/supervisor/supervisor.hpp"

namespace nanoservo::link {

namespace detail {

inline std::string hz(std::uint32_t bits) {
  const double rate = static_cast<double>(std::bit_cast<float>(bits));
  std::string text = std::to_string(rate);
  text.erase(text.find_last_not_of('0') + 1);
  if (!text.empty() && text.back() == '.') text.pop_back();
  return text + " Hz";
}

// An f32 carried in a refusal's a or b, to 4 significant digits.
inline std::string number(std::uint32_t bits) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", static_cast<double>(std::bit_cast<float>(bits)));
  return text;
}

inline std::string hex(std::uint32_t value) {
  constexpr char kDigits[] = "0123456789abcdef";
  std::string text = "0x";
  for (int shift = 28; shift >= 0; shift -= 4) text += kDigits[(value >> shift) & 0xFU];
  return text;
}

// The refusal's text with its numbers (README.md, "Refusals").
inline std::string explain(Reason reason, const Refusal& f) {
  const auto n = [](std::uint32_t v) { return std::to_string(v); };
  switch (reason) {
    case Reason::kNotIdle:
      return std::string("not idle (state ") +
             supervisor::to_string(static_cast<supervisor::State>(f.a)) + ")";
    case Reason::kSampleRateMismatch:
      return "controller designed for " + hz(f.a) + ", loop runs at " + hz(f.b);
    case Reason::kBlobRejected:
      return std::string("blob rejected: ") +
             blob::to_string(static_cast<blob::BlobError>(f.blob_error)) + " at byte offset " +
             n(f.a);
    case Reason::kUploadGap:
      return "chunk at offset " + n(f.b) + ", expected offset " + n(f.a);
    case Reason::kUploadTooLarge:
      return "blob of " + n(f.a) + " bytes exceeds the limit of " + n(f.b) + " bytes";
    case Reason::kUploadIncomplete:
      return "commit after " + n(f.a) + " of " + n(f.b) + " bytes";
    case Reason::kUploadCrcMismatch:
      return "uploaded bytes have CRC-32 " + hex(f.b) + ", begin announced " + hex(f.a);
    case Reason::kStillRamping:
      return "output still ramping to the safe code (at " + n(f.a) + ", safe " + n(f.b) + ")";
    case Reason::kUnknownCommand:
      return "unknown command id " + n(f.a);
    case Reason::kBadPayloadLength:
      return "payload of " + n(f.a) + " bytes, expected " + n(f.b);
    case Reason::kBadField:
      return "field at payload offset " + n(f.a) + " out of range";
    case Reason::kBadPlan:
      return std::string("excitation plan rejected: ") +
             identify::to_string(static_cast<identify::PlanError>(f.a));
    case Reason::kDriveRange:
      return "excitation would drive the output to " + number(f.a) + " V, beyond " + number(f.b) +
             " V";
    case Reason::kTravelRange:
      return "excitation would move the stage to " + number(f.a) + " um, beyond the travel limit " +
             number(f.b) + " um";
    case Reason::kNotMeasured:
      return "point not measured yet (" + n(f.a) + " measured)";
    case Reason::kRunAborted:
      return "identification ended at point " + n(f.a) + " (fault " +
             supervisor::to_string(static_cast<supervisor::FaultCode>(f.b & 0xFFU)) +
             ((f.b >> 8U) == 2U ? ", a lock-in block lost" : "") + ")";
    default:
      return to_string(reason);
  }
}

}  // namespace detail

inline std::string describe(const Response& response) {
  const ResponseHeader& h = response.header;
  if (h.version != kProtocolVersion || h.status == Status::kVersionMismatch) {
    VersionInfo v{h.version};
    if (h.version == kProtocolVersion) static_cast<void>(decode_message(response.payload(), v));
    return "firmware speaks protocol version " + std::to_string(v.firmware_version) +
           ", this host version " + std::to_string(kProtocolVersion);
  }
  if (h.status == Status::kOk) return "ok";
  Refusal f;
  const std::string status = to_string(h.status);
  if (!decode_message(response.payload(), f)) return status + ": " + to_string(h.reason);
  return status + ": " + detail::explain(h.reason, f);
}

}  // namespace nanoservo::link
