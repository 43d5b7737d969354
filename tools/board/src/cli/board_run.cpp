// `nanoservo board run --scenario NAME|FILE --out DIR`: a scenario of `nanoservo sim` on a
// board: configure (board_plan.hpp), telemetry within the link budget, load if asked, arm,
// capture the run with the keepalive, stop; then the files sim writes, with the same keys and
// window (tools/board/README.md, "board run").
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "board_capture_files.hpp"
#include "board_link.hpp"
#include "board_options.hpp"
#include "board_plan.hpp"
#include "board_upload.hpp"
#include "cli_support.hpp"
#include "nanoservo/board/link_budget.hpp"
#include "nanoservo/telemetry/record.hpp"

namespace nanoservo::cli {
namespace {

struct RunOptions {
  std::string scenario;
  std::string out;
  std::string controller_dir;
  std::string aw = "robust";
  std::string channels = "r,y,u";
  std::uint32_t decimation = 0;  // 0: the smallest the link carries
  bool no_plots = false;
};

using telemetry::Channel;

constexpr std::uint16_t bit(Channel c) {
  return static_cast<std::uint16_t>(1U << static_cast<unsigned>(c));
}

link::TelemetryRequest telemetry_request(const RunOptions& o, const BoardOptions& b,
                                         double loop_rate_hz) {
  const std::optional<std::uint16_t> mask = board::channel_mask(o.channels);
  const std::uint16_t needed = bit(Channel::kR) | bit(Channel::kY) | bit(Channel::kU);
  if (!mask || (*mask & needed) != needed) {
    throw UserError("--channels " + o.channels +
                    ": a list of telemetry channels that includes r, y and u (the indices need "
                    "them), e.g. r,y,u,u_m");
  }
  std::uint32_t decimation = o.decimation;
  if (decimation == 0) {
    decimation = board::link_budget(*mask, 1, b.baud, loop_rate_hz).smallest_decimation;
  }
  const board::LinkBudget budget = board::link_budget(*mask, decimation, b.baud, loop_rate_hz);
  if (!budget.fits || decimation == 0) {
    throw UserError("--baud " + std::to_string(b.baud) + ": " +
                    board::describe_refusal(budget, b.baud));
  }
  return {*mask, decimation, 1};
}

// Arm, and status right behind it in the same write: the board reads both in one read of its
// port and executes them one after the other (one command a call), between the same two ticks
// on the virtual board (16 calls a batch) and microseconds apart on an MCU, so status's sample
// index is the sample the run counts from, n = 0 of sim's run. (Two writes may reach the
// virtual board in different batches: the origin would be a batch, 20 samples, late.)
std::int64_t arm_at(board::BoardSession& session) {
  constexpr std::array<link::CommandId, 2> kArmThenStatus{link::CommandId::kArm,
                                                          link::CommandId::kStatus};
  const std::vector<std::uint16_t> seq = session.send_together(kArmThenStatus);
  expect_ok(session.await(seq[0], link::CommandId::kArm), link::CommandId::kArm);
  const link::Response r = session.await(seq[1], link::CommandId::kStatus);
  link::StatusInfo s;
  if (!link::decode_message(r.payload(), s)) throw UserError("status: not a status payload");
  return s.sample_index;
}

board::CaptureContext context_of(const BoardPlan& plan, const BoardOptions& b, double fs,
                                 const std::string& controller_origin) {
  board::CaptureContext c;
  const blob::CoefficientSet& k = plan.controllers.coefficients;
  c.scaling = plan.request.numeric == "q31" ? k.q31.scaling : k.f32.scaling;
  c.sigma1_v = plan.loop.input.actuator.dac.sigma1_v;
  c.sigma2_v = plan.loop.input.actuator.dac.sigma2_v;
  c.aw = plan.request.aw;
  c.controller_origin = controller_origin;
  c.port = b.port;
  c.sample_rate_hz = fs;
  return c;
}

struct Prepared {
  BoardPlan plan;
  link::TelemetryRequest telemetry;
  std::string controller_origin;
};

// Everything before arming: checks first (nothing sent for a run that cannot go), then
// configure, telemetry and the upload.
Prepared prepare(board::BoardSession& s, const RunOptions& o, const BoardOptions& b,
                 const sim::Scenario& scenario) {
  const link::HelloInfo h = hello(s);
  Prepared p{plan_for(scenario, o.aw, o.controller_dir, h), {}, {}};
  p.telemetry = telemetry_request(o, b, static_cast<double>(h.loop_rate_hz));
  std::optional<ControllerFile> controller;
  if (!o.controller_dir.empty()) {
    controller = read_controller(o.controller_dir);
    check_against(*controller, h);
    p.controller_origin = controller->path;
  } else if (h.controller_loaded == 0) {
    throw UserError(
        "the board has no controller: load one (`board load DIR`) or give "
        "--controller DIR");
  } else if (h.numeric == 1) {
    throw UserError(
        "the board runs q31: give --controller DIR (its full scales read the "
        "telemetry)");
  } else {
    p.controller_origin = "the board's " + std::string(h.controller_name.view());
  }
  for (const std::string& part : p.plan.plant_only) {
    std::fprintf(stderr, "note: %s of %s is the stage's, not sent to the board\n", part.c_str(),
                 scenario.name.c_str());
  }
  configure(s, p.plan, link::kDefaultWatchdogMs);
  expect_ok(s.request(link::CommandId::kTelemetry, p.telemetry), link::CommandId::kTelemetry);
  if (controller) {
    const link::CommitInfo info = upload(s, *controller, h, [](std::size_t, std::size_t) {});
    std::fprintf(stderr, "loaded %s (CRC-32 0x%08x)\n", controller->path.c_str(), info.blob_crc);
  }
  return p;
}

void show_progress(const board::CaptureProgress& p) {
  std::fprintf(stderr, "run  %5.1f s wall  frames %llu  lost %llu  rejected %llu\n", p.elapsed_s,
               static_cast<unsigned long long>(p.frames), static_cast<unsigned long long>(p.lost),
               static_cast<unsigned long long>(p.bad));
}

board::CaptureResult capture_run(board::BoardSession& s, const Prepared& p, std::int64_t origin,
                                 double fs) {
  const closed_loop::LoopRun& run = p.plan.loop.input.run;
  const std::int64_t last = origin + run.total_samples - 1;
  board::CaptureSettings settings;
  // Wall-clock bound: the capture normally ends at the run's last sample (telemetry flows in
  // every state, so a fault ends it too); the bound is only for a board that goes silent. Ten
  // times the run's duration, and 5 s for the line: the QEMU board image runs at a fraction of
  // real time (hal/boards/README.md, "Virtual time").
  settings.duration = std::chrono::milliseconds(
      std::llround((10.0 * static_cast<double>(run.total_samples) / fs + 5.0) * 1e3));
  settings.until_sample = last;
  settings.q31_scaling_known = p.plan.request.numeric != "q31" || !p.controller_origin.empty();
  settings.progress_interval = std::chrono::milliseconds(1000);
  settings.should_stop = [] { return InterruptCatcher::caught(); };
  board::CaptureResult c = s.capture(settings, fs);
  show_progress({c.wall_s, c.records.size(), c.decoder.missing_records,
                 board::bad_frames(c.decoder) + c.split.oversized});
  const link::StatusInfo after = stop_and_wait(s, std::chrono::milliseconds(5000));
  if (c.interrupted) {
    throw Interrupted("interrupted at sample " +
                      std::to_string(c.records.empty() ? origin : c.records.back().sample) +
                      " of the run: the board stopped (" + state_name(after.state) +
                      "); nothing written");
  }
  if (!c.reached_until_sample) {
    throw board::NoResponse("the telemetry ended at sample " +
                            std::to_string(c.records.empty() ? origin : c.records.back().sample) +
                            " before the run's last sample " + std::to_string(last) +
                            " (board state " + state_name(after.state) + ")");
  }
  // sim's run ends with sample total - 1: a record past it is not in sim's window.
  std::erase_if(c.records, [&](const board::CapturedRecord& r) { return r.sample > last; });
  return c;
}

void run(const RunOptions& o, const BoardOptions& b) {
  check_output_target(o.out);
  sim::Scenario scenario;
  try {
    scenario = sim::load_scenario(o.scenario);
  } catch (const sim::ScenarioError& e) {
    throw UserError(e.what());
  }
  std::optional<Prepared> p;
  board::CaptureResult capture;
  std::int64_t origin = 0;
  const InterruptCatcher interrupts;  // Ctrl-C stops the board, then leaves
  with_board(
      b,
      [&](board::BoardSession& s) {
        p.emplace(prepare(s, o, b, scenario));
        origin = arm_at(s);
        capture = capture_run(s, *p, origin, p->plan.loop.input.run.sample_rate_hz);
      },
      "; nothing written");
  const double fs = p->plan.loop.input.run.sample_rate_hz;
  const board::CaptureWindow window{origin, scenario.t0_s, scenario.tf_s};
  nlohmann::json metrics;
  const std::string wrote = write_capture_files(scenario, capture, window,
                                                context_of(p->plan, b, fs, p->controller_origin),
                                                o.out, !o.no_plots, &metrics);
  std::printf(
      "%s  aw %s  on %s (decimation %u)\n  e_m       %.1f nm (r - y_measured)\n"
      "  L2[e]     %.1f nm\n  sat[u]_m  %.4f V\n  wrote     %s\n",
      scenario.name.c_str(), o.aw.c_str(), b.port.c_str(), p->telemetry.decimation,
      metrics["e_m_nm"].get<double>(), metrics["l2_nm"].get<double>(),
      metrics["sat_u_m_v"].get<double>(), wrote.c_str());
}

}  // namespace

void add_board_run(CLI::App& board, std::shared_ptr<const BoardOptions> options) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* sub = board.add_subcommand(
      "run",
      "A scenario of `nanoservo sim` on the board: configure it as sim does (reference,\n"
      "antiwindup mode, supervisor limits, test signal), telemetry within the link budget,\n"
      "load --controller if given, arm, capture the scenario's duration, stop. Writes the files\n"
      "`nanoservo sim` writes (metrics.json with its keys and window, trace.csv, figures), so\n"
      "the two can be put side by side. A lost port: exit 3, nothing written.");
  sub->add_option("--scenario", o->scenario, "built-in scenario NAME or a .toml FILE")->required();
  sub->add_option("--out", o->out, "output directory")->required();
  sub->add_option("--controller", o->controller_dir,
                  "upload DIR/controller.bin first (default: the board's controller)");
  sub->add_option("--aw", o->aw, "antiwindup mode")
      ->check(CLI::IsMember({"none", "wp", "robust", "adaptive"}))
      ->capture_default_str();
  sub->add_option("--channels", o->channels, "telemetry channels (with r, y, u)")
      ->capture_default_str();
  sub->add_option("--decimation", o->decimation,
                  "one record every D samples (default: the smallest the link carries)");
  sub->add_flag("--no-plots", o->no_plots, "skip the figures");
  sub->fallthrough();
  sub->callback([options, o] { run(*o, *options); });
}

}  // namespace nanoservo::cli
