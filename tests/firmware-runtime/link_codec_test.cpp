// The link codec (firmware/link/README.md, "Frames"): every message round-trips field by
// field, frames survive COBS including its 0xFF block path, the parsers reject by reason, and
// the host's StreamSplitter separates interleaved telemetry and responses.
#include <gtest/gtest.h>

#include <numeric>
#include <vector>

#include "link_test_support.hpp"
#include "nanoservo/link/describe_response.hpp"
#include "nanoservo/link/frame_codec.hpp"
#include "nanoservo/link/messages.hpp"
#include "nanoservo/link/stream_splitter.hpp"
#include "nanoservo/telemetry/record.hpp"

namespace {

using namespace nanoservo;
using link::CommandId;
using link::FrameError;
using link::Reason;
using link::Status;

// COBS-decodes one line (delimiter included) into its frame.
std::vector<std::byte> unframe(std::span<const std::byte> line) {
  EXPECT_FALSE(line.empty());
  EXPECT_EQ(line.back(), std::byte{0});
  std::vector<std::byte> frame(line.size());
  const std::ptrdiff_t n = telemetry::cobs::decode(line.first(line.size() - 1), frame);
  EXPECT_GE(n, 0);
  frame.resize(static_cast<std::size_t>(n < 0 ? 0 : n));
  return frame;
}

template <class Message>
Message round_trip(const Message& m) {
  const std::vector<std::byte> bytes = test::payload_of(m);
  Message back{};
  EXPECT_TRUE(link::decode_message(bytes, back));
  // One byte more or less is not the message.
  std::vector<std::byte> longer = bytes;
  longer.push_back(std::byte{0});
  Message other{};
  EXPECT_FALSE(link::decode_message(longer, other));
  if (!bytes.empty()) {
    EXPECT_FALSE(
        link::decode_message(std::span<const std::byte>(bytes).first(bytes.size() - 1), other));
  }
  return back;
}

TEST(LinkCodec, CommandFrameRoundTripsWithItsSequenceAndPayload) {
  const std::vector<std::byte> payload = {std::byte{1}, std::byte{0}, std::byte{0xFE}};
  const std::vector<std::byte> line = test::command_frame(0xBEEF, CommandId::kConfigure, payload);
  ASSERT_EQ(line.size(), link::line_bytes(6 + 3 + 4));
  const std::vector<std::byte> frame = unframe(line);
  const link::ParsedCommand parsed = link::parse_command(frame);
  ASSERT_EQ(parsed.error, FrameError::kNone);
  EXPECT_EQ(parsed.header.sequence, 0xBEEF);
  EXPECT_EQ(parsed.header.command, static_cast<std::uint8_t>(CommandId::kConfigure));
  EXPECT_EQ(parsed.header.version, link::kProtocolVersion);
  ASSERT_EQ(parsed.payload.size(), payload.size());
  EXPECT_TRUE(std::equal(payload.begin(), payload.end(), parsed.payload.begin()));
  // The frame layout of README.md: type, version, seq (LE), command, length, payload, CRC.
  EXPECT_EQ(frame[0], std::byte{0x02});
  EXPECT_EQ(frame[1], std::byte{1});
  EXPECT_EQ(frame[2], std::byte{0xEF});
  EXPECT_EQ(frame[3], std::byte{0xBE});
  EXPECT_EQ(frame[4], std::byte{0x03});
  EXPECT_EQ(frame[5], std::byte{3});
  EXPECT_EQ(frame.size(), 6U + 3U + 4U);
}

TEST(LinkCodec, ResponseFrameRoundTrips) {
  const link::Refusal detail{3, 5, 0x01020304U, 0xA0B0C0D0U};
  const std::vector<std::byte> payload = test::payload_of(detail);
  std::vector<std::byte> line(link::kMaxResponseLineBytes);
  line.resize(
      link::encode_response({7, 0x08, Status::kRefused, Reason::kNoController}, payload, line));
  const std::vector<std::byte> frame = unframe(line);
  const link::ParsedResponse parsed = link::parse_response(frame);
  ASSERT_EQ(parsed.error, FrameError::kNone);
  EXPECT_EQ(parsed.header.sequence, 7);
  EXPECT_EQ(parsed.header.command, 0x08);
  EXPECT_EQ(parsed.header.status, Status::kRefused);
  EXPECT_EQ(parsed.header.reason, Reason::kNoController);
  link::Refusal back;
  ASSERT_TRUE(link::decode_message(parsed.payload, back));
  EXPECT_EQ(back.app_status, 3);
  EXPECT_EQ(back.blob_error, 5);
  EXPECT_EQ(back.a, 0x01020304U);
  EXPECT_EQ(back.b, 0xA0B0C0D0U);
}

// A payload of 255 non-zero bytes makes a frame with a run of more than 254 non-zero bytes:
// its COBS encoding has a 0xFF block, which the assembler must decode like any other.
TEST(LinkCodec, LongNonZeroRunsTakeTheCobsFullBlockPath) {
  std::vector<std::byte> payload(link::kMaxPayloadBytes);
  for (std::size_t i = 0; i < payload.size(); ++i) {
    payload[i] = static_cast<std::byte>(1 + i % 255);
  }
  const std::vector<std::byte> line = test::command_frame(0x0101, CommandId::kLoadChunk, payload);
  ASSERT_GT(line.size(), 256U);
  EXPECT_NE(std::find(line.begin(), line.end(), std::byte{0xFF}), line.end());
  EXPECT_EQ(line[0], std::byte{0xFF});  // header bytes 0x02 0x01 0x01 0x01 0x06 0xFF are non-zero
  link::FrameAssembler<link::kMaxCommandFrameBytes> assembler;
  link::Assembly last = link::Assembly::kPending;
  for (const std::byte b : line) last = assembler.feed(b);
  ASSERT_EQ(last, link::Assembly::kFrame);
  const link::ParsedCommand parsed = link::parse_command(assembler.frame());
  ASSERT_EQ(parsed.error, FrameError::kNone);
  EXPECT_TRUE(
      std::equal(payload.begin(), payload.end(), parsed.payload.begin(), parsed.payload.end()));
}

TEST(LinkCodec, ParsersRejectByReason) {
  std::vector<std::byte> frame = unframe(test::command_frame(1, CommandId::kHello));
  EXPECT_EQ(link::parse_command(std::span<const std::byte>(frame).first(9)).error,
            FrameError::kTooShort);
  std::vector<std::byte> flipped = frame;
  flipped[4] ^= std::byte{0x01};
  EXPECT_EQ(link::parse_command(flipped).error, FrameError::kBadCrc);
  // Re-sealed frames: the CRC is right, one header field is not.
  auto resealed = [](std::vector<std::byte> body) {
    body.resize(body.size() - 4);
    std::vector<std::byte> line(link::kMaxResponseLineBytes);
    line.resize(link::seal_frame(body, line));
    return unframe(line);
  };
  std::vector<std::byte> typed = frame;
  typed[0] = std::byte{0x03};
  EXPECT_EQ(link::parse_command(resealed(typed)).error, FrameError::kBadType);
  std::vector<std::byte> versioned = frame;
  versioned[1] = std::byte{2};
  const link::ParsedCommand other = link::parse_command(resealed(versioned));
  EXPECT_EQ(other.error, FrameError::kBadVersion);
  EXPECT_EQ(other.header.sequence, 1);  // readable: the host gets its answer
  EXPECT_EQ(other.header.version, 2);
  std::vector<std::byte> lengthy = frame;
  lengthy[5] = std::byte{1};
  EXPECT_EQ(link::parse_command(resealed(lengthy)).error, FrameError::kBadLength);
}

TEST(LinkCodec, TypedRequestsEncodeAsTheirPayload) {
  const link::TelemetryRequest request{0x03FF, 20, 1};
  std::vector<std::byte> line(link::kMaxCommandLineBytes);
  line.resize(link::encode_request(9, CommandId::kTelemetry, request, line));
  EXPECT_EQ(line, test::command_frame(9, CommandId::kTelemetry, test::payload_of(request)));
  const std::vector<std::byte> too_long(252, std::byte{1});
  std::vector<std::byte> out(link::kMaxCommandLineBytes);
  EXPECT_EQ(link::encode_request(9, CommandId::kLoadChunk, link::LoadChunk{0, too_long}, out), 0U);
  const std::vector<std::byte> longest(251, std::byte{1});
  EXPECT_GT(link::encode_request(9, CommandId::kLoadChunk, link::LoadChunk{0, longest}, out), 0U);
}

TEST(LinkCodec, EncodersRefuseWhatDoesNotFit) {
  std::vector<std::byte> payload(link::kMaxPayloadBytes + 1, std::byte{1});
  std::vector<std::byte> line(1000);
  EXPECT_EQ(link::encode_command(1, CommandId::kLoadChunk, payload, line), 0U);
  std::vector<std::byte> small(8);
  EXPECT_EQ(link::encode_command(1, CommandId::kHello, {}, small), 0U);
}

TEST(LinkCodec, MessagesRoundTripFieldByField) {
  link::HelloInfo hello;
  hello.numeric = 1;
  hello.loop_rate_hz = 20000.0F;
  hello.controller_loaded = 1;
  hello.controller_crc = 0xCAFEF00DU;
  hello.controller_name.assign("paper-50hz-robust");
  hello.firmware_id.assign("nanoservo nucleo-g474re");
  hello.build_hash.assign("0123456789abcdef0123456789abcdef01234567");
  const link::HelloInfo h = round_trip(hello);
  EXPECT_EQ(h.protocol_version, link::kProtocolVersion);
  EXPECT_EQ(h.numeric, 1);
  EXPECT_EQ(h.loop_rate_hz, 20000.0F);
  EXPECT_EQ(h.max_blob_bytes, blob::kMaxBlobBytes);
  EXPECT_EQ(h.max_chunk_bytes, link::kMaxChunkBytes);
  EXPECT_EQ(h.controller_crc, 0xCAFEF00DU);
  EXPECT_EQ(h.controller_name.view(), "paper-50hz-robust");
  EXPECT_EQ(h.firmware_id.view(), "nanoservo nucleo-g474re");
  EXPECT_EQ(h.build_hash.view(), "0123456789abcdef0123456789abcdef01234567");

  link::StatusInfo status;
  std::uint32_t v = 1;
  status.state = 2;
  status.latched_fault = 7;
  status.fault_mask = 0x80;
  status.boot_load = 3;
  status.boot_app_status = 5;
  status.boot_blob_error = 5;
  status.upload_active = 1;
  for (std::uint32_t* f :
       {&status.upload_received, &status.sample_index, &status.link.frames_ok,
        &status.link.bad_cobs, &status.link.bad_crc, &status.link.bad_version,
        &status.link.bad_format, &status.link.oversized, &status.overruns,
        &status.telemetry_overflows, &status.telemetry_frames, &status.rejected_blobs,
        &status.coefficient_generation, &status.uploads_abandoned, &status.watchdog_trips,
        &status.watchdog_ms, &status.fault_count}) {
    *f = v++ * 0x01010101U;
  }
  std::iota(status.max_cycles.cycles.begin(), status.max_cycles.cycles.end(), 1000U);
  const link::StatusInfo s = round_trip(status);
  EXPECT_EQ(test::payload_of(s), test::payload_of(status));
  EXPECT_EQ(s.watchdog_ms, status.watchdog_ms);
  EXPECT_EQ(s.max_cycles.cycles[6], 1006U);
  EXPECT_EQ(s.link.oversized, status.link.oversized);

  link::ConfigureRequest c;
  c.waveform = 1;
  c.amplitude_um = 45.0F;
  c.offset_um = 50.0F;
  c.rest_um = -0.0F;
  c.frequency_hz = 50.0F;
  c.phase_rad = 1.5F;
  c.ramp_samples = 2000;
  c.travel_min_counts = -4167;
  c.travel_max_counts = 100000;
  c.fault_ramp_samples = 12345;
  c.injection_shape = 2;
  c.injection_start_s = 0.25F;
  c.watchdog_ms = 0;
  c.turnaround_fraction = 0.2F;
  const std::vector<std::byte> configure_bytes = test::payload_of(c);
  EXPECT_EQ(configure_bytes.size(), link::kConfigureRequestBytes);
  EXPECT_EQ(round_trip(c).turnaround_fraction, 0.2F);
  // The last field, at offset 72 (firmware/link/README.md): 0.2F is 0x3E4CCCCD, little endian.
  EXPECT_EQ(configure_bytes[72], std::byte{0xCD});
  EXPECT_EQ(configure_bytes[75], std::byte{0x3E});
  EXPECT_EQ(configure_bytes[link::kFieldInjectionShape], std::byte{2});
  EXPECT_EQ(configure_bytes[link::kFieldAntiwindup], std::byte{2});
  EXPECT_EQ(test::payload_of(round_trip(c)), configure_bytes);

  EXPECT_EQ(test::payload_of(round_trip(link::TelemetryRequest{0x03FF, 20, 1})).size(), 7U);
  const link::LoadBeginRequest begin = round_trip(test::begin_request(configure_bytes, "x"));
  EXPECT_EQ(begin.total_bytes, link::kConfigureRequestBytes);
  EXPECT_EQ(begin.blob_crc, crc32(configure_bytes));
  EXPECT_EQ(begin.name.view(), "x");
  EXPECT_EQ(round_trip(link::CommitInfo{1, 2, 1}).saved, 1);
  EXPECT_EQ(round_trip(link::ChunkAck{77}).received, 77U);
  EXPECT_EQ(round_trip(link::VersionInfo{}).firmware_version, link::kProtocolVersion);
}

TEST(LinkCodec, NamesLongerThanTheLimitDoNotDecode) {
  std::vector<std::byte> bytes = {std::byte{0}, std::byte{0}, std::byte{0},
                                  std::byte{0}, std::byte{0}, std::byte{0},
                                  std::byte{0}, std::byte{0}, std::byte{33}};
  bytes.resize(bytes.size() + 33, std::byte{'a'});
  link::LoadBeginRequest begin;
  EXPECT_FALSE(link::decode_message(bytes, begin));
  link::Name name;
  name.assign("tab\there");
  EXPECT_FALSE(name.printable());
  name.assign("");
  EXPECT_FALSE(name.printable());
}

// Device output as a host sees it: telemetry and responses interleaved, whole frames each,
// read in pieces of any size, with line noise between them.
TEST(LinkCodec, StreamSplitterSeparatesTelemetryFromResponses) {
  std::vector<std::byte> stream;
  auto append = [&](std::span<const std::byte> line) {
    stream.insert(stream.end(), line.begin(), line.end());
  };
  std::array<std::byte, telemetry::kMaxFrameBytes> tele{};
  telemetry::Record record;
  std::vector<std::byte> response(link::kMaxResponseLineBytes);
  for (std::uint32_t i = 0; i < 5; ++i) {
    record.sample_index = 20 * i + (i == 4 ? 40U : 0U);  // two records lost before the last
    record.dac_code = 1000 + i;
    append(std::span<const std::byte>(tele).first(telemetry::encode_frame(
        record, {telemetry::NumericTag::kF32, telemetry::kLoopSignalsMask, 0, 20}, tele)));
    const std::size_t n = link::encode_response(
        {static_cast<std::uint16_t>(i), 0x02, Status::kOk, Reason::kNone}, {}, response);
    append(std::span<const std::byte>(response).first(n));
    stream.push_back(std::byte{0x55});  // noise: a bad frame at the next delimiter
    stream.push_back(std::byte{0});
  }
  for (const std::size_t piece : {std::size_t{1}, std::size_t{7}, stream.size()}) {
    link::StreamSplitter splitter;
    std::vector<std::uint32_t> samples;
    std::vector<std::uint16_t> sequences;
    for (std::size_t at = 0; at < stream.size(); at += piece) {
      const std::size_t n = std::min(piece, stream.size() - at);
      splitter.feed(
          std::span<const std::byte>(stream).subspan(at, n),
          [&](const telemetry::DecodedFrame& f) { samples.push_back(f.sample_index); },
          [&](const link::Response& r) { sequences.push_back(r.header.sequence); });
    }
    EXPECT_EQ(samples, (std::vector<std::uint32_t>{0, 20, 40, 60, 120}));
    EXPECT_EQ(splitter.counters().missing_records, 2U);
    EXPECT_EQ(sequences, (std::vector<std::uint16_t>{0, 1, 2, 3, 4}));
    EXPECT_EQ(splitter.counters().telemetry_frames, 5U);
    EXPECT_EQ(splitter.counters().responses, 5U);
    EXPECT_EQ(splitter.counters().bad_cobs, 5U);  // the one-byte noise frames
  }
}

TEST(LinkCodec, DescribeNamesTheReasonWithItsNumbers) {
  link::Response r;
  r.header.status = Status::kRefused;
  r.header.reason = Reason::kSampleRateMismatch;
  auto with = [&](link::Refusal f) {
    const std::vector<std::byte> bytes = test::payload_of(f);
    std::copy(bytes.begin(), bytes.end(), r.bytes.begin());
    r.size = bytes.size();
    return link::describe(r);
  };
  EXPECT_EQ(
      with({10, 0, std::bit_cast<std::uint32_t>(10000.0F), std::bit_cast<std::uint32_t>(20000.0F)}),
      "refused: controller designed for 10000 Hz, loop runs at 20000 Hz");
  r.header.reason = Reason::kBlobRejected;
  EXPECT_EQ(with({5, static_cast<std::uint8_t>(blob::BlobError::kBadCrc), 12, 0}),
            "refused: blob rejected: CRC-32 mismatch at byte offset 12");
  r.header.reason = Reason::kNotIdle;
  EXPECT_EQ(with({0, 0, 2, 0}), "refused: not idle (state tracking)");
  r.header.reason = Reason::kNoController;
  EXPECT_EQ(with({}), "refused: no verified controller");
  r.header.status = Status::kVersionMismatch;
  r.header.reason = Reason::kVersionMismatch;
  const std::vector<std::byte> v = test::payload_of(link::VersionInfo{});
  std::copy(v.begin(), v.end(), r.bytes.begin());
  r.size = v.size();
  EXPECT_EQ(link::describe(r), "firmware speaks protocol version 1, this host version 1");
}

}  // namespace
