#pragma once
// report.md's "Fig. 17: saturation-depth sweep" (the scenario's target: without antiwindup the loop
// must diverge or oscillate without bound, as in Fig. 17; tools/design/README.md, "Acceptance
// bounds").
// table2-saturation runs again with σ2 over a grid around the scenario's 6.75 V, each antiwindup
// mode in f32 and Q31 with the scenario's controller, and `none` f32 once more with the
// supervisor's encoder-jump and travel limits out of reach and the run going on past |e| > 20 µm.
// The section shows, from those runs, how deep the saturation must be before each mode fails, and
// whether what stops `none` there is an unbounded oscillation or the supervisor stopping a bounded
// windup orbit (sim/README.md, "Fig. 17").
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "controller_source.hpp"
#include "nanoservo/supervisor/supervisor.hpp"
#include "report.hpp"
#include "run.hpp"
#include "scenario.hpp"

namespace nanoservo::sim::report {

// One run of the sweep, as the section judges it.
struct DepthPoint {
  double sigma2_v = 0.0;
  double e_m_nm = 0.0;
  bool bounded = true;
  bool supervisor_fault = false;  // the supervisor latched a fault
  std::string reason;             // why the run is not bounded; empty if it is
};

struct DepthSeries {
  std::string aw;
  std::string numeric;
  // The supervisor's jump and travel limits out of reach (widened_supervisor) and the run going
  // on past |e| > 20 µm: "bounded" then means the stage stays inside [−10, 110] µm and the
  // error envelope does not grow over the window (envelope_growth_nm), whatever its size.
  bool widened = false;
  std::vector<DepthPoint> points;  // σ2 ascending: the deepest saturation first
};

// Where a series stops being bounded, scanning from the shallowest σ2 down. Indices into the
// points, −1 for none.
struct DepthBracket {
  int deepest_bounded = -1;  // end of the unbroken bounded chain from the shallowest point
  int first_failed = -1;     // the next deeper point (it fails), −1 if the chain reaches the end
  int bounded_deeper = 0;    // bounded points deeper than first_failed (a ragged onset)
};
[[nodiscard]] DepthBracket depth_bracket(const std::vector<DepthPoint>& points);

// σ2 from 6.45 to 6.85 V in 0.01 V steps, with `scenario_sigma2_v` in it exactly.
[[nodiscard]] std::vector<double> depth_grid(double scenario_sigma2_v);

// The firmware's supervisor defaults with the encoder-jump and travel limits out of reach.
[[nodiscard]] supervisor::SupervisorConfig widened_supervisor();

// Growth of the error envelope over the window [t0, t0 + tf]: max |e| over its second half
// minus max |e| over its first half, nm. 0 for a trace that does not cover both halves.
[[nodiscard]] double envelope_growth_nm(const std::vector<TraceRow>& trace, double t0_s,
                                        double tf_s);
// An orbit grows when its envelope grows by more than both of these. The envelope is a maximum
// over noisy samples: in 0.5 s bins of 5 s runs (`none`, f32, widened) it wanders by up to 0.5 %
// at 6.79 V (913-921 nm) and 4 % at 6.80 V (387-401 nm), by 15-26 nm at every depth measured
// (6.48, 6.60, 6.78-6.80 V), without a trend.
inline constexpr double kOrbitGrowthTolerance = 0.01;  // of the window's e_m
inline constexpr double kOrbitGrowthNoiseNm = 50.0;

// The verdict on one run of a series.
[[nodiscard]] DepthPoint judge_depth_run(double sigma2_v, const RunResult& result, bool widened);

// Each run as it finishes: its scenario, request and result (without its trace).
using DepthRunObserver =
    std::function<void(const Scenario&, const RunRequest&, const RunResult&, const DepthPoint&)>;

// One line of the sweep: `base` (table2-saturation) with σ2 set to each grid value.
[[nodiscard]] DepthSeries run_depth_series(const Scenario& base, const ControllerSet& controller,
                                           const std::string& aw, const std::string& numeric,
                                           bool widened, const std::vector<double>& grid,
                                           const DepthRunObserver& observer = {});

struct DepthSweep {
  std::string controller;
  double scenario_sigma2_v = 0.0;
  // What every run of the sweep shares with the scenario (the section states it from these).
  std::string stage_preset;
  bool interference = false;
  double duration_s = 0.0;
  double t0_s = 0.0;
  double tf_s = 0.0;
  // The largest command of the scenario's run without saturation (σ2 at the DAC's top, robust,
  // f32): what the 100 µm crest needs.
  double crest_demand_v = 0.0;
  std::vector<double> grid;
  std::vector<DepthSeries> series;  // none, wp, robust × f32, q31; then `none` f32 widened
};

// The runs of the section: 7 × the grid, plus the crest-demand run.
[[nodiscard]] DepthSweep run_depth_sweep(const DepthRunObserver& observer = {});

// The section's text (heading, what ran, the brackets, the conclusion at the scenario's σ2).
[[nodiscard]] std::string depth_sweep_markdown(const DepthSweep& sweep, const std::string& figure,
                                               const std::string& table);

// Runs the sweep, writes each run's metrics.json under dir/depth-sweep/, the table
// depth-sweep/sweep.csv and (with plots) depth-sweep.png; returns the section.
[[nodiscard]] std::string depth_sweep_section(const std::filesystem::path& dir,
                                              const AllOptions& options);

}  // namespace nanoservo::sim::report
