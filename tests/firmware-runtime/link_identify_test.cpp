// The identify commands over the link (firmware/link/README.md, "Identification"): a plan loaded
// in two frames, started, and every point read back as it completes; an excitation that would
// saturate the drive or leave the travel refused before anything moves; bad plans refused by
// reason; a fault mid-run reported with the point reached.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "link_runtime_bench.hpp"
#include "nanoservo/link/describe_response.hpp"

namespace {

using namespace nanoservo;
using link::CommandId;
using link::Reason;
using link::Status;
using test::LinkBench;

// counts = rest + code / 8, one sample behind the DAC: G = (2^20 − 1)/10/8 · 1.2 nm per volt.
// The plans stay below 640 Hz: the sine's largest step, 6553 counts · 2π·f/fs, stays within
// the supervisor's 2000-count encoder-jump limit.
constexpr double kGainUmPerV = 1048575.0 / 10.0 / 8.0 * 0.0012;

void follow_dac(LinkBench& bench, std::size_t ticks) {
  for (std::size_t i = 0; i < ticks; ++i) {
    bench.board.encoder_.sample.count =
        test::kRestCount + static_cast<std::int32_t>(bench.board.dac_.pending / 8U);
    bench.tick();
  }
}

identify::PlanHeader header(std::uint8_t points) {
  return {0, 2.0F, 0.5F, 0.0F, 16.0F, 16.0F, 0.005F, 2, 0.01F, 3, 0.005F, points};
}

link::IdentifyFrequencies frequencies(std::uint8_t first, std::initializer_list<float> hz) {
  link::IdentifyFrequencies f;
  f.first = first;
  for (const float v : hz) f.hz[f.count++] = v;
  return f;
}

void expect_refused(const link::Response& r, Status status, Reason reason) {
  EXPECT_EQ(r.header.status, status) << link::describe(r);
  EXPECT_EQ(r.header.reason, reason) << link::describe(r);
}

void load_plan(LinkBench& bench, const identify::PlanHeader& h, std::initializer_list<float> a,
               std::initializer_list<float> b) {
  ASSERT_EQ(bench.host->send(CommandId::kIdentifyPlan, link::IdentifyPlanRequest{h}).header.status,
            Status::kOk);
  ASSERT_EQ(bench.host->send(CommandId::kIdentifyFrequencies, frequencies(0, a)).header.status,
            Status::kOk);
  const auto first = static_cast<std::uint8_t>(a.size());
  if (b.size() == 0) return;
  ASSERT_EQ(bench.host->send(CommandId::kIdentifyFrequencies, frequencies(first, b)).header.status,
            Status::kOk);
}

TEST(LinkIdentify, PlanStartAndEveryPointReadOverTheLink) {
  LinkBench bench;
  follow_dac(bench, 10);
  load_plan(bench, header(3), {200.0F, 400.0F}, {600.0F});
  const link::Response start = bench.host->send(CommandId::kIdentifyStart);
  ASSERT_EQ(start.header.status, Status::kOk) << link::describe(start);
  link::IdentifyStartInfo info;
  ASSERT_TRUE(link::decode_message(start.payload(), info));
  EXPECT_EQ(info.segments, 3U);
  std::vector<identify::PointResult> points;
  for (std::size_t pass = 0; pass < 400 && points.size() < info.segments; ++pass) {
    follow_dac(bench, 100);
    const link::Response r =
        bench.host->send(CommandId::kIdentifyRead,
                         link::IdentifyReadRequest{static_cast<std::uint16_t>(points.size())});
    link::IdentifyPoint p;
    if (r.header.status == Status::kOk && link::decode_message(r.payload(), p)) {
      points.push_back(p.result);
    } else {
      expect_refused(r, Status::kRefused, Reason::kNotMeasured);
    }
  }
  ASSERT_EQ(points.size(), 3U);
  for (const identify::PointResult& p : points) {
    const std::complex<double> g =
        std::complex<double>(p.y_re, p.y_im) / std::complex<double>(p.u_re, p.u_im);
    const double omega_t = 2.0 * 3.14159265358979 * static_cast<double>(p.frequency_hz) / 20000.0;
    // The encoder's rounding: 2 counts on a bin of 0.5 V / 8 codes a count.
    EXPECT_LE(std::abs(g / (kGainUmPerV * std::polar(1.0, -omega_t)) - 1.0), 2.0 / 6553.0);
  }
  follow_dac(bench, 400);  // the ramp down, then disarmed
  EXPECT_EQ(bench.state(), supervisor::State::kIdle);
  EXPECT_EQ(bench.dac(), test::kSafeCode);
  EXPECT_EQ(bench.host->send(CommandId::kIdentifyRead, link::IdentifyReadRequest{3}).header.reason,
            Reason::kBadField);
}

TEST(LinkIdentify, AnExcitationBeyondTheDriveOrTheTravelIsRefusedBeforeAnythingMoves) {
  LinkBench bench;
  follow_dac(bench, 10);
  identify::PlanHeader h = header(1);
  h.bias_v = 9.8F;  // 9.8 + 0.5 V > 10 V
  load_plan(bench, h, {100.0F}, {});
  const link::Response drive = bench.host->send(CommandId::kIdentifyStart);
  expect_refused(drive, Status::kRefused, Reason::kDriveRange);
  EXPECT_EQ(link::describe(drive),
            "refused: excitation would drive the output to 10.3 V, beyond 10 V");
  h.bias_v = 2.0F;
  h.peak_gain_um_per_v = 100.0F;  // 81.5 µm + 50 µm > 120 µm
  load_plan(bench, h, {100.0F}, {});
  expect_refused(bench.host->send(CommandId::kIdentifyStart), Status::kRefused,
                 Reason::kTravelRange);
  follow_dac(bench, 1000);
  EXPECT_EQ(bench.state(), supervisor::State::kIdle);
  EXPECT_TRUE(std::all_of(bench.board.dac_.writes.begin(), bench.board.dac_.writes.end(),
                          [](std::uint32_t code) { return code == test::kSafeCode; }));
}

TEST(LinkIdentify, BadPlansAreRefusedByReason) {
  LinkBench bench;
  expect_refused(bench.host->send(CommandId::kIdentifyStart), Status::kRefused, Reason::kBadPlan);
  identify::PlanHeader h = header(0);
  const link::Response none =
      bench.host->send(CommandId::kIdentifyPlan, link::IdentifyPlanRequest{h});
  expect_refused(none, Status::kRefused, Reason::kBadPlan);
  EXPECT_EQ(link::describe(none),
            "refused: excitation plan rejected: points, blocks, times or gains out of range");
  h = header(2);
  ASSERT_EQ(bench.host->send(CommandId::kIdentifyPlan, link::IdentifyPlanRequest{h}).header.status,
            Status::kOk);
  expect_refused(bench.host->send(CommandId::kIdentifyFrequencies, frequencies(1, {100.0F})),
                 Status::kRefused, Reason::kBadPlan);  // not in order
  expect_refused(bench.host->send(CommandId::kIdentifyStart), Status::kRefused, Reason::kBadPlan);
  load_plan(bench, h, {300.0F, 100.0F}, {});  // decreasing
  const link::Response order = bench.host->send(CommandId::kIdentifyStart);
  expect_refused(order, Status::kRefused, Reason::kBadPlan);
  EXPECT_EQ(order.payload()[2],
            std::byte{static_cast<std::uint8_t>(identify::PlanError::kBadFrequency)});
  load_plan(bench, h, {100.0F, 6000.0F}, {});  // above fs/4
  expect_refused(bench.host->send(CommandId::kIdentifyStart), Status::kRefused, Reason::kBadPlan);
  const std::vector<std::byte> odd(6, std::byte{0});
  expect_refused(bench.host->send(CommandId::kIdentifyFrequencies, odd), Status::kBadRequest,
                 Reason::kBadPayloadLength);
  expect_refused(bench.host->send(CommandId::kIdentifyRead, link::IdentifyReadRequest{0}),
                 Status::kBadRequest, Reason::kBadField);
  h.closed_loop = 1;
  load_plan(bench, h, {100.0F, 200.0F}, {});
  expect_refused(bench.host->send(CommandId::kIdentifyStart), Status::kRefused,
                 Reason::kNoController);
  EXPECT_EQ(bench.state(), supervisor::State::kIdle);
}

TEST(LinkIdentify, AFaultMidRunEndsItThroughTheSupervisorsRampAndNamesThePoint) {
  LinkBench bench;
  follow_dac(bench, 10);
  load_plan(bench, header(3), {200.0F, 400.0F}, {600.0F});
  ASSERT_EQ(bench.host->send(CommandId::kIdentifyStart).header.status, Status::kOk);
  follow_dac(bench, 1200);  // arming, ramp and the first point: 910 samples
  ASSERT_EQ(bench.host->send(CommandId::kIdentifyRead, link::IdentifyReadRequest{0}).header.status,
            Status::kOk);
  bench.board.encoder_.sample.signal_ok = false;
  bench.tick();
  bench.board.encoder_.sample.signal_ok = true;
  EXPECT_EQ(bench.state(), supervisor::State::kFault);
  follow_dac(bench, test::kFaultRampSamples);
  EXPECT_EQ(bench.dac(), test::kSafeCode);
  const link::Response r = bench.host->send(CommandId::kIdentifyRead, link::IdentifyReadRequest{2});
  expect_refused(r, Status::kRefused, Reason::kRunAborted);
  EXPECT_EQ(link::describe(r),
            "refused: identification ended at point 1 (fault encoder signal lost)");
}

}  // namespace
