#include "controller_source.hpp"

#include <fstream>
#include <iterator>
#include <vector>

#include "nanoservo/blob/describe_blob_error.hpp"
#include "scenario.hpp"

// The generated controllers (codegen.hpp), checked in under firmware/generated with the table of
// all of them (controller_table.hpp), which the design.generated tests regenerate and diff. Until
// a design is generated the program still builds, and asks for --controller instead.
#if __has_include("nanoservo/generated/all_controllers.hpp")
#include "nanoservo/generated/all_controllers.hpp"
#define NANOSERVO_SIM_HAVE_GENERATED 1
#endif

namespace nanoservo::sim {
namespace {

// The controller of that name in the generated table; false when the build has none of it.
bool generated_controller([[maybe_unused]] const std::string& name,
                          [[maybe_unused]] blob::CoefficientSet& coefficients) {
#ifdef NANOSERVO_SIM_HAVE_GENERATED
  for (const generated::GeneratedController& c : generated::kAllControllers) {
    if (name == c.name) {
      coefficients.f32 = *c.f32;
      coefficients.q31 = *c.q31;
      return true;
    }
  }
#endif
  return false;
}

}  // namespace

ControllerSet builtin_controller(const std::string& name) {
  ControllerSet set;
  set.origin = "generated " + name + " (firmware/generated/nanoservo/generated/" + name + ".hpp)";
  set.coefficients.has_f32 = true;
  set.coefficients.has_q31 = true;
  if (generated_controller(name, set.coefficients)) return set;
  throw ScenarioError("controller '" + name +
                      "' is not in this build: firmware/generated/nanoservo/generated/" + name +
                      ".hpp has not been generated yet; pass --controller DIR with a "
                      "DIR/controller.bin written by `nanoservo design --out DIR`");
}

ControllerSet load_controller_dir(const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / "controller.bin";
  // A directory of that name opens as a stream whose first read throws.
  if (std::filesystem::is_directory(file)) {
    throw ScenarioError("--controller " + dir.string() + ": " + file.string() +
                        " is a directory, not a controller blob");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ScenarioError("--controller " + dir.string() + ": cannot open " + file.string());
  const std::vector<char> raw((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
  std::vector<std::byte> bytes(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) bytes[i] = static_cast<std::byte>(raw[i]);
  ControllerSet set;
  const blob::BlobResult result = blob::decode_coefficient_blob(bytes, &set.coefficients);
  if (!result.ok()) {
    throw ScenarioError("--controller " + file.string() + ": " + blob::describe(result));
  }
  set.origin = file.string();
  return set;
}

}  // namespace nanoservo::sim
