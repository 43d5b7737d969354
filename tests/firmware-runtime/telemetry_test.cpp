// Telemetry: COBS vectors, frame round trip, corrupted streams, SPSC ring, decimation,
// overflow counting and partial sink writes.
#include <gtest/gtest.h>

#include <atomic>
#include <random>
#include <thread>
#include <vector>

#include "nanoservo/telemetry/frame_decoder.hpp"
#include "nanoservo/telemetry/telemetry_channel.hpp"

namespace {

using namespace nanoservo::telemetry;

std::vector<std::byte> bytes(std::initializer_list<int> values) {
  std::vector<std::byte> out;
  for (const int v : values) out.push_back(static_cast<std::byte>(v));
  return out;
}

std::vector<std::byte> cobs_encode(const std::vector<std::byte>& in) {
  std::vector<std::byte> out(cobs::max_encoded_size(in.size()));
  const std::size_t n = cobs::encode(in, out);
  EXPECT_GT(n, 0U);
  out.resize(n);
  return out;
}

std::vector<std::byte> cobs_decode(const std::vector<std::byte>& in) {
  std::vector<std::byte> out(in.size());
  const std::ptrdiff_t n = cobs::decode(in, out);
  EXPECT_GE(n, 0);
  out.resize(static_cast<std::size_t>(n < 0 ? 0 : n));
  return out;
}

// The examples of Cheshire & Baker's COBS as commonly tabulated.
TEST(Cobs, KnownVectors) {
  EXPECT_EQ(cobs_encode(bytes({0x00})), bytes({0x01, 0x01}));
  EXPECT_EQ(cobs_encode(bytes({0x00, 0x00})), bytes({0x01, 0x01, 0x01}));
  EXPECT_EQ(cobs_encode(bytes({0x00, 0x11, 0x00})), bytes({0x01, 0x02, 0x11, 0x01}));
  EXPECT_EQ(cobs_encode(bytes({0x11, 0x22, 0x00, 0x33})), bytes({0x03, 0x11, 0x22, 0x02, 0x33}));
  EXPECT_EQ(cobs_encode(bytes({0x11, 0x22, 0x33, 0x44})), bytes({0x05, 0x11, 0x22, 0x33, 0x44}));
  EXPECT_EQ(cobs_encode(bytes({0x11, 0x00, 0x00, 0x00})), bytes({0x02, 0x11, 0x01, 0x01, 0x01}));
  std::vector<std::byte> run254;
  for (int i = 1; i <= 254; ++i) run254.push_back(static_cast<std::byte>(i));
  std::vector<std::byte> want = {std::byte{0xFF}};
  want.insert(want.end(), run254.begin(), run254.end());
  EXPECT_EQ(cobs_encode(run254), want);  // 01..FE -> FF 01..FE
  std::vector<std::byte> run255 = run254;
  run255.push_back(std::byte{0xFF});
  want.push_back(std::byte{0x02});
  want.push_back(std::byte{0xFF});
  EXPECT_EQ(cobs_encode(run255), want);  // 01..FF -> FF 01..FE 02 FF
  std::vector<std::byte> zero_then_run = {std::byte{0}};
  zero_then_run.insert(zero_then_run.end(), run254.begin(), run254.end());
  std::vector<std::byte> want2 = {std::byte{0x01}, std::byte{0xFF}};
  want2.insert(want2.end(), run254.begin(), run254.end());
  EXPECT_EQ(cobs_encode(zero_then_run), want2);  // 00 01..FE -> 01 FF 01..FE
}

TEST(Cobs, RandomRoundTripHasNoZerosAndBoundedOverhead) {
  std::mt19937 rng(5);
  for (int i = 0; i < 2000; ++i) {
    std::vector<std::byte> in(rng() % 700);
    for (auto& b : in) b = static_cast<std::byte>(rng() % 3 == 0 ? 0 : rng() & 0xFF);
    const auto encoded = cobs_encode(in);
    for (const std::byte b : encoded) ASSERT_NE(b, std::byte{0});
    ASSERT_LE(encoded.size(), cobs::max_encoded_size(in.size()));
    ASSERT_EQ(cobs_decode(encoded), in);
  }
}

TEST(Cobs, DecodeRejectsMalformedInput) {
  std::vector<std::byte> out(16);
  EXPECT_EQ(cobs::decode(bytes({0x05, 0x11, 0x22}), out), -1);  // code past the end
  EXPECT_EQ(cobs::decode(bytes({0x03, 0x00, 0x22}), out), -1);  // stray zero
  std::vector<std::byte> tiny(2);
  EXPECT_EQ(cobs::decode(bytes({0x05, 0x11, 0x22, 0x33, 0x44}), tiny), -1);  // out too small
}

Record random_record(std::mt19937& rng, std::uint32_t index) {
  Record r;
  r.sample_index = index;
  r.dac_code = static_cast<std::uint32_t>(rng() & 0xFFFFFU);
  r.step_cycles = static_cast<std::uint32_t>(rng() % 5000);
  r.state = static_cast<std::uint8_t>(rng() % 4);
  r.fault = static_cast<std::uint8_t>(rng() % 8);
  for (auto& c : r.channels) c = static_cast<std::uint32_t>(rng());  // includes zero bytes
  r.channels[3] = 0;                                                 // an all-zero channel
  return r;
}

std::vector<std::byte> frame_bytes(const Record& r, const FrameMeta& meta) {
  std::vector<std::byte> out(kMaxFrameBytes);
  const std::size_t n = encode_frame(r, meta, out);
  EXPECT_GT(n, 0U);
  out.resize(n);
  return out;
}

void expect_matches(const DecodedFrame& f, const Record& r, const FrameMeta& meta) {
  EXPECT_EQ(f.sample_index, r.sample_index);
  EXPECT_EQ(f.dac_code, r.dac_code);
  EXPECT_EQ(f.step_cycles, r.step_cycles);
  EXPECT_EQ(f.state, r.state);
  EXPECT_EQ(f.fault, r.fault);
  EXPECT_EQ(f.channel_mask, meta.channel_mask);
  EXPECT_EQ(f.overflow_count, meta.overflow_count);
  EXPECT_EQ(f.decimation, meta.decimation);
  EXPECT_EQ(f.numeric, meta.numeric);
  for (std::size_t i = 0; i < kChannelCount; ++i) {
    const bool selected = (meta.channel_mask & (1U << i)) != 0U;
    EXPECT_EQ(f.channels[i], selected ? r.channels[i] : 0U) << i;
  }
}

TEST(TelemetryFrame, LayoutOfAMinimalFrame) {
  Record r;
  r.sample_index = 0x04030201U;
  r.dac_code = 0x000A0B0CU;
  r.step_cycles = 1000;
  r.state = 2;
  r.fault = 0;
  r.channels[0] = 0x3F800000U;  // r = 1.0f
  const FrameMeta meta{NumericTag::kF32, 0x0001, 7, 20};
  const auto frame = frame_bytes(r, meta);
  std::vector<std::byte> encoded(frame.begin(), frame.end() - 1);
  EXPECT_EQ(frame.back(), std::byte{0});
  const auto payload = cobs_decode(encoded);
  ASSERT_EQ(payload.size(), kFrameHeaderBytes + 4 + 4);
  const auto at = [&](std::size_t i) { return static_cast<int>(payload[i]); };
  EXPECT_EQ(at(0), 0x01);  // type
  EXPECT_EQ(at(1), 1);     // version
  EXPECT_EQ(at(2), 0);     // f32
  EXPECT_EQ(at(3), 2);     // state
  EXPECT_EQ(at(6), 0x01);  // mask low byte
  EXPECT_EQ(at(8), 0x01);  // sample index, little-endian
  EXPECT_EQ(at(11), 0x04);
  EXPECT_EQ(at(12), 7);     // overflow count
  EXPECT_EQ(at(16), 0x0C);  // DAC code
  EXPECT_EQ(at(24), 20);    // decimation
  EXPECT_EQ(at(31), 0x3F);  // r = 1.0f, MSB
  const std::uint32_t crc = nanoservo::crc32(std::span(payload).first(32));
  EXPECT_EQ(static_cast<std::uint32_t>(at(32)) | static_cast<std::uint32_t>(at(33)) << 8 |
                static_cast<std::uint32_t>(at(34)) << 16 | static_cast<std::uint32_t>(at(35)) << 24,
            crc);
}

TEST(TelemetryFrame, RoundTripForEveryMaskShape) {
  std::mt19937 rng(11);
  FrameDecoder decoder;
  const std::uint16_t masks[] = {
      0x0000, 0x0001, kLoopSignalsMask, kStageCyclesMask, kAllChannelsMask, 0x8001, 0x5555};
  std::uint32_t index = 0;
  for (const std::uint16_t mask : masks) {
    for (int i = 0; i < 50; ++i) {
      const Record r = random_record(rng, index);
      index += 3;
      const FrameMeta meta{i % 2 == 0 ? NumericTag::kF32 : NumericTag::kQ31, mask,
                           static_cast<std::uint32_t>(rng() % 9), 3};
      int frames = 0;
      decoder.feed(frame_bytes(r, meta), [&](const DecodedFrame& f) {
        expect_matches(f, r, meta);
        ++frames;
      });
      ASSERT_EQ(frames, 1);
    }
  }
  EXPECT_EQ(decoder.stats().frames_ok, 350U);
  EXPECT_EQ(decoder.stats().missing_records, 0U);
  EXPECT_EQ(decoder.stats().bad_crc + decoder.stats().bad_cobs + decoder.stats().bad_format, 0U);
}

// A stream of frames, some corrupted (bit flips, dropped bytes, inserted garbage): every intact
// frame is decoded, no corrupted frame is accepted, and the decoder resynchronizes each time.
TEST(TelemetryFrame, CorruptedStreamLosesOnlyTheCorruptedFrames) {
  std::mt19937 rng(99);
  std::vector<std::byte> stream;
  std::vector<Record> intact;
  const FrameMeta meta{NumericTag::kQ31, kLoopSignalsMask | kStageCyclesMask, 0, 1};
  int corrupted = 0;
  stream.push_back(std::byte{0x42});  // joins mid-frame: garbage before the first delimiter
  stream.push_back(std::byte{0x00});
  for (std::uint32_t i = 0; i < 1000; ++i) {
    const Record r = random_record(rng, i);
    auto frame = frame_bytes(r, meta);
    const bool keep = i == 0 || i == 999;  // gaps are counted between good frames
    switch (keep ? 4 : rng() % 5) {
      case 0: {  // flip one bit of the encoded frame (not the delimiter)
        const std::size_t at = rng() % (frame.size() - 1);
        frame[at] ^= static_cast<std::byte>(1U << (rng() % 8));
        ++corrupted;
        break;
      }
      case 1: {  // drop one byte
        frame.erase(frame.begin() + static_cast<std::ptrdiff_t>(rng() % (frame.size() - 1)));
        ++corrupted;
        break;
      }
      default:
        intact.push_back(r);
        break;
    }
    stream.insert(stream.end(), frame.begin(), frame.end());
    if (rng() % 10 == 0) stream.push_back(std::byte{0});  // idle delimiters are harmless
  }
  FrameDecoder decoder;
  std::vector<DecodedFrame> got;
  // Feed in odd-sized chunks, as a UART driver would deliver them.
  for (std::size_t at = 0; at < stream.size(); at += 37) {
    const std::size_t n = std::min<std::size_t>(37, stream.size() - at);
    decoder.feed(std::span(stream).subspan(at, n),
                 [&](const DecodedFrame& f) { got.push_back(f); });
  }
  ASSERT_EQ(got.size(), intact.size());
  for (std::size_t i = 0; i < got.size(); ++i) expect_matches(got[i], intact[i], meta);
  const auto& s = decoder.stats();
  // A flipped bit can also turn a byte into 0x00 and split the frame in two: each piece is
  // rejected, so rejections are at least the corrupted frames.
  EXPECT_GE(s.bad_crc + s.bad_cobs + s.bad_format, static_cast<std::uint32_t>(corrupted));
  EXPECT_EQ(s.missing_records, static_cast<std::uint32_t>(corrupted));
  std::printf("frames: %zu intact, %d corrupted; rejected crc %u cobs %u format %u\n",
              intact.size(), corrupted, s.bad_crc, s.bad_cobs, s.bad_format);
}

TEST(TelemetryFrame, OversizedGarbageIsCountedAndSkipped) {
  FrameDecoder decoder;
  std::vector<std::byte> garbage(3 * kMaxFrameBytes, std::byte{0x55});
  garbage.push_back(std::byte{0});
  decoder.feed(garbage, [](const DecodedFrame&) { FAIL(); });
  EXPECT_EQ(decoder.stats().oversized, 1U);
  std::mt19937 rng(1);
  const Record r = random_record(rng, 5);
  const FrameMeta meta{};
  int frames = 0;
  decoder.feed(frame_bytes(r, meta), [&](const DecodedFrame& f) {
    expect_matches(f, r, meta);
    ++frames;
  });
  EXPECT_EQ(frames, 1);
}

TEST(SpscRing, FifoOrderAndFullDetection) {
  SpscRing<std::uint32_t, 8> ring;
  std::uint32_t out = 0;
  EXPECT_FALSE(ring.pop(out));
  for (std::uint32_t i = 0; i < 8; ++i) EXPECT_TRUE(ring.push(i));
  EXPECT_FALSE(ring.push(99));
  EXPECT_EQ(ring.size(), 8U);
  for (std::uint32_t i = 0; i < 8; ++i) {
    ASSERT_TRUE(ring.pop(out));
    EXPECT_EQ(out, i);
  }
  EXPECT_FALSE(ring.pop(out));
}

// A real producer thread and consumer thread. The producer retries when the ring is full, so
// every item must arrive exactly once, in order, and whole (the second word checks for torn
// slots, which would appear if a slot were published before it was written).
TEST(SpscRing, ConcurrentProducerConsumerDeliversEveryItemInOrder) {
  struct Item {
    std::uint64_t value;
    std::uint64_t check;
  };
  static SpscRing<Item, 64> ring;
  constexpr std::uint64_t kItems = 200000;
  std::uint64_t full_retries = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kItems; ++i) {
      while (!ring.push(Item{i, ~i})) {
        ++full_retries;
        std::this_thread::yield();
      }
    }
  });
  std::uint64_t expected = 0;
  bool intact = true;
  Item item{};
  while (expected < kItems) {
    if (!ring.pop(item)) {
      std::this_thread::yield();
      continue;
    }
    if (item.value != expected || item.check != ~expected) intact = false;
    ++expected;
  }
  producer.join();
  EXPECT_TRUE(intact);
  EXPECT_EQ(expected, kItems);
  EXPECT_EQ(ring.size(), 0U);
}

