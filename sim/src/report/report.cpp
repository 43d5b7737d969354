#include "report.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "nanoservo/plot/plot.hpp"
#include "nanoservo/sim/loop_width.hpp"
#include "nanoservo/stage/stage_physics.hpp"
#include "outputs.hpp"
#include "report_depth_sweep.hpp"
#include "report_format_rule.hpp"
#include "report_harmonic.hpp"
#include "report_loop_shape.hpp"
#include "report_optimized_aw.hpp"
#include "report_paper_tables.hpp"
#include "report_raster.hpp"
#include "report_runs.hpp"
#include "report_sweeps.hpp"
#include "run.hpp"
#include "scenario.hpp"

namespace nanoservo::sim {
namespace {

using report::Entry;
using report::fixed;
using report::Key;

// "fig12-50hz: paper_50hz, ..." for the report's header.
std::string controllers_by_scenario() {
  std::string out;
  for (const std::string& name : builtin_scenario_names()) {
    out += (out.empty() ? "" : "; ") + name + ": " + load_scenario(name).controller;
  }
  return out;
}

// The scenario's controller, or --controller DIR for every scenario; `builtin_only` (the
// paper-loop-shape comparison) always takes the scenario's generated controller.
ControllerSet controller_for(const Scenario& s, const AllOptions& o,
                             std::map<std::string, ControllerSet>& cache,
                             bool builtin_only = false) {
  if (o.controller_dir && !builtin_only) {
    const std::string key = o.controller_dir->string();
    if (!cache.count(key)) cache[key] = load_controller_dir(*o.controller_dir);
    return cache[key];
  }
  if (!cache.count(s.controller)) cache[s.controller] = builtin_controller(s.controller);
  return cache[s.controller];
}

// One run of the report: a scenario's case in one antiwindup mode, numeric format and stage.
struct Job {
  Scenario scenario;
  CaseSpec spec;
  RunRequest request;
  bool loop_shape_comparison = false;  // report_loop_shape.hpp
};

// Every built-in scenario's cases in each of its modes, float32 and Q31.
std::vector<Job> scenario_jobs(const AllOptions& options) {
  std::vector<Job> jobs;
  for (const std::string& name : builtin_scenario_names()) {
    const Scenario s = load_scenario(name);
    // The Fig. 12 and Table I/II scenarios also on the stress stage (12 % hysteresis;
    // tools/design/README.md, "Acceptance bounds"; for Fig. 12 that adds the hysteresis its
    // simulation leaves out).
    std::vector<std::string> stages = {s.stage.preset};
    if ((s.stage.preset == "paper" || s.stage.preset == "linear") && s.cases.empty()) {
      stages.push_back("stress");
    }
    for (const CaseSpec& spec : scenario_cases(s)) {
      for (const std::string& stage : stages) {
        for (const std::string& aw : s.aw_modes) {
          for (const std::string numeric : {"f32", "q31"}) {
            RunRequest r;
            r.aw = aw;
            r.numeric = numeric;
            r.stage_preset = stage;
            r.keep_trace =
                options.plots && numeric == "f32" && (s.cases.empty() || spec.label == "nominal");
            jobs.push_back({s, spec, r});
          }
        }
      }
    }
  }
  return jobs;
}

// Whether the paper-loop-shape comparison's generated controller is in this build.
bool paper_loop_shape_built() {
  bool have_paper_loop_shape = true;
  try {
    (void)builtin_controller(report::kPaperLoopShapeController);
  } catch (const ScenarioError&) {
    have_paper_loop_shape = false;
  }
  return have_paper_loop_shape;
}

// The paper-loop-shape comparison's runs: the scenario's case with the paper-weight controller.
void add_paper_loop_shape_jobs(const AllOptions& options, std::vector<Job>& jobs) {
  for (const report::LoopShapeRun& run : report::paper_loop_shape_runs()) {
    Scenario s = load_scenario(run.scenario);
    s.controller = report::kPaperLoopShapeController;
    CaseSpec spec = scenario_cases(s).front();
    spec.label = report::kPaperLoopShapeLabel;
    for (const std::string numeric : {"f32", "q31"}) {
      RunRequest r;
      r.aw = run.aw;
      r.numeric = numeric;
      r.stage_preset = s.stage.preset;
      r.keep_trace = options.plots && numeric == "f32" && run.aw == "none";
      jobs.push_back({s, spec, r, true});
    }
  }
}

// The loop time of the runs, for the report's throughput section.
struct Throughput {
  std::size_t runs = 0;
  double simulated = 0.0, wall = 0.0;
  double untraced_samples = 0.0, untraced_wall = 0.0;  // the runs that wrote no trace
};

// What the report's steps share: its folder and options, the controllers loaded so far, every
// run's entry, the loop time and the report text.
struct ReportState {
  ReportState(const std::filesystem::path& report_dir, const AllOptions& report_options)
      : dir(report_dir), options(report_options) {}
  const std::filesystem::path& dir;
  const AllOptions& options;
  std::map<std::string, ControllerSet> cache;
  std::map<Key, Entry> runs;
  Throughput throughput;
  std::ostringstream md;
};

// Runs one job into its folder (metrics.json, the plots if it kept a trace), enters it in the
// run table and returns its metrics for all.json.
nlohmann::json run_job(const Job& job, std::size_t job_count, ReportState& state) {
  const std::filesystem::path& dir = state.dir;
  const AllOptions& options = state.options;
  Throughput& t = state.throughput;
  const ControllerSet controllers =
      controller_for(job.scenario, options, state.cache, job.loop_shape_comparison);
  RunResult result = run_case(job.scenario, job.spec, job.request, controllers);
  t.simulated += result.metrics.simulated_s;
  t.wall += result.metrics.wall_s;
  if (!job.request.keep_trace) {
    t.untraced_samples += static_cast<double>(result.metrics.samples);
    t.untraced_wall += result.metrics.wall_s;
  }
  const std::string sub = (job.loop_shape_comparison ? "paper-loop-shape/" : "") +
                          job.scenario.name + "/" +
                          (job.scenario.cases.empty() ? "" : job.spec.label + "/") +
                          job.request.aw + "-" + job.request.numeric + "-" + result.stage.preset;
  std::filesystem::create_directories(dir / sub);
  Entry entry;
  if (!result.trace.empty()) {
    for (const std::string& f : write_plots(job.scenario, result, dir / sub, "")) {
      entry.figures.push_back(sub + "/" + f);
    }
  }
  const nlohmann::json metrics = metrics_json(job.scenario, result);
  std::ofstream(dir / sub / "metrics.json") << metrics.dump(2) << "\n";
  result.trace.clear();
  result.trace.shrink_to_fit();
  result.model_gain_trace.clear();
  result.model_gain_trace.shrink_to_fit();
  entry.checks = check_targets(job.scenario, result);
  ++t.runs;
  if (options.progress) {
    const Metrics& m = result.metrics;
    options.progress("[" + std::to_string(t.runs) + "/" + std::to_string(job_count) + "] " + sub +
                     ": " +
                     (m.diverged ? std::string("diverged")
                                 : "e_m " + fixed(m.e_m_nm, 1) + " nm, L2 " + fixed(m.l2_nm, 1) +
                                       " nm, sat " + fixed(m.sat_u_m_v, 3) + " V"));
  }
  entry.result = std::move(result);
  state.runs[{job.scenario.name, job.spec.label, job.request.aw, job.request.numeric,
              entry.result.stage.preset}] = std::move(entry);
  return metrics;
}

// Every job, then all.json with every run's metrics.
void run_jobs(const std::vector<Job>& jobs, ReportState& state) {
  nlohmann::json all = nlohmann::json::array();
  for (const Job& job : jobs) all.push_back(run_job(job, jobs.size(), state));
  std::ofstream(state.dir / "all.json") << all.dump(2) << "\n";
}

// The report's title and the conditions every run shares.
void write_header(ReportState& state) {
  std::ostringstream& md = state.md;
  const AllOptions& options = state.options;
  md << "# nanoservo simulation report\n\n"
     << "Written by `nanoservo sim --all`. Every number below comes from the runs in this folder "
        "(each run's `metrics.json`; all of them in `all.json`). Controller: "
     << (options.controller_dir
             ? options.controller_dir->string() + "/controller.bin in every scenario"
             : "each scenario's own, from the generated headers (" + controllers_by_scenario() +
                   ")")
     << ". 20 kHz, 20-bit DAC over 0–10 V, 1.2 nm encoder with 0.3 nm RMS noise (Fig. 12: an ideal "
        "1 pm sensor, no noise), "
        "one-sample computation delay, window t0 = 1 s, T_f = 1 s. The tracking error is the true "
        "stage position against r (sensor noise and quantization excluded).\n\n";
}

// The stage model's physical split and the presets' measured open-loop hysteresis.
void write_stage_model(ReportState& state) {
  std::ostringstream& md = state.md;
  const AllOptions& options = state.options;
  const std::filesystem::path& dir = state.dir;
  md << "## Stage model\n\n";
  const stage::StagePhysics& p = stage::kIdentifiedPhysics;
  md << "G(s) = b0/(s³ + a2 s² + a1 s + a0), identified a2 = 5810, a1 = 1.09e7, a0 = 3.52e10, "
        "b0 = 5.13e5, split physically (sim/stage/include/nanoservo/stage/stage_physics.hpp): "
        "electrical "
        "pole "
     << fixed(p.electrical_pole_rad_s, 1)
     << " rad/s, platform stiffness 80 N/µm / 4.8² = " << fixed(p.stiffness_n_per_m * 1e-6, 3)
     << " N/µm, effective mass " << fixed(p.mass_kg, 4) << " kg, damping "
     << fixed(p.damping_n_s_per_m, 1) << " N s/m, force constant "
     << fixed(p.force_per_volt_n_per_v, 2)
     << " N/V. Bouc-Wen H(q) of the piezo voltage, subtracted from the drive ahead of the "
        "electrical pole as in (31).\n\n";
  md << "| preset | open-loop loop width (1 Hz, full stroke, measured) | gain compensation "
        "|\n|---|---|---|\n";
  plot::Figure loops;
  loops.title = "Open-loop hysteresis of the stage presets: 1 Hz full-stroke drive (3rd period)";
  loops.x.label = "drive u (V)";
  loops.y.label = "position from rest (µm)";
  for (const std::string preset : {"paper", "stress"}) {
    const LoopWidthMeasurement w = measure_open_loop_width(preset);
    md << "| " << preset << " | " << fixed(100.0 * w.width_fraction, 2) << " % | "
       << fixed(w.gain_compensation, 4) << " |\n";
    const auto micrometres = [](std::vector<double> y) {
      for (double& v : y) v *= 1e6;
      return y;
    };
    const std::string color = preset == "paper" ? "#1f77b4" : "#d62728";
    loops.series.push_back(plot::series(preset + " (ascending)", w.ascending_drive_v,
                                        micrometres(w.ascending_output_m), plot::Style::kLines,
                                        color));
    loops.series.push_back(plot::series(preset + " (descending)", w.descending_drive_v,
                                        micrometres(w.descending_output_m), plot::Style::kDashed,
                                        color));
  }
  md << "\n";
  if (options.plots) {
    plot::write_png(loops, dir / "stage-hysteresis.png");
    md << "![open-loop hysteresis of the presets](stage-hysteresis.png)\n\n";
  }
}

// The paper-loop-shape comparison, the depth sweep and Q31 against float32.
void write_comparisons(ReportState& state, bool have_paper_loop_shape) {
  std::ostringstream& md = state.md;
  const AllOptions& options = state.options;
  const std::map<Key, Entry>& runs = state.runs;
  const std::string t2 = "table2-saturation";  // report_paper_tables.hpp's Table II
  if (have_paper_loop_shape) {
    md << report::paper_loop_shape_markdown(
        runs, options.controller_dir ? options.controller_dir->string() + "/controller.bin"
                                     : "generated " + load_scenario(t2).controller);
  }
  md << report::depth_sweep_section(state.dir, options);
  md << report::format_rule_markdown(runs);
}

// Figs. 14 and 19 with the paper-weight design and with the robust design, each with the
// linear certificate of its controller, then the conclusion on the paper's claim.
void write_sweeps(ReportState& state) {
  std::ostringstream& md = state.md;
  const AllOptions& options = state.options;
  const std::map<Key, Entry>& runs = state.runs;
  std::map<std::string, ControllerSet>& cache = state.cache;
  const auto sweep = [&](const std::string& name, const std::string& heading) {
    const Scenario s = load_scenario(name);
    const ControllerSet controller = controller_for(s, options, cache);
    const report::SweepSummary summary = report::summarize_sweep(
        s, controller, options.controller_dir ? controller.origin : s.controller, runs);
    md << report::sweep_markdown(s, summary, runs, heading);
    return summary;
  };
  const report::SweepSummary paper_parameters = sweep(
      "fig14-parameters", "Fig. 14: model-parameter variations (table2-saturation conditions)");
  const report::SweepSummary robust_parameters =
      sweep("fig14-parameters-robust-design",
            "Fig. 14 with the robust-mode design: model-parameter variations");
  const report::SweepSummary paper_load =
      sweep("fig19-load", "Fig. 19: load mass 0–200 g (table2-saturation conditions)");
  const report::SweepSummary robust_load =
      sweep("fig19-load-robust-design", "Fig. 19 with the robust-mode design: load mass 0–200 g");
  md << report::paper_claim_markdown(paper_load, robust_load, paper_parameters, robust_parameters);
}

// The load sweep as a figure.
void write_load_sweep_figure(ReportState& state) {
  std::ostringstream& md = state.md;
  const std::map<Key, Entry>& runs = state.runs;
  const Scenario s = load_scenario("fig19-load");
  plot::Page page;
  page.height_px = 800;
  plot::Figure em, sat;
  em.title = "fig19-load: e_m against load (f32, paper stage; diverged runs left out)";
  em.x.label = "load (g)";
  em.y.label = "e_m (nm)";
  em.y.log_scale = true;
  sat.title = "sat[u]_m against load";
  sat.x.label = "load (g)";
  sat.y.label = "sat[u]_m (V)";
  for (const std::string& aw : s.aw_modes) {
    std::vector<double> x, y, xs, ys;
    for (const CaseSpec& c : s.cases) {
      const auto it = runs.find({"fig19-load", c.label, aw, "f32", "paper"});
      if (it == runs.end() || it->second.result.metrics.diverged ||
          !it->second.result.metrics.fault.empty()) {
        continue;
      }
      x.push_back(c.load_g);
      y.push_back(std::max(it->second.result.metrics.e_m_nm, 1e-3));
      xs.push_back(c.load_g);
      ys.push_back(it->second.result.metrics.sat_u_m_v);
    }
    if (!x.empty()) {
      em.series.push_back(plot::series(aw, x, y, plot::Style::kLinesPoints));
      sat.series.push_back(plot::series(aw, xs, ys, plot::Style::kLinesPoints));
    }
  }
  em.reference_lines.push_back({plot::ReferenceLine::Orientation::kHorizontal, 1600.0, "red"});
  sat.reference_lines.push_back({plot::ReferenceLine::Orientation::kHorizontal, 0.08, "red"});
  if (!em.series.empty() && state.options.plots) {
    page.panels = {em, sat};
    plot::write_png(page, state.dir / "fig19-load-sweep.png");
    md << "\n![load sweep](fig19-load-sweep.png)\n";
  }
}

// The list of every run's figures and the loop time of the runs.
void write_figures_and_throughput(ReportState& state) {
  std::ostringstream& md = state.md;
  const Throughput& t = state.throughput;
  md << "\n## Figures\n\n";
  for (const auto& [key, entry] : state.runs) {
    for (const std::string& f : entry.figures) md << "- [" << f << "](" << f << ")\n";
  }
  md << "\n## Throughput\n\n"
     << t.runs << " runs, " << fixed(t.simulated, 1) << " s simulated in " << fixed(t.wall, 2)
     << " s of loop time (" << fixed(t.simulated / t.wall, 0)
     << "x real time, including trace recording where figures were drawn).\n";
  if (t.untraced_samples > 0.0) {
    md << "The runs without a trace (" << fixed(t.untraced_samples, 0)
       << " samples): " << fixed(t.untraced_wall * 1e9 / t.untraced_samples, 1)
       << " ns per simulated sample of wall time, loop bookkeeping and metrics included "
          "(bound ≤ 100 ns, tools/design/README.md, \"Acceptance bounds\"; Google Benchmark "
          "figures: tools/bench/sim).\n";
  }
}

}  // namespace

std::string run_all(const std::filesystem::path& dir, const AllOptions& options) {
  std::vector<Job> jobs = scenario_jobs(options);
  const bool have_paper_loop_shape = paper_loop_shape_built();
  if (have_paper_loop_shape) add_paper_loop_shape_jobs(options, jobs);
  ReportState state(dir, options);
  run_jobs(jobs, state);
  write_header(state);
  write_stage_model(state);
  state.md << report::fig12_markdown(state.runs) << report::table1_markdown(state.runs)
           << report::harmonic_markdown(state.runs) << report::table2_markdown(state.runs)
           << report::raster_markdown(state.runs);
  state.md << report::aw_comparison_section(dir, options);
  write_comparisons(state, have_paper_loop_shape);
  write_sweeps(state);
  write_load_sweep_figure(state);
  write_figures_and_throughput(state);
  std::ofstream(dir / "report.md") << state.md.str();
  return state.md.str();
}

}  // namespace nanoservo::sim
