#pragma once
// What a run leaves behind: metrics.json, trace.csv, the figures, and a readable summary.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "run.hpp"
#include "scenario.hpp"

namespace nanoservo::sim {

// Target verdicts for one result (empty when the scenario sets none for its mode).
struct TargetCheck {
  std::string index;  // "e_m", "L2[e]", "sat[u]_m", "diverges"
  double measured = 0.0;
  double target = 0.0;
  bool met = false;
};
std::vector<TargetCheck> check_targets(const Scenario& scenario, const RunResult& result);

nlohmann::json metrics_json(const Scenario& scenario, const RunResult& result);
// Columns t [s]; r, y (true position), y_measured (encoder), e = r - y, e_controller (the
// controller's r - y_lin), y_d, y_lin [um]; u_lin, u_d, u (including the injected
// interference), u_m, u_tilde, drive (amplifier input after the DAC's saturation), hysteresis
// (Bouc-Wen h), interference (the d the firmware added ahead of its saturation) [V].
void write_trace_csv(const RunResult& result, const std::filesystem::path& file);
// Where control.png's zoom-in looks (needs the trace): the window's extreme of u on the side
// where it comes closest to its bound or passes it furthest, the upper bound under saturation
// (Table II) and the lower one where only the reference minimum clips (Table I at 5 Hz).
struct SaturationZoom {
  bool at_lower = false;  // sigma1 and the minimum of u, else sigma2 and the peak
  double bound_v = 0.0;
  double t_s = 0.0;  // the first window sample of that extreme
  double u_v = 0.0;
};
SaturationZoom saturation_zoom(const RunResult& result);
// Figures in the style of the paper's: reference and output with the error, the control signal
// against the saturation bounds with a zoom-in. Returns the file names written.
std::vector<std::string> write_plots(const Scenario& scenario, const RunResult& result,
                                     const std::filesystem::path& dir, const std::string& prefix);
// A tracking index in nm as the summary and report.md print it: 0.1 nm steps from 1 nm up,
// three decimals below, where Fig. 12's ideal-sensor runs sit (their L2[e] of 0.021 nm printed
// as "0.0 nm", which reads as no error at all).
std::string nanometres(double nm);
// The summary printed to stdout.
std::string summary_text(const Scenario& scenario, const RunResult& result);

}  // namespace nanoservo::sim
