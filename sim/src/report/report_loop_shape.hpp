#pragma once
// report.md's "Fig. 17 beside the paper's loop shape": table2-saturation (σ2 = 6.75 V) and
// table1-50hz run again with the generated paper_50hz_paper_shape controller (the printed K with
// its right-half-plane zero pair moved to −50 ± j314.8 rad/s, tools/design/README.md,
// "Paper-shape stand-in"; a comparison, never shipped), next to the report's own controller. It answers, from the runs, whether the missing
// divergence without antiwindup (the bounded orbit that
// Fig17.WithoutAntiwindupF32SettlesIntoABoundedOrbit asserts) is a property of the shipped
// design's larger margin (sim/README.md, "Fig. 17").
#include <string>
#include <vector>

#include "report_runs.hpp"

namespace nanoservo::sim::report {

inline constexpr const char* kPaperLoopShapeLabel = "paper loop shape";
inline constexpr const char* kPaperLoopShapeController = "paper_50hz_paper_shape";

struct LoopShapeRun {
  std::string scenario;
  std::string aw;
};

// The comparison runs, each in f32 and Q31 on the paper stage: 2 s each.
std::vector<LoopShapeRun> paper_loop_shape_runs();

// The section; `own_controller` names the report's controller for the comparison columns.
std::string paper_loop_shape_markdown(const RunTable& runs, const std::string& own_controller);

}  // namespace nanoservo::sim::report
