#include "report_sweeps.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace nanoservo::sim::report {
namespace {

std::string stability_word(const LinearLoopCheck& c) {
  return c.stable ? "stable" : "**unstable**";
}

double resonance_hz(const CaseSpec& spec) {
  return std::sqrt(case_physics(spec).natural_frequency_squared()) / (2.0 * std::numbers::pi);
}

std::string grams(double g) {
  return fixed(g, 0) + " g";
}

const ModeReach* reach_of(const SweepSummary& s, const std::string& aw) {
  for (const ModeReach& m : s.modes) {
    if (m.aw == aw) return &m;
  }
  return nullptr;
}

// "up to 75 g" / "at no case" for a chain end, in loads.
std::string load_reach(const SweepSummary& s, int last) {
  return last < 0 ? std::string("at none of the loads")
                  : "up to " + grams(s.cases[static_cast<std::size_t>(last)].spec.load_g);
}

std::string case_reach(const SweepSummary& s, int last) {
  return last < 0 ? std::string("in none of the cases")
                  : "up to " + s.cases[static_cast<std::size_t>(last)].spec.label;
}

double sweep_max_load_g(const SweepSummary& s) {
  double g = 0.0;
  for (const SweepCase& c : s.cases) g = std::max(g, c.spec.load_g);
  return g;
}

bool reaches_last_case(const SweepSummary& s, int last) {
  return last >= 0 && static_cast<std::size_t>(last) + 1 == s.cases.size();
}

std::string range_sentence(const SweepSummary& s) {
  const LinearStabilityRange& r = s.range;
  std::string out;
  if (r.max_stable_load_g < 0.0) {
    out = "unstable at no load";
  } else if (r.max_stable_load_g + r.load_step_g > r.load_max_g + 1e-9) {
    out = "stable over the whole 0–" + grams(r.load_max_g) + " load grid";
  } else {
    out = "stable up to " + grams(r.max_stable_load_g) + " (" + fixed(r.load_step_g, 0) +
          " g grid; unstable at " + grams(r.max_stable_load_g + r.load_step_g) + ")";
  }
  out += " and for resonance scales " + fixed(r.stable_scale_min, 3) + "–" +
         fixed(r.stable_scale_max, 3) + " (" + fixed(r.scale_step, 3) + " grid over " +
         fixed(r.scale_min, 2) + "–" + fixed(r.scale_max, 2);
  if (r.stable_scale_min - r.scale_step >= r.scale_min - 1e-9) {
    out += "; unstable at " + fixed(r.stable_scale_min - r.scale_step, 3);
  }
  return out + ")";
}

std::string failure_sentence(const SweepSummary& s) {
  return "Runs (case × mode × format) that diverge or fault: " +
         std::to_string(s.linearly_unstable_runs_failed) + " of " +
         std::to_string(s.linearly_unstable_runs) + " on linearly unstable cases, " +
         std::to_string(s.linearly_stable_runs_failed) + " of " +
         std::to_string(s.linearly_stable_runs) + " on linearly stable ones";
}

// "W-P's L2 over the loads it stays bounded at: 387–572 nm".
std::string l2_span(const ModeReach& m) {
  if (m.l2_max_nm < 0.0) return "no bounded run";
  return fixed(m.l2_min_nm, 0) + "–" + fixed(m.l2_max_nm, 0) + " nm";
}

// The cases robust AW misses although the linear loop is stable, with their slowest mode.
std::string missed_but_stable(const SweepSummary& s, const ModeReach& m) {
  std::string out;
  for (std::size_t i = 0; i < s.cases.size(); ++i) {
    if (m.held[i] || !s.cases[i].linear_f32.stable) continue;
    out += (out.empty() ? "" : ", ") + s.cases[i].spec.label + " (" +
           fixed(s.cases[i].linear_f32.max_real_rad_s, 1) + " rad/s)";
  }
  return out;
}

}  // namespace

bool failed(const Metrics& m) {
  return m.diverged || !m.fault.empty();
}

bool holds_bounds(const Scenario& s, const Metrics& m) {
  if (failed(m)) return false;
  const TargetSpec& t = s.targets;
  return (!t.e_m_nm || m.e_m_nm <= *t.e_m_nm) && (!t.l2_nm || m.l2_nm <= *t.l2_nm) &&
         (!t.sat_u_m_v || m.sat_u_m_v <= *t.sat_u_m_v);
}

