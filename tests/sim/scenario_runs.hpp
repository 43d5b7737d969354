#pragma once
// One built-in scenario case run in float32 and Q31 with its generated controller, as the
// tracking-target and pinned-figure tests need it. Each run's indices go to the test log.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "generated_controller.hpp"
#include "run.hpp"
#include "scenario.hpp"

namespace nanoservo::sim::testing {

struct Outcome {
  Metrics f32;
  Metrics q31;
  std::vector<TraceRow> f32_trace;  // filled only when asked for (keep_trace)
  std::vector<TraceRow> q31_trace;
};

// Runs `scenario` (its first case, or the case labelled `case_label`) in both formats; nullopt
// when this build has no generated design for it.
inline std::optional<Outcome> run_both(const Scenario& scenario, const std::string& aw,
                                       const std::string& stage = "",
                                       const std::string& case_label = "",
                                       bool keep_trace = false) {
  const std::optional<ControllerSet> controllers = generated_controller(scenario.controller);
  if (!controllers) return std::nullopt;
  const std::vector<CaseSpec> cases = scenario_cases(scenario);
  CaseSpec selected = cases.front();
  if (!case_label.empty()) {
    const auto it = std::find_if(cases.begin(), cases.end(),
                                 [&](const CaseSpec& c) { return c.label == case_label; });
    if (it == cases.end()) ADD_FAILURE() << scenario.name << " has no case " << case_label;
    if (it != cases.end()) selected = *it;
  }
  Outcome out;
  for (const std::string numeric : {"f32", "q31"}) {
    RunRequest request;
    request.aw = aw;
    request.numeric = numeric;
    request.stage_preset = stage;
    request.keep_trace = keep_trace;
    RunResult r = run_case(scenario, selected, request, *controllers);
    std::printf("%s [%s] aw=%s %s stage=%s: e_m %.1f nm, L2 %.1f nm, sat %.4f V%s%s%s\n",
                scenario.name.c_str(), selected.label.c_str(), aw.c_str(), numeric.c_str(),
                r.stage.preset.c_str(), r.metrics.e_m_nm, r.metrics.l2_nm, r.metrics.sat_u_m_v,
                r.metrics.diverged ? ", DIVERGED " : "", r.metrics.divergence.c_str(),
                r.metrics.fault.empty() ? "" : (", fault " + r.metrics.fault).c_str());
    const bool f32 = numeric == std::string("f32");
    (f32 ? out.f32 : out.q31) = r.metrics;
    (f32 ? out.f32_trace : out.q31_trace) = std::move(r.trace);
  }
  return out;
}

inline std::optional<Outcome> run_both(const std::string& name, const std::string& aw,
                                       const std::string& stage = "",
                                       const std::string& case_label = "") {
  return run_both(load_scenario(name), aw, stage, case_label);
}

}  // namespace nanoservo::sim::testing

// Declares `const Outcome& var`, the run_both(...) of the arguments, or ends the test
// (generated_controller.hpp: skipped, or failed under NANOSERVO_REQUIRE_ALL_TOOLS).
#define RUN_OR_SKIP(var, ...)                                                                  \
  const std::optional<::nanoservo::sim::testing::Outcome> var##_opt =                          \
      ::nanoservo::sim::testing::run_both(__VA_ARGS__);                                        \
  if (!var##_opt) NANOSERVO_SKIP_OR_FAIL() << "no generated controller in firmware/generated"; \
  const ::nanoservo::sim::testing::Outcome& var = *var##_opt
