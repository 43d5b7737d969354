#pragma once
// Whether a telemetry stream fits the serial link (tools/board/README.md, "Link budget"). The
// device's direction carries the telemetry frames and the answers to the host's keepalive; the
// line moves baud / 10 bytes a second (8N1: a start bit, 8 data bits, a stop bit).
//
//   frame on the line  = 32 + 4 N payload bytes (telemetry/README.md, "Frame, byte by byte")
//                        + 1 COBS code byte (the payload is shorter than 254 bytes)
//                        + 1 delimiter                                   = 34 + 4 N
//   telemetry          = (loop rate / decimation) * (34 + 4 N) bytes/s
//   keepalive          = one status response (8 + 104 + 4 bytes, COBS + delimiter: 118) every
//                        100 ms (firmware/link/README.md, "Watchdog")    = 1180 bytes/s
//   fits               : telemetry <= baud / 10 - keepalive
//
// A refusal names what does fit: the largest set of the requested channels, taken in channel
// order (bit 0 first), at the requested decimation, and the smallest decimation that carries
// all the requested channels.
#include <cstdint>
#include <optional>
#include <string>

namespace nanoservo::board {

inline constexpr double kKeepaliveIntervalS = 0.1;
// 12 + 118: the status command and its response on the line.
inline constexpr std::uint32_t kStatusCommandLineBytes = 12;
inline constexpr std::uint32_t kStatusResponseLineBytes = 118;

// 34 + 4 N bytes on the line for a record of N channels.
std::uint32_t telemetry_line_bytes(unsigned channels);
// The device's direction: baud / 10 less the keepalive's responses, bytes per second.
double telemetry_capacity_bytes_per_s(unsigned baud);

struct LinkBudget {
  std::uint16_t mask = 0;
  std::uint32_t decimation = 1;
  double bytes_per_s = 0.0;     // the requested stream
  double capacity_per_s = 0.0;  // telemetry_capacity_bytes_per_s
  bool fits = false;
  std::uint16_t largest_mask = 0;         // of the requested channels, at the decimation
  std::uint32_t smallest_decimation = 0;  // for all the requested channels
};

LinkBudget link_budget(std::uint16_t mask, std::uint32_t decimation, unsigned baud,
                       double loop_rate_hz);

// "r, y, u" for a mask, "none" for 0.
std::string channel_names(std::uint16_t mask);
// The mask of "r,y,u" (sim's trace names, telemetry/README.md "Channels"); empty for an
// unknown name.
std::optional<std::uint16_t> channel_mask(const std::string& comma_separated);

// The refusal, one sentence naming what fits (empty when it fits).
std::string describe_refusal(const LinkBudget& budget, unsigned baud);

}  // namespace nanoservo::board
