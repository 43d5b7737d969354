// `nanoservo sim`: host-in-the-loop runs of the firmware control step on the simulated stage.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "nanoservo/plot/plot.hpp"
#include "outputs.hpp"
#include "report.hpp"
#include "run.hpp"
#include "scenario.hpp"
#include "subcommands.hpp"

namespace nanoservo::cli {
namespace {

struct SimOptions {
  std::string scenario;
  bool all = false;
  bool list = false;
  std::string aw = "robust";
  std::string numeric = "f32";
  std::string stage;
  std::string controller_dir;
  std::string out;
  std::string only_case;
  bool interference = false;
  double stage_gain = 1.0;
  bool no_plots = false;
  bool no_trace = false;
};

void run_one(const SimOptions& o) {
  const sim::Scenario scenario = sim::load_scenario(o.scenario);
  const sim::ControllerSet controllers = o.controller_dir.empty()
                                             ? sim::builtin_controller(scenario.controller)
                                             : sim::load_controller_dir(o.controller_dir);
  std::vector<sim::CaseSpec> cases = sim::scenario_cases(scenario);
  if (!o.only_case.empty()) {
    std::erase_if(cases, [&](const sim::CaseSpec& c) { return c.label != o.only_case; });
    if (cases.empty())
      throw UserError("--case '" + o.only_case + "': no such case in " + scenario.name);
  }
  sim::RunRequest request;
  request.aw = o.aw;
  request.numeric = o.numeric;
  request.stage_preset = o.stage;
  request.interference = o.interference;
  request.stage_gain = o.stage_gain;
  request.keep_trace = !(o.no_trace && o.no_plots);

  StagedOutputDir out(o.out);
  const bool sweep = cases.size() > 1;
  nlohmann::json sweep_json = nlohmann::json::array();
  nlohmann::json top;
  std::vector<std::string> written;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    if (sweep)
      std::fprintf(stderr, "[%zu/%zu] %s %s ...\n", i + 1, cases.size(), scenario.name.c_str(),
                   cases[i].label.c_str());
    const sim::RunResult result = sim::run_case(scenario, cases[i], request, controllers);
    const std::string prefix = sweep ? cases[i].label + "-" : "";
    if (!o.no_trace) {
      sim::write_trace_csv(result, out.path(prefix + "trace.csv"));
      written.push_back(prefix + "trace.csv");
    }
    if (!o.no_plots) {
      for (const std::string& f : sim::write_plots(scenario, result, out.staging(), prefix)) {
        written.push_back(f);
      }
    }
    const nlohmann::json metrics = sim::metrics_json(scenario, result);
    if (i == 0) top = metrics;
    sweep_json.push_back(metrics);
    std::fputs(sim::summary_text(scenario, result).c_str(), stdout);
    if (sweep) std::fputs("\n", stdout);
  }
  if (sweep) top["cases"] = sweep_json;
  std::ofstream(out.path("metrics.json")) << top.dump(2) << "\n";
  written.insert(written.begin(), "metrics.json");
  out.commit();
  std::string list;
  for (const std::string& f : written) list += (list.empty() ? "" : ", ") + f;
  std::printf("  wrote     %s/{%s}\n", o.out.c_str(), list.c_str());
}

void run(const SimOptions& o) {
  if (o.list) {
    // One column for the names, as wide as the longest (fig14-parameters-robust-design).
    int width = 0;
    for (const std::string& name : sim::builtin_scenario_names()) {
      width = std::max(width, static_cast<int>(name.size()));
    }
    for (const std::string& name : sim::builtin_scenario_names()) {
      const sim::Scenario s = sim::load_scenario(name);
      std::printf("%-*s  %s\n", width, name.c_str(), s.title.c_str());
    }
    return;
  }
  if (o.all == !o.scenario.empty())
    throw UserError("give exactly one of --scenario NAME and --all");
  if (o.out.empty()) throw UserError("--out DIR is required");
  try {
    if (o.all) {
      StagedOutputDir out(o.out);
      sim::AllOptions all;
      if (!o.controller_dir.empty()) all.controller_dir = o.controller_dir;
      all.plots = !o.no_plots;
      all.progress = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
      sim::run_all(out.staging(), all);
      out.commit();
      std::printf("wrote %s/report.md\n", o.out.c_str());
    } else {
      run_one(o);
    }
  } catch (const sim::ScenarioError& e) {
    throw UserError(e.what());
  } catch (const plot::PlotError& e) {
    throw UserError(std::string("plot: ") + e.what());
  }
}

}  // namespace