SweepSummary summarize_sweep(const Scenario& s, const ControllerSet& controller,
                             const std::string& controller_name, const RunTable& runs) {
  SweepSummary out;
  out.scenario = s.name;
  out.controller = controller_name;
  const LinearLoopSetup f32 = linear_loop_setup(s, "f32");
  const LinearLoopSetup q31 = linear_loop_setup(s, "q31");
  for (const CaseSpec& c : s.cases) {
    const stage::StagePhysics physics = case_physics(c);
    out.cases.push_back({c, check_linear_loop(controller, physics, f32),
                         controller.coefficients.has_q31
                             ? check_linear_loop(controller, physics, q31)
                             : LinearLoopCheck{}});
  }
  out.range = linear_stability_range(controller, f32);
  for (const std::string& aw : s.aw_modes) {
    ModeReach reach;
    reach.aw = aw;
    bool held_chain = true;
    bool bounded_chain = true;
    for (std::size_t i = 0; i < out.cases.size(); ++i) {
      const SweepCase& c = out.cases[i];
      for (const std::string numeric : {"f32", "q31"}) {
        const Metrics* m = find_metrics(runs, {s.name, c.spec.label, aw, numeric, "paper"});
        if (m == nullptr) continue;
        const bool stable =
            numeric == std::string("f32") ? c.linear_f32.stable : c.linear_q31.stable;
        (stable ? out.linearly_stable_runs : out.linearly_unstable_runs) += 1;
        if (failed(*m))
          (stable ? out.linearly_stable_runs_failed : out.linearly_unstable_runs_failed) += 1;
      }
      const Metrics* m = find_metrics(runs, {s.name, c.spec.label, aw, "f32", "paper"});
      const bool held = m != nullptr && holds_bounds(s, *m);
      const bool bounded = m != nullptr && !failed(*m);
      reach.cases_held += held ? 1 : 0;
      reach.held.push_back(held);
      if (bounded) {
        reach.l2_min_nm = reach.l2_max_nm < 0.0 ? m->l2_nm : std::min(reach.l2_min_nm, m->l2_nm);
        reach.l2_max_nm = std::max(reach.l2_max_nm, m->l2_nm);
      }
      held_chain = held_chain && held;
      bounded_chain = bounded_chain && bounded;
      if (held_chain) reach.last_held = static_cast<int>(i);
      if (bounded_chain) reach.last_bounded = static_cast<int>(i);
      if (m != nullptr && failed(*m) && reach.first_failed < 0)
        reach.first_failed = static_cast<int>(i);
    }
    out.modes.push_back(reach);
  }
  return out;
}

