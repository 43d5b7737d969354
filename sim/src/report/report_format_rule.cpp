#include "report_format_rule.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <tuple>

namespace nanoservo::sim::report {
namespace {

// A typographic minus, as in the report's other signed figures.
std::string signed_fixed(double v, int digits) {
  std::string text = fixed(v, digits);
  if (!text.empty() && text[0] == '-') text.replace(0, 1, "−");
  return text;
}

// Enough digits for the 1 nm floor to be readable next to sub-nanometre figures.
std::string nm(double v) {
  const double a = std::abs(v);
  return signed_fixed(v, a >= 100.0 ? 1 : a >= 1.0 ? 2 : 3) + " nm";
}

std::string percent(double relative) {
  if (!std::isfinite(relative)) return "–";
  return (relative > 0.0 ? "+" : "") + signed_fixed(relative * 100.0, 1) + " %";
}

std::string verdict(const FormatRuleCheck& c) {
  if (!c.met) return "**missed**";
  // Say when the 1 nm floor, not the 10 %, is the bound that the pair meets.
  return kFormatRuleRelative * std::abs(c.f32_nm) < kFormatRuleFloorNm &&
                 std::abs(c.difference_nm) > kFormatRuleRelative * std::abs(c.f32_nm)
             ? "met (1 nm floor)"
             : "met";
}

// A '|' (as in "|e| = ...") would end a markdown table cell.
std::string table_cell(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

std::string pair_name(const Key& k) {
  return k.scenario + (k.label == "nominal" ? "" : " [" + k.label + "]") + ", " + k.aw + ", " +
         k.stage + " stage";
}

// The supervisor's fault usually comes first and causes the divergence: both are given.
std::string failure(const std::string& numeric, const Metrics& m) {
  std::string out;
  const auto add = [&](const std::string& part) { out += (out.empty() ? "" : ", then ") + part; };
  if (!m.fault.empty()) add("supervisor fault: " + m.fault);
  if (m.diverged) add("diverged: " + m.divergence);
  if (m.nonfinite) add("non-finite controller state");
  return out.empty() ? out : numeric + " " + out;
}

// Within this of the reference minimum the 1.2 nm encoder's noise clips u at σ1 = 0 V
// (sim/README.md, Fig. 12: at 0.5 µm the 14.6 µm/V static gain leaves 34 mV of headroom, ten
// times the noise that reaches u).
constexpr double kClippingBandUm = 0.5;

bool near_minimum(const RunResult& r) {
  return r.metrics.e_m_r_um - r.reference_min_um < kClippingBandUm;
}

// "f32 e = −26.02 nm at t = 1.10995 s, r = 0.000 µm (0.000 µm above the reference minimum)".
std::string where_e_m(const RunResult& r, const std::string& numeric) {
  const Metrics& m = r.metrics;
  const double above_min = m.e_m_r_um - r.reference_min_um;
  const double below_max = r.reference_max_um - m.e_m_r_um;
  return numeric + " e = " + nm(m.e_m_signed_nm) + " at t = " + fixed(m.e_m_t_s, 5) +
         " s, r = " + fixed(m.e_m_r_um, 3) + " µm (" +
         (above_min <= below_max ? fixed(above_min, 3) + " µm above the reference minimum"
                                 : fixed(below_max, 3) + " µm below its maximum") +
         ")";
}

std::string clipped(const Metrics& m, const std::string& numeric) {
  return numeric + " " + std::to_string(m.clipped_low_samples) + " / " +
         std::to_string(m.clipped_high_samples);
}

// Case labels in their natural order ("nominal" first, "25g" before "100g").
bool label_before(const std::string& a, const std::string& b) {
  if ((a == "nominal") != (b == "nominal")) return a == "nominal";
  std::size_t i = 0, j = 0;
  const auto digit = [](char c) { return c >= '0' && c <= '9'; };
  while (i < a.size() && j < b.size()) {
    if (digit(a[i]) && digit(b[j])) {
      std::size_t ei = i, ej = j;
      while (ei < a.size() && digit(a[ei])) ++ei;
      while (ej < b.size() && digit(b[ej])) ++ej;
      const std::string na = a.substr(i, ei - i), nb = b.substr(j, ej - j);
      if (na.size() != nb.size()) return na.size() < nb.size();
      if (na != nb) return na < nb;
      i = ei;
      j = ej;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

}  // namespace

FormatRuleCheck apply_format_rule(double f32_nm, double q31_nm) {
  FormatRuleCheck c;
  c.f32_nm = f32_nm;
  c.q31_nm = q31_nm;
  c.difference_nm = q31_nm - f32_nm;
  c.relative = c.difference_nm / std::abs(f32_nm);
  c.allowed_nm = std::max(kFormatRuleRelative * std::abs(f32_nm), kFormatRuleFloorNm);
  // Written so that NaN fails: every comparison with NaN is false.
  c.met = std::abs(c.difference_nm) <= c.allowed_nm;
  return c;
}

std::string not_comparable_reason(const Metrics& f32, const Metrics& q31) {
  const std::string a = failure("f32", f32);
  const std::string b = failure("q31", q31);
  if (a.empty()) return b;
  return b.empty() ? a : a + "; " + b;
}

std::vector<FormatPair> format_pairs(const RunTable& runs) {
  std::vector<FormatPair> pairs;
  for (const auto& [key, entry] : runs) {
    if (key.numeric != "f32") continue;
    Key q = key;
    q.numeric = "q31";
    const auto other = runs.find(q);
    if (other == runs.end()) continue;
    FormatPair p;
    p.f32_key = key;
    p.f32 = &entry.result;
    p.q31 = &other->second.result;
    p.not_comparable = not_comparable_reason(p.f32->metrics, p.q31->metrics);
    if (p.not_comparable.empty()) {
      p.e_m = apply_format_rule(p.f32->metrics.e_m_nm, p.q31->metrics.e_m_nm);
      p.l2 = apply_format_rule(p.f32->metrics.l2_nm, p.q31->metrics.l2_nm);
    }
    pairs.push_back(p);
  }
  std::stable_sort(pairs.begin(), pairs.end(), [](const FormatPair& a, const FormatPair& b) {
    const Key& x = a.f32_key;
    const Key& y = b.f32_key;
    if (x.scenario != y.scenario) return x.scenario < y.scenario;
    if (x.label != y.label) return label_before(x.label, y.label);
    return std::tie(x.aw, x.stage) < std::tie(y.aw, y.stage);
  });
  return pairs;
}

std::string format_rule_markdown(const RunTable& runs) {
  const std::vector<FormatPair> pairs = format_pairs(runs);
  std::ostringstream md;
  md << "\n## Q31 against float32 (within 10 % or 1 nm)\n\n"
     << "Every scenario, case, antiwindup mode and stage that ran in both formats. An index meets "
        "the rule when |q31 − f32| ≤ max(0.10 |f32|, 1 nm); Δ is (q31 − f32) / |f32|. A pair in "
        "which either run diverged or faulted is not comparable.\n\n"
     << "| scenario | case | aw | stage | f32 e_m | q31 e_m | Δ e_m | e_m | f32 L2 | q31 L2 | Δ L2 "
        "| L2 |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::size_t comparable = 0, met = 0, misses_near_minimum = 0;
  bool table1_5hz_missed = false;  // sim/README.md measures that scenario's misses
  std::size_t not_comparable = 0;
  std::vector<std::string> misses;
  std::ostringstream evidence;
  for (const FormatPair& p : pairs) {
    const Key& k = p.f32_key;
    md << "| " << k.scenario << " | " << k.label << " | " << k.aw << " | " << k.stage << " | ";
    if (!p.not_comparable.empty()) {
      md << "not comparable: " << table_cell(p.not_comparable)
         << " | – | – | – | – | – | – | – |\n";
      ++not_comparable;
      continue;
    }
    ++comparable;
    if (p.met()) ++met;
    md << nm(p.e_m.f32_nm) << " | " << nm(p.e_m.q31_nm) << " | " << percent(p.e_m.relative) << " | "
       << verdict(p.e_m) << " | " << nm(p.l2.f32_nm) << " | " << nm(p.l2.q31_nm) << " | "
       << percent(p.l2.relative) << " | " << verdict(p.l2) << " |\n";
    const Metrics& f = p.f32->metrics;
    const Metrics& q = p.q31->metrics;
    for (const auto& [index, check] : {std::pair{"e_m", p.e_m}, std::pair{"L2", p.l2}}) {
      if (check.met) continue;
      misses.push_back(pair_name(k) + " " + index + " (" + percent(check.relative) + ")");
      if (near_minimum(*p.f32) && near_minimum(*p.q31)) ++misses_near_minimum;
      table1_5hz_missed = table1_5hz_missed || k.scenario == "table1-5hz";
      evidence << "- **" << pair_name(k) << ", " << index << "**: q31 " << nm(check.q31_nm)
               << " against f32 " << nm(check.f32_nm) << " (" << percent(check.relative)
               << ", allowed ±" << nm(check.allowed_nm)
               << "). Largest |e|: " << where_e_m(*p.f32, "f32") << "; " << where_e_m(*p.q31, "q31")
               << ". Window samples with u clipped at σ1 = " << fixed(p.f32->stage.sigma1_v, 2)
               << " V / σ2 = " << fixed(p.f32->stage.sigma2_v, 2) << " V: " << clipped(f, "f32")
               << ", " << clipped(q, "q31") << " (of " << f.window_samples << ").\n";
    }
  }
  md << "\n**Summary:** " << pairs.size() << " pairs; meeting the rule on e_m and L2: " << met
     << "; missing it: " << comparable - met << "; not comparable: " << not_comparable;
  if (not_comparable > 0) md << " (their reasons are in the table)";
  if (misses.empty()) {
    md << ". No index missed.\n";
  } else {
    md << ". Missed indices (" << misses.size() << "): ";
    for (std::size_t i = 0; i < misses.size(); ++i) md << (i ? "; " : "") << misses[i];
    md << ".\n\nEvidence from the runs (metrics.json `e_m_t_s`, `e_m_r_um`, `e_m_signed_nm`, "
          "`clipped_low_samples`, `clipped_high_samples`):\n\n"
       << evidence.str() << "\nIn " << misses_near_minimum << " of the " << misses.size()
       << " misses both formats' largest |e| lies within " << fixed(kClippingBandUm, 1)
       << " µm of the reference minimum";
    if (misses_near_minimum > 0) {
      md << ", where the encoder's noise clips the command at σ1 (sim/README.md, \"Fig. 12: an "
            "ideal sensor; the 1.2 nm encoder clips the 5 Hz command at σ1\")";
    }
    md << ".";
    if (table1_5hz_missed) {
      md << " For table1-5hz, sim/README.md (\"table1-5hz: Q31 e_m against f32\") measures how "
            "far one run resolves the rule: there e_m is one sample of a noise-driven extreme "
            "(noise seeds, picometre reference changes).";
    }
    md << "\n";
  }
  return md.str();
}

}  // namespace nanoservo::sim::report
