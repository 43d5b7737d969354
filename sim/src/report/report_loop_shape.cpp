#include "report_loop_shape.hpp"

#include <sstream>
#include <tuple>

#include "scenario.hpp"

namespace nanoservo::sim::report {
namespace {

const std::string kTable2 = "table2-saturation";
const std::string kTable1 = "table1-50hz";

// "bounded (e_m 4.32 µm)", "diverged (supervisor: …)" or "not run", for the verdict sentence.
std::string outcome(const Metrics* m) {
  if (m == nullptr) return "not run";
  if (m->diverged) {
    return "diverged" + (m->fault.empty() ? "" : " (the supervisor latched \"" + m->fault + "\")");
  }
  return "stays bounded (e_m " + fixed(m->e_m_nm * 1e-3, 2) + " µm)";
}

std::string checks_text(const RunTable& runs, const Key& key) {
  const auto it = runs.find(key);
  if (it == runs.end()) return "not run";
  std::string out;
  for (const TargetCheck& c : it->second.checks) {
    out += (out.empty() ? "" : ", ") + c.index + (c.met ? " met" : " **missed**");
  }
  return out.empty() ? "no targets" : out;
}

// Which of the two loops reproduces Fig. 17, and what that says about the shortfall.
std::string conclusion(const Metrics* own, const Metrics* paper) {
  if (own == nullptr || paper == nullptr) return "";
  if (paper->diverged && !own->diverged) {
    return " The divergence of Fig. 17 follows the loop shape: the paper's loop shape diverges "
           "where the report's controller holds a bounded orbit.";
  }
  if (paper->diverged && own->diverged) return " Both loops reproduce Fig. 17 at this depth.";
  if (!paper->diverged && own->diverged) {
    return " Only the report's controller diverges at this depth.";
  }
  std::string out =
      " Neither loop reproduces Fig. 17 at this depth: the paper's loop shape, too, holds a "
      "bounded orbit without antiwindup, so the shortfall is not a matter of the report's "
      "controller's loop shape";
  if (paper->e_m_nm > own->e_m_nm) out += "; the paper's loop shape orbits with the larger error";
  return out + " (sim/README.md, \"Fig. 17\", has the depths at which each loop diverges).";
}

std::string index_name(const std::string& index) {
  if (index == "l2") return "L2[e]";
  if (index == "sat") return "sat[u]_m";
  return index;
}

}  // namespace

std::vector<LoopShapeRun> paper_loop_shape_runs() {
  return {{kTable2, "none"}, {kTable2, "wp"}, {kTable2, "robust"}, {kTable1, "robust"}};
}

std::string paper_loop_shape_markdown(const RunTable& runs, const std::string& own_controller) {
  std::ostringstream md;
  md << "\n## Fig. 17 beside the paper's loop shape\n\n"
     << "table2-saturation and table1-50hz again, with the generated `" << kPaperLoopShapeController
     << "` controller (tools/designs/paper-50hz-paper-shape.toml: the printed K with its "
        "right-half-plane zero pair moved to −50 ± j314.8 rad/s, tools/design/README.md, "
        "\"Paper-shape stand-in\"; a comparison, never "
        "shipped), beside the report's controller ("
     << own_controller << "). Paper stage, no interference.\n\n"
     << "| run | index | report's controller f32 | report's controller q31 | paper loop shape "
        "f32 | paper loop shape q31 |\n|---|---|---|---|---|---|\n";
  const std::tuple<std::string, std::string, std::string> rows[] = {
      {kTable2, "none", "e_m"},  {kTable2, "none", "l2"},    {kTable2, "wp", "e_m"},
      {kTable2, "wp", "l2"},     {kTable2, "wp", "sat"},     {kTable2, "robust", "e_m"},
      {kTable2, "robust", "l2"}, {kTable2, "robust", "sat"}, {kTable1, "robust", "e_m"},
      {kTable1, "robust", "l2"}};
  for (const auto& [scenario, aw, index] : rows) {
    md << "| " << scenario << " " << aw << " | " << index_name(index);
    for (const char* label : {"nominal", kPaperLoopShapeLabel}) {
      for (const std::string numeric : {"f32", "q31"}) {
        md << " | " << cell(runs, {scenario, label, aw, numeric, "paper"}, index);
      }
    }
    md << " |\n";
  }
  const Metrics* own = find_metrics(runs, {kTable2, "nominal", "none", "f32", "paper"});
  const Metrics* paper =
      find_metrics(runs, {kTable2, kPaperLoopShapeLabel, "none", "f32", "paper"});
  md << "\n**Without antiwindup at σ2 = " << fixed(load_scenario(kTable2).actuator.sigma2_v, 2)
     << " V (f32).** The report's controller " << outcome(own) << "; the paper's loop shape "
     << outcome(paper) << "." << conclusion(own, paper) << "\n\n"
     << "The scenarios' targets with the paper's loop shape (f32 / q31): table2-saturation robust "
     << checks_text(runs, {kTable2, kPaperLoopShapeLabel, "robust", "f32", "paper"}) << " / "
     << checks_text(runs, {kTable2, kPaperLoopShapeLabel, "robust", "q31", "paper"})
     << "; table1-50hz robust "
     << checks_text(runs, {kTable1, kPaperLoopShapeLabel, "robust", "f32", "paper"}) << " / "
     << checks_text(runs, {kTable1, kPaperLoopShapeLabel, "robust", "q31", "paper"})
     << " (with the one-sample delay this loop shape misses Table I's L2 bound, "
        "tools/design/README.md, \"Computation delay\": the reason the project ships a "
        "better K).\n";
  return md.str();
}

}  // namespace nanoservo::sim::report
