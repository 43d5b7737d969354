// `nanoservo board monitor`: listens to a board's telemetry for some seconds and writes
// trace.csv and metrics.json as `nanoservo sim` does (tools/board/README.md, "Capture files").
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include "board_options.hpp"
#include "cli_support.hpp"
#include "controller_source.hpp"
#include "nanoservo/board/capture_outputs.hpp"
#include "nanoservo/board/serial_port.hpp"
#include "nanoservo/board/telemetry_capture.hpp"
#include "nanoservo/config/toml_table_reader.hpp"
#include "nanoservo/plot/plot.hpp"
#include "scenario.hpp"

namespace nanoservo::cli {
namespace {

struct MonitorOptions {
  double seconds = 0.0;
  std::string out;
  std::string controller_dir;
  bool no_plots = false;
};

// The running controller's full scales and actuator bounds, from its controller.bin.
board::CaptureContext capture_context(const MonitorOptions& o, const BoardOptions& b) {
  board::CaptureContext context;
  context.port = b.port;
  if (o.controller_dir.empty()) return context;
  sim::ControllerSet set;
  try {
    set = sim::load_controller_dir(o.controller_dir);
  } catch (const sim::ScenarioError& e) {
    throw UserError(e.what());
  }
  const blob::CoefficientSet& c = set.coefficients;
  context.scaling = c.has_q31 ? c.q31.scaling : c.f32.scaling;
  context.sigma1_v = c.has_f32 ? c.f32.sigma1_v : c.q31.sigma1_v;
  context.sigma2_v = c.has_f32 ? c.f32.sigma2_v : c.q31.sigma2_v;
  context.controller_origin = set.origin;
  return context;
}

// On a terminal one line rewritten in place; in a log only the last one.
void show_progress(const board::CaptureProgress& p, double seconds, bool final_line) {
  static const bool terminal = ::isatty(STDERR_FILENO) != 0;
  if (!terminal && !final_line) return;
  std::fprintf(stderr, "%smonitor  %5.1f / %.1f s  frames %llu  lost %llu  rejected %llu%s",
               terminal ? "\r" : "", p.elapsed_s, seconds,
               static_cast<unsigned long long>(p.frames), static_cast<unsigned long long>(p.lost),
               static_cast<unsigned long long>(p.bad), final_line ? "\n" : "");
  std::fflush(stderr);
}

board::CaptureResult listen(const MonitorOptions& o, const BoardOptions& b) {
  std::optional<board::SerialPort> port;
  try {
    port.emplace(b.port, b.baud);
  } catch (const board::PortError& e) {
    throw UserError(e.what());
  }
  board::CaptureSettings settings;
  settings.duration = std::chrono::milliseconds(std::llround(o.seconds * 1e3));
  settings.q31_scaling_known = !o.controller_dir.empty();
  board::CaptureProgress last;
  settings.on_progress = [&](const board::CaptureProgress& p) {
    last = p;
    show_progress(p, o.seconds, false);
  };
  try {
    board::CaptureResult result = board::capture_telemetry(*port, settings);
    show_progress(last, o.seconds, true);
    return result;
  } catch (const board::PortLost& e) {
    show_progress(last, o.seconds, true);
    throw DeviceLost(std::string(e.what()) + " after " + std::to_string(last.frames) +
                     " frames; nothing written");
  } catch (const board::CaptureError& e) {
    throw UserError(e.what());
  }
}

void print_summary(const BoardOptions& b, const board::CaptureResult& capture,
                   const nlohmann::json& metrics, const std::string& wrote) {
  std::printf("monitor   %s: %zu records, %llu missing, decimation %u\n", b.port.c_str(),
              capture.records.size(),
              static_cast<unsigned long long>(capture.decoder.missing_records),
              capture.records.back().frame.decimation);
  std::printf("  e_m       %.1f nm (r - y_measured)\n  L2[e]     %.1f nm\n  sat[u]_m  %.4f V\n",
              metrics["e_m_nm"].get<double>(), metrics["l2_nm"].get<double>(),
              metrics["sat_u_m_v"].get<double>());
  std::printf("  wrote     %s\n", wrote.c_str());
}

void run(const MonitorOptions& o, const BoardOptions& b) {
  if (!(o.seconds > 0.0) || !std::isfinite(o.seconds)) {
    throw UserError("--seconds " + config::format_number(o.seconds) +
                    ": must be a positive number");
  }
  check_output_target(o.out);
  const board::CaptureContext context = capture_context(o, b);
  const board::CaptureResult capture = listen(o, b);
  sim::Scenario scenario;
  scenario.name = "board-monitor";
  scenario.title = "telemetry of the board on " + b.port;
  const board::CaptureWindow window;
  nlohmann::json metrics;
  try {
    metrics = board::capture_metrics_json(scenario, capture, window, context);
  } catch (const board::CaptureError& e) {
    throw UserError(e.what());
  }
  StagedOutputDir out(o.out);
  board::write_capture_trace_csv(capture, window, context, out.path("trace.csv"));
  std::ofstream(out.path("metrics.json")) << metrics.dump(2) << "\n";
  std::string written = "metrics.json, trace.csv";
  if (!o.no_plots) {
    try {
      for (const std::string& f :
           board::write_capture_plots(scenario, capture, window, context, out.staging())) {
        written += ", " + f;
      }
    } catch (const plot::PlotError& e) {
      throw UserError(std::string("plot: ") + e.what());
    }
  }
  out.commit();
  print_summary(b, capture, metrics, o.out + "/{" + written + "}");
}

}  // namespace

void add_board_monitor(CLI::App& board, std::shared_ptr<const BoardOptions> shared) {
  auto o = std::make_shared<MonitorOptions>();
  CLI::App* monitor = board.add_subcommand(
      "monitor",
      "Listen to the board's telemetry and write DIR/trace.csv, DIR/metrics.json (with the\n"
      "keys and window rule of `nanoservo sim`; e = r - y_measured; lost records counted, never\n"
      "filled in) and the figures. Progress (frames received, lost) on stderr. A port lost\n"
      "mid-capture, or an interrupt: nothing written (exit 3 for the lost port).");
  monitor->add_option("--seconds", o->seconds, "how long to listen [s]")->required();
  monitor->add_option("--out", o->out, "output directory")->required();
  monitor->add_option("--controller", o->controller_dir,
                      "directory with the running controller.bin: its actuator bounds for "
                      "sat[u]_m (default [0, 10] V) and full scales (needed for q31 telemetry)");
  monitor->add_flag("--no-plots", o->no_plots, "skip the figures");
  monitor->fallthrough();  // `board monitor --port P` as well as `board --port P monitor`
  monitor->callback([o, shared] { run(*o, *shared); });
}

}  // namespace nanoservo::cli
