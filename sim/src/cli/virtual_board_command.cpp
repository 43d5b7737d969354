// `nanoservo virtual-board`: the firmware on the simulated stage, in real time, behind a pty.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "cli_support.hpp"
#include "nanoservo/config/toml_table_reader.hpp"
#include "pty_port.hpp"
#include "scenario.hpp"
#include "subcommands.hpp"
#include "virtual_board.hpp"

namespace nanoservo::cli {
namespace {

// Finite and positive: NaN passes every comparison, so it is tested as "not > 0".
void check_positive(const std::string& flag, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw UserError(flag + " " + config::format_number(value) + ": must be a positive number");
  }
}

void check(const sim::VirtualBoardOptions& o) {
  check_positive("--speed", o.speed);
  if (o.stage.load_g && (!(*o.stage.load_g >= 0.0) || !std::isfinite(*o.stage.load_g))) {
    throw UserError("--load-g " + config::format_number(*o.stage.load_g) +
                    ": must be 0 or more grams");
  }
  if (o.stage.resonance_scale) check_positive("--resonance-scale", *o.stage.resonance_scale);
  if (o.stage.damping_scale) check_positive("--damping-scale", *o.stage.damping_scale);
  if (!o.link_file.empty()) {
    const std::filesystem::path dir = std::filesystem::absolute(o.link_file).parent_path();
    if (!std::filesystem::is_directory(dir) || ::access(dir.c_str(), W_OK | X_OK) != 0) {
      throw UserError("--link-file " + o.link_file + ": cannot write in " + dir.string());
    }
  }
}

void run(const sim::VirtualBoardOptions& o) {
  check(o);
  try {
    sim::run_virtual_board(o, stdout, stderr);
  } catch (const sim::ScenarioError& e) {
    throw UserError(e.what());
  }
}

}  // namespace

void add_virtual_board_command(CLI::App& app) {
  auto o = std::make_shared<sim::VirtualBoardOptions>();
  CLI::App* vb = app.add_subcommand(
      "virtual-board",
      "Run the firmware (ServoApp on the simulated stage) as a board behind a pseudo-terminal.\n"
      "Prints 'virtual board on /dev/pts/N' as its first line; any serial tool, or `nanoservo\n"
      "board --port /dev/pts/N`, connects there. It boots idle without a controller and never\n"
      "arms by itself. Time is lockstep-simulated (every 50 us tick computed, none skipped) and\n"
      "paced to the wall clock in 1 ms batches; a host that cannot keep up makes it run late,\n"
      "and it says so on stderr. Stops cleanly on SIGINT or SIGTERM (exit 0).\n"
      "Bad options: one message, exit 2.");
  vb->add_option("--speed", o->speed,
                 "simulated seconds per wall second (above 1: faster than real time)")
      ->capture_default_str();
  vb->add_option("--scenario", o->stage.scenario,
                 "scenario (name or .toml) whose [stage], [actuator] and [sensor] the board has, "
                 "as `nanoservo sim` builds them")
      ->capture_default_str();
  vb->add_option("--stage", o->stage.stage,
                 "stage preset (default: the scenario's): paper (6 % hysteresis), stress (12 %), "
                 "linear (none)")
      ->check(CLI::IsMember({"paper", "stress", "linear"}));
  vb->add_option("--load-g", o->stage.load_g, "load on the platform [g] (default: the scenario's)");
  vb->add_option("--resonance-scale", o->stage.resonance_scale,
                 "stiffness variation: resonance frequency factor (default: the scenario's)");
  vb->add_option("--damping-scale", o->stage.damping_scale,
                 "damping factor (default: the scenario's)");
  vb->add_option("--seed", o->stage.seed, "encoder noise seed (default: the scenario's)");
  vb->add_option("--numeric", o->stage.numeric, "firmware arithmetic")
      ->check(CLI::IsMember({"f32", "q31"}))
      ->capture_default_str();
  vb->add_option("--link-file", o->link_file,
                 "also write the pty's path to this file (atomically; removed on exit)");
  vb->callback([o] { run(*o); });
}

}  // namespace nanoservo::cli