void add_sim_command(CLI::App& app) {
  auto options = std::make_shared<SimOptions>();
  CLI::App* sim = app.add_subcommand(
      "sim",
      "Run the firmware control loop on the simulated piezo stage (host in the loop).\n"
      "One scenario (--scenario) writes DIR/metrics.json, trace.csv and plots; --all runs every\n"
      "built-in scenario in the modes, formats and stages it lists and writes DIR/report.md.\n"
      "On bad input nothing is written and the exit code is 2.");
  CLI::Option* scenario =
      sim->add_option("--scenario", options->scenario,
                      "built-in scenario name (see --list) or a path to a scenario .toml file");
  CLI::Option* all = sim->add_flag(
      "--all", options->all,
      "run every built-in scenario (each in the modes, formats and stages the report needs) and "
      "write DIR/report.md");
  CLI::Option* list =
      sim->add_flag("--list", options->list, "list the built-in scenarios (takes no other option)");
  CLI::Option* aw = sim->add_option("--aw", options->aw, "antiwindup mode")
                        ->check(CLI::IsMember({"none", "wp", "robust", "adaptive"}))
                        ->capture_default_str();
  CLI::Option* numeric = sim->add_option("--numeric", options->numeric, "controller arithmetic")
                             ->check(CLI::IsMember({"f32", "q31"}))
                             ->capture_default_str();
  CLI::Option* stage =
      sim->add_option("--stage", options->stage,
                      "stage preset (default: the scenario's): paper (6 % hysteresis), stress "
                      "(12 %), linear (none)")
          ->check(CLI::IsMember({"paper", "stress", "linear"}));
  CLI::Option* controller =
      sim->add_option("--controller", options->controller_dir,
                      "directory with controller.bin from `nanoservo design --out DIR` (designed "
                      "at the scenario's sample rate); with --all, for every scenario");
  CLI::Option* only_case =
      sim->add_option("--case", options->only_case, "run only this case of a sweep scenario");
  CLI::Option* interference =
      sim->add_flag("--interference", options->interference,
                    "switch on the scenario's periodic interference (Figs. 13, 17, 18)");
  CLI::Option* stage_gain = sim->add_option(
      "--stage-gain", options->stage_gain,
      "the stage's static gain relative to the identified stage's, in [0.5, 2] (default 1): a "
      "plant the adaptive mode's model gain must find");
  CLI::Option* no_plots = sim->add_flag("--no-plots", options->no_plots, "skip the figures");
  CLI::Option* no_trace = sim->add_flag(
      "--no-trace", options->no_trace,
      "skip trace.csv (the figures still record the trace in memory: with --no-plots too, "
      "nothing is recorded, which is the loop's full speed); --all writes no trace.csv");
  CLI::Option* out = sim->add_option("--out", options->out, "output directory");
  // --all chooses the modes, formats and stages itself: a flag that picks one run's would be
  // silently ignored.
  for (CLI::Option* one_run : {scenario, aw, numeric, stage, only_case, interference, stage_gain}) {
    all->excludes(one_run);
  }
  // --list runs nothing, so every other option would be ignored (checked here rather than by
  // excludes(), which would list all eleven in every line of --help).
  const std::vector<CLI::Option*> others{scenario,   all,        aw,        numeric,
                                         stage,      controller, only_case, interference,
                                         stage_gain, no_plots,   no_trace,  out};
  sim->callback([options, list, others] {
    if (list->count() > 0) {
      for (const CLI::Option* other : others) {
        if (other->count() > 0)
          throw UserError("--list takes no other option (got " + other->get_name() + ")");
      }
    }
    run(*options);
  });
}

}  // namespace nanoservo::cli
