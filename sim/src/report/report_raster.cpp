#include "report_raster.hpp"

#include <sstream>

#include "scenario.hpp"

namespace nanoservo::sim::report {
namespace {

// The scan e_m as a share of the triangle's peak-to-peak range.
std::string share_of_range(const Metrics& m, const Scenario& s) {
  return fixed(100.0 * m.scan_e_m_nm * 1e-3 / (2.0 * s.reference.amplitude_um), 3) + " %";
}

std::string scan_cells(const RunTable& runs, const Key& key, const Scenario& s) {
  const Metrics* m = find_metrics(runs, key);
  if (m == nullptr) return "– | – | –";
  if (m->diverged) return "diverged | – | –";
  if (!m->fault.empty()) return "fault | – | –";
  return nanometres(m->scan_e_m_nm) + " | " + nanometres(m->scan_l2_nm) + " | " +
         share_of_range(*m, s);
}

}  // namespace

std::string raster_markdown(const RunTable& runs) {
  std::ostringstream md;
  md << "## Raster scans: triangle references\n\n"
        "The fast axis of a raster scan on the single-axis stage: a triangle over 80 µm peak to "
        "peak with rounded turn-arounds (each scenario's turnaround_fraction). Scan e_m and scan "
        "L2 are e_m and L2[e] over the central scan_fraction of each scan line, the part a "
        "microscope images (sim/README.md, \"Triangle and raster references\"); the window as "
        "for the other scenarios. raster-NNhz runs the single internal model at the scan "
        "frequency, raster-NNhz-harmonic the same loop with the internal model at f and its odd "
        "harmonics to 9f. Published repetitive control reaches about 2 % of the range at "
        "25 Hz.\n\n"
        "| scenario | controller | stage | f32 scan e_m | f32 scan L2 | f32 e_m / range | "
        "Q31 scan e_m | Q31 scan L2 | Q31 e_m / range | target |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& name : builtin_scenario_names()) {
    const Scenario s = load_scenario(name);
    if (s.reference.waveform != "triangle") continue;
    for (const std::string stage : {"paper", "stress"}) {
      const Key f32{name, "nominal", "robust", "f32", stage};
      const Key q31{name, "nominal", "robust", "q31", stage};
      if (find_metrics(runs, f32) == nullptr && find_metrics(runs, q31) == nullptr) continue;
      std::string target = "–";
      if (s.targets.scan_e_m_nm && stage == s.stage.preset) {
        const Metrics* a = find_metrics(runs, f32);
        const Metrics* b = find_metrics(runs, q31);
        const bool met = a != nullptr && b != nullptr && !a->diverged && !b->diverged &&
                         a->scan_e_m_nm <= *s.targets.scan_e_m_nm &&
                         b->scan_e_m_nm <= *s.targets.scan_e_m_nm;
        target =
            "scan e_m ≤ " + nanometres(*s.targets.scan_e_m_nm) + ": " + (met ? "met" : "MISSED");
      }
      md << "| " << name << " | " << s.controller << " | " << stage << " | "
         << scan_cells(runs, f32, s) << " | " << scan_cells(runs, q31, s) << " | " << target
         << " |\n";
    }
  }
  md << "\n";
  return md.str();
}

}  // namespace nanoservo::sim::report
