// The capture over a port: records kept in order with their sample index unwrapped across the
// frame's 2^32 wrap, and Q31 telemetry refused without the full scales to read it.
#include "nanoservo/board/telemetry_capture.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <vector>

#include "nanoservo/telemetry/record.hpp"
#include "pty_pair.hpp"

namespace nanoservo::board {
namespace {

using namespace std::chrono_literals;

void send_frame(int fd, std::uint32_t sample_index, telemetry::NumericTag numeric) {
  telemetry::Record record;
  record.sample_index = sample_index;
  telemetry::FrameMeta meta;
  meta.numeric = numeric;
  meta.decimation = 20;
  std::array<std::byte, telemetry::kMaxFrameBytes> out{};
  const std::size_t n = telemetry::encode_frame(record, meta, out);
  ASSERT_EQ(::write(fd, out.data(), n), static_cast<ssize_t>(n));
}

TEST(TelemetryCapture, UnwrapsTheSampleIndexAcrossItsWrap) {
  testing::PtyMaster master;
  SerialPort port(master.slave_path(), 115200);
  for (const std::uint32_t index : {0xFFFFFFD8U, 0xFFFFFFECU, 0x00000000U, 0x00000014U}) {
    send_frame(master.fd(), index, telemetry::NumericTag::kF32);
  }
  CaptureSettings settings;
  settings.duration = 200ms;
  const CaptureResult c = capture_telemetry(port, settings);
  ASSERT_EQ(c.records.size(), 4U);
  const std::int64_t first = 0xFFFFFFD8LL;
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(c.records[i].sample, first + 20 * static_cast<std::int64_t>(i));
  }
  EXPECT_EQ(c.decoder.missing_records, 0U);
}

TEST(TelemetryCapture, RefusesQ31TelemetryWithoutTheFullScales) {
  testing::PtyMaster master;
  SerialPort port(master.slave_path(), 115200);
  send_frame(master.fd(), 0, telemetry::NumericTag::kQ31);
  CaptureSettings settings;
  settings.duration = 200ms;
  EXPECT_THROW(capture_telemetry(port, settings), CaptureError);
  settings.q31_scaling_known = true;
  send_frame(master.fd(), 20, telemetry::NumericTag::kQ31);
  EXPECT_EQ(capture_telemetry(port, settings).records.size(), 1U);
}

TEST(TelemetryCapture, EndsWithPortLostWhenTheDeviceGoesAway) {
  testing::PtyMaster master;
  SerialPort port(master.slave_path(), 115200);
  master.close();
  CaptureSettings settings;
  settings.duration = 500ms;
  EXPECT_THROW(capture_telemetry(port, settings), PortLost);
}

}  // namespace
}  // namespace nanoservo::board
