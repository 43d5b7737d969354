#pragma once
// The runs of `nanoservo sim --all` as the report's sections look them up (report.cpp,
// report_sweeps.cpp): one entry per scenario, case, antiwindup mode, numeric format and stage.
#include <cstdio>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "outputs.hpp"
#include "run.hpp"

namespace nanoservo::sim::report {

inline std::string fixed(double v, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

struct Key {
  std::string scenario, label, aw, numeric, stage;
  bool operator<(const Key& o) const {
    return std::tie(scenario, label, aw, numeric, stage) <
           std::tie(o.scenario, o.label, o.aw, o.numeric, o.stage);
  }
};

struct Entry {
  RunResult result;                  // without trace
  std::vector<std::string> figures;  // relative to the report
  std::vector<TargetCheck> checks;
};

using RunTable = std::map<Key, Entry>;

// The metrics of a run, or nullptr if it did not run.
inline const Metrics* find_metrics(const RunTable& runs, const Key& key) {
  const auto it = runs.find(key);
  return it == runs.end() ? nullptr : &it->second.result.metrics;
}

// "diverged", "fault", "–" (not run) or the index with its unit.
inline std::string cell(const RunTable& runs, const Key& key, const std::string& index) {
  const Metrics* m = find_metrics(runs, key);
  if (m == nullptr) return "–";
  if (m->diverged) return "diverged";
  if (!m->fault.empty()) return "fault";
  if (index == "e_m") return nanometres(m->e_m_nm);
  if (index == "l2") return nanometres(m->l2_nm);
  return fixed(m->sat_u_m_v, 3) + " V";
}

}  // namespace nanoservo::sim::report
