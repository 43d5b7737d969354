#include "controller_source.hpp"

#include <fstream>
#include <iterator>
#include <vector>

#include "nanoservo/blob/describe_blob_error.hpp"
#include "scenario.hpp"

// The generated controllers (codegen.hpp): nanoservo::generated::<name>::kControllerF32
// and kControllerQ31, checked in under firmware/generated. Until a design is generated the
// program still builds, and asks for --controller instead.
#if __has_include("nanoservo/generated/paper_50hz.hpp")
#include "nanoservo/generated/paper_50hz.hpp"
#define NANOSERVO_SIM_HAVE_PAPER_50HZ 1
#endif
#if __has_include("nanoservo/generated/paper_5hz.hpp")
#include "nanoservo/generated/paper_5hz.hpp"
#define NANOSERVO_SIM_HAVE_PAPER_5HZ 1
#endif
#if __has_include("nanoservo/generated/paper_50hz_robust.hpp")
#include "nanoservo/generated/paper_50hz_robust.hpp"
#define NANOSERVO_SIM_HAVE_PAPER_50HZ_ROBUST 1
#endif
#if __has_include("nanoservo/generated/paper_50hz_paper_shape.hpp")
#include "nanoservo/generated/paper_50hz_paper_shape.hpp"
#define NANOSERVO_SIM_HAVE_PAPER_50HZ_PAPER_SHAPE 1
#endif
#if __has_include("nanoservo/generated/paper_50hz_optimized.hpp")
#include "nanoservo/generated/paper_50hz_optimized.hpp"
#define NANOSERVO_SIM_HAVE_PAPER_50HZ_OPTIMIZED 1
#endif

namespace nanoservo::sim {

ControllerSet builtin_controller(const std::string& name) {
  ControllerSet set;
  set.origin = "generated " + name + " (firmware/generated/nanoservo/generated/" + name + ".hpp)";
  set.coefficients.has_f32 = true;
  set.coefficients.has_q31 = true;
#ifdef NANOSERVO_SIM_HAVE_PAPER_50HZ
  if (name == "paper_50hz") {
    set.coefficients.f32 = generated::paper_50hz::kControllerF32;
    set.coefficients.q31 = generated::paper_50hz::kControllerQ31;
    return set;
  }
#endif
#ifdef NANOSERVO_SIM_HAVE_PAPER_5HZ
  if (name == "paper_5hz") {
    set.coefficients.f32 = generated::paper_5hz::kControllerF32;
    set.coefficients.q31 = generated::paper_5hz::kControllerQ31;
    return set;
  }
#endif
#ifdef NANOSERVO_SIM_HAVE_PAPER_50HZ_ROBUST
  if (name ==
      "paper_50hz_robust") {  // robust-mode stabilizer (tools/designs/paper-50hz-robust.toml)
    set.coefficients.f32 = generated::paper_50hz_robust::kControllerF32;
    set.coefficients.q31 = generated::paper_50hz_robust::kControllerQ31;
    return set;
  }
#endif
#ifdef NANOSERVO_SIM_HAVE_PAPER_50HZ_PAPER_SHAPE
  // The paper's loop shape, for comparison only (tools/designs/paper-50hz-paper-shape.toml).
  if (name == "paper_50hz_paper_shape") {
    set.coefficients.f32 = generated::paper_50hz_paper_shape::kControllerF32;
    set.coefficients.q31 = generated::paper_50hz_paper_shape::kControllerQ31;
    return set;
  }
#endif
#ifdef NANOSERVO_SIM_HAVE_PAPER_50HZ_OPTIMIZED
  // paper_50hz's K with the optimized θ̃1 (tools/designs/paper-50hz-optimized.toml).
  if (name == "paper_50hz_optimized") {
    set.coefficients.f32 = generated::paper_50hz_optimized::kControllerF32;
    set.coefficients.q31 = generated::paper_50hz_optimized::kControllerQ31;
    return set;
  }
#endif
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