struct CollectingSink {
  std::vector<std::byte> bytes;
  std::size_t per_call = 1000000;
  std::size_t write(std::span<const std::byte> data) {
    const std::size_t n = std::min(per_call, data.size());
    bytes.insert(bytes.end(), data.begin(), data.begin() + static_cast<std::ptrdiff_t>(n));
    return n;
  }
};

TEST(TelemetryChannel, DecimationSelectsEveryNthSample) {
  TelemetryChannel<64> channel(NumericTag::kF32);
  channel.configure({kLoopSignalsMask, 7, true});
  for (std::uint32_t n = 0; n < 70; ++n) {
    Record r;
    r.sample_index = n;
    channel.offer(r);
  }
  EXPECT_EQ(channel.pushed_count(), 10U);
  CollectingSink sink;
  channel.service(sink, 100);
  FrameDecoder decoder;
  std::vector<std::uint32_t> indices;
  decoder.feed(sink.bytes, [&](const DecodedFrame& f) {
    indices.push_back(f.sample_index);
    EXPECT_EQ(f.decimation, 7U);  // the frame header carries the configured decimation
  });
  ASSERT_EQ(indices.size(), 10U);
  for (std::size_t i = 0; i < indices.size(); ++i) EXPECT_EQ(indices[i], 7U * i);
  // Records 7 samples apart at decimation 7: nothing is missing (with decimation 1 in the
  // header the decoder counted 6 missing records per frame).
  EXPECT_EQ(decoder.stats().missing_records, 0U);
}

