#pragma once
// The files of an identification (tools/design/README.md, "Plant identification", outputs),
// written by `nanoservo identify` for --frf and for a run on a board alike:
//   frf.csv          the measurement, normalized (frf_csv.hpp)
//   fit.json         the fitted coefficients, intervals, residuals, coherence, W, excitation
//   identified.toml  the template design file with the fitted [plant] and [uncertainty]
//                    (third-order plants only: the form design files take)
//   bode.png         magnitude and phase as in Fig. 9: measurement, fit, the band |W|
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "nanoservo/identify/fit/design_template.hpp"
#include "nanoservo/identify/fit/frf_csv.hpp"
#include "nanoservo/identify/fit/plant_fit.hpp"

namespace nanoservo::identify {

[[nodiscard]] nlohmann::json fit_json(const FrfData& data, const PlantFit& fit,
                                      const std::string& template_name);

// Writes the files into dir, an existing directory (the caller's staging directory: nothing
// appears under --out until the caller commits it). Returns the names written. Throws
// FrfError for a file it cannot write and plot::PlotError when gnuplot fails.
std::vector<std::string> write_fit_outputs(const std::filesystem::path& dir, const FrfData& data,
                                           const PlantFit& fit, const DesignTemplate& design,
                                           const std::string& frf_name, bool plots);

}  // namespace nanoservo::identify
