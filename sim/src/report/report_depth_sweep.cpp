#include "report_depth_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "nanoservo/plot/plot.hpp"
#include "outputs.hpp"
#include "report_runs.hpp"
#include "report_sweeps.hpp"

namespace nanoservo::sim::report {
namespace {

const std::string kScenario = "table2-saturation";
// σ2 = 6.45 V: deep enough that `none` with the supervisor's limits widened fails too (it
// leaves the position range below 6.48 V on the (31) stage, sim/README.md "Fig. 17").
constexpr int kGridFirstCentivolt = 645;
constexpr int kGridLastCentivolt = 685;  // 6.85 V, above the crest demand (~6.83 V)
// The divergence limit (run.cpp: |e| > 20 µm after t0; tools/design/README.md, "Acceptance
// bounds").
constexpr double kDivergenceLimitNm = 20000.0;

std::string volts(double v) {
  return fixed(v, 2) + " V";
}

// "2", "0.5": a time as the scenario file gives it.
std::string seconds(double s) {
  std::ostringstream out;
  out << s;
  return out.str();
}

std::string micrometres(double nm) {
  return fixed(nm * 1e-3, 2) + " µm";
}

std::string series_name(const DepthSeries& s) {
  return s.aw + " " + s.numeric + (s.widened ? ", supervisor limits widened" : "");
}

// The run folder below depth-sweep/, in the report's naming (aw-numeric-stage).
std::string run_folder(const Scenario& s, const RunRequest& r, const RunResult& result) {
  return "depth-sweep/sigma2-" + fixed(s.actuator.sigma2_v, 2) + "/" + r.aw + "-" + r.numeric +
         "-" + result.stage.preset + (r.supervisor ? "-widened" : "");
}

const DepthSeries* find_series(const DepthSweep& sweep, const std::string& aw,
                               const std::string& numeric, bool widened) {
  for (const DepthSeries& s : sweep.series) {
    if (s.aw == aw && s.numeric == numeric && s.widened == widened) return &s;
  }
  return nullptr;
}

const DepthPoint* point_at(const DepthSeries& s, double sigma2_v) {
  for (const DepthPoint& p : s.points) {
    if (std::abs(p.sigma2_v - sigma2_v) < 1e-9) return &p;
  }
  return nullptr;
}

// The deepest σ2 of the unbroken chain from the shallowest point whose e_m stays within the
// divergence limit (for the widened series, whose bounded orbits may exceed it), or −1.
int deepest_within_limit(const DepthSeries& s) {
  int deepest = -1;
  for (int i = static_cast<int>(s.points.size()) - 1; i >= 0; --i) {
    const DepthPoint& p = s.points[static_cast<std::size_t>(i)];
    if (!p.bounded || p.e_m_nm > kDivergenceLimitNm) break;
    deepest = i;
  }
  return deepest;
}

std::string bracket_row(const DepthSeries& s) {
  const DepthBracket b = depth_bracket(s.points);
  const auto at = [&](int i) -> const DepthPoint& { return s.points[static_cast<std::size_t>(i)]; };
  std::string row = "| " + series_name(s) + " | ";
  row += b.deepest_bounded < 0 ? std::string("none of the grid")
                               : volts(at(b.deepest_bounded).sigma2_v) + " (e_m " +
                                     micrometres(at(b.deepest_bounded).e_m_nm) + ")";
  if (b.deepest_bounded == 0) row += ", the grid's deepest point";
  row += " | ";
  row += b.first_failed < 0 ? std::string("–") : volts(at(b.first_failed).sigma2_v);
  row += " | ";
  row += b.first_failed < 0 ? std::string("–") : at(b.first_failed).reason;
  row += " | " + std::to_string(b.bounded_deeper) + " |\n";
  return row;
}

// What the runs say about Fig. 17 at the scenario's σ2.
std::string conclusion(const DepthSweep& sweep) {
  const DepthSeries* none = find_series(sweep, "none", "f32", false);
  const DepthSeries* widened = find_series(sweep, "none", "f32", true);
  if (none == nullptr || widened == nullptr) return "";
  const DepthPoint* here = point_at(*none, sweep.scenario_sigma2_v);
  if (here == nullptr) return "";
  std::ostringstream md;
  md << "**Fig. 17 at the scenario's σ2 = " << volts(sweep.scenario_sigma2_v) << ".** ";
  if (!here->bounded) {
    md << "Without antiwindup the f32 loop fails there (" << here->reason
       << "): Fig. 17 reproduces at the scenario's depth.\n";
    return md.str();
  }
  const DepthBracket plain = depth_bracket(none->points);
  const DepthBracket wide = depth_bracket(widened->points);
  md << "Fig. 17 does not reproduce there: without antiwindup the f32 loop holds a bounded orbit "
        "(e_m "
     << micrometres(here->e_m_nm) << ")";
  if (plain.first_failed >= 0) {
    const DepthPoint& onset = none->points[static_cast<std::size_t>(plain.first_failed)];
    md << ", and fails only " << fixed(sweep.scenario_sigma2_v - onset.sigma2_v, 2)
       << " V deeper, at " << volts(onset.sigma2_v) << " ("
       << fixed(100.0 * (1.0 - onset.sigma2_v / sweep.crest_demand_v), 1)
       << " % below the crest demand, against "
       << fixed(100.0 * (1.0 - sweep.scenario_sigma2_v / sweep.crest_demand_v), 1)
       << " % for the scenario)";
    if (onset.supervisor_fault) md << ", where the supervisor stops it";
    // The widened loop's bounded chain reaches deeper than the shipped one's: between the two
    // onsets the shipped supervisor stops an orbit that would have stayed bounded.
    if (wide.deepest_bounded >= 0 && wide.deepest_bounded <= plain.first_failed) {
      const DepthPoint& deepest = widened->points[static_cast<std::size_t>(wide.deepest_bounded)];
      md << ". With the supervisor's limits widened the same loop keeps a bounded orbit down to "
         << volts(deepest.sigma2_v) << " (e_m " << micrometres(deepest.e_m_nm) << ")";
      if (wide.first_failed < 0) {
        md << ", the grid's end";
      } else {
        const DepthPoint& end = widened->points[static_cast<std::size_t>(wide.first_failed)];
        md << " and fails only at " << volts(end.sigma2_v) << " (" << end.reason << ")";
      }
      md << ". So from " << volts(onset.sigma2_v) << " down to " << volts(deepest.sigma2_v)
         << " what the report counts as divergence is "
         << (onset.supervisor_fault ? "the supervisor stopping " : "") << "a windup orbit that ";
      const int within = deepest_within_limit(*widened);
      if (within >= 0 && within <= plain.first_failed && within > wide.deepest_bounded) {
        md << "stays within the 20 µm limit down to "
           << volts(widened->points[static_cast<std::size_t>(within)].sigma2_v)
           << " and is larger but does not grow below";
      } else {
        md << "does not grow";
      }
      md << ", not the unbounded oscillation of Fig. 17";
    }
  } else {
    md << " over the whole grid";
  }
  md << ".\n";
  return md.str();
}

plot::Figure depth_figure(const std::string& title, const DepthSweep& sweep) {
  plot::Figure f;
  f.title = title;
  f.x.label = "σ2 (V)";
  f.y.label = "e_m (nm)";
  f.y.log_scale = true;
  f.legend_position = "top right";
  f.y.min = 1e2;  // below every e_m of the sweep (the unsaturated runs: ~290 nm)
  f.y.max = 1e6;  // room for the legend above the failed runs
  f.reference_lines = {
      {plot::ReferenceLine::Orientation::kHorizontal, kDivergenceLimitNm, "red"},
      {plot::ReferenceLine::Orientation::kVertical, sweep.scenario_sigma2_v, "gray40"},
      {plot::ReferenceLine::Orientation::kVertical, sweep.crest_demand_v, "dark-orange"}};
  return f;
}

// The series as a line through its bounded runs (gaps where it fails) and its failed runs as
// markers on the divergence limit: what a failed run reaches after it stopped (or nothing, when
// it stopped before t0) is no orbit size. A triangle where the supervisor latched a fault, a
// cross otherwise; f32 filled / upright, Q31 open / turned.
void add_series(plot::Figure& f, const DepthSeries& s, const std::string& color,
                double line_width = 1.5) {
  const bool f32 = s.numeric == "f32";
  std::vector<double> x, y, fault_x, diverged_x;
  for (const DepthPoint& p : s.points) {
    x.push_back(p.sigma2_v);
    y.push_back(p.bounded ? p.e_m_nm : std::numeric_limits<double>::quiet_NaN());
    if (!p.bounded) (p.supervisor_fault ? fault_x : diverged_x).push_back(p.sigma2_v);
  }
  plot::Series line = plot::series(series_name(s), x, y, plot::Style::kLinesPoints, color);
  line.point_type = f32 ? 7 : 6;  // filled / open circle
  line.line_width = line_width;
  f.series.push_back(line);
  const auto markers = [&](const std::vector<double>& at, const std::string& what, int type) {
    if (at.empty()) return;
    plot::Series m = plot::series(series_name(s) + ": " + what, at,
                                  std::vector<double>(at.size(), kDivergenceLimitNm),
                                  plot::Style::kPoints, color);
    m.point_type = type;
    m.line_width = 2.0;
    f.series.push_back(m);
  };
  markers(fault_x, "supervisor fault", f32 ? 9 : 10);  // triangle up filled / down open
  markers(diverged_x, s.widened ? "unbounded" : "diverged", f32 ? 2 : 1);  // cross / plus
}

std::string mode_color(const std::string& aw) {
  if (aw == "none") return "#d62728";
  if (aw == "wp") return "#2ca02c";
  return "#1f77b4";
}

void write_depth_figure(const DepthSweep& sweep, const std::filesystem::path& png) {
  plot::Figure modes = depth_figure(kScenario + ": e_m against σ2, " + seconds(sweep.duration_s) +
                                        " s runs (red: 20 µm limit; gray: scenario σ2; orange: "
                                        "crest demand)",
                                    sweep);
  plot::Figure widened = depth_figure(
      "none f32 with the supervisor's jump/travel limits widened, beside the shipped supervisor",
      sweep);
  for (const DepthSeries& s : sweep.series) {
    if (s.widened) continue;
    add_series(modes, s, mode_color(s.aw));
    // Broad under the widened line, which follows it exactly where nothing trips.
    if (s.aw == "none" && s.numeric == "f32") add_series(widened, s, mode_color(s.aw), 4.0);
  }
  for (const DepthSeries& s : sweep.series) {
    if (s.widened) add_series(widened, s, "#9467bd");
  }
  plot::Page page;
  page.width_px = 1300;
  page.height_px = 950;
  page.panels = {modes, widened};
  plot::write_png(page, png);
}

void write_depth_table(const DepthSweep& sweep, const std::filesystem::path& csv) {
  std::ofstream out(csv);
  out << "sigma2_v,aw,numeric,supervisor,e_m_nm,bounded,supervisor_fault,reason\n";
  for (const DepthSeries& s : sweep.series) {
    for (const DepthPoint& p : s.points) {
      out << fixed(p.sigma2_v, 3) << "," << s.aw << "," << s.numeric << ","
          << (s.widened ? "widened" : "shipped") << "," << fixed(p.e_m_nm, 1) << ","
          << (p.bounded ? 1 : 0) << "," << (p.supervisor_fault ? 1 : 0) << ",\"" << p.reason
          << "\"\n";
    }
  }
}

}  // namespace

DepthBracket depth_bracket(const std::vector<DepthPoint>& points) {
  DepthBracket b;
  int i = static_cast<int>(points.size()) - 1;
  for (; i >= 0 && points[static_cast<std::size_t>(i)].bounded; --i) b.deepest_bounded = i;
  if (i < 0) return b;
  b.first_failed = i;
  for (--i; i >= 0; --i) b.bounded_deeper += points[static_cast<std::size_t>(i)].bounded ? 1 : 0;
  return b;
}

std::vector<double> depth_grid(double scenario_sigma2_v) {
  std::vector<double> grid;
  for (int cv = kGridFirstCentivolt; cv <= kGridLastCentivolt; ++cv) grid.push_back(cv / 100.0);
  if (std::none_of(grid.begin(), grid.end(), [&](double v) { return v == scenario_sigma2_v; })) {
    grid.push_back(scenario_sigma2_v);
    std::sort(grid.begin(), grid.end());
  }
  return grid;
}

supervisor::SupervisorConfig widened_supervisor() {
  supervisor::SupervisorConfig out;  // the firmware's defaults otherwise
  out.max_encoder_step_counts = std::numeric_limits<decltype(out.max_encoder_step_counts)>::max();
  out.travel_min_counts = std::numeric_limits<decltype(out.travel_min_counts)>::min() + 1;
  out.travel_max_counts = std::numeric_limits<decltype(out.travel_max_counts)>::max();
  return out;
}

double envelope_growth_nm(const std::vector<TraceRow>& trace, double t0_s, double tf_s) {
  const double middle = t0_s + 0.5 * tf_s;
  double first = 0.0, second = 0.0;
  bool reached_second = false;
  for (const TraceRow& row : trace) {
    if (row.t < t0_s || row.t > t0_s + tf_s) continue;
    double& half = row.t < middle ? first : second;
    half = std::max(half, std::abs(row.e));
    reached_second = reached_second || row.t >= middle;
  }
  return reached_second ? (second - first) * 1e3 : 0.0;
}

DepthPoint judge_depth_run(double sigma2_v, const RunResult& result, bool widened) {
  const Metrics& m = result.metrics;
  DepthPoint p;
  p.sigma2_v = sigma2_v;
  p.e_m_nm = m.e_m_nm;
  p.supervisor_fault = !m.fault.empty();
  // The non-finite state is found at the run's end and ends nothing: it is named on its own.
  const char* const kNonfinite = "non-finite controller state";
  if (!widened) {
    if (p.supervisor_fault) {
      p.reason = "supervisor: " + m.fault;
    } else if (m.diverged) {
      p.reason = m.divergence;
    } else if (m.nonfinite) {
      p.reason = kNonfinite;
    }
    p.bounded = p.reason.empty();
    return p;
  }
  // Widened: the run went on past |e| > 20 µm; only leaving the range ends it.
  const bool ended_early = m.simulated_s + 1e-6 < result.t0_s + result.tf_s;
  const double growth_nm = envelope_growth_nm(result.trace, result.t0_s, result.tf_s);
  if (p.supervisor_fault) {
    p.reason = "supervisor: " + m.fault;
  } else if (ended_early) {
    p.reason = m.divergence;
  } else if (m.nonfinite) {
    p.reason = kNonfinite;
  } else if (growth_nm > std::max(kOrbitGrowthTolerance * m.e_m_nm, kOrbitGrowthNoiseNm)) {
    p.reason = "envelope grows by " + fixed(growth_nm, 0) + " nm over the window";
  }
  p.bounded = p.reason.empty();
  return p;
}

DepthSeries run_depth_series(const Scenario& base, const ControllerSet& controller,
                             const std::string& aw, const std::string& numeric, bool widened,
                             const std::vector<double>& grid, const DepthRunObserver& observer) {
  DepthSeries series;
  series.aw = aw;
  series.numeric = numeric;
  series.widened = widened;
  for (const double sigma2 : grid) {
    Scenario s = base;
    s.actuator.sigma2_v = sigma2;
    RunRequest request;
    request.aw = aw;
    request.numeric = numeric;
    request.keep_trace = widened;  // the envelope's growth
    if (widened) {
      request.supervisor = widened_supervisor();
      request.stop_at_error_limit = false;
    }
    RunResult result = run_case(s, scenario_cases(s).front(), request, controller);
    const DepthPoint point = judge_depth_run(sigma2, result, widened);
    result.trace = {};  // judged: what the observer writes is the metrics
    if (observer) observer(s, request, result, point);
    series.points.push_back(point);
  }
  return series;
}

DepthSweep run_depth_sweep(const DepthRunObserver& observer) {
  const Scenario base = load_scenario(kScenario);
  const ControllerSet controller = builtin_controller(base.controller);
  DepthSweep sweep;
  sweep.controller = base.controller;
  sweep.scenario_sigma2_v = base.actuator.sigma2_v;
  sweep.stage_preset = base.stage.preset;
  sweep.interference = base.interference.enabled;
  sweep.duration_s = base.duration_s;
  sweep.t0_s = base.t0_s;
  sweep.tf_s = base.tf_s;
  sweep.grid = depth_grid(base.actuator.sigma2_v);
  {
    Scenario unsaturated = base;
    unsaturated.actuator.sigma2_v = ActuatorSpec{}.sigma2_v;  // 10 V, the DAC's top
    RunRequest request;
    request.keep_trace = false;
    sweep.crest_demand_v =
        run_case(unsaturated, scenario_cases(unsaturated).front(), request, controller)
            .metrics.u_max_v;
  }
  for (const std::string& aw : base.aw_modes) {
    for (const std::string numeric : {"f32", "q31"}) {
      sweep.series.push_back(
          run_depth_series(base, controller, aw, numeric, false, sweep.grid, observer));
    }
  }
  sweep.series.push_back(
      run_depth_series(base, controller, "none", "f32", true, sweep.grid, observer));
  return sweep;
}

std::string depth_sweep_markdown(const DepthSweep& sweep, const std::string& figure,
                                 const std::string& table) {
  const double deepest = sweep.grid.front();
  const double shallowest = sweep.grid.back();
  std::ostringstream md;
  md << "\n## Fig. 17: saturation-depth sweep\n\n"
     << kScenario << " with σ2 from " << volts(deepest) << " to " << volts(shallowest)
     << " in 0.01 V steps (" << sweep.grid.size()
     << " points, the scenario's σ2 = " << volts(sweep.scenario_sigma2_v)
     << " among them), every antiwindup mode in f32 and Q31, controller " << sweep.controller
     << " (generated), " << sweep.stage_preset << " stage, " << (sweep.interference ? "with" : "no")
     << " interference, " << seconds(sweep.duration_s) << " s runs with the window "
     << seconds(sweep.t0_s) << "–" << seconds(sweep.t0_s + sweep.tf_s)
     << " s. The crest demand, the largest command of the same run without saturation (σ2 at the "
        "DAC's top, robust, f32), is "
     << fixed(sweep.crest_demand_v, 3) << " V; the scenario's σ2 is "
     << fixed(100.0 * (1.0 - sweep.scenario_sigma2_v / sweep.crest_demand_v), 1)
     << " % below it. A run is *bounded* when it neither diverges (|e| > 20 µm after t0, or the "
        "position outside [−10, 110] µm) nor latches a supervisor fault nor ends with a non-finite "
        "controller state. The last line repeats "
        "`none` f32 with the supervisor's encoder-jump and travel limits out of reach and the "
        "run going on past |e| > 20 µm: there *bounded* means that the stage stays inside "
        "[−10, 110] µm and that the largest |e| over the window's second half exceeds the first "
        "half's by at most "
     << fixed(100.0 * kOrbitGrowthTolerance, 0) << " % of e_m or " << fixed(kOrbitGrowthNoiseNm, 0)
     << " nm (the envelope's noise), whatever the orbit's size. Each run's metrics.json is under "
        "depth-sweep/; all of them in ["
     << table << "](" << table << ").\n\n";
  if (!figure.empty()) {
    md << "![saturation-depth sweep](" << figure
       << ")\n\nLines join the bounded runs. A run that fails is a marker on the 20 µm limit "
          "line (a triangle where the supervisor latched a fault, else a cross), not at its e_m: "
          "after the supervisor's ramp to safe that is the distance to a resting stage, and a "
          "run that stops before t0 has none. Dotted lines: the 20 µm divergence limit, the "
          "scenario's σ2 and the crest demand.\n\n";
  }
  md << "| line | deepest bounded σ2, scanning down from " << volts(shallowest)
     << " | first failing σ2 | how it fails | bounded points deeper |\n|---|---|---|---|---|\n";
  for (const DepthSeries& s : sweep.series) md << bracket_row(s);
  if (const DepthSeries* widened = find_series(sweep, "none", "f32", true)) {
    const int within = deepest_within_limit(*widened);
    if (within >= 0) {
      md << "\nWith the supervisor's limits widened, `none` f32 stays within the 20 µm limit "
            "down to "
         << volts(widened->points[static_cast<std::size_t>(within)].sigma2_v)
         << "; deeper, its bounded orbit is larger than the limit and the runner's verdict is "
            "\"diverged\" although nothing grows.\n";
    }
  }
  md << "\n" << conclusion(sweep);
  return md.str();
}

std::string depth_sweep_section(const std::filesystem::path& dir, const AllOptions& options) {
  std::size_t done = 0;
  const Scenario base = load_scenario(kScenario);
  // Each mode in f32 and Q31, and `none` f32 widened (run_depth_sweep).
  const std::size_t total =
      (2 * base.aw_modes.size() + 1) * depth_grid(base.actuator.sigma2_v).size();
  const DepthRunObserver observer = [&](const Scenario& s, const RunRequest& r,
                                        const RunResult& result, const DepthPoint& p) {
    const std::string sub = run_folder(s, r, result);
    std::filesystem::create_directories(dir / sub);
    std::ofstream(dir / sub / "metrics.json") << metrics_json(s, result).dump(2) << "\n";
    ++done;
    if (options.progress) {
      options.progress("[depth " + std::to_string(done) + "/" + std::to_string(total) + "] " + sub +
                       ": e_m " + fixed(p.e_m_nm, 1) + " nm" +
                       (p.bounded ? "" : ", not bounded: " + p.reason));
    }
  };
  const DepthSweep sweep = run_depth_sweep(observer);
  const std::string table = "depth-sweep/sweep.csv";
  write_depth_table(sweep, dir / table);
  std::string figure;
  if (options.plots) {
    figure = "depth-sweep.png";
    write_depth_figure(sweep, dir / figure);
  }
  return depth_sweep_markdown(sweep, figure, table);
}

}  // namespace nanoservo::sim::report
