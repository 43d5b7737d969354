#include "report.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "nanoservo/plot/plot.hpp"
#include "nanoservo/sim/loop_width.hpp"
#include "nanoservo/sim/stage_physics.hpp"
#include "outputs.hpp"
#include "report_depth_sweep.hpp"
#include "report_format_rule.hpp"
#include "report_loop_shape.hpp"
#include "report_runs.hpp"
#include "report_sweeps.hpp"
#include "run.hpp"
#include "scenario.hpp"

namespace nanoservo::sim {
namespace {

using report::cell;
using report::Entry;
using report::fixed;
using report::Key;

std::string verdicts(const std::map<Key, Entry>& runs, const Key& key) {
  const auto it = runs.find(key);
  if (it == runs.end() || it->second.checks.empty()) return "";
  std::string out;
  for (const TargetCheck& c : it->second.checks) {
    out += (out.empty() ? "" : ", ") + c.index + (c.met ? " met" : " **missed**");
  }
  return out;
}

// A run that counts as diverged because the supervisor stopped it is a protective stop, not
// the unbounded oscillation of Fig. 17: the sentence names the fault so the verdict is not read
// as one.
std::string fault_sentence(const std::map<Key, Entry>& runs, const Key& key) {
  const auto it = runs.find(key);
  if (it == runs.end() || it->second.result.metrics.fault.empty()) return "";
  return " The " + key.numeric + " run without antiwindup counts as diverged because the " +
         "supervisor latched \"" + it->second.result.metrics.fault +
         "\" and ramped the DAC to safe (|e| then exceeds 20 µm): a protective stop on the " +
         "windup, not an unbounded oscillation (sim/README.md, Fig. 17).";
}

// Whether the paper's ordering robust < W-P < adaptive IM (Table II) reproduces, from the runs.
std::string ordering_paragraph(const std::map<Key, Entry>& runs, const std::string& scenario) {
  std::string out =
      "**Ordering (Table II: robust < W-P < adaptive IM).** The adaptive internal model [20] is "
      "not implemented in nanoservo, so only robust against W-P can be compared; the third "
      "place of the ordering is not checked.";
  for (const std::string stage : {"paper", "stress"}) {
    for (const std::string numeric : {"f32", "q31"}) {
      const auto r = runs.find({scenario, "nominal", "robust", numeric, stage});
      const auto w = runs.find({scenario, "nominal", "wp", numeric, stage});
      if (r == runs.end() || w == runs.end()) continue;
      const Metrics& a = r->second.result.metrics;
      const Metrics& b = w->second.result.metrics;
      out += " " + stage + " stage, " + numeric + ": ";
      if (a.diverged || b.diverged || !a.fault.empty() || !b.fault.empty()) {
        out += "a run failed (see the table).";
        continue;
      }
      auto compare = [](const std::string& name, double robust, double wp, int digits,
                        const std::string& unit) {
        return name + " " + fixed(robust, digits) + (robust < wp ? " < " : " ≥ ") +
               fixed(wp, digits) + unit;
      };
      out += compare("e_m", a.e_m_nm, b.e_m_nm, 1, " nm") + ", " +
             compare("L2", a.l2_nm, b.l2_nm, 1, " nm") + ", " +
             compare("sat[u]_m", a.sat_u_m_v, b.sat_u_m_v, 4, " V") + ";";
    }
  }
  out +=
      " Why the two stay close: both compensators use the nominal stage model, and then W-P "
      "with M = I and robust AW differ only through θ̃1 (29), which acts where the plant "
      "differs from the model (tools/design/README.md, \"Antiwindup\"). In Table II that "
      "difference is the Bouc-Wen "
      "hysteresis alone; the parameter and load sweeps below widen it.";
  return out;
}

// "31 / 0, 4.9 mV": window samples with u below sigma1 / above sigma2, and sat[u]_m.
std::string clipping_cell(const std::map<Key, Entry>& runs, const Key& key) {
  const Metrics* m = report::find_metrics(runs, key);
  if (m == nullptr) return "–";
  return std::to_string(m->clipped_low_samples) + " / " + std::to_string(m->clipped_high_samples) +
         ", " + fixed(m->sat_u_m_v * 1e3, 1) + " mV";
}

// Table I is the paper's tracking "without saturation": say, from the runs, where u clipped
// anyway (which run, how many window samples, at which bound, and r at its e_m sample).
std::string table1_clipping_sentence(const std::map<Key, Entry>& runs,
                                     const std::vector<std::string>& scenarios) {
  std::vector<std::string> clipped;
  bool clipped_low = false;  // what sim/README.md explains
  for (const std::string& name : scenarios) {
    for (const std::string stage : {"paper", "stress"}) {
      for (const std::string numeric : {"f32", "q31"}) {
        const auto it = runs.find({name, "nominal", "robust", numeric, stage});
        if (it == runs.end()) continue;
        const Metrics& m = it->second.result.metrics;
        const StageInfo& st = it->second.result.stage;
        if (m.clipped_low_samples + m.clipped_high_samples == 0) continue;
        std::string bounds;
        if (m.clipped_low_samples > 0) {
          clipped_low = true;
          bounds =
              std::to_string(m.clipped_low_samples) + " below σ1 = " + fixed(st.sigma1_v, 2) + " V";
        }
        if (m.clipped_high_samples > 0) {
          bounds += (bounds.empty() ? "" : " and ") + std::to_string(m.clipped_high_samples) +
                    " above σ2 = " + fixed(st.sigma2_v, 2) + " V";
        }
        clipped.push_back(name + " " + numeric + " (" + stage + " stage): " + bounds + " of " +
                          std::to_string(m.window_samples) + " window samples, sat[u]_m " +
                          fixed(m.sat_u_m_v * 1e3, 1) + " mV, its e_m at r = " +
                          fixed(m.e_m_r_um, 3) + " µm (t = " + fixed(m.e_m_t_s, 5) + " s)");
      }
    }
  }
  if (clipped.empty()) return "";
  std::string out =
      "\nThe table is the paper's tracking without saturation, but u left [σ1, σ2] in " +
      std::to_string(clipped.size()) + " of its runs: ";
  for (std::size_t i = 0; i < clipped.size(); ++i) out += (i ? "; " : "") + clipped[i];
  out += ".";
  if (clipped_low) {
    out +=
        " Why the encoder's noise clips the command at the reference minimum, and what it does to "
        "e_m: sim/README.md, \"Fig. 12: an ideal sensor; the 1.2 nm encoder clips the 5 Hz "
        "command at σ1\" and \"table1-5hz: Q31 e_m against f32\".";
  }
  out += "\n";
  return out;
}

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

}  // namespace

std::string run_all(const std::filesystem::path& dir, const AllOptions& options) {
  struct Job {
    Scenario scenario;
    CaseSpec spec;
    RunRequest request;
    bool loop_shape_comparison = false;  // report_loop_shape.hpp
  };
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

  // The paper-loop-shape comparison, when its generated controller is in this build.
  bool have_paper_loop_shape = true;
  try {
    (void)builtin_controller(report::kPaperLoopShapeController);
  } catch (const ScenarioError&) {
    have_paper_loop_shape = false;
  }
  if (have_paper_loop_shape) {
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

  std::map<std::string, ControllerSet> cache;
  std::map<Key, Entry> runs;
  nlohmann::json all = nlohmann::json::array();
  double simulated = 0.0, wall = 0.0;
  // The throughput bound is for trace writing off.
  double untraced_samples = 0.0, untraced_wall = 0.0;
  std::size_t done = 0;
  for (const Job& job : jobs) {
    const ControllerSet controllers =
        controller_for(job.scenario, options, cache, job.loop_shape_comparison);
    RunResult result = run_case(job.scenario, job.spec, job.request, controllers);
    simulated += result.metrics.simulated_s;
    wall += result.metrics.wall_s;
    if (!job.request.keep_trace) {
      untraced_samples += static_cast<double>(result.metrics.samples);
      untraced_wall += result.metrics.wall_s;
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
    all.push_back(metrics);
    result.trace.clear();
    result.trace.shrink_to_fit();
    entry.checks = check_targets(job.scenario, result);
    ++done;
    if (options.progress) {
      const Metrics& m = result.metrics;
      options.progress("[" + std::to_string(done) + "/" + std::to_string(jobs.size()) + "] " + sub +
                       ": " +
                       (m.diverged ? std::string("diverged")
                                   : "e_m " + fixed(m.e_m_nm, 1) + " nm, L2 " + fixed(m.l2_nm, 1) +
                                         " nm, sat " + fixed(m.sat_u_m_v, 3) + " V"));
    }
    entry.result = std::move(result);
    runs[{job.scenario.name, job.spec.label, job.request.aw, job.request.numeric,
          entry.result.stage.preset}] = std::move(entry);
  }
  std::ofstream(dir / "all.json") << all.dump(2) << "\n";

  std::ostringstream md;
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

  md << "## Stage model\n\n";
  const StagePhysics& p = kIdentifiedPhysics;
  md << "G(s) = b0/(s³ + a2 s² + a1 s + a0), identified a2 = 5810, a1 = 1.09e7, a0 = 3.52e10, "
        "b0 = 5.13e5, split physically (sim/include/nanoservo/sim/stage_physics.hpp): electrical "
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

  md << "## Fig. 12: simulation without saturation (hysteresis off)\n\n"
     << "| scenario | paper | f32 e_m | q31 e_m | f32 L2 | q31 L2 | target | stress f32 e_m | "
        "stress q31 e_m | stress f32 L2 | stress q31 L2 "
        "|\n|---|---|---|---|---|---|---|---|---|---|"
        "---|\n";
  for (const std::string name : {"fig12-50hz", "fig12-5hz"}) {
    const Key f{name, "nominal", "robust", "f32", "linear"};
    const Key q{name, "nominal", "robust", "q31", "linear"};
    const Key sf{name, "nominal", "robust", "f32", "stress"};
    const Key sq{name, "nominal", "robust", "q31", "stress"};
    md << "| " << name << " | " << (name == std::string("fig12-50hz") ? "< 57 nm" : "< 30 nm")
       << " | " << cell(runs, f, "e_m") << " | " << cell(runs, q, "e_m") << " | "
       << cell(runs, f, "l2") << " | " << cell(runs, q, "l2")
       << " | e_m ≤ 5 nm: " << verdicts(runs, f) << " / " << verdicts(runs, q) << " | "
       << cell(runs, sf, "e_m") << " | " << cell(runs, sq, "e_m") << " | " << cell(runs, sf, "l2")
       << " | " << cell(runs, sq, "l2") << " |\n";
  }
  md << "\nThe stress columns run the same scenario with the stress stage's 12 % Bouc-Wen "
        "hysteresis (the paper's simulation used the linear model): the targets apply to the "
        "linear stage only.\n";

  md << "\n## Table I: tracking without saturation (robust AW)\n\n"
     << "| f | paper e_m | paper L2[e] | sim f32 e_m | sim f32 L2 | sim q31 e_m | sim q31 L2 | "
        "stress f32 e_m | stress f32 L2 | stress q31 e_m | stress q31 L2 | targets (paper stage) "
        "| f32 clipped σ1 / σ2, sat[u]_m | q31 clipped σ1 / σ2, sat[u]_m | stress f32 clipped "
        "σ1 / σ2, sat[u]_m | stress q31 clipped σ1 / σ2, sat[u]_m |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  const std::pair<std::string, std::string> table1[] = {{"table1-50hz", "231.8 nm | 141.1 nm"},
                                                        {"table1-5hz", "163.9 nm | 82.4 nm"}};
  for (const auto& [name, paper] : table1) {
    const Key f{name, "nominal", "robust", "f32", "paper"};
    const Key q{name, "nominal", "robust", "q31", "paper"};
    const Key sf{name, "nominal", "robust", "f32", "stress"};
    const Key sq{name, "nominal", "robust", "q31", "stress"};
    md << "| " << (name == "table1-50hz" ? "50 Hz" : "5 Hz") << " | " << paper << " | "
       << cell(runs, f, "e_m") << " | " << cell(runs, f, "l2") << " | " << cell(runs, q, "e_m")
       << " | " << cell(runs, q, "l2") << " | " << cell(runs, sf, "e_m") << " | "
       << cell(runs, sf, "l2") << " | " << cell(runs, sq, "e_m") << " | " << cell(runs, sq, "l2")
       << " | " << verdicts(runs, f) << " / " << verdicts(runs, q) << " | "
       << clipping_cell(runs, f) << " | " << clipping_cell(runs, q) << " | "
       << clipping_cell(runs, sf) << " | " << clipping_cell(runs, sq) << " |\n";
  }
  md << "\nThe clipped columns count the window samples with u below σ1 and above σ2.\n"
     << table1_clipping_sentence(runs, {"table1-50hz", "table1-5hz"});
  md << "\nThe paper's adaptive internal model [20] (660.6 / 447.3 nm at 50 Hz, 211.9 / 140.8 nm "
        "at "
        "5 Hz) is not implemented here. Other modes on the paper stage (the antiwindup path acts "
        "only on the clipped samples):\n\n| scenario | aw | f32 e_m | f32 L2 | q31 e_m | q31 L2 "
        "| f32 clipped σ1 / σ2, sat[u]_m | q31 clipped σ1 / σ2, sat[u]_m "
        "|\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& [name, paper] : table1) {
    for (const std::string aw : {"wp", "none"}) {
      const Key f{name, "nominal", aw, "f32", "paper"};
      const Key q{name, "nominal", aw, "q31", "paper"};
      md << "| " << name << " | " << aw << " | " << cell(runs, f, "e_m") << " | "
         << cell(runs, f, "l2") << " | " << cell(runs, q, "e_m") << " | " << cell(runs, q, "l2")
         << " | " << clipping_cell(runs, f) << " | " << clipping_cell(runs, q) << " |\n";
    }
  }

  md << "\n## Table II: tracking with input saturation (σ2 = 6.75 V)\n\n"
     << "| index | paper robust | paper W-P [16] | paper adaptive [20] | sim robust f32 | sim "
        "robust q31 | "
        "sim W-P f32 | sim W-P q31 | sim none f32 | sim none q31 "
        "|\n|---|---|---|---|---|---|---|---|---|---|\n";
  const std::string t2 = "table2-saturation";
  // index, the paper's row, the row's name
  const std::tuple<std::string, std::string, std::string> rows[] = {
      {"e_m", "e_m | 1.12 µm | 1.46 µm | 3.17 µm", "e_m"},
      {"l2", "L2[e] | 235.1 nm | 303.6 nm | 650.4 nm", "L2[e]"},
      {"sat", "sat[u]_m | 0.07 V | 0.39 V | 0.75 V", "sat[u]_m"}};
  for (const auto& [index, paper, name] : rows) {
    (void)name;
    md << "| " << paper;
    for (const std::string aw : {"robust", "wp", "none"}) {
      for (const std::string numeric : {"f32", "q31"}) {
        md << " | " << cell(runs, {t2, "nominal", aw, numeric, "paper"}, index);
      }
    }
    md << " |\n";
  }
  md << "\nTargets (robust): " << verdicts(runs, {t2, "nominal", "robust", "f32", "paper"})
     << " (f32); " << verdicts(runs, {t2, "nominal", "robust", "q31", "paper"})
     << " (q31). Without antiwindup: " << verdicts(runs, {t2, "nominal", "none", "f32", "paper"})
     << " (f32), " << verdicts(runs, {t2, "nominal", "none", "q31", "paper"}) << " (q31)."
     << fault_sentence(runs, {t2, "nominal", "none", "f32", "paper"})
     << fault_sentence(runs, {t2, "nominal", "none", "q31", "paper"}) << "\n\n"
     << "Stress stage (12 % hysteresis):\n\n| index | robust f32 | robust q31 | W-P f32 | W-P q31 "
        "| none f32 | none q31 |\n|---|---|---|---|---|---|---|\n";
  for (const auto& [index, paper, name] : rows) {
    (void)paper;
    md << "| " << name;  // the stress table printed the lookup keys "l2" and "sat"
    for (const std::string aw : {"robust", "wp", "none"}) {
      for (const std::string numeric : {"f32", "q31"}) {
        md << " | " << cell(runs, {t2, "nominal", aw, numeric, "stress"}, index);
      }
    }
    md << " |\n";
  }

  md << "\n" << ordering_paragraph(runs, t2) << "\n";
  if (have_paper_loop_shape) {
    md << report::paper_loop_shape_markdown(
        runs, options.controller_dir ? options.controller_dir->string() + "/controller.bin"
                                     : "generated " + load_scenario(t2).controller);
  }
  md << report::depth_sweep_section(dir, options);
  md << report::format_rule_markdown(runs);

  // Figs. 14 and 19 with the paper-weight design and with the robust design, each with the
  // linear certificate of its controller, then the conclusion on the paper's claim.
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

  // The load sweep as a figure.
  {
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
    if (!em.series.empty() && options.plots) {
      page.panels = {em, sat};
      plot::write_png(page, dir / "fig19-load-sweep.png");
      md << "\n![load sweep](fig19-load-sweep.png)\n";
    }
  }

  md << "\n## Figures\n\n";
  for (const auto& [key, entry] : runs) {
    for (const std::string& f : entry.figures) md << "- [" << f << "](" << f << ")\n";
  }
  md << "\n## Throughput\n\n"
     << jobs.size() << " runs, " << fixed(simulated, 1) << " s simulated in " << fixed(wall, 2)
     << " s of loop time (" << fixed(simulated / wall, 0)
     << "x real time, including trace recording where figures were drawn).\n";
  if (untraced_samples > 0.0) {
    md << "The runs without a trace (" << fixed(untraced_samples, 0)
       << " samples): " << fixed(untraced_wall * 1e9 / untraced_samples, 1)
       << " ns per simulated sample of wall time, loop bookkeeping and metrics included "
          "(bound ≤ 100 ns, tools/design/README.md, \"Acceptance bounds\"; Google Benchmark "
          "figures: tools/bench/sim).\n";
  }
  std::ofstream(dir / "report.md") << md.str();
  return md.str();
}

}  // namespace nanoservo::sim
