#pragma once
// Where the controller coefficients come from: the generated headers checked in under
// firmware/generated, one per design file of tools/designs and found by its name (paper_50hz,
// paper_5hz, ...) in the table of all of them (all_controllers.hpp), or DIR/controller.bin
// written by `nanoservo design --out DIR`, decoded and validated by the firmware's blob loader.
#include <filesystem>
#include <string>

#include "nanoservo/blob/coefficient_blob.hpp"

namespace nanoservo::sim {

struct ControllerSet {
  blob::CoefficientSet coefficients;
  std::string origin;  // for reports: "generated paper_50hz" or the blob path
};

// Throws ScenarioError when the named controller is not available in this build.
ControllerSet builtin_controller(const std::string& name);
// Throws ScenarioError naming the file and the blob problem.
ControllerSet load_controller_dir(const std::filesystem::path& dir);

}  // namespace nanoservo::sim
