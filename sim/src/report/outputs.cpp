#include "outputs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "adaptation_plot.hpp"
#include "nanoservo/plot/plot.hpp"

namespace nanoservo::sim {
namespace {

std::string fixed(double v, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

bool applies(const std::vector<std::string>& modes, const std::string& aw) {
  return std::find(modes.begin(), modes.end(), aw) != modes.end();
}

// Every k-th sample so a figure holds at most ~6000 points per series.
std::size_t stride(std::size_t n) {
  return std::max<std::size_t>(1, n / 6000);
}

bool result_has_trace(const RunResult& r) {
  return !r.trace.empty();
}

}  // namespace

std::string nanometres(double nm) {
  return fixed(nm, nm < 1.0 ? 3 : 1) + " nm";
}

SaturationZoom saturation_zoom(const RunResult& r) {
  double peak_t = r.t0_s, peak_u = -1e300, low_t = r.t0_s, low_u = 1e300;
  for (const TraceRow& row : r.trace) {
    if (row.t >= r.t0_s && row.t <= r.t0_s + r.tf_s) {
      if (row.u > peak_u) {
        peak_u = row.u;
        peak_t = row.t;
      }
      if (row.u < low_u) {
        low_u = row.u;
        low_t = row.t;
      }
    }
  }
  if (r.stage.sigma1_v - low_u > peak_u - r.stage.sigma2_v) {
    return {true, r.stage.sigma1_v, low_t, low_u};
  }
  return {false, r.stage.sigma2_v, peak_t, peak_u};
}

std::vector<TargetCheck> check_targets(const Scenario& scenario, const RunResult& result) {
  std::vector<TargetCheck> checks;
  const TargetSpec& t = scenario.targets;
  const Metrics& m = result.metrics;
  const bool failed = m.diverged || !m.fault.empty();
  if (applies(t.diverge_aw, result.aw)) {
    checks.push_back({"diverges", failed ? 1.0 : 0.0, 1.0, failed});
    return checks;
  }
  if (!applies(t.aw, result.aw)) return checks;
  if (t.e_m_nm) checks.push_back({"e_m", m.e_m_nm, *t.e_m_nm, !failed && m.e_m_nm <= *t.e_m_nm});
  if (t.l2_nm) checks.push_back({"L2[e]", m.l2_nm, *t.l2_nm, !failed && m.l2_nm <= *t.l2_nm});
  if (t.scan_e_m_nm && m.scan) {
    checks.push_back(
        {"scan e_m", m.scan_e_m_nm, *t.scan_e_m_nm, !failed && m.scan_e_m_nm <= *t.scan_e_m_nm});
  }
  if (t.sat_u_m_v) {
    checks.push_back(
        {"sat[u]_m", m.sat_u_m_v, *t.sat_u_m_v, !failed && m.sat_u_m_v <= *t.sat_u_m_v});
  }
  return checks;
}

nlohmann::json metrics_json(const Scenario& scenario, const RunResult& r) {
  const Metrics& m = r.metrics;
  nlohmann::json j;
  j["scenario"] = r.scenario;
  j["case"] = r.case_label;
  j["aw"] = r.aw;
  j["numeric"] = r.numeric;
  j["stage"] = r.stage.preset;
  j["t0_s"] = r.t0_s;
  j["tf_s"] = r.tf_s;
  j["e_m_nm"] = m.e_m_nm;
  j["l2_nm"] = m.l2_nm;
  j["sat_u_m_v"] = m.sat_u_m_v;
  j["diverged"] = m.diverged;
  j["divergence"] = m.divergence;
  j["simulated_s"] = m.simulated_s;
  j["wall_s"] = m.wall_s;
  j["cpu_s"] = m.cpu_s;
  j["samples"] = m.samples;
  j["ns_per_sample"] = m.ns_per_sample;
  j["cpu_ns_per_sample"] = m.samples > 0 ? m.cpu_s * 1e9 / static_cast<double>(m.samples) : 0.0;
  j["real_time_factor"] = m.wall_s > 0.0 ? m.simulated_s / m.wall_s : 0.0;
  j["trace_recorded"] = !r.trace.empty();
  j["measured_e_m_nm"] = m.measured_e_m_nm;
  j["u_min_v"] = m.u_min_v;
  j["u_max_v"] = m.u_max_v;
  j["saturated_fraction"] = m.saturated_fraction;
  j["window_samples"] = m.window_samples;
  j["clipped_low_samples"] = m.clipped_low_samples;
  j["clipped_high_samples"] = m.clipped_high_samples;
  j["e_m_t_s"] = m.e_m_t_s;
  j["e_m_r_um"] = m.e_m_r_um;
  j["e_m_signed_nm"] = m.e_m_signed_nm;
  if (m.scan) {
    j["scan_fraction"] = m.scan_fraction;
    j["scan_e_m_nm"] = m.scan_e_m_nm;
    j["scan_l2_nm"] = m.scan_l2_nm;
    j["scan_samples"] = m.scan_samples;
  }
  j["q31_saturation_count"] = m.q31_saturations;
  j["nonfinite"] = m.nonfinite;
  j["supervisor_fault"] = m.fault;
  if (r.aw == "adaptive") {
    j["model_gain_end"] = m.model_gain_end;
    j["model_gain_window_min"] = m.model_gain_window_min;
    j["model_gain_window_max"] = m.model_gain_window_max;
    j["model_gain_finite"] = m.model_gain_finite;
  }
  j["paper"] = scenario.paper;
  j["controller"] = r.controller_origin;
  j["controller_layout"] =
      r.fixed_layout ? "fixed (the generated paper_50hz shape)" : "any (run-time cascades)";
  nlohmann::json stage;
  stage["preset"] = r.stage.preset;
  stage["load_g"] = r.stage.load_g;
  stage["resonance_scale"] = r.stage.resonance_scale;
  stage["damping_factor"] = r.stage.damping_factor;
  stage["resonance_hz"] = r.stage.resonance_hz;
  stage["hysteresis_gain_compensation"] = r.stage.gain_compensation;
  stage["encoder_zero_offset_um"] = r.stage.zero_offset_um;
  stage["sigma1_v"] = r.stage.sigma1_v;
  stage["sigma2_v"] = r.stage.sigma2_v;
  stage["computation_delay"] = r.stage.computation_delay;
  stage["interference"] = r.stage.interference;
  j["stage_details"] = stage;
  nlohmann::json targets = nlohmann::json::array();
  for (const TargetCheck& c : check_targets(scenario, r)) {
    targets.push_back(
        {{"index", c.index}, {"measured", c.measured}, {"target", c.target}, {"met", c.met}});
  }
  j["targets"] = targets;
  return j;
}

void write_trace_csv(const RunResult& r, const std::filesystem::path& file) {
  std::ofstream out(file);
  if (!out) throw ScenarioError("cannot write " + file.string());
  // Units: t in s; r, y, y_measured, e, e_controller, y_d, y_lin in um; all others in V.
  // The adaptive mode adds its model gain ĝ (dimensionless) as a last column.
  const bool adaptive = r.model_gain_trace.size() == r.trace.size() && !r.trace.empty();
  out << "t,r,y,y_measured,e,e_controller,y_d,y_lin,u_lin,u_d,u,u_m,u_tilde,drive,hysteresis,"
         "interference"
      << (adaptive ? ",model_gain\n" : "\n");
  char line[512];
  for (std::size_t i = 0; i < r.trace.size(); ++i) {
    const TraceRow& t = r.trace[i];
    std::snprintf(line, sizeof line,
                  "%.6f,%.6f,%.6f,%.6f,%.7f,%.7f,%.7f,%.6f,%.7f,%.7f,%.7f,%.7f,%.7f,%.7f,%.7f,%.7f",
                  t.t, t.r, t.y_true, t.y, t.e, t.e_ctrl, t.y_d, t.y_lin, t.u_lin, t.u_d, t.u,
                  t.u_m, t.u_tilde, t.drive_v, t.h_v, t.interference_v);
    out << line;
    if (adaptive) {
      std::snprintf(line, sizeof line, ",%.7f", r.model_gain_trace[i]);
      out << line;
    }
    out << "\n";
  }
  if (!out) throw ScenarioError("cannot write " + file.string());
}

std::vector<std::string> write_plots(const Scenario& scenario, const RunResult& r,
                                     const std::filesystem::path& dir, const std::string& prefix) {
  std::vector<std::string> files;
  if (r.trace.empty()) return files;
  const std::size_t k = stride(r.trace.size());
  std::vector<double> t, ref, y, e_nm, u, drive;
  for (std::size_t i = 0; i < r.trace.size(); i += k) {
    const TraceRow& row = r.trace[i];
    t.push_back(row.t);
    ref.push_back(row.r);
    y.push_back(row.y_true);
    e_nm.push_back(row.e * 1e3);
    u.push_back(row.u);
    drive.push_back(row.drive_v);
  }
  // The scenario's name is the user's text: printed as typed, not as enhanced-text markup.
  const std::string what =
      plot::literal(r.scenario + (r.case_label == "nominal" ? "" : " [" + r.case_label + "]")) +
      ", aw " + r.aw + ", " + r.numeric + ", stage " + r.stage.preset;

  // Fig. 12 / 16 / 18 style: reference and output, and the tracking error.
  plot::Page tracking;
  tracking.height_px = 800;
  plot::Figure top;
  top.title = what + ": reference and output";
  top.x.label = "t (s)";
  top.y.label = "position (um)";
  top.legend_box = true;  // the traces fill the graph: a transparent key was unreadable
  top.series.push_back(plot::series("r (reference)", t, ref, plot::Style::kDashed, "black"));
  top.series.push_back(plot::series("y (stage)", t, y, plot::Style::kLines, "#d62728"));
  plot::Figure bottom;
  bottom.title = "tracking error e = r - y (window " + fixed(r.t0_s, 2) + "-" +
                 fixed(r.t0_s + r.tf_s, 2) + " s: e_m " + nanometres(r.metrics.e_m_nm) + ", L2 " +
                 nanometres(r.metrics.l2_nm) + ")";
  bottom.x.label = "t (s)";
  bottom.y.label = "e (nm)";
  bottom.legend_box = true;
  bottom.series.push_back(plot::series("e", t, e_nm, plot::Style::kLines, "#1f77b4"));
  bottom.reference_lines.push_back({plot::ReferenceLine::Orientation::kVertical, r.t0_s, "gray40"});
  bottom.reference_lines.push_back(
      {plot::ReferenceLine::Orientation::kVertical, r.t0_s + r.tf_s, "gray40"});
  // Keep the start-up transient from flattening the error of the window.
  double window_peak = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] >= r.t0_s) window_peak = std::max(window_peak, std::abs(e_nm[i]));
  }
  if (window_peak > 0.0 && !r.metrics.diverged) {
    bottom.y.min = -1.5 * window_peak;
    bottom.y.max = 1.5 * window_peak;
  }
  tracking.panels = {top, bottom};
  const std::string tracking_png = prefix + "tracking.png";
  plot::write_png(tracking, dir / tracking_png);
  files.push_back(tracking_png);

  // Fig. 17 / 18 style: the control signal against the saturation bound, with a zoom-in on two
  // reference periods at the start of the window.
  plot::Page control;
  control.height_px = 800;
  plot::Figure full;
  full.title = what + ": controller output u and applied drive";
  full.x.label = "t (s)";
  full.y.label = "voltage (V)";
  full.legend_box = true;
  full.series.push_back(plot::series("u (controller)", t, u, plot::Style::kLines, "#1f77b4"));
  full.series.push_back(
      plot::series("drive (after saturation)", t, drive, plot::Style::kLines, "#2ca02c"));
  full.reference_lines.push_back(
      {plot::ReferenceLine::Orientation::kHorizontal, r.stage.sigma1_v, "red"});
  full.reference_lines.push_back(
      {plot::ReferenceLine::Orientation::kHorizontal, r.stage.sigma2_v, "red"});
  if (r.metrics.diverged) {
    full.y.min = -5.0;
    full.y.max = 15.0;
  }
  // Zoom-in (Fig. 18): the extreme of u against the bound it nears (saturation_zoom).
  plot::Figure zoom;
  const SaturationZoom target = saturation_zoom(r);
  const double bound = target.bound_v;
  const double u_extreme = target.u_v;
  const double half_width = 0.15 / scenario.reference.frequency_hz;
  std::vector<double> zt, zu, zd;
  for (const TraceRow& row : r.trace) {
    if (row.t >= target.t_s - half_width && row.t <= target.t_s + half_width) {
      zt.push_back(row.t);
      zu.push_back(row.u);
      zd.push_back(row.drive_v);
    }
  }
  zoom.title = std::string("zoom-in on the ") + (target.at_lower ? "minimum" : "peak") +
               " of u against " + (target.at_lower ? "sigma1" : "sigma2") + " = " +
               fixed(bound, 2) + " V (sat[u]_m " + fixed(r.metrics.sat_u_m_v, 3) + " V)";
  zoom.x.label = "t (s)";
  zoom.y.label = "voltage (V)";
  if (!zt.empty() && !r.metrics.diverged) {
    zoom.series.push_back(plot::series("u", zt, zu, plot::Style::kLines, "#1f77b4"));
    zoom.series.push_back(plot::series("drive", zt, zd, plot::Style::kDashed, "#2ca02c"));
    zoom.reference_lines.push_back({plot::ReferenceLine::Orientation::kHorizontal, bound, "red"});
    if (target.at_lower) {
      const double lower = std::min(u_extreme, bound);
      zoom.y.max = std::max(u_extreme, bound) + 0.3;
      zoom.y.min = lower - 0.05 - 0.2 * (*zoom.y.max - lower);
    } else {
      const double upper = std::max(u_extreme, bound);
      zoom.y.min = std::min(u_extreme, bound) - 0.3;
      zoom.y.max = upper + 0.05 + 0.2 * (upper - *zoom.y.min);
    }
  }
  control.panels = {full};
  if (!zoom.series.empty()) control.panels.push_back(zoom);
  const std::string control_png = prefix + "control.png";
  plot::write_png(control, dir / control_png);
  files.push_back(control_png);
  return with_adaptation_plot(r, dir, prefix, std::move(files));
}

