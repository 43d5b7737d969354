#include "report_harmonic.hpp"

#include <sstream>

namespace nanoservo::sim::report {
namespace {

std::string verdict_cell(const RunTable& runs, const Key& key) {
  const auto it = runs.find(key);
  if (it == runs.end() || it->second.checks.empty()) return "–";
  std::string out;
  for (const TargetCheck& c : it->second.checks) {
    out += (out.empty() ? "" : ", ") + c.index + (c.met ? " met" : " **missed**");
  }
  return out;
}

struct Row {
  const char* frequency;
  const char* single;
  const char* harmonic;
  const char* paper;
};

}  // namespace

std::string harmonic_markdown(const RunTable& runs) {
  std::ostringstream md;
  md << "\n## Table I with the harmonic internal model (robust AW, paper stage)\n\n"
     << "The internal model holds the reference and its odd harmonics, Λ = Π_k (s² + (kω0)²): "
        "k = 1, 3, 5, 7, 9 at 50 Hz and k = 1, 3 at 5 Hz (tools/designs/paper-*-harmonic.toml; "
        "tools/design/README.md, \"Multi-mode internal model\").\n\n"
     << "| f | paper e_m / L2 | single model f32 e_m / L2 | q31 | harmonic f32 e_m / L2 | q31 | "
        "harmonic targets f32 / q31 |\n|---|---|---|---|---|---|---|\n";
  const Row rows[] = {{"50 Hz", "table1-50hz", "table1-50hz-harmonic", "231.8 / 141.1 nm"},
                      {"5 Hz", "table1-5hz", "table1-5hz-harmonic", "163.9 / 82.4 nm"}};
  const auto pair = [&](const std::string& scenario, const std::string& numeric) {
    const Key k{scenario, "nominal", "robust", numeric, "paper"};
    return cell(runs, k, "e_m") + " / " + cell(runs, k, "l2");
  };
  for (const Row& r : rows) {
    const Key hf{r.harmonic, "nominal", "robust", "f32", "paper"};
    const Key hq{r.harmonic, "nominal", "robust", "q31", "paper"};
    md << "| " << r.frequency << " | " << r.paper << " | " << pair(r.single, "f32") << " | "
       << pair(r.single, "q31") << " | " << pair(r.harmonic, "f32") << " | "
       << pair(r.harmonic, "q31") << " | " << verdict_cell(runs, hf) << " / "
       << verdict_cell(runs, hq) << " |\n";
  }
  md << "\nAt 50 Hz the hysteresis's 3rd to 9th harmonics go (150–450 Hz, the 9th above the "
        "421 Hz resonance: each pair is placed with the loop's phase there), and what is left is "
        "the 11th and 13th. At 5 Hz the harmonics are below 0.5 nm each and the floor is the "
        "encoder and the clip at σ1 at the reference minimum: over noise seeds the two models "
        "are the same within the spread (test HarmonicTargets."
        "TableOneAt5HzIsNoWorseThanTheSingleModelWithinTheNoise).\n";
  return md.str();
}

}  // namespace nanoservo::sim::report
