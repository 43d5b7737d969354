#pragma once
// Rules (a) and (b) of the Q31 scaling, one block at a time (controller_realization.hpp,
// SCALING RULE and GAINS; realize/README.md, rule 4): every node's bound and power-of-two full
// scale, the gain moves toward the block output, the structure of every section in both formats,
// and the re-plans (split, gain nudge, gain section, re-pairing) that start an attempt over.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "loop_simulation.hpp"
#include "nanoservo/design/realize/controller_realization.hpp"

namespace nanoservo::design::realize::detail {

// The power of two at or above v (1 for v <= 0 and NaN): every full scale is one.
double pow2_ceil(double v);

// A figure in an error or refusal message (4 significant digits).
std::string fmt(double v);

// One attempt's figures from the double-precision reference runs of the unquantized loop.
struct AttemptBounds {
  std::vector<DoubleRunResult> runs;  // robust, W-P per start; runs[0]: robust, raised cosine
  std::array<std::vector<double>, 2> measurement_l1;  // (b) per node of K and internal model
  double measurement_bound_um = 0.0;                  // n_max of (b)
  double error_bound_um = 0.0;                        // K's input bound for (a) ...
  double error_bound_floor_um = 0.0;                  // ... and how far it may be halved
  double excess_bound_v = 0.0;                        // the θ blocks' ũ bound for (a) ...
  double excess_bound_floor_v = 0.0;                  // ... and how far it may be halved
  ControllerScaling scaling;
  std::array<double, 5> in_fs{};  // per block, firmware units
  std::array<double, 5> out_fs{};
};

// What the attempts share: the section plans, and per block the one-off re-plans made so far
// (its last section's gain was moved below its power of two; its unholdable real pair was
// re-paired, a full block).
struct Replan {
  std::array<BlockPlan, 5> plans;
  std::array<bool, 5> nudged{};
  std::array<bool, 5> paired_apart{};
  int attempt = 0;
};

// Scales block `b` into `rep`: its full scales, input bound and sections with both formats'
// structures. Returns true when it re-planned the block instead (the attempt starts over).
// Throws std::invalid_argument when the block's last section cannot fit the Q31 formats.
bool scale_block(std::size_t b, const AttemptBounds& bounds, const RealizationOptions& options,
                 Replan& replan, BlockReport& rep);

}  // namespace nanoservo::design::realize::detail
