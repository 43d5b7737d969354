#include "report_optimized_aw.hpp"

#include <fstream>
#include <sstream>

#include "controller_source.hpp"
#include "outputs.hpp"
#include "report_runs.hpp"
#include "scenario.hpp"

namespace nanoservo::sim::report {
namespace {

struct Scheme {
  std::string name;      // in the runs
  std::string title;     // in the table
  std::string scenario;  // whose controller it runs
  std::string aw;
};

const std::vector<Scheme>& schemes() {
  static const std::vector<Scheme> s = {
      {"optimized", "optimized", kOptimizedScenario, "robust"},
      {"prop1", "Prop. 1 (robust)", "table2-saturation", "robust"},
      {"wp", "W-P", "table2-saturation", "wp"}};
  return s;
}

const Metrics* find(const std::vector<AwComparisonRun>& runs, const std::string& condition,
                    const std::string& scheme, const std::string& numeric) {
  for (const AwComparisonRun& r : runs) {
    if (r.condition == condition && r.scheme == scheme && r.numeric == numeric) return &r.metrics;
  }
  return nullptr;
}

std::string indices(const Metrics* m) {
  if (m == nullptr) return "– | – | –";
  if (m->diverged) return "diverged | | ";
  if (!m->fault.empty()) return "fault | | ";
  return nanometres(m->e_m_nm) + " | " + nanometres(m->l2_nm) + " | " + fixed(m->sat_u_m_v, 3) +
         " V";
}

// "0.99× / 0.94×": optimized against W-P on e_m and L2[e].
std::string ratios(const Metrics* o, const Metrics* wp) {
  if (o == nullptr || wp == nullptr || o->diverged || wp->diverged) return "–";
  return fixed(o->e_m_nm / wp->e_m_nm, 3) + "× / " + fixed(o->l2_nm / wp->l2_nm, 3) + "×";
}

}  // namespace

std::vector<AwCondition> aw_conditions() {
  return {{"σ2 = 6.75 V (table2-saturation)", "nominal", false, 0.0, ""},
          {"`--interference`", "interference", true, 0.0, ""},
          {"σ2 = 6.6 V", "sigma2-6.60", false, 6.6, ""},
          {"stress stage (12 % hysteresis)", "stress", false, 0.0, "stress"}};
}

std::vector<AwComparisonRun> run_aw_comparison(const std::filesystem::path& dir,
                                               const AllOptions& options) {
  std::vector<AwComparisonRun> out;
  for (const AwCondition& c : aw_conditions()) {
    for (const Scheme& scheme : schemes()) {
      Scenario s = load_scenario(scheme.scenario);
      if (c.sigma2_v > 0.0) s.actuator.sigma2_v = c.sigma2_v;
      const ControllerSet controller = builtin_controller(s.controller);
      for (const std::string numeric : {"f32", "q31"}) {
        RunRequest r;
        r.aw = scheme.aw;
        r.numeric = numeric;
        r.stage_preset = c.stage;
        r.interference = c.interference;
        r.keep_trace = false;
        const RunResult result = run_case(s, scenario_cases(s).front(), r, controller);
        out.push_back({c.folder, scheme.name, numeric, result.metrics});
        if (!dir.empty()) {
          const std::filesystem::path sub =
              dir / "optimized-aw" / c.folder / (scheme.name + "-" + numeric);
          std::filesystem::create_directories(sub);
          std::ofstream(sub / "metrics.json") << metrics_json(s, result).dump(2) << "\n";
        }
        if (options.progress) {
          options.progress("[optimized-aw] " + c.folder + " " + scheme.name + " " + numeric +
                           ": e_m " + fixed(result.metrics.e_m_nm, 1) + " nm");
        }
      }
    }
  }
  return out;
}

std::string aw_comparison_markdown(const std::vector<AwComparisonRun>& runs) {
  std::ostringstream md;
  md << "\n## Optimized antiwindup beside Prop. 1 and W-P\n\n"
     << "`" << kOptimizedController
     << "` (tools/designs/paper-50hz-optimized.toml) has paper_50hz's "
     << "K and differs only by θ̃1: `[antiwindup] method = \"optimized\"` minimizes the dead-zone "
        "cost of the design's own LTI loop over the Popov-certified set (tools/design/README.md, "
        "\"Optimized antiwindup\"). Prop. 1 and W-P are table2-saturation's runs. Each condition "
        "below runs all three, the first at the scenario's conditions, the other three at "
        "conditions the cost was not built from. The last column is the optimized scheme against "
        "W-P, f32.\n\n"
     << "| condition | scheme | f32 e_m | f32 L2[e] | f32 sat[u]_m | q31 e_m | q31 L2[e] | q31 "
        "sat[u]_m | e_m / L2 vs W-P |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const AwCondition& c : aw_conditions()) {
    for (const Scheme& s : schemes()) {
      md << "| " << c.label << " | " << s.title << " | "
         << indices(find(runs, c.folder, s.name, "f32")) << " | "
         << indices(find(runs, c.folder, s.name, "q31")) << " | "
         << (s.name == "optimized"
                 ? ratios(find(runs, c.folder, s.name, "f32"), find(runs, c.folder, "wp", "f32"))
                 : std::string(""))
         << " |\n";
    }
  }
  md << "\nThe target for the optimized scheme, e_m and L2[e] at most 0.9× W-P's with "
        "sat[u]_m ≤ 0.08 V, is not reached: in the design model the error deviation peaks while "
        "u is still clipped, before θ̃1 can act, so e_m stays within about 1 % of W-P's (0.987× "
        "with the interference), and L2[e] at 0.9× W-P's needs a dead-zone output above W-P's, "
        "sat[u]_m 0.088 V or more (tools/design/README.md, \"Optimized antiwindup\", the "
        "measured trade-off).\n";
  return md.str();
}

std::string aw_comparison_section(const std::filesystem::path& dir, const AllOptions& options) {
  if (options.controller_dir) return "";
  try {
    (void)builtin_controller(kOptimizedController);
  } catch (const ScenarioError&) {
    return "";
  }
  return aw_comparison_markdown(run_aw_comparison(dir, options));
}

}  // namespace nanoservo::sim::report
