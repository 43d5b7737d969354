// trace.csv and the figures of a board capture (capture_outputs.hpp).
#include <array>
#include <cstdio>
#include <fstream>
#include <limits>

#include "nanoservo/board/capture_outputs.hpp"
#include "outputs.hpp"

namespace nanoservo::board {

using telemetry::Channel;

namespace {

// The channels' names in trace.csv: sim's where the quantity is the same (outputs.hpp).
constexpr std::array<const char*, telemetry::kChannelCount> kColumn = {  // by channel bit
    "r",
    "y_measured",
    "y_d",
    "y_lin",
    "e_controller",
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

std::string header(std::uint16_t mask) {
  std::string h = "t,sample,state,fault,dac_code";
  for (std::size_t i = 0; i < telemetry::kChannelCount; ++i) {
    if ((mask & (1U << i)) != 0U) h += std::string(",") + kColumn[i];
  }
  if ((mask & 0x3U) == 0x3U) h += ",e_measured";
  return h + "\n";
}

}  // namespace

void write_capture_trace_csv(const CaptureResult& capture, const CaptureWindow& window,
                             const CaptureContext& context, const std::filesystem::path& file) {
  std::ofstream out(file);
  if (!out) throw CaptureError("cannot write " + file.string());
  const std::uint16_t mask =
      capture.records.empty() ? 0 : capture.records.front().frame.channel_mask;
  const std::int64_t origin =
      capture.records.empty() ? 0 : window.origin_sample.value_or(capture.records.front().sample);
  out << header(mask);
  char field[64];
  for (const CapturedRecord& rec : capture.records) {
    const telemetry::DecodedFrame& f = rec.frame;
    std::snprintf(field, sizeof field, "%.6f,%lld,%u,%u,%u",
                  static_cast<double>(rec.sample - origin) / context.sample_rate_hz,
                  static_cast<long long>(rec.sample), f.state, f.fault, f.dac_code);
    out << field;
    for (std::size_t i = 0; i < telemetry::kChannelCount; ++i) {
      if ((mask & (1U << i)) == 0U) continue;
      const auto c = static_cast<Channel>(i);
      if (!f.has(c)) {  // the mask changed after the first record: absent, not zero
        out << ",nan";
        continue;
      }
      const double v = telemetry::physical_value(f, c, context.scaling);
      std::snprintf(field, sizeof field, i < 10 ? (i < 5 ? ",%.6f" : ",%.7f") : ",%.0f", v);
      out << field;
    }
    if ((mask & 0x3U) == 0x3U) {
      const double e = telemetry::physical_value(f, Channel::kR, context.scaling) -
                       telemetry::physical_value(f, Channel::kY, context.scaling);
      std::snprintf(field, sizeof field, ",%.7f", e);
      out << field;
    }
    out << "\n";
  }
  if (!out) throw CaptureError("cannot write " + file.string());
}

namespace {

double channel_or(const telemetry::DecodedFrame& f, Channel c, const CaptureContext& ctx,
                  double otherwise) {
  return f.has(c) ? telemetry::physical_value(f, c, ctx.scaling) : otherwise;
}

// A record as sim's trace row, for sim's figures: the board's y is the measured one, its e
// r - y_measured, and its drive the command after the firmware's saturation (u_m); what it
// cannot observe (hysteresis, the injected signal) is NaN, which the figures do not draw.
sim::TraceRow trace_row(const CapturedRecord& rec, std::int64_t origin, const CaptureContext& ctx) {
  const telemetry::DecodedFrame& f = rec.frame;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  sim::TraceRow row{};
  row.t = static_cast<double>(rec.sample - origin) / ctx.sample_rate_hz;
  row.r = channel_or(f, Channel::kR, ctx, nan);
  row.y = channel_or(f, Channel::kY, ctx, nan);
  row.y_true = row.y;
  row.e = row.r - row.y;
  row.e_ctrl = channel_or(f, Channel::kE, ctx, nan);
  row.y_d = channel_or(f, Channel::kYd, ctx, nan);
  row.y_lin = channel_or(f, Channel::kYlin, ctx, nan);
  row.u_lin = channel_or(f, Channel::kUlin, ctx, nan);
  row.u_d = channel_or(f, Channel::kUd, ctx, nan);
  row.u = channel_or(f, Channel::kU, ctx, nan);
  row.u_m = channel_or(f, Channel::kUm, ctx, nan);
  row.u_tilde = channel_or(f, Channel::kUtilde, ctx, nan);
  row.drive_v = row.u_m;
  row.h_v = nan;
  row.interference_v = nan;
  return row;
}

}  // namespace

std::vector<std::string> write_capture_plots(const sim::Scenario& scenario,
                                             const CaptureResult& capture,
                                             const CaptureWindow& window,
                                             const CaptureContext& context,
                                             const std::filesystem::path& dir) {
  sim::RunResult result = capture_run_result(scenario, capture, window, context);
  const std::int64_t origin = window.origin_sample.value_or(capture.records.front().sample);
  result.trace.reserve(capture.records.size());
  for (const CapturedRecord& rec : capture.records) {
    result.trace.push_back(trace_row(rec, origin, context));
  }
  return sim::write_plots(scenario, result, dir, "");
}

}  // namespace nanoservo::board
