// `nanoservo board monitor`: listens to a board's telemetry for some seconds and writes
// trace.csv and metrics.json as `nanoservo sim` does (tools/board/README.md, "Capture files").
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include "board_capture_files.hpp"
#include "board_link.hpp"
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

// The session's capture keeps the link watchdog fed while the board is armed (a status every
// 100 ms), so monitoring a tracking board keeps it tracking.
board::CaptureResult listen(board::BoardSession& session, const MonitorOptions& o,
                            double loop_rate_hz) {
  board::CaptureSettings settings;
  settings.duration = std::chrono::milliseconds(std::llround(o.seconds * 1e3));
  settings.q31_scaling_known = !o.controller_dir.empty();
  board::CaptureProgress last;
  settings.on_progress = [&](const board::CaptureProgress& p) {
    last = p;
    show_progress(p, o.seconds, false);
  };
  try {
    board::CaptureResult result = session.capture(settings, loop_rate_hz);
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
  board::CaptureResult capture;
  // The monitor listens only: a device that does not answer commands (telemetry-only
  // firmware) is still monitored, so no hello first; the keepalive needs no answer.
  with_board(b, [&](board::BoardSession& session) {
    capture = listen(session, o, context.sample_rate_hz);
  });
  sim::Scenario scenario;
  scenario.name = "board-monitor";
  scenario.title = "telemetry of the board on " + b.port;
  nlohmann::json metrics;
  const std::string wrote = write_capture_files(scenario, capture, board::CaptureWindow{}, context,
                                                o.out, !o.no_plots, &metrics);
  print_summary(b, capture, metrics, wrote);
}

}  // namespace

void add_board_monitor(CLI::App& board, std::shared_ptr<const BoardOptions> shared) {
  auto o = std::make_shared<MonitorOptions>();
  CLI::App* monitor = board.add_subcommand(
      "monitor",
      "Listen to the board's telemetry and write DIR/trace.csv, DIR/metrics.json (with the\n"
      "keys and window rule of `nanoservo sim`; e = r - y_measured; lost records counted, never\n"
      "filled in) and the figures. Progress (frames received, lost) on stderr. While the\n"
      "board is armed it sends the keepalive (a status every 100 ms) that holds off the link\n"
      "watchdog. A port lost mid-capture, or an interrupt: nothing written (exit 3 for the\n"
      "lost port).");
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