// Disabled mid-run (configure between samples), the channel keeps nothing; enabled again, it
// keeps the first sample and then every decimation-th, as after the first configure.
TEST(TelemetryChannel, DisablingKeepsNothingAndReenablingRestartsTheDecimation) {
  TelemetryChannel<64> channel(NumericTag::kF32);
  channel.configure({kLoopSignalsMask, 5, true});
  std::vector<std::uint32_t> kept;
  auto offer = [&](std::uint32_t n) {
    const std::uint32_t before = channel.pushed_count();
    channel.offer_filled([&](Record& r) { r.sample_index = n; });
    if (channel.pushed_count() != before) kept.push_back(n);
  };
  // Off for fewer samples than the countdown had left (3 after sample 11), then for many.
  const std::uint32_t switches[] = {12, 14, 26, 50, 62};
  std::uint32_t n = 0;
  for (std::size_t i = 0; i < std::size(switches); ++i) {
    for (; n < switches[i]; ++n) offer(n);
    channel.configure({kLoopSignalsMask, 5, i % 2 == 1});
  }
  EXPECT_EQ(kept, (std::vector<std::uint32_t>{0, 5, 10, 14, 19, 24, 50, 55, 60}));
}

TEST(TelemetryChannel, OverflowIsCountedReportedAndMatchesTheGaps) {
  TelemetryChannel<16> channel(NumericTag::kQ31);
  channel.configure({kAllChannelsMask, 1, true});
  CollectingSink sink;
  std::uint32_t n = 0;
  // Producer outpaces the consumer: 100 samples per service of at most 4 frames.
  for (int round = 0; round < 20; ++round) {
    for (int i = 0; i < 100; ++i, ++n) {
      Record r;
      r.sample_index = n;
      channel.offer(r);
    }
    channel.service(sink, 4);
  }
  while (channel.service(sink, 100) != 0) {
  }
  const std::uint32_t dropped = channel.overflow_count();
  EXPECT_EQ(dropped + channel.pushed_count(), 2000U);
  EXPECT_GT(dropped, 1000U);
  FrameDecoder decoder;
  std::uint32_t frames = 0;
  decoder.feed(sink.bytes, [&](const DecodedFrame&) { ++frames; });
  EXPECT_EQ(frames, channel.pushed_count());
  EXPECT_EQ(decoder.stats().device_overflow, dropped);  // reported in the last frame
  // The gaps the host sees between records are exactly the records dropped on the device,
  // except the drops after the last delivered record.
  const std::uint32_t last_index = decoder.frame().sample_index;
  EXPECT_EQ(decoder.stats().missing_records + (1999U - last_index), dropped);
}

