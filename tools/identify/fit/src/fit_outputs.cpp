// The identification's files (fit_outputs.hpp).
#include "nanoservo/identify/fit/fit_outputs.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>

#include "nanoservo/plot/plot.hpp"

namespace nanoservo::identify {
namespace {

constexpr double kPi = std::numbers::pi;

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.flush();
  if (!out) throw FrfError("cannot write " + path.string());
}

double db_um_per_v(Complex g) {
  return 20.0 * std::log10(std::abs(g) * 1e6);
}

// Phase in degrees, unwrapped along the frequency axis from the first point.
std::vector<double> unwrapped_degrees(const std::vector<Complex>& h) {
  std::vector<double> out;
  double previous = 0.0;
  for (const Complex& v : h) {
    double p = std::arg(v) * 180.0 / kPi;
    if (!out.empty()) p -= 360.0 * std::round((p - previous) / 360.0);
    out.push_back(p);
    previous = p;
  }
  return out;
}

struct BodeCurves {
  std::vector<double> hz, magnitude_db, phase_deg, upper_db, lower_db, phase_up, phase_down;
  std::vector<double> continuous_db, continuous_deg;
};

BodeCurves fitted_curves(const PlantFit& fit, double first_hz, double last_hz) {
  BodeCurves c;
  const double nyquist = 0.5 / fit.options.sampling.sample_time_s;
  c.hz = plot::logspace(first_hz / 1.5, std::min(last_hz * 1.5, 0.98 * nyquist), 400);
  std::vector<double> omega;
  for (const double f : c.hz) omega.push_back(2.0 * kPi * f);
  const Eigen::VectorXcd h = sampled_response(fit.fitted, fit.options.sampling, omega);
  std::vector<Complex> sampled(h.begin(), h.end()), continuous;
  for (const double w : omega) continuous.push_back(fit.fitted.response(w));
  c.phase_deg = unwrapped_degrees(sampled);
  c.continuous_deg = unwrapped_degrees(continuous);
  for (std::size_t i = 0; i < omega.size(); ++i) {
    const double g = std::abs(sampled[i]);
    const double w = fit.weight.magnitude(omega[i]);
    c.magnitude_db.push_back(db_um_per_v(sampled[i]));
    c.continuous_db.push_back(db_um_per_v(continuous[i]));
    c.upper_db.push_back(20.0 * std::log10((g + w) * 1e6));
    c.lower_db.push_back(20.0 * std::log10(std::max(g - w, 1e-3 * g) * 1e6));
    const double spread = w < g ? std::asin(w / g) * 180.0 / kPi : 180.0;
    c.phase_up.push_back(c.phase_deg[i] + spread);
    c.phase_down.push_back(c.phase_deg[i] - spread);
  }
  return c;
}

plot::Figure bode_panel(const std::string& title, const std::string& y_label) {
  plot::Figure f;
  f.title = title;
  f.x.label = "frequency [Hz]";
  f.x.log_scale = true;
  f.y.label = y_label;
  f.legend_position = "bottom left";
  f.legend_box = true;
  return f;
}

plot::Page bode_page(const PlantFit& fit) {
  const BodeCurves c =
      fitted_curves(fit, fit.points.front().frequency_hz, fit.points.back().frequency_hz);
  std::vector<double> hz, db;
  std::vector<Complex> measured;
  for (const PointResidual& p : fit.points) {
    hz.push_back(p.frequency_hz);
    db.push_back(db_um_per_v(p.measured));
    measured.push_back(p.measured);
  }
  // The measured phase on the fit's branch, so both unwrap alike.
  std::vector<double> deg = unwrapped_degrees(measured);
  const Complex first_fit = fit.points.front().fitted;
  const double shift =
      360.0 * std::round((std::arg(first_fit) - std::arg(measured.front())) / (2.0 * kPi));
  for (double& d : deg) d += shift;
  plot::Figure magnitude =
      bode_panel("Identified plant (Fig. 9 style): magnitude", "|G| [dB re 1 um/V]");
  magnitude.series = {
      plot::series("measured", hz, db, plot::Style::kPoints, "black"),
      plot::series("fit, as sampled (ZOH, delay)", c.hz, c.magnitude_db, plot::Style::kLines,
                   "#0072b2"),
      plot::series("fit G(jw)", c.hz, c.continuous_db, plot::Style::kDashed, "#009e73"),
      plot::series("|G| +- |W|", c.hz, c.upper_db, plot::Style::kDashed, "#d55e00"),
      plot::series("", c.hz, c.lower_db, plot::Style::kDashed, "#d55e00")};
  plot::Figure phase = bode_panel("phase", "phase [deg]");
  phase.series = {
      plot::series("measured", hz, deg, plot::Style::kPoints, "black"),
      plot::series("fit, as sampled (ZOH, delay)", c.hz, c.phase_deg, plot::Style::kLines,
                   "#0072b2"),
      plot::series("fit G(jw)", c.hz, c.continuous_deg, plot::Style::kDashed, "#009e73"),
      plot::series("band of |W|", c.hz, c.phase_up, plot::Style::kDashed, "#d55e00"),
      plot::series("", c.hz, c.phase_down, plot::Style::kDashed, "#d55e00")};
  plot::Page page;
  page.panels = {magnitude, phase};
  page.height_px = 900;
  return page;
}

}  // namespace

std::vector<std::string> write_fit_outputs(const std::filesystem::path& dir, const FrfData& data,
                                           const PlantFit& fit, const DesignTemplate& design,
                                           const std::string& frf_name, bool plots) {
  std::vector<std::string> written{"frf.csv", "fit.json"};
  write_frf_csv(dir / "frf.csv", data);
  write_text(dir / "fit.json", fit_json(data, fit, design.path.filename().string()).dump(2) + "\n");
  const ModelStructure& st = fit.options.structure;
  if (st.order == 3 && st.excess == 3) {
    write_text(dir / "identified.toml", identified_design_text(design, fit, frf_name));
    written.emplace_back("identified.toml");
  }
  if (plots) {
    plot::write_png(bode_page(fit), dir / "bode.png");
    written.emplace_back("bode.png");
  }
  return written;
}

}  // namespace nanoservo::identify
