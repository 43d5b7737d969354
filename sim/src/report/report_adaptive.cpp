#include "report_adaptive.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <tuple>

namespace nanoservo::sim::report {
namespace {

// "0.9937 (0.9935–0.9946 over the window)", or "–" when the run is missing.
std::string gain_text(const RunTable& runs, const Key& key) {
  const Metrics* m = find_metrics(runs, key);
  if (m == nullptr) return "–";
  return fixed(m->model_gain_end, 4) + " (" + fixed(m->model_gain_window_min, 4) + "–" +
         fixed(m->model_gain_window_max, 4) + ")";
}

bool usable(const Metrics* m) {
  return m != nullptr && !m->diverged && m->fault.empty();
}

// "e_m 1488.0 / 1464.8 / 1460.8 nm: robust < W-P no, W-P < adaptive no"
std::string order_text(const std::string& name, double robust, double wp, double adaptive,
                       int digits, const std::string& unit) {
  return name + " " + fixed(robust, digits) + " / " + fixed(wp, digits) + " / " +
         fixed(adaptive, digits) + unit + ": robust < W-P " + (robust < wp ? "yes" : "no") +
         ", W-P < adaptive " + (wp < adaptive ? "yes" : "no");
}

// Largest |adaptive − W-P| / W-P over the three indices of one stage and format.
double largest_difference(const Metrics& w, const Metrics& a) {
  const auto rel = [](double x, double y) {
    return std::abs(x - y) / std::max(std::abs(y), 1e-12);
  };
  return std::max({rel(a.e_m_nm, w.e_m_nm), rel(a.l2_nm, w.l2_nm), rel(a.sat_u_m_v, w.sat_u_m_v)});
}

}  // namespace

std::string table1_adaptive_markdown(const RunTable& runs) {
  std::ostringstream md;
  md << "\nThe paper's adaptive internal model [20] beside the adaptive mode (the project's "
        "reading of [20]: tools/design/README.md, \"Adaptive internal-model control\"), paper "
        "stage; ĝ is the model gain at the end of the run and its range over the window:\n\n"
     << "| f | paper adaptive e_m | paper adaptive L2[e] | sim adaptive f32 e_m | sim adaptive "
        "f32 L2 | sim adaptive q31 e_m | sim adaptive q31 L2 | ĝ f32 | ĝ q31 |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  const std::tuple<std::string, std::string, std::string> rows[] = {
      {"table1-50hz", "50 Hz", "660.6 nm | 447.3 nm"},
      {"table1-5hz", "5 Hz", "211.9 nm | 140.8 nm"}};
  for (const auto& [name, f, paper] : rows) {
    const Key kf{name, "nominal", "adaptive", "f32", "paper"};
    const Key kq{name, "nominal", "adaptive", "q31", "paper"};
    md << "| " << f << " | " << paper << " | " << cell(runs, kf, "e_m") << " | "
       << cell(runs, kf, "l2") << " | " << cell(runs, kq, "e_m") << " | " << cell(runs, kq, "l2")
       << " | " << gain_text(runs, kf) << " | " << gain_text(runs, kq) << " |\n";
  }
  return md.str();
}

std::string ordering_paragraph(const RunTable& runs, const std::string& scenario) {
  std::string out =
      "**Ordering (Table II: robust < W-P < adaptive IM).** e_m, L2[e] and sat[u]_m as robust / "
      "W-P / adaptive.";
  double difference = 0.0;
  for (const std::string stage : {"paper", "stress"}) {
    for (const std::string numeric : {"f32", "q31"}) {
      const Metrics* r = find_metrics(runs, {scenario, "nominal", "robust", numeric, stage});
      const Metrics* w = find_metrics(runs, {scenario, "nominal", "wp", numeric, stage});
      const Metrics* a = find_metrics(runs, {scenario, "nominal", "adaptive", numeric, stage});
      if (r == nullptr || w == nullptr || a == nullptr) continue;
      out += " " + stage + " stage, " + numeric + ": ";
      if (!usable(r) || !usable(w) || !usable(a)) {
        out += "a run failed (see the table).";
        continue;
      }
      difference = std::max(difference, largest_difference(*w, *a));
      out += order_text("e_m", r->e_m_nm, w->e_m_nm, a->e_m_nm, 1, " nm") + "; " +
             order_text("L2", r->l2_nm, w->l2_nm, a->l2_nm, 1, " nm") + "; " +
             order_text("sat[u]_m", r->sat_u_m_v, w->sat_u_m_v, a->sat_u_m_v, 4, " V") + ".";
    }
  }
  const Metrics* g = find_metrics(runs, {scenario, "nominal", "adaptive", "f32", "paper"});
  const double gain_offset = g == nullptr ? 0.0 : std::abs(1.0 - g->model_gain_end);
  out +=
      " Why adaptive stays beside W-P instead of two to three times above it: the adaptive "
      "mode is W-P's structure with the model ĝ·G_m and the command scaled by 1/ĝ, and its "
      "IMC filter keeps the internal model, so between saturations it is the designed loop "
      "with its gain divided by ĝ. On the paper stage ĝ settles at " +
      gain_text(runs, {scenario, "nominal", "adaptive", "f32", "paper"}) +
      " (f32): the hysteretic stage's equivalent gain is " + fixed(100.0 * gain_offset, 2) +
      " % from the model's, and the adaptive indices lie within " + fixed(100.0 * difference, 1) +
      " % of W-P's on both stages and formats. The paper calls [20] \"a particular case of "
      "the W-P compensator without tracking capability\": an IMC filter without the internal "
      "model, which leaves the reference-frequency error that the internal model removes. "
      "That variant is not built here (the implemented Q tracks the sinusoid), so the "
      "paper's third place is not reproduced.";
  return out;
}

}  // namespace nanoservo::sim::report
