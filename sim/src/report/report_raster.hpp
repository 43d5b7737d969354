#pragma once
// The report's raster-scan section: every built-in triangle scenario's scan indices (e_m and
// L2[e] over the central scan_fraction of each scan line; sim/README.md, "Triangle and raster
// references") in float32 and Q31 on each stage it ran on, beside the published repetitive
// control figure.
#include <string>

#include "report_runs.hpp"

namespace nanoservo::sim::report {

std::string raster_markdown(const RunTable& runs);

}  // namespace nanoservo::sim::report
