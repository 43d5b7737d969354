// `nanoservo board track`: configure a sine reference (and antiwindup mode) and arm, with the
// supervisor limits `nanoservo sim` gives the base scenario's encoder (board_plan.hpp).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "board_link.hpp"
#include "board_options.hpp"
#include "board_plan.hpp"
#include "cli_support.hpp"
#include "nanoservo/config/toml_table_reader.hpp"

namespace nanoservo::cli {
namespace {

struct TrackOptions {
  double frequency_hz = 50.0;
  double amplitude_um = 50.0;
  double offset_um = 50.0;
  double phase_rad = 1.5707963267948966;
  double ramp_s = 0.25;
  std::string aw = "robust";
  std::string scenario = "table1-50hz";
  std::uint32_t watchdog_ms = link::kDefaultWatchdogMs;
};

sim::Scenario tracking_scenario(const TrackOptions& o) {
  sim::Scenario s;
  try {
    s = sim::load_scenario(o.scenario);
  } catch (const sim::ScenarioError& e) {
    throw UserError(e.what());
  }
  const double low = o.offset_um - std::abs(o.amplitude_um);
  const double high = o.offset_um + std::abs(o.amplitude_um);
  if (!std::isfinite(low) || !std::isfinite(high) || low < sim::kStrokeMinUm ||
      high > sim::kStrokeMaxUm) {
    throw UserError("--offset " + config::format_number(o.offset_um) + " --amplitude " +
                    config::format_number(o.amplitude_um) + ": the reference leaves the stroke [" +
                    config::format_number(sim::kStrokeMinUm) + ", " +
                    config::format_number(sim::kStrokeMaxUm) + "] um");
  }
  if (!(o.ramp_s >= 0.0)) throw UserError("--ramp " + config::format_number(o.ramp_s) + ": < 0");
  s.reference = {o.amplitude_um, o.offset_um, o.frequency_hz, o.phase_rad, o.ramp_s};
  return s;
}

void track(board::BoardSession& session, const TrackOptions& o, const sim::Scenario& scenario) {
  const link::HelloInfo h = hello(session);
  const BoardPlan plan = plan_for(scenario, o.aw, "", h);
  configure(session, plan, o.watchdog_ms);
  expect_ok(session.request(link::CommandId::kArm), link::CommandId::kArm);
  std::printf("tracking   r = %g sin(2 pi %g t + %g) + %g um, aw %s, controller %.*s\n",
              o.amplitude_um, o.frequency_hz, o.phase_rad, o.offset_um, o.aw.c_str(),
              static_cast<int>(h.controller_name.size), h.controller_name.chars.data());
  if (o.watchdog_ms != 0) {
    std::printf(
        "watchdog   %u ms: the board disarms unless a host keeps talking "
        "(`nanoservo board monitor` does; --watchdog-ms 0 turns it off)\n",
        o.watchdog_ms);
  }
}

}  // namespace

void add_board_track(CLI::App& board, std::shared_ptr<const BoardOptions> options) {
  auto o = std::make_shared<TrackOptions>();
  CLI::App* sub = board.add_subcommand(
      "track",
      "Configure r = A sin(2 pi f t + phase) + offset (amplitude and offset ramped in) and the\n"
      "antiwindup mode, then arm. The supervisor limits are those `nanoservo sim` uses for\n"
      "--scenario's encoder. The board must be idle with a controller loaded.");
  sub->add_option("--frequency", o->frequency_hz, "Hz")->capture_default_str();
  sub->add_option("--amplitude", o->amplitude_um, "um")->capture_default_str();
  sub->add_option("--offset", o->offset_um, "um")->capture_default_str();
  sub->add_option("--phase", o->phase_rad, "rad at the start")->capture_default_str();
  sub->add_option("--ramp", o->ramp_s, "s of linear start of amplitude and offset")
      ->capture_default_str();
  sub->add_option("--aw", o->aw, "antiwindup mode")
      ->check(CLI::IsMember({"none", "wp", "robust", "adaptive"}))
      ->capture_default_str();
  sub->add_option("--scenario", o->scenario, "scenario whose supervisor limits to use")
      ->capture_default_str();
  sub->add_option("--watchdog-ms", o->watchdog_ms, "link watchdog, ms (0 off, at most 60000)")
      ->check(CLI::Range(0U, link::kMaxWatchdogMs))
      ->capture_default_str();
  sub->fallthrough();
  sub->callback([options, o] {
    const sim::Scenario scenario = tracking_scenario(*o);  // bad input before the port opens
    with_board(*options, [&](board::BoardSession& s) { track(s, *o, scenario); });
  });
}

}  // namespace nanoservo::cli