std::string sweep_markdown(const Scenario& s, const SweepSummary& summary, const RunTable& runs,
                           const std::string& heading) {
  std::ostringstream md;
  md << "\n## " << heading << "\n\n"
     << "Scenario `" << s.name << "`, controller " << summary.controller
     << ". The linear-loop columns are the design library's certificate for this controller's "
        "realized K and internal model (f32 / Q31 coefficients as shipped) with the ZOH of the "
        "case's stage, the one-sample delay, ũ = 0 (no saturation, so θ1 and θ2 idle: the same "
        "for every antiwindup mode) and no hysteresis; max Re is the largest ln|z|·fs over the "
        "closed-loop poles.\n\n"
     << "| case | resonance | aw | f32 e_m | f32 L2 | f32 sat[u]_m | q31 e_m | q31 L2 | q31 "
        "sat[u]_m | holds bounds (f32) | linear loop f32 / q31 | max Re (f32) | max \\|z\\| "
        "(f32) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const SweepCase& c : summary.cases) {
    for (const std::string& aw : s.aw_modes) {
      const Key f{s.name, c.spec.label, aw, "f32", "paper"};
      const Key q{s.name, c.spec.label, aw, "q31", "paper"};
      const Metrics* m = find_metrics(runs, f);
      md << "| " << c.spec.label << " | " << fixed(resonance_hz(c.spec), 1) << " Hz | " << aw
         << " | " << cell(runs, f, "e_m") << " | " << cell(runs, f, "l2") << " | "
         << cell(runs, f, "sat") << " | " << cell(runs, q, "e_m") << " | " << cell(runs, q, "l2")
         << " | " << cell(runs, q, "sat") << " | "
         << (m == nullptr          ? "–"
             : holds_bounds(s, *m) ? "yes"
                                   : "no")
         << " | " << stability_word(c.linear_f32) << " / " << stability_word(c.linear_q31) << " | "
         << fixed(c.linear_f32.max_real_rad_s, 1) << " rad/s | "
         << fixed(c.linear_f32.max_pole_radius, 6) << " |\n";
    }
  }
  md << "\nLargest case (in file order) up to which each mode holds";
  if (s.targets.e_m_nm) md << " e_m ≤ " << fixed(*s.targets.e_m_nm, 0) << " nm,";
  if (s.targets.l2_nm) md << " L2 ≤ " << fixed(*s.targets.l2_nm, 0) << " nm,";
  if (s.targets.sat_u_m_v) md << " sat[u]_m ≤ " << fixed(*s.targets.sat_u_m_v, 2) << " V";
  md << " without diverging (f32):";
  for (const ModeReach& r : summary.modes) {
    md << " " << r.aw << ": "
       << (r.last_held < 0 ? std::string("none of them")
                           : summary.cases[static_cast<std::size_t>(r.last_held)].spec.label)
       << " (" << r.cases_held << " of " << summary.cases.size() << " cases hold);";
  }
  md << "\nLargest case up to which each mode neither diverges nor faults (f32):";
  for (const ModeReach& r : summary.modes) {
    md << " " << r.aw << ": "
       << (r.last_bounded < 0 ? std::string("none of them")
                              : summary.cases[static_cast<std::size_t>(r.last_bounded)].spec.label)
       << ";";
  }
  md << "\nLinear certificate of this controller (f32 realization): " << range_sentence(summary)
     << ". " << failure_sentence(summary) << ".\n";
  return md.str();
}

