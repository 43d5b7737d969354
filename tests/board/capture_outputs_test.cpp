// A board capture's metrics.json: sim's keys, sim's window rule, over the records received,
// with the missing ones counted (capture_outputs.hpp).
#include "nanoservo/board/capture_outputs.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>

#include "outputs.hpp"
#include "run.hpp"

namespace nanoservo::board {
namespace {

using telemetry::Channel;

constexpr std::int64_t kOrigin = 1000;
constexpr std::int64_t kDecimation = 20;

// Record k at sample kOrigin + 20 k: e = r - y = k nm, u = 5 V but 10.5 V at k = 100 and 12 V
// at k = 180 (outside the window below).
CaptureResult synthetic_capture(int records, int dropped) {
  CaptureResult c;
  for (int k = 0; k < records; ++k) {
    if (k == dropped) continue;
    CapturedRecord rec;
    rec.sample = kOrigin + kDecimation * k;
    telemetry::DecodedFrame& f = rec.frame;
    f.channel_mask = telemetry::kLoopSignalsMask;
    f.decimation = static_cast<std::uint32_t>(kDecimation);
    f.sample_index = static_cast<std::uint32_t>(rec.sample);
    const float r = 50.0F;
    const float y = r - 0.001F * static_cast<float>(k);
    const float u = k == 100 ? 10.5F : (k == 180 ? 12.0F : 5.0F);
    f.channels[static_cast<std::size_t>(Channel::kR)] = std::bit_cast<std::uint32_t>(r);
    f.channels[static_cast<std::size_t>(Channel::kY)] = std::bit_cast<std::uint32_t>(y);
    f.channels[static_cast<std::size_t>(Channel::kU)] = std::bit_cast<std::uint32_t>(u);
    c.records.push_back(rec);
  }
  c.decoder.missing_records = dropped >= 0 ? 1 : 0;
  c.wall_s = 0.2;
  return c;
}

// Window [origin + 1000, origin + 3000] samples: records k = 50 ... 150.
CaptureWindow window() {
  CaptureWindow w;
  w.origin_sample = kOrigin;
  w.t0_s = 0.05;
  w.tf_s = 0.1;
  return w;
}

TEST(CaptureMetrics, HasEveryKeyOfSimsMetricsJson) {
  sim::Scenario scenario;
  const nlohmann::json sim_keys = sim::metrics_json(scenario, sim::RunResult{});
  const nlohmann::json board =
      capture_metrics_json(scenario, synthetic_capture(200, -1), window(), CaptureContext{});
  for (const auto& [key, value] : sim_keys.items()) {
    EXPECT_TRUE(board.contains(key)) << key;
  }
}

TEST(CaptureMetrics, TakesTheIndicesOverSimsWindowOnly) {
  const nlohmann::json j =
      capture_metrics_json(sim::Scenario{}, synthetic_capture(200, -1), window(), CaptureContext{});
  EXPECT_EQ(j["window_samples"], 101);
  EXPECT_EQ(j["window_records_expected"], 101);
  EXPECT_EQ(j["window_records_missing"], 0);
  // e = k nm for k = 50 ... 150 (float arithmetic on 50 um: 4 ulp of 50 um, 15 pm).
  EXPECT_NEAR(j["e_m_nm"].get<double>(), 150.0, 0.015);
  EXPECT_NEAR(j["e_m_t_s"].get<double>(), 20.0 * 150 / 20000.0, 1e-12);
  double sum = 0.0;
  for (int k = 50; k <= 150; ++k) sum += static_cast<double>(k) * k;
  EXPECT_NEAR(j["l2_nm"].get<double>(), std::sqrt(sum / 101.0), 0.015);
  // u = 10.5 V at k = 100 against sigma2 = 10 V; the 12 V at k = 180 lies after the window.
  EXPECT_NEAR(j["sat_u_m_v"].get<double>(), 0.5, 1e-6);
  EXPECT_EQ(j["clipped_high_samples"], 1);
  EXPECT_NEAR(j["t0_s"].get<double>(), 0.05, 1e-12);
  EXPECT_NEAR(j["tf_s"].get<double>(), 0.1, 1e-12);
}

// A lost record is counted, in the window and in the capture, and the indices are those of the
// records that arrived: nothing is interpolated in its place.
TEST(CaptureMetrics, CountsARecordLostInTheWindow) {
  const nlohmann::json j = capture_metrics_json(sim::Scenario{}, synthetic_capture(200, 150),
                                                window(), CaptureContext{});
  EXPECT_EQ(j["window_samples"], 100);
  EXPECT_EQ(j["window_records_expected"], 101);
  EXPECT_EQ(j["window_records_missing"], 1);
  EXPECT_EQ(j["records_missing"], 1);
  EXPECT_NEAR(j["e_m_nm"].get<double>(), 149.0, 0.015);
}

TEST(CaptureMetrics, RefusesAMaskWithoutTheIndicesSignals) {
  CaptureResult c = synthetic_capture(10, -1);
  for (CapturedRecord& rec : c.records) rec.frame.channel_mask = 0x0003;  // r, y; no u
  EXPECT_THROW(capture_metrics_json(sim::Scenario{}, c, window(), CaptureContext{}), CaptureError);
  EXPECT_THROW(capture_metrics_json(sim::Scenario{}, CaptureResult{}, window(), CaptureContext{}),
               CaptureError);
  // A mask that loses u after the first record: its u would read as 0 V.
  CaptureResult changed = synthetic_capture(10, -1);
  changed.records[5].frame.channel_mask = 0x0003;
  EXPECT_THROW(capture_metrics_json(sim::Scenario{}, changed, window(), CaptureContext{}),
               CaptureError);
}

}  // namespace
}  // namespace nanoservo::board
