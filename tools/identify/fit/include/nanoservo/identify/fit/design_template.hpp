#pragma once
// The template design file of `nanoservo identify` (--template, default
// tools/designs/paper-50hz.toml): its weights, bounds, reference and sampling are what the
// identified design keeps; the fit takes the loop's sampling and (40)'s α from it
// (tools/design/README.md, "Plant identification", outputs).
#include <filesystem>
#include <string>

#include "nanoservo/design/model/design_spec.hpp"
#include "nanoservo/identify/fit/plant_fit.hpp"

namespace nanoservo::identify {

struct DesignTemplate {
  std::filesystem::path path;
  std::string text;
  design::model::DesignSpec spec;
};

// Throws design::model::DesignInputError naming the file for a template `nanoservo design`
// would refuse.
[[nodiscard]] DesignTemplate read_design_template(const std::filesystem::path& path);
// The same from text (a built-in template); name stands for the file in messages.
[[nodiscard]] DesignTemplate design_template_from_text(const std::string& name,
                                                       const std::string& text);

// The fit's options for this template: T = 1/rate_hz, the computation delay of [sampling],
// α of [uncertainty]; the structure is the caller's.
[[nodiscard]] FitOptions fit_options_for(const DesignTemplate& t, const ModelStructure& structure);

// The template's text with [design] name and description, [plant] and [uncertainty]'s
// k0, alpha2, alpha1, alpha0 replaced by the fit's (the comments and every other key as they
// were). Only for the third-order plant of (31), the one design files take: FitRefused
// otherwise. The result is checked to parse as a design file.
[[nodiscard]] std::string identified_design_text(const DesignTemplate& t, const PlantFit& fit,
                                                 const std::string& frf_name);

}  // namespace nanoservo::identify
