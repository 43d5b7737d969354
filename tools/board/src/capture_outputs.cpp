#include "nanoservo/board/capture_outputs.hpp"

#include <cmath>
#include <cstdio>

#include "nanoservo/closed_loop/loop_metrics.hpp"
#include "nanoservo/supervisor/fault_codes.hpp"
#include "outputs.hpp"
#include "run.hpp"
#include "scenario_loop.hpp"

namespace nanoservo::board {
namespace {

using telemetry::Channel;

struct WindowSamples {
  std::int64_t origin = 0;
  std::int64_t first = 0;
  std::int64_t last = 0;
};

// As LoopRun's window (scenario_loop.cpp, loop_run): seconds rounded to samples from the origin.
WindowSamples window_samples(const CaptureResult& c, const CaptureWindow& w, double fs) {
  WindowSamples s;
  s.origin = w.origin_sample.value_or(c.records.front().sample);
  const double span_s = static_cast<double>(c.records.back().sample - s.origin) / fs;
  s.first = s.origin + std::llround(w.t0_s * fs);
  s.last = s.origin + std::llround((w.t0_s + w.tf_s.value_or(span_s - w.t0_s)) * fs);
  return s;
}

void check_channels(const CaptureResult& c) {
  if (c.records.empty()) {
    throw CaptureError("no telemetry record arrived: is telemetry enabled on the board?");
  }
  // Every record: a mask changed mid-capture would read its missing channels as zeros.
  for (const CapturedRecord& rec : c.records) {
    const telemetry::DecodedFrame& f = rec.frame;
    if (f.has(Channel::kR) && f.has(Channel::kY) && f.has(Channel::kU)) continue;
    char mask[8];
    std::snprintf(mask, sizeof mask, "0x%04x", f.channel_mask);
    throw CaptureError(std::string("the telemetry's channel mask ") + mask + " (sample " +
                       std::to_string(rec.sample) +
                       ") lacks r, y or u (bits 0, 1, 7): the indices need all three");
  }
}

// Records the decimation grid puts in [first, last], within the capture's span (records before
// the first or after the last one received are not in the capture at all).
std::int64_t expected_records(const CaptureResult& c, const WindowSamples& w) {
  const std::int64_t d = c.records.back().frame.decimation;
  const std::int64_t grid = c.records.front().sample;
  const std::int64_t lo = std::max(w.first, grid);
  const std::int64_t hi = std::min(w.last, c.records.back().sample);
  if (hi < lo) return 0;
  const std::int64_t k_lo = (lo - grid + d - 1) / d;
  const std::int64_t k_hi = (hi - grid) / d;
  return k_hi - k_lo + 1;
}

struct Indices {
  sim::Metrics metrics;
  std::int64_t window_records = 0;
};

Indices window_indices(const CaptureResult& c, const WindowSamples& w, const CaptureContext& ctx) {
  closed_loop::WindowAccumulator window(w.first - w.origin, w.last - w.origin, ctx.sigma1_v,
                                        ctx.sigma2_v);
  Indices out;
  for (const CapturedRecord& rec : c.records) {
    const double r = telemetry::physical_value(rec.frame, Channel::kR, ctx.scaling);
    const double y = telemetry::physical_value(rec.frame, Channel::kY, ctx.scaling);
    const double u = telemetry::physical_value(rec.frame, Channel::kU, ctx.scaling);
    // Relative to the origin, as sim's n counts from the run's start (e_m's time).
    window.add(rec.sample - w.origin, r, y, r - y, u);
    if (out.metrics.fault.empty() && rec.frame.fault != 0) {
      out.metrics.fault =
          std::string(supervisor::to_string(static_cast<supervisor::FaultCode>(rec.frame.fault))) +
          " at t = " +
          std::to_string(static_cast<double>(rec.sample - w.origin) / ctx.sample_rate_hz) + " s";
    }
  }
  sim::write_window_metrics(window.indices(), ctx.sample_rate_hz, out.metrics);
  return out;
}

sim::RunResult run_result(const sim::Scenario& scenario, const CaptureResult& c,
                          const WindowSamples& w, const CaptureContext& ctx) {
  sim::RunResult r;
  r.scenario = scenario.name;
  r.case_label = "board";
  r.aw = ctx.aw;
  r.numeric = c.records.front().frame.numeric == telemetry::NumericTag::kQ31 ? "q31" : "f32";
  r.t0_s = static_cast<double>(w.first - w.origin) / ctx.sample_rate_hz;
  r.tf_s = static_cast<double>(w.last - w.first) / ctx.sample_rate_hz;
  r.controller_origin = ctx.controller_origin;
  r.stage.preset = "board";
  r.stage.sigma1_v = ctx.sigma1_v;
  r.stage.sigma2_v = ctx.sigma2_v;
  sim::Metrics& m = r.metrics;
  // Each record stands for the `decimation` samples up to the next one.
  const std::int64_t span =
      c.records.back().sample - c.records.front().sample + c.records.back().frame.decimation;
  m.samples = span;
  m.simulated_s = static_cast<double>(span) / ctx.sample_rate_hz;
  m.wall_s = c.wall_s;
  return r;
}

// What a board's capture adds to sim's keys: where the records came from, how many arrived,
// and how many are missing (in the window and in the whole capture).
void add_capture_keys(nlohmann::json& j, const CaptureResult& c, const WindowSamples& w,
                      std::int64_t window_records, const CaptureContext& ctx) {
  const telemetry::DecoderStats& d = c.decoder;
  const std::int64_t expected = expected_records(c, w);
  j["source"] = "board telemetry";
  j["port"] = ctx.port;
  j["error_definition"] =
      "e = r - y_measured (the board has no true position: e_m_nm and l2_nm include the "
      "encoder's quantization and noise)";
  j["decimation"] = c.records.back().frame.decimation;
  j["records_received"] = c.records.size();
  j["records_missing"] = d.missing_records;
  j["window_records"] = window_records;
  j["window_records_expected"] = expected;
  j["window_records_missing"] = expected - window_records;
  j["first_sample"] = c.records.front().sample;
  j["last_sample"] = c.records.back().sample;
  j["origin_sample"] = w.origin;
  j["device_overflow"] = d.device_overflow;
  j["frames_rejected"] = {{"bad_cobs", d.bad_cobs},
                          {"bad_crc", d.bad_crc},
                          {"bad_format", d.bad_format},
                          {"oversized", d.oversized + c.split.oversized}};
  j["other_frames"] = c.split.other_frames;
  j["bytes"] = c.bytes;
}

}  // namespace

sim::RunResult capture_run_result(const sim::Scenario& scenario, const CaptureResult& capture,
                                  const CaptureWindow& window, const CaptureContext& context) {
  check_channels(capture);
  const WindowSamples w = window_samples(capture, window, context.sample_rate_hz);
  const Indices indices = window_indices(capture, w, context);
  sim::RunResult result = run_result(scenario, capture, w, context);
  const sim::Metrics timing = result.metrics;
  result.metrics = indices.metrics;
  result.metrics.samples = timing.samples;
  result.metrics.simulated_s = timing.simulated_s;
  result.metrics.wall_s = timing.wall_s;
  return result;
}

nlohmann::json capture_metrics_json(const sim::Scenario& scenario, const CaptureResult& capture,
                                    const CaptureWindow& window, const CaptureContext& context) {
  const sim::RunResult result = capture_run_result(scenario, capture, window, context);
  const WindowSamples w = window_samples(capture, window, context.sample_rate_hz);
  nlohmann::json j = sim::metrics_json(scenario, result);
  // Not observable through telemetry: they would read as measured zeros.
  for (const char* key : {"cpu_s", "cpu_ns_per_sample", "ns_per_sample", "q31_saturation_count",
                          "nonfinite", "controller_layout"}) {
    j[key] = nullptr;
  }
  j["trace_recorded"] = true;
  for (auto& [key, value] : j["stage_details"].items()) {
    if (key != "preset" && key != "sigma1_v" && key != "sigma2_v") value = nullptr;
  }
  add_capture_keys(j, capture, w, result.metrics.window_samples, context);
  return j;
}

}  // namespace nanoservo::board
