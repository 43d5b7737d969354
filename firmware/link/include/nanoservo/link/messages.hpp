#pragma once
// The payloads of the commands and responses (README.md, "Commands"), one struct each, with
// encode(ByteWriter&) and decode(ByteReader&) -> bool. decode() is false unless the payload
// holds exactly the fields, so a payload of the wrong length never reaches a command.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "nanoservo/base/byte_order.hpp"
#include "nanoservo/identify/identify_plan.hpp"
#include "nanoservo/identify/point_result.hpp"
#include "nanoservo/link/protocol.hpp"

namespace nanoservo::link {

// A length-prefixed string of at most N bytes (u8 length, then the bytes, no terminator).
template <std::size_t N>
struct Text {
  static_assert(N <= 255);
  std::array<char, N> chars{};
  std::uint8_t size = 0;

  constexpr std::string_view view() const { return {chars.data(), size}; }
  // Copies at most N bytes of `s`.
  constexpr void assign(std::string_view s) {
    size = static_cast<std::uint8_t>(s.size() < N ? s.size() : N);
    for (std::size_t i = 0; i < size; ++i) chars[i] = s[i];
  }
  // 1..N printable ASCII characters (what a controller name must be).
  constexpr bool printable() const {
    if (size == 0) return false;
    for (std::size_t i = 0; i < size; ++i) {
      if (chars[i] < ' ' || chars[i] > '~') return false;
    }
    return true;
  }
};

template <std::size_t N>
constexpr void encode(ByteWriter& w, const Text<N>& text) {
  w.u8(text.size);
  for (std::size_t i = 0; i < text.size; ++i) w.u8(static_cast<std::uint8_t>(text.chars[i]));
}

template <std::size_t N>
constexpr bool decode(ByteReader& r, Text<N>& text) {
  const std::uint8_t size = r.u8();
  if (size > N || size > r.remaining()) return false;
  text.size = size;
  for (std::size_t i = 0; i < size; ++i) text.chars[i] = static_cast<char>(r.u8());
  return !r.truncated();
}

using Name = Text<kMaxNameBytes>;

// hello -> response payload.
struct HelloInfo {
  std::uint8_t protocol_version = kProtocolVersion;
  std::uint8_t numeric = 0;  // 0 float32, 1 Q31 (telemetry::NumericTag)
  float loop_rate_hz = 0.0F;
  std::uint16_t max_blob_bytes = static_cast<std::uint16_t>(kMaxBlobBytes);
  std::uint8_t max_chunk_bytes = static_cast<std::uint8_t>(kMaxChunkBytes);
  std::uint8_t controller_loaded = 0;
  std::uint32_t controller_crc = 0;  // CRC-32 of the loaded blob (the whole controller.bin)
  Name controller_name{};
  Text<32> firmware_id{};
  Text<40> build_hash{};
};

constexpr void encode(ByteWriter& w, const HelloInfo& h) {
  w.u8(h.protocol_version);
  w.u8(h.numeric);
  w.f32(h.loop_rate_hz);
  w.u16(h.max_blob_bytes);
  w.u8(h.max_chunk_bytes);
  w.u8(h.controller_loaded);
  w.u32(h.controller_crc);
  encode(w, h.controller_name);
  encode(w, h.firmware_id);
  encode(w, h.build_hash);
}

constexpr bool decode(ByteReader& r, HelloInfo& h) {
  h.protocol_version = r.u8();
  h.numeric = r.u8();
  h.loop_rate_hz = r.f32();
  h.max_blob_bytes = r.u16();
  h.max_chunk_bytes = r.u8();
  h.controller_loaded = r.u8();
  h.controller_crc = r.u32();
  return decode(r, h.controller_name) && decode(r, h.firmware_id) && decode(r, h.build_hash) &&
         !r.truncated() && r.remaining() == 0;
}

// What boot found in the store (status).
enum class BootLoad : std::uint8_t {
  kNoRecord = 0,          // the store holds no valid record: no controller
  kLoaded = 1,            // the stored controller is active
  kRecordUnreadable = 2,  // a record, but not a controller record (README.md, "Stored record")
  kRejected = 3,          // ServoApp refused the stored blob (boot_app_status, boot_blob_error)
};

// Frame counters of the device's command decoder.
struct LinkCounters {
  std::uint32_t frames_ok = 0;    // valid command frames (each got a response)
  std::uint32_t bad_cobs = 0;     // not a COBS encoding
  std::uint32_t bad_crc = 0;      // CRC-32 mismatch (or shorter than a header)
  std::uint32_t bad_version = 0;  // CRC good, other protocol version (answered)
  std::uint32_t bad_format = 0;   // CRC good, wrong frame type or length byte
  std::uint32_t oversized = 0;    // more bytes than the largest command before a delimiter
};

// The largest step cycles per ServoApp stage (ServoApp::max_cycles()).
struct StageMaxCycles {
  std::array<std::uint32_t, 7> cycles{};  // encoder, checks, reference, control, output,
                                          // telemetry, total
};

// status -> response payload.
struct StatusInfo {
  std::uint8_t state = 0;          // supervisor::State
  std::uint8_t latched_fault = 0;  // supervisor::FaultCode
  std::uint16_t fault_mask = 0;
  std::uint8_t boot_load = 0;        // BootLoad
  std::uint8_t boot_app_status = 0;  // app::AppStatus of the boot load
  std::uint8_t boot_blob_error = 0;  // blob::BlobError of the boot load
  std::uint8_t upload_active = 0;
  std::uint32_t upload_received = 0;
  std::uint32_t sample_index = 0;
  LinkCounters link{};
  std::uint32_t overruns = 0;  // the control tick's overrun count
  std::uint32_t telemetry_overflows = 0;
  std::uint32_t telemetry_frames = 0;  // telemetry frames written to the port
  std::uint32_t rejected_blobs = 0;
  std::uint32_t coefficient_generation = 0;
  std::uint32_t uploads_abandoned = 0;
  std::uint32_t watchdog_trips = 0;
  std::uint32_t watchdog_ms = 0;  // 0: off
  std::uint32_t fault_count = 0;  // faults raised since boot
  StageMaxCycles max_cycles{};
};

constexpr void encode(ByteWriter& w, const LinkCounters& c) {
  for (const std::uint32_t v :
       {c.frames_ok, c.bad_cobs, c.bad_crc, c.bad_version, c.bad_format, c.oversized}) {
    w.u32(v);
  }
}

constexpr void decode(ByteReader& r, LinkCounters& c) {
  for (std::uint32_t* v :
       {&c.frames_ok, &c.bad_cobs, &c.bad_crc, &c.bad_version, &c.bad_format, &c.oversized}) {
    *v = r.u32();
  }
}

constexpr void encode(ByteWriter& w, const StatusInfo& s) {
  for (const std::uint8_t v : {s.state, s.latched_fault}) w.u8(v);
  w.u16(s.fault_mask);
  for (const std::uint8_t v :
       {s.boot_load, s.boot_app_status, s.boot_blob_error, s.upload_active}) {
    w.u8(v);
  }
  w.u32(s.upload_received);
  w.u32(s.sample_index);
  encode(w, s.link);
  for (const std::uint32_t v : {s.overruns, s.telemetry_overflows, s.telemetry_frames,
                                s.rejected_blobs, s.coefficient_generation, s.uploads_abandoned,
                                s.watchdog_trips, s.watchdog_ms, s.fault_count}) {
    w.u32(v);
  }
  for (const std::uint32_t v : s.max_cycles.cycles) w.u32(v);
}

constexpr bool decode(ByteReader& r, StatusInfo& s) {
  s.state = r.u8();
  s.latched_fault = r.u8();
  s.fault_mask = r.u16();
  for (std::uint8_t* v : {&s.boot_load, &s.boot_app_status, &s.boot_blob_error, &s.upload_active}) {
    *v = r.u8();
  }
  s.upload_received = r.u32();
  s.sample_index = r.u32();
  decode(r, s.link);
  for (std::uint32_t* v : {&s.overruns, &s.telemetry_overflows, &s.telemetry_frames,
                           &s.rejected_blobs, &s.coefficient_generation, &s.uploads_abandoned,
                           &s.watchdog_trips, &s.watchdog_ms, &s.fault_count}) {
    *v = r.u32();
  }
  for (std::uint32_t& v : s.max_cycles.cycles) v = r.u32();
  return !r.truncated() && r.remaining() == 0;
}

// configure -> request payload (units: README.md, "configure").
struct ConfigureRequest {
  std::uint8_t waveform = 0;  // reference::Waveform: 0 sine, 1 triangle
  float amplitude_um = 0.0F;
  float offset_um = 0.0F;
  float rest_um = 0.0F;
  float frequency_hz = 0.0F;
  float phase_rad = 0.0F;
  std::uint32_t ramp_samples = 0;
  std::uint8_t rest_at_measured_position = 1;
  std::uint8_t antiwindup = 2;  // AntiwindupMode: 0 none, 1 W-P, 2 robust, 3 adaptive
  std::uint32_t max_encoder_step_counts = 0;
  std::int32_t travel_min_counts = 0;
  std::int32_t travel_max_counts = 0;
  std::uint32_t saturation_threshold = 0;
  std::uint32_t arming_samples = 0;
  std::uint32_t fault_ramp_samples = 0;
  std::uint8_t injection_shape = 0;  // reference::InjectionShape: 0 off, 1 pulse, 2 sine
  float injection_amplitude_v = 0.0F;
  float injection_frequency_hz = 0.0F;
  float injection_width_s = 0.0F;
  float injection_start_s = 0.0F;
  std::uint32_t watchdog_ms = kDefaultWatchdogMs;  // 0: off
  // The triangle's rounded share of each scan line (reference::ReferenceConfig), in [0, 1].
  float turnaround_fraction = 0.0F;
};

constexpr void encode(ByteWriter& w, const ConfigureRequest& c) {
  w.u8(c.waveform);
  for (const float v : {c.amplitude_um, c.offset_um, c.rest_um, c.frequency_hz, c.phase_rad}) {
    w.f32(v);
  }
  w.u32(c.ramp_samples);
  w.u8(c.rest_at_measured_position);
  w.u8(c.antiwindup);
  w.u32(c.max_encoder_step_counts);
  w.i32(c.travel_min_counts);
  w.i32(c.travel_max_counts);
  for (const std::uint32_t v : {c.saturation_threshold, c.arming_samples, c.fault_ramp_samples}) {
    w.u32(v);
  }
  w.u8(c.injection_shape);
  for (const float v : {c.injection_amplitude_v, c.injection_frequency_hz, c.injection_width_s,
                        c.injection_start_s}) {
    w.f32(v);
  }
  w.u32(c.watchdog_ms);
  w.f32(c.turnaround_fraction);
}

constexpr bool decode(ByteReader& r, ConfigureRequest& c) {
  c.waveform = r.u8();
  for (float* v : {&c.amplitude_um, &c.offset_um, &c.rest_um, &c.frequency_hz, &c.phase_rad}) {
    *v = r.f32();
  }
  c.ramp_samples = r.u32();
  c.rest_at_measured_position = r.u8();
  c.antiwindup = r.u8();
  c.max_encoder_step_counts = r.u32();
  c.travel_min_counts = r.i32();
  c.travel_max_counts = r.i32();
  for (std::uint32_t* v : {&c.saturation_threshold, &c.arming_samples, &c.fault_ramp_samples}) {
    *v = r.u32();
  }
  c.injection_shape = r.u8();
  for (float* v : {&c.injection_amplitude_v, &c.injection_frequency_hz, &c.injection_width_s,
                   &c.injection_start_s}) {
    *v = r.f32();
  }
  c.watchdog_ms = r.u32();
  c.turnaround_fraction = r.f32();
  return !r.truncated() && r.remaining() == 0;
}

// Offsets of the configure fields that the link itself range-checks (the refusal's value a).
inline constexpr std::uint32_t kFieldWaveform = 0;
inline constexpr std::uint32_t kFieldRestAtMeasured = 25;
inline constexpr std::uint32_t kFieldAntiwindup = 26;
inline constexpr std::uint32_t kFieldInjectionShape = 51;
inline constexpr std::uint32_t kFieldWatchdog = 68;
inline constexpr std::size_t kConfigureRequestBytes = 76;

// telemetry -> request payload.
struct TelemetryRequest {
  std::uint16_t channel_mask = 0;
  std::uint32_t decimation = 1;  // >= 1
  std::uint8_t enabled = 1;
};

constexpr void encode(ByteWriter& w, const TelemetryRequest& t) {
  w.u16(t.channel_mask);
  w.u32(t.decimation);
  w.u8(t.enabled);
}

constexpr bool decode(ByteReader& r, TelemetryRequest& t) {
  t.channel_mask = r.u16();
  t.decimation = r.u32();
  t.enabled = r.u8();
  return !r.truncated() && r.remaining() == 0;
}

// load-begin -> request payload.
struct LoadBeginRequest {
  std::uint32_t total_bytes = 0;
  std::uint32_t blob_crc = 0;  // CRC-32/IEEE of the whole blob
  Name name{};
};

constexpr void encode(ByteWriter& w, const LoadBeginRequest& b) {
  w.u32(b.total_bytes);
  w.u32(b.blob_crc);
  encode(w, b.name);
}

constexpr bool decode(ByteReader& r, LoadBeginRequest& b) {
  b.total_bytes = r.u32();
  b.blob_crc = r.u32();
  return decode(r, b.name) && !r.truncated() && r.remaining() == 0;
}

// load-chunk -> request payload: u32 offset, then the bytes (the rest of the payload).
struct LoadChunk {
  std::uint32_t offset = 0;
  std::span<const std::byte> bytes{};
};

constexpr void encode(ByteWriter& w, const LoadChunk& c) {
  w.u32(c.offset);
  for (const std::byte b : c.bytes) w.u8(static_cast<std::uint8_t>(b));
}

// `payload` is the whole chunk payload; the bytes are a view into it.
constexpr bool decode_chunk(std::span<const std::byte> payload, LoadChunk& c) {
  if (payload.size() < 5) return false;
  ByteReader r(payload);
  c.offset = r.u32();
  c.bytes = payload.subspan(4);
  return true;
}

// load-chunk -> response payload (ok): the bytes received so far.
struct ChunkAck {
  std::uint32_t received = 0;
};

constexpr void encode(ByteWriter& w, const ChunkAck& a) {
  w.u32(a.received);
}

constexpr bool decode(ByteReader& r, ChunkAck& a) {
  a.received = r.u32();
  return !r.truncated() && r.remaining() == 0;
}

// load-commit -> response payload (ok).
struct CommitInfo {
  std::uint32_t blob_crc = 0;
  std::uint32_t coefficient_generation = 0;
  std::uint8_t saved = 0;  // 1: Store::save accepted the record
};

constexpr void encode(ByteWriter& w, const CommitInfo& c) {
  w.u32(c.blob_crc);
  w.u32(c.coefficient_generation);
  w.u8(c.saved);
}

constexpr bool decode(ByteReader& r, CommitInfo& c) {
  c.blob_crc = r.u32();
  c.coefficient_generation = r.u32();
  c.saved = r.u8();
  return !r.truncated() && r.remaining() == 0;
}

// The payload of every refused or bad-request response (README.md, "Refusals").
struct Refusal {
  std::uint8_t app_status = 0;  // app::AppStatus behind the reason, 0 if none
  std::uint8_t blob_error = 0;  // blob::BlobError for kBlobRejected, else 0
  std::uint32_t a = 0;          // per reason (README.md)
  std::uint32_t b = 0;
};

constexpr void encode(ByteWriter& w, const Refusal& f) {
  w.u8(f.app_status);
  w.u8(f.blob_error);
  w.u32(f.a);
  w.u32(f.b);
}

constexpr bool decode(ByteReader& r, Refusal& f) {
  f.app_status = r.u8();
  f.blob_error = r.u8();
  f.a = r.u32();
  f.b = r.u32();
  return !r.truncated() && r.remaining() == 0;
}

// version mismatch -> response payload: the firmware's protocol version.
struct VersionInfo {
  std::uint8_t firmware_version = kProtocolVersion;
};

constexpr void encode(ByteWriter& w, const VersionInfo& v) {
  w.u8(v.firmware_version);
}

constexpr bool decode(ByteReader& r, VersionInfo& v) {
  v.firmware_version = r.u8();
  return !r.truncated() && r.remaining() == 0;
}

// identify-plan -> request payload (README.md, "Identification"): the plan's header.
struct IdentifyPlanRequest {
  identify::PlanHeader header{};
};
inline constexpr std::size_t kIdentifyPlanBytes = 37;

constexpr void encode(ByteWriter& w, const IdentifyPlanRequest& p) {
  const identify::PlanHeader& h = p.header;
  w.u8(h.closed_loop);
  for (const float v : {h.bias_v, h.amplitude_v, h.amplitude2_v, h.dc_gain_um_per_v,
                        h.peak_gain_um_per_v, h.settle_s}) {
    w.f32(v);
  }
  w.u16(h.settle_periods);
  w.f32(h.block_s);
  w.u8(h.blocks);
  w.f32(h.ramp_s);
  w.u8(h.points);
}

constexpr bool decode(ByteReader& r, IdentifyPlanRequest& p) {
  identify::PlanHeader& h = p.header;
  h.closed_loop = r.u8();
  for (float* v : {&h.bias_v, &h.amplitude_v, &h.amplitude2_v, &h.dc_gain_um_per_v,
                   &h.peak_gain_um_per_v, &h.settle_s}) {
    *v = r.f32();
  }
  h.settle_periods = r.u16();
  h.block_s = r.f32();
  h.blocks = r.u8();
  h.ramp_s = r.f32();
  h.points = r.u8();
  return !r.truncated() && r.remaining() == 0;
}

// identify-frequencies -> request payload: u8 index of the first, then 1 … 60 f32 frequencies.
inline constexpr std::size_t kMaxFrequenciesPerFrame = 60;
struct IdentifyFrequencies {
  std::uint8_t first = 0;
  std::uint8_t count = 0;
  std::array<float, kMaxFrequenciesPerFrame> hz{};
};

constexpr void encode(ByteWriter& w, const IdentifyFrequencies& f) {
  w.u8(f.first);
  for (std::size_t i = 0; i < f.count; ++i) w.f32(f.hz[i]);
}

constexpr bool decode(ByteReader& r, IdentifyFrequencies& f) {
  f.first = r.u8();
  const std::size_t rest = r.remaining();
  if (r.truncated() || rest == 0 || rest % 4 != 0 || rest / 4 > kMaxFrequenciesPerFrame) {
    return false;
  }
  f.count = static_cast<std::uint8_t>(rest / 4);
  for (std::size_t i = 0; i < f.count; ++i) f.hz[i] = r.f32();
  return !r.truncated() && r.remaining() == 0;
}

// identify-start -> response payload (ok): the plan's board time and its segments.
struct IdentifyStartInfo {
  std::uint32_t samples = 0;   // both ramps and every segment, control samples
  std::uint16_t segments = 0;  // points × amplitudes: the results identify-read returns
};

constexpr void encode(ByteWriter& w, const IdentifyStartInfo& i) {
  w.u32(i.samples);
  w.u16(i.segments);
}

constexpr bool decode(ByteReader& r, IdentifyStartInfo& i) {
  i.samples = r.u32();
  i.segments = r.u16();
  return !r.truncated() && r.remaining() == 0;
}

// identify-read -> request payload: the result's index (segment order: point-major, the first
// amplitude before the second).
struct IdentifyReadRequest {
  std::uint16_t index = 0;
};

constexpr void encode(ByteWriter& w, const IdentifyReadRequest& q) {
  w.u16(q.index);
}

constexpr bool decode(ByteReader& r, IdentifyReadRequest& q) {
  q.index = r.u16();
  return !r.truncated() && r.remaining() == 0;
}

// identify-read -> response payload (ok): one measured point (identify/point_result.hpp).
struct IdentifyPoint {
  identify::PointResult result{};
};
inline constexpr std::size_t kIdentifyPointBytes = 44;

constexpr void encode(ByteWriter& w, const IdentifyPoint& p) {
  const identify::PointResult& x = p.result;
  w.u16(x.point);
  w.u8(x.amplitude);
  w.u8(x.blocks);
  w.u32(x.periods);
  w.u32(x.block_samples);
  for (const float v :
       {x.frequency_hz, x.amplitude_v, x.u_re, x.u_im, x.y_re, x.y_im, x.g_sigma, x.distortion}) {
    w.f32(v);
  }
}

constexpr bool decode(ByteReader& r, IdentifyPoint& p) {
  identify::PointResult& x = p.result;
  x.point = r.u16();
  x.amplitude = r.u8();
  x.blocks = r.u8();
  x.periods = r.u32();
  x.block_samples = r.u32();
  for (float* v : {&x.frequency_hz, &x.amplitude_v, &x.u_re, &x.u_im, &x.y_re, &x.y_im, &x.g_sigma,
                   &x.distortion}) {
    *v = r.f32();
  }
  return !r.truncated() && r.remaining() == 0;
}

// Encodes one message into `out`; the written bytes, empty if it does not fit.
template <class Message>
constexpr std::span<const std::byte> encode_message(const Message& m, std::span<std::byte> out) {
  ByteWriter w(out);
  encode(w, m);
  return w.overflowed() ? std::span<const std::byte>{} : w.written();
}

// Decodes a whole payload into `m`; false unless it holds exactly the message's fields.
template <class Message>
constexpr bool decode_message(std::span<const std::byte> payload, Message& m) {
  ByteReader r(payload);
  return decode(r, m);
}

}  // namespace nanoservo::link
