#pragma once
// design.json and the plots of `nanoservo design` (tools/design/README.md).
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "nanoservo/design/model/pipeline.hpp"

namespace nanoservo::design::model {

// Every key of the interface the other tools read (test Pipeline.DesignJsonHasEveryInterfaceKey),
// plus the paper comparisons and the blocks from realize.
[[nodiscard]] nlohmann::json design_json(const DesignResult& result);

// Writes the PNG plots into `dir`; returns their file names. Throws plot::PlotError.
std::vector<std::string> write_plots(const DesignResult& result, const std::filesystem::path& dir);

}  // namespace nanoservo::design::model
