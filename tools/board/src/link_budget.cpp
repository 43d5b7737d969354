#include "nanoservo/board/link_budget.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>

#include "nanoservo/telemetry/record.hpp"

namespace nanoservo::board {
namespace {

constexpr const char* kChannelNames[telemetry::kChannelCount] = {"r",
                                                                 "y",
                                                                 "y_d",
                                                                 "y_lin",
                                                                 "e",
                                                                 "u_lin",
                                                                 "u_d",
                                                                 "u",
                                                                 "u_m",
                                                                 "u_tilde",
                                                                 "cycles_encoder",
                                                                 "cycles_checks",
                                                                 "cycles_reference",
                                                                 "cycles_control",
                                                                 "cycles_output",
                                                                 "encoder_count"};

double stream_bytes_per_s(unsigned channels, std::uint32_t decimation, double loop_rate_hz) {
  return loop_rate_hz / static_cast<double>(decimation) * telemetry_line_bytes(channels);
}

// The first `n` channels of `mask` in channel order.
std::uint16_t first_channels(std::uint16_t mask, unsigned n) {
  std::uint16_t out = 0;
  for (unsigned bit = 0; bit < telemetry::kChannelCount && n > 0; ++bit) {
    if ((mask >> bit) & 1U) {
      out = static_cast<std::uint16_t>(out | (1U << bit));
      --n;
    }
  }
  return out;
}

}  // namespace

std::uint32_t telemetry_line_bytes(unsigned channels) {
  return static_cast<std::uint32_t>(telemetry::kFrameHeaderBytes + 4U * channels + 4U + 1U + 1U);
}

double telemetry_capacity_bytes_per_s(unsigned baud) {
  return static_cast<double>(baud) / 10.0 - kStatusResponseLineBytes / kKeepaliveIntervalS;
}

LinkBudget link_budget(std::uint16_t mask, std::uint32_t decimation, unsigned baud,
                       double loop_rate_hz) {
  LinkBudget b;
  b.mask = mask;
  b.decimation = decimation < 1 ? 1 : decimation;
  const auto channels = static_cast<unsigned>(std::popcount(mask));
  b.bytes_per_s = stream_bytes_per_s(channels, b.decimation, loop_rate_hz);
  b.capacity_per_s = telemetry_capacity_bytes_per_s(baud);
  b.fits = b.bytes_per_s <= b.capacity_per_s;
  // (34 + 4 N) fs / D <= C  <=>  N <= (C D / fs - 34) / 4  and  D >= fs (34 + 4 N) / C.
  const double room = b.capacity_per_s * b.decimation / loop_rate_hz;
  const double n_fit = std::floor((room - telemetry_line_bytes(0)) / 4.0);
  b.largest_mask = n_fit < 0 ? 0 : first_channels(mask, static_cast<unsigned>(n_fit));
  if (b.capacity_per_s > 0) {
    const double d = std::ceil(loop_rate_hz * telemetry_line_bytes(channels) / b.capacity_per_s);
    b.smallest_decimation = d < 1 ? 1U : static_cast<std::uint32_t>(d);
  }
  return b;
}

std::string channel_names(std::uint16_t mask) {
  std::string out;
  for (unsigned bit = 0; bit < telemetry::kChannelCount; ++bit) {
    if (((mask >> bit) & 1U) == 0) continue;
    if (!out.empty()) out += ", ";
    out += kChannelNames[bit];
  }
  return out.empty() ? "none" : out;
}

std::optional<std::uint16_t> channel_mask(const std::string& list) {
  std::uint16_t mask = 0;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    const std::string name = list.substr(start, comma - start);
    unsigned bit = 0;
    while (bit < telemetry::kChannelCount && name != kChannelNames[bit]) ++bit;
    if (bit == telemetry::kChannelCount) return std::nullopt;
    mask = static_cast<std::uint16_t>(mask | (1U << bit));
    start = comma + 1;
  }
  return mask;
}

std::string describe_refusal(const LinkBudget& b, unsigned baud) {
  if (b.fits) return "";
  char text[512];
  char mask[8];
  std::snprintf(mask, sizeof mask, "0x%04x", b.largest_mask);
  const std::string fits_channels =
      b.largest_mask == 0 ? std::string("no channel fits")
                          : "only " + channel_names(b.largest_mask) + " fit (mask " + mask + ")";
  const std::string fits_decimation =
      b.smallest_decimation == 0 ? std::string("no decimation (the keepalive alone fills it)")
                                 : "decimation " + std::to_string(b.smallest_decimation);
  std::snprintf(text, sizeof text,
                "telemetry of %s at decimation %u needs %.0f bytes/s; %u baud (8N1) carries %.0f "
                "bytes/s after the keepalive's %.0f: at decimation %u %s; all of them need %s",
                channel_names(b.mask).c_str(), b.decimation, b.bytes_per_s, baud, b.capacity_per_s,
                kStatusResponseLineBytes / kKeepaliveIntervalS, b.decimation, fits_channels.c_str(),
                fits_decimation.c_str());
  return text;
}

}  // namespace nanoservo::board
