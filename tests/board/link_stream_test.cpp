// The device's stream split by frame type: telemetry records to the firmware's decoder, the
// other frames (responses) whole to the command layer, on one interleaved stream.
#include "nanoservo/board/link_stream.hpp"

#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "nanoservo/base/byte_order.hpp"
#include "nanoservo/base/crc32.hpp"
#include "nanoservo/telemetry/cobs.hpp"
#include "nanoservo/telemetry/record.hpp"

namespace nanoservo::board {
namespace {

std::vector<std::byte> telemetry_frame(std::uint32_t sample_index) {
  telemetry::Record record;
  record.sample_index = sample_index;
  record.channels[0] = 0x3F800000U;  // r = 1.0f
  telemetry::FrameMeta meta;
  meta.decimation = 20;
  std::array<std::byte, telemetry::kMaxFrameBytes> out{};
  const std::size_t n = telemetry::encode_frame(record, meta, out);
  return {out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n)};
}

// A response as the contract frames it: type, version, body, CRC-32 over all before it. Its
// body is long enough to hold zero bytes and a 0x01 that is not at the start.
std::vector<std::byte> response_payload() {
  std::array<std::byte, 64> payload{};
  ByteWriter w(payload);
  w.u8(0x03);
  w.u8(1);
  w.u32(0x00010000U);
  w.u8(0x01);
  w.u32(crc32(w.written()));
  return {w.written().begin(), w.written().end()};
}

std::vector<std::byte> framed(const std::vector<std::byte>& payload) {
  std::vector<std::byte> out(telemetry::cobs::max_encoded_size(payload.size()) + 1);
  const std::size_t n = telemetry::cobs::encode(payload, out);
  out.resize(n);
  out.push_back(std::byte{0});
  return out;
}

struct Collected {
  std::vector<std::uint32_t> samples;
  std::vector<std::vector<std::byte>> others;
};

LinkStream collecting(Collected& c) {
  return LinkStream(
      [&](const telemetry::DecodedFrame& f) { c.samples.push_back(f.sample_index); },
      [&](std::span<const std::byte> p) { c.others.emplace_back(p.begin(), p.end()); });
}

TEST(LinkStream, HandsResponsesBetweenTelemetryFramesToTheCommandLayerWhole) {
  Collected c;
  LinkStream stream = collecting(c);
  std::vector<std::byte> bytes;
  for (const auto& part :
       {telemetry_frame(0), framed(response_payload()), telemetry_frame(20), telemetry_frame(40)}) {
    bytes.insert(bytes.end(), part.begin(), part.end());
  }
  // Byte by byte and in one chunk: where the reads split the stream does not matter.
  for (const std::byte b : bytes) stream.feed(std::span(&b, 1));
  EXPECT_EQ(c.samples, (std::vector<std::uint32_t>{0, 20, 40}));
  ASSERT_EQ(c.others.size(), 1U);
  EXPECT_EQ(c.others[0], response_payload());
  EXPECT_EQ(stream.split_stats().other_frames, 1U);
  EXPECT_EQ(stream.telemetry_stats().bad_format, 0U);
  EXPECT_EQ(stream.telemetry_stats().missing_records, 0U);
}

// A record lost on the way is counted from the sample indices, and a corrupted frame by its
// reason; decoding resumes at the next delimiter.
TEST(LinkStream, CountsALostAndACorruptedRecordAndResumes) {
  Collected c;
  LinkStream stream = collecting(c);
  std::vector<std::byte> corrupted = telemetry_frame(40);
  corrupted[10] ^= std::byte{0x10};
  for (const auto& part :
       {telemetry_frame(0), corrupted, telemetry_frame(60), telemetry_frame(80)}) {
    stream.feed(part);
  }
  EXPECT_EQ(c.samples, (std::vector<std::uint32_t>{0, 60, 80}));
  const telemetry::DecoderStats& s = stream.telemetry_stats();
  EXPECT_EQ(s.bad_crc + s.bad_cobs + s.bad_format, 1U);
  EXPECT_EQ(s.missing_records, 2U);  // 20 and 40
  EXPECT_TRUE(c.others.empty());
}

TEST(LinkStream, SkipsAnOversizedRunAndCountsIt) {
  Collected c;
  LinkStream stream = collecting(c);
  std::vector<std::byte> junk(kMaxLinkFrameBytes + 10, std::byte{0x55});
  junk.push_back(std::byte{0});
  stream.feed(junk);
  stream.feed(telemetry_frame(0));
  EXPECT_EQ(stream.split_stats().oversized, 1U);
  EXPECT_EQ(c.samples.size(), 1U);
}

}  // namespace
}  // namespace nanoservo::board
