#include "report_paper_tables.hpp"

#include "report_adaptive.hpp"

#include <sstream>
#include <tuple>
#include <utility>
#include <vector>

namespace nanoservo::sim::report {
namespace {

std::string verdicts(const RunTable& runs, const Key& key) {
  const auto it = runs.find(key);
  if (it == runs.end() || it->second.checks.empty()) return "";
  std::string out;
  for (const TargetCheck& c : it->second.checks) {
    out += (out.empty() ? "" : ", ") + c.index + (c.met ? " met" : " **missed**");
  }
  return out;
}

// A run that counts as diverged because the supervisor stopped it is a protective stop, not
// the unbounded oscillation of Fig. 17: the sentence names the fault so the verdict is not read
// as one.
std::string fault_sentence(const RunTable& runs, const Key& key) {
  const auto it = runs.find(key);
  if (it == runs.end() || it->second.result.metrics.fault.empty()) return "";
  return " The " + key.numeric + " run without antiwindup counts as diverged because the " +
         "supervisor latched \"" + it->second.result.metrics.fault +
         "\" and ramped the DAC to safe (|e| then exceeds 20 µm): a protective stop on the " +
         "windup, not an unbounded oscillation (sim/README.md, Fig. 17).";
}

// "31 / 0, 4.9 mV": window samples with u below sigma1 / above sigma2, and sat[u]_m.
std::string clipping_cell(const RunTable& runs, const Key& key) {
  const Metrics* m = find_metrics(runs, key);
  if (m == nullptr) return "–";
  return std::to_string(m->clipped_low_samples) + " / " + std::to_string(m->clipped_high_samples) +
         ", " + fixed(m->sat_u_m_v * 1e3, 1) + " mV";
}

// Table I is the paper's tracking "without saturation": say, from the runs, where u clipped
// anyway (which run, how many window samples, at which bound, and r at its e_m sample).
std::string table1_clipping_sentence(const RunTable& runs,
                                     const std::vector<std::string>& scenarios) {
  std::vector<std::string> clipped;
  bool clipped_low = false;  // what sim/README.md explains
  for (const std::string& name : scenarios) {
    for (const std::string stage : {"paper", "stress"}) {
      for (const std::string numeric : {"f32", "q31"}) {
        const auto it = runs.find({name, "nominal", "robust", numeric, stage});
        if (it == runs.end()) continue;
        const Metrics& m = it->second.result.metrics;
        const StageInfo& st = it->second.result.stage;
        if (m.clipped_low_samples + m.clipped_high_samples == 0) continue;
        std::string bounds;
        if (m.clipped_low_samples > 0) {
          clipped_low = true;
          bounds =
              std::to_string(m.clipped_low_samples) + " below σ1 = " + fixed(st.sigma1_v, 2) + " V";
        }
        if (m.clipped_high_samples > 0) {
          bounds += (bounds.empty() ? "" : " and ") + std::to_string(m.clipped_high_samples) +
                    " above σ2 = " + fixed(st.sigma2_v, 2) + " V";
        }
        clipped.push_back(name + " " + numeric + " (" + stage + " stage): " + bounds + " of " +
                          std::to_string(m.window_samples) + " window samples, sat[u]_m " +
                          fixed(m.sat_u_m_v * 1e3, 1) + " mV, its e_m at r = " +
                          fixed(m.e_m_r_um, 3) + " µm (t = " + fixed(m.e_m_t_s, 5) + " s)");
      }
    }
  }
  if (clipped.empty()) return "";
  std::string out =
      "\nThe table is the paper's tracking without saturation, but u left [σ1, σ2] in " +
      std::to_string(clipped.size()) + " of its runs: ";
  for (std::size_t i = 0; i < clipped.size(); ++i) out += (i ? "; " : "") + clipped[i];
  out += ".";
  if (clipped_low) {
    out +=
        " Why the encoder's noise clips the command at the reference minimum, and what it does to "
        "e_m: sim/README.md, \"Fig. 12: an ideal sensor; the 1.2 nm encoder clips the 5 Hz "
        "command at σ1\" and \"table1-5hz: Q31 e_m against f32\".";
  }
  out += "\n";
  return out;
}

}  // namespace

std::string fig12_markdown(const RunTable& runs) {
  std::ostringstream md;
  md << "## Fig. 12: simulation without saturation (hysteresis off)\n\n"
     << "| scenario | paper | f32 e_m | q31 e_m | f32 L2 | q31 L2 | target | stress f32 e_m | "
        "stress q31 e_m | stress f32 L2 | stress q31 L2 "
        "|\n|---|---|---|---|---|---|---|---|---|---|"
        "---|\n";
  for (const std::string name : {"fig12-50hz", "fig12-5hz"}) {
    const Key f{name, "nominal", "robust", "f32", "linear"};
    const Key q{name, "nominal", "robust", "q31", "linear"};
    const Key sf{name, "nominal", "robust", "f32", "stress"};
    const Key sq{name, "nominal", "robust", "q31", "stress"};
    md << "| " << name << " | " << (name == std::string("fig12-50hz") ? "< 57 nm" : "< 30 nm")
       << " | " << cell(runs, f, "e_m") << " | " << cell(runs, q, "e_m") << " | "
       << cell(runs, f, "l2") << " | " << cell(runs, q, "l2")
       << " | e_m ≤ 5 nm: " << verdicts(runs, f) << " / " << verdicts(runs, q) << " | "
       << cell(runs, sf, "e_m") << " | " << cell(runs, sq, "e_m") << " | " << cell(runs, sf, "l2")
       << " | " << cell(runs, sq, "l2") << " |\n";
  }
  md << "\nThe stress columns run the same scenario with the stress stage's 12 % Bouc-Wen "
        "hysteresis (the paper's simulation used the linear model): the targets apply to the "
        "linear stage only.\n";
  return md.str();
}

std::string table1_markdown(const RunTable& runs) {
  std::ostringstream md;
  md << "\n## Table I: tracking without saturation (robust AW)\n\n"
     << "| f | paper e_m | paper L2[e] | sim f32 e_m | sim f32 L2 | sim q31 e_m | sim q31 L2 | "
        "stress f32 e_m | stress f32 L2 | stress q31 e_m | stress q31 L2 | targets (paper stage) "
        "| f32 clipped σ1 / σ2, sat[u]_m | q31 clipped σ1 / σ2, sat[u]_m | stress f32 clipped "
        "σ1 / σ2, sat[u]_m | stress q31 clipped σ1 / σ2, sat[u]_m |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  const std::pair<std::string, std::string> table1[] = {{"table1-50hz", "231.8 nm | 141.1 nm"},
                                                        {"table1-5hz", "163.9 nm | 82.4 nm"}};
  for (const auto& [name, paper] : table1) {
    const Key f{name, "nominal", "robust", "f32", "paper"};
    const Key q{name, "nominal", "robust", "q31", "paper"};
    const Key sf{name, "nominal", "robust", "f32", "stress"};
    const Key sq{name, "nominal", "robust", "q31", "stress"};
    md << "| " << (name == "table1-50hz" ? "50 Hz" : "5 Hz") << " | " << paper << " | "
       << cell(runs, f, "e_m") << " | " << cell(runs, f, "l2") << " | " << cell(runs, q, "e_m")
       << " | " << cell(runs, q, "l2") << " | " << cell(runs, sf, "e_m") << " | "
       << cell(runs, sf, "l2") << " | " << cell(runs, sq, "e_m") << " | " << cell(runs, sq, "l2")
       << " | " << verdicts(runs, f) << " / " << verdicts(runs, q) << " | "
       << clipping_cell(runs, f) << " | " << clipping_cell(runs, q) << " | "
       << clipping_cell(runs, sf) << " | " << clipping_cell(runs, sq) << " |\n";
  }
  md << "\nThe clipped columns count the window samples with u below σ1 and above σ2.\n"
     << table1_clipping_sentence(runs, {"table1-50hz", "table1-5hz"});
  md << table1_adaptive_markdown(runs);
  md << "\nOther modes on the paper stage (the antiwindup path acts only on the clipped "
        "samples; adaptive also divides the command by its model gain ĝ):\n\n| scenario | aw | f32 "
        "e_m | f32 L2 | q31 e_m | q31 L2 "
        "| f32 clipped σ1 / σ2, sat[u]_m | q31 clipped σ1 / σ2, sat[u]_m "
        "|\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& [name, paper] : table1) {
    for (const std::string aw : {"wp", "none", "adaptive"}) {
      const Key f{name, "nominal", aw, "f32", "paper"};
      const Key q{name, "nominal", aw, "q31", "paper"};
      md << "| " << name << " | " << aw << " | " << cell(runs, f, "e_m") << " | "
         << cell(runs, f, "l2") << " | " << cell(runs, q, "e_m") << " | " << cell(runs, q, "l2")
         << " | " << clipping_cell(runs, f) << " | " << clipping_cell(runs, q) << " |\n";
    }
  }
  return md.str();
}

