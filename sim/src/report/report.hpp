#pragma once
// `nanoservo sim --all`: every built-in scenario in every mode it lists, float32 and Q31, the
// paper stage and (where the scenario uses it) the stress stage; report.md puts the paper's
// Tables I and II beside the simulated figures, with the sweeps and every figure linked.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "controller_source.hpp"

namespace nanoservo::sim {

struct AllOptions {
  std::optional<std::filesystem::path> controller_dir;  // else the generated controllers
  bool plots = true;
  std::function<void(const std::string&)> progress;  // one line per run (stderr)
};

// Writes report.md, all.json and the per-run folders into `dir` (a staging directory).
// Returns the report text.
std::string run_all(const std::filesystem::path& dir, const AllOptions& options);

}  // namespace nanoservo::sim