std::string paper_claim_markdown(const SweepSummary& paper_load, const SweepSummary& robust_load,
                                 const SweepSummary& paper_parameters,
                                 const SweepSummary& robust_parameters) {
  const ModeReach* pr = reach_of(paper_load, "robust");
  const ModeReach* pw = reach_of(paper_load, "wp");
  const ModeReach* rr = reach_of(robust_load, "robust");
  const ModeReach* rw = reach_of(robust_load, "wp");
  const ModeReach* fr = reach_of(paper_parameters, "robust");
  const ModeReach* gr = reach_of(robust_parameters, "robust");
  if (!pr || !pw || !rr || !rw || !fr || !gr) return "";
  const double top = sweep_max_load_g(paper_load);
  const auto load_at = [](const SweepSummary& s, int i) {
    return grams(s.cases[static_cast<std::size_t>(i)].spec.load_g);
  };
  std::ostringstream md;
  md << "\n## The paper's claim: robust AW within the bounds up to 200 g, W-P fails above 150 g\n\n"
     << "From the runs above; \"holds\" means the Table II bounds of the scenario's [targets] in "
        "the f32 run, \"bounded\" no divergence and no fault, both over the unbroken chain of "
        "loads from 0 g.\n\n"
     << "- **Paper-weight design** (" << paper_load.controller << "): robust AW holds "
     << load_reach(paper_load, pr->last_held) << " and is bounded "
     << load_reach(paper_load, pr->last_bounded) << "; W-P holds "
     << load_reach(paper_load, pw->last_held) << " (L2 " << l2_span(*pw)
     << " where bounded) and is bounded " << load_reach(paper_load, pw->last_bounded)
     << ". Linear loop: " << range_sentence(paper_load) << ". " << failure_sentence(paper_load)
     << ".\n"
     << "- **Robust design** (" << robust_load.controller << "): robust AW holds "
     << load_reach(robust_load, rr->last_held) << " and is bounded "
     << load_reach(robust_load, rr->last_bounded) << "; W-P holds "
     << load_reach(robust_load, rw->last_held) << " (L2 " << l2_span(*rw) << ") and is bounded "
     << load_reach(robust_load, rw->last_bounded)
     << ". Linear loop: " << range_sentence(robust_load) << ". " << failure_sentence(robust_load)
     << ".\n"
     << "- **Fig. 14** (resonance and damping variations): robust AW holds "
     << case_reach(paper_parameters, fr->last_held) << " with " << paper_parameters.controller;
  const std::string missed = missed_but_stable(paper_parameters, *fr);
  if (!missed.empty()) {
    md << " and misses, with a stable linear loop (slowest closed-loop mode), " << missed;
  }
  md << "; it holds " << case_reach(robust_parameters, gr->last_held) << " with "
     << robust_parameters.controller << " (" << gr->cases_held << " of "
     << robust_parameters.cases.size() << " cases). " << failure_sentence(paper_parameters) << " ("
     << paper_parameters.controller << ").\n\n";

  const bool robust_claim_paper = reaches_last_case(paper_load, pr->last_held) && top >= 200.0;
  const bool robust_claim_robust = reaches_last_case(robust_load, rr->last_held) && top >= 200.0;
  // W-P bounded at every load up to 150 g and failing at a larger one.
  const auto wp_claim = [](const SweepSummary& s, const ModeReach& w) {
    return w.last_bounded >= 0 &&
           s.cases[static_cast<std::size_t>(w.last_bounded)].spec.load_g >= 150.0 &&
           w.first_failed >= 0 &&
           s.cases[static_cast<std::size_t>(w.first_failed)].spec.load_g > 150.0;
  };
  const bool all_unstable_fail =
      paper_load.linearly_unstable_runs > 0 &&
      paper_load.linearly_unstable_runs_failed == paper_load.linearly_unstable_runs;
  md << "**Verdict.** \"Robust AW within the bounds up to 200 g\" "
     << (robust_claim_paper ? "reproduces" : "does not reproduce")
     << " with the paper's loop shape and "
     << (robust_claim_robust ? "reproduces" : "does not reproduce")
     << " with the robust design. \"W-P fails above 150 g\" "
     << (wp_claim(paper_load, *pw) ? "reproduces" : "does not reproduce")
     << " with the paper's loop shape and "
     << (wp_claim(robust_load, *rw) ? "reproduces" : "does not reproduce")
     << " with the robust design.";
  if (!robust_claim_paper) {
    md << " With the paper's loop shape the limit is the linear loop, not the antiwindup: the "
          "loop with ũ = 0, where θ1 and θ2 carry nothing, is "
       << range_sentence(paper_load) << ", and no antiwindup scheme can hold a load beyond that";
    if (all_unstable_fail) md << "; every run on a linearly unstable load diverges or faults";
    if (pr->first_failed >= 0 && pw->first_failed >= 0) {
      md << (pr->first_failed == pw->first_failed
                 ? ", and both modes first fail at the same load ("
                 : ", and the modes first fail at different loads (")
         << "robust AW at " << load_at(paper_load, pr->first_failed) << ", W-P at "
         << load_at(paper_load, pw->first_failed) << ")";
    }
    md << ".";
    const std::string degraded = missed_but_stable(paper_load, *pr);
    if (!degraded.empty()) {
      md << " Robust AW also misses the bounds at " << degraded
         << " although the linear loop is still stable there (slowest closed-loop mode; at "
         << paper_load.cases.front().spec.label << ": "
         << fixed(paper_load.cases.front().linear_f32.max_real_rad_s, 1) << " rad/s).";
    }
  }
  if (robust_claim_robust) {
    md << " The robust design, whose linear loop is " << range_sentence(robust_load)
       << ", removes the failures: robust AW holds the bounds at every load of the sweep.";
    if (!wp_claim(robust_load, *rw) && rw->first_failed < 0) {
      md << " W-P never fails there either; it misses the bounds at "
         << robust_load.cases.size() - static_cast<std::size_t>(rw->cases_held) << " of "
         << robust_load.cases.size() << " loads (L2 " << l2_span(*rw) << " against robust AW's "
         << l2_span(*rr) << "): W-P is worse than robust AW, but no failure above 150 g appears.";
    }
  }
  md << "\n";
  return md.str();
}

}  // namespace nanoservo::sim::report
