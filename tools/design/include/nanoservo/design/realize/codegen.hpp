#pragma once
// Code generation from a ControllerRealization (README.md): a deterministic C++ header with
// constexpr ControllerF32 and ControllerQ31 tables, the versioned coefficient blob (runtime's
// serializer, blob/coefficient_blob.hpp, CRC-32), and the `blocks` description for design.json.
//
// DETERMINISM: the text depends on the realization only. Floats are written as C++ hexfloat
// literals (exact, round-trip by construction) followed by a %.9g comment; no timestamps, no
// paths, no locale. Same input -> byte-identical output (tests/design-realize/codegen_test.cpp).
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "nanoservo/design/realize/controller_realization.hpp"

namespace nanoservo::design::realize {

// `symbol` names the namespace of the tables: nanoservo::generated::<symbol>::kControllerF32 etc.
std::string generate_header(const ControllerRealization& r, const std::string& symbol);

// The blob (both formats). Throws std::runtime_error if the serializer refuses.
std::vector<std::uint8_t> generate_blob(const ControllerRealization& r);

// `blocks` and `quantized` for design.json: per block the stored-form discrete model (gain,
// zeros, poles, delay, firmware units), the signal wiring, and per section the plan (roots), the
// structure per format, the exact and the realized coefficients as doubles, the Q31 mantissas and
// exponents, the node full scale and the measured errors; `quantized` holds the per-format
// verification figures (stable, max_pole_radius, internal_model realized_hz, noise, ...).
nlohmann::json blocks_json(const ControllerRealization& r);
nlohmann::json quantized_json(const ControllerRealization& r);

// %.17g, or a string for non-finite values ("inf", "nan") so the JSON stays valid.
nlohmann::json json_number(double v);

}  // namespace nanoservo::design::realize