std::string table2_markdown(const RunTable& runs) {
  std::ostringstream md;
  md << "\n## Table II: tracking with input saturation (σ2 = 6.75 V)\n\n"
     << "| index | paper robust | paper W-P [16] | paper adaptive [20] | sim robust f32 | sim "
        "robust q31 | "
        "sim W-P f32 | sim W-P q31 | sim none f32 | sim none q31 | sim adaptive f32 | sim "
        "adaptive q31 |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  const std::string t2 = "table2-saturation";
  // index, the paper's row, the row's name
  const std::tuple<std::string, std::string, std::string> rows[] = {
      {"e_m", "e_m | 1.12 µm | 1.46 µm | 3.17 µm", "e_m"},
      {"l2", "L2[e] | 235.1 nm | 303.6 nm | 650.4 nm", "L2[e]"},
      {"sat", "sat[u]_m | 0.07 V | 0.39 V | 0.75 V", "sat[u]_m"}};
  for (const auto& [index, paper, name] : rows) {
    (void)name;
    md << "| " << paper;
    for (const std::string aw : {"robust", "wp", "none", "adaptive"}) {
      for (const std::string numeric : {"f32", "q31"}) {
        md << " | " << cell(runs, {t2, "nominal", aw, numeric, "paper"}, index);
      }
    }
    md << " |\n";
  }
  md << "\nTargets (robust): " << verdicts(runs, {t2, "nominal", "robust", "f32", "paper"})
     << " (f32); " << verdicts(runs, {t2, "nominal", "robust", "q31", "paper"})
     << " (q31). Without antiwindup: " << verdicts(runs, {t2, "nominal", "none", "f32", "paper"})
     << " (f32), " << verdicts(runs, {t2, "nominal", "none", "q31", "paper"}) << " (q31)."
     << fault_sentence(runs, {t2, "nominal", "none", "f32", "paper"})
     << fault_sentence(runs, {t2, "nominal", "none", "q31", "paper"}) << "\n\n"
     << "Stress stage (12 % hysteresis):\n\n| index | robust f32 | robust q31 | W-P f32 | W-P q31 "
        "| none f32 | none q31 | adaptive f32 | adaptive q31 "
        "|\n|---|---|---|---|---|---|---|---|---|"
        "\n";
  for (const auto& [index, paper, name] : rows) {
    (void)paper;
    md << "| " << name;  // the stress table printed the lookup keys "l2" and "sat"
    for (const std::string aw : {"robust", "wp", "none", "adaptive"}) {
      for (const std::string numeric : {"f32", "q31"}) {
        md << " | " << cell(runs, {t2, "nominal", aw, numeric, "stress"}, index);
      }
    }
    md << " |\n";
  }

  md << "\n"
     << ordering_paragraph(runs, t2)
     << " Why robust and W-P stay close: both compensators use the nominal stage model, and then "
        "W-P with M = I and robust AW differ only through θ̃1 (29), which acts where the plant "
        "differs from the model (tools/design/README.md, \"Antiwindup\"). In Table II that "
        "difference is the Bouc-Wen hysteresis alone; the parameter and load sweeps below widen "
        "it.\n";
  return md.str();
}

}  // namespace nanoservo::sim::report