std::string summary_text(const Scenario& scenario, const RunResult& r) {
  const Metrics& m = r.metrics;
  std::ostringstream s;
  s << r.scenario << (r.case_label == "nominal" ? "" : " [" + r.case_label + "]") << "  aw " << r.aw
    << "  " << r.numeric << "  stage " << r.stage.preset << "\n";
  s << "  " << scenario.title << "\n";
  s << "  actuator  [" << fixed(r.stage.sigma1_v, 2) << ", " << fixed(r.stage.sigma2_v, 2)
    << "] V, computation delay " << (r.stage.computation_delay ? "on" : "off")
    << (r.stage.interference ? ", periodic interference on" : "") << "\n";
  s << "  window    " << fixed(r.t0_s, 3) << " s + " << fixed(r.tf_s, 3) << " s\n";
  auto verdict = [&](const std::string& index) {
    for (const TargetCheck& c : check_targets(scenario, r)) {
      if (c.index == index) {
        return std::string(c.met ? "   target <= " : "   MISSED target <= ") +
               (index == "sat[u]_m" ? fixed(c.target, 3) + " V" : fixed(c.target, 1) + " nm");
      }
    }
    return std::string();
  };
  if (m.diverged) s << "  DIVERGED  " << m.divergence << "\n";
  if (!m.fault.empty()) s << "  FAULT     supervisor latched " << m.fault << "\n";
  s << "  e_m       " << nanometres(m.e_m_nm) << verdict("e_m") << "\n";
  s << "  L2[e]     " << nanometres(m.l2_nm) << verdict("L2[e]") << "\n";
  if (m.scan) {
    s << "  scan e_m  " << nanometres(m.scan_e_m_nm) << verdict("scan e_m") << "  (central "
      << fixed(100.0 * m.scan_fraction, 0) << " % of each scan line)\n";
    s << "  scan L2   " << nanometres(m.scan_l2_nm) << "\n";
  }
  s << "  sat[u]_m  " << fixed(m.sat_u_m_v, 4) << " V" << verdict("sat[u]_m") << "\n";
  for (const TargetCheck& c : check_targets(scenario, r)) {
    if (c.index == "diverges") {
      s << "  expected to diverge (Fig. 17): " << (c.met ? "yes, it does" : "NO, it did not")
        << "\n";
    }
  }
  if (!scenario.paper.empty()) s << "  paper     " << scenario.paper << "\n";
  s << "  simulated " << fixed(m.simulated_s, 3) << " s in " << fixed(m.wall_s, 3) << " s wall, "
    << fixed(m.cpu_s, 3) << " s CPU (" << fixed(m.cpu_s > 0 ? m.simulated_s / m.cpu_s : 0.0, 0)
    << "x real time on CPU time" << (result_has_trace(r) ? ", trace recording on" : "") << ")\n";
  return s.str();
}

}  // namespace nanoservo::sim
