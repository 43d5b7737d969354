#include "adaptation_plot.hpp"

#include <algorithm>
#include <vector>

#include "nanoservo/plot/plot.hpp"
#include "report_runs.hpp"

namespace nanoservo::sim {

std::string write_adaptation_plot(const RunResult& r, const std::filesystem::path& dir,
                                  const std::string& prefix) {
  // At most ~6000 points, as the other plots of a run.
  const std::size_t k = std::max<std::size_t>(1, r.trace.size() / 6000);
  std::vector<double> t, g;
  for (std::size_t i = 0; i < r.trace.size(); i += k) {
    t.push_back(r.trace[i].t);
    g.push_back(r.model_gain_trace[i]);
  }
  plot::Page page;
  page.height_px = 500;
  plot::Figure f;
  using report::fixed;
  f.title = plot::literal(r.scenario) + ", aw adaptive, " + r.numeric + ", stage " +
            r.stage.preset + ": model gain estimate (end " + fixed(r.metrics.model_gain_end, 4) +
            ", window " + fixed(r.metrics.model_gain_window_min, 4) + "-" +
            fixed(r.metrics.model_gain_window_max, 4) + ")";
  f.x.label = "t (s)";
  f.y.label = "model gain g^ (1 = the design's G_m)";
  f.legend_box = true;
  f.series.push_back(plot::series("g^", t, g, plot::Style::kLines, "#9467bd"));
  f.reference_lines.push_back({plot::ReferenceLine::Orientation::kVertical, r.t0_s, "gray40"});
  page.panels = {f};
  const std::string file = prefix + "adaptation.png";
  plot::write_png(page, dir / file);
  return file;
}

std::vector<std::string> with_adaptation_plot(const RunResult& r, const std::filesystem::path& dir,
                                              const std::string& prefix,
                                              std::vector<std::string> files) {
  if (!r.trace.empty() && r.model_gain_trace.size() == r.trace.size()) {
    files.push_back(write_adaptation_plot(r, dir, prefix));
  }
  return files;
}

}  // namespace nanoservo::sim