TEST(TelemetryChannel, PartialSinkWritesNeverCutAFrame) {
  TelemetryChannel<64> channel(NumericTag::kF32);
  channel.configure({kLoopSignalsMask | channel_bit(Channel::kEncoderCount), 1, true});
  std::mt19937 rng(3);
  std::vector<Record> sent;
  for (std::uint32_t n = 0; n < 40; ++n) {
    Record r = random_record(rng, n);
    sent.push_back(r);
    channel.offer(r);
  }
  CollectingSink sink;
  sink.per_call = 7;  // a UART FIFO that takes 7 bytes at a time
  for (int i = 0; i < 1000; ++i) channel.service(sink, 1);
  EXPECT_EQ(channel.frames_sent(), 40U);
  FrameDecoder decoder;
  std::size_t k = 0;
  const FrameMeta meta{NumericTag::kF32, channel.config().channel_mask, 0, 1};
  decoder.feed(sink.bytes, [&](const DecodedFrame& f) {
    ASSERT_LT(k, sent.size());
    expect_matches(f, sent[k++], meta);
  });
  EXPECT_EQ(k, 40U);
}

}  // namespace

namespace {

TEST(TelemetryDecoder, PhysicalValuesUseTheScaling) {
  using namespace nanoservo;
  telemetry::DecodedFrame f;
  f.numeric = telemetry::NumericTag::kQ31;
  f.channel_mask = telemetry::kAllChannelsMask;
  f.channels[0] = 1U << 30;                                // r: half of 128 µm
  f.channels[4] = static_cast<std::uint32_t>(-(1 << 29));  // e: -quarter of 8 µm
  f.channels[8] = 1U << 28;                                // u_m: eighth of 32 V
  f.channels[15] = static_cast<std::uint32_t>(-5);         // encoder count
  const ControllerScaling s{};
  EXPECT_EQ(telemetry::physical_value(f, telemetry::Channel::kR, s), 64.0);
  EXPECT_EQ(telemetry::physical_value(f, telemetry::Channel::kE, s), -2.0);
  EXPECT_EQ(telemetry::physical_value(f, telemetry::Channel::kUm, s), 4.0);
  EXPECT_EQ(telemetry::physical_value(f, telemetry::Channel::kEncoderCount, s), -5.0);
  f.numeric = telemetry::NumericTag::kF32;
  f.channels[0] = std::bit_cast<std::uint32_t>(12.5F);
  EXPECT_EQ(telemetry::physical_value(f, telemetry::Channel::kR, s), 12.5);
}

}  // namespace
