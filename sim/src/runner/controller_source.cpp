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
#if __has_include("nanoservo/generated/paper_50hz_harmonic.hpp")
#include "nanoservo/generated/paper_50hz_harmonic.hpp"
#define NANOSERVO_SIM_HAVE_PAPER_50HZ_HARMONIC 1
#endif
#if __has_include("nanoservo/generated/paper_5hz_harmonic.hpp")
#include "nanoservo/generated/paper_5hz_harmonic.hpp"
#define NANOSERVO_SIM_HAVE_PAPER_5HZ_HARMONIC 1
#endif
// The raster scans' designs (tools/designs/raster-*.toml), checked in together.
#if __has_include("nanoservo/generated/raster_10hz.hpp")
#include "nanoservo/generated/raster_10hz.hpp"
#include "nanoservo/generated/raster_10hz_harmonic.hpp"
#include "nanoservo/generated/raster_25hz.hpp"
#include "nanoservo/generated/raster_25hz_harmonic.hpp"
#define NANOSERVO_SIM_HAVE_RASTER 1
#endif

namespace nanoservo::sim {
namespace {

// The raster scans' single- and harmonic-model designs at 10 and 25 Hz (raster-50hz runs
// paper_50hz and paper_50hz_harmonic); false for another name.
bool raster_controller([[maybe_unused]] const std::string& name,
                       [[maybe_unused]] ControllerSet& set) {
#ifdef NANOSERVO_SIM_HAVE_RASTER
  const auto take = [&](const ControllerF32& f32, const ControllerQ31& q31) {
    set.coefficients.f32 = f32;
    set.coefficients.q31 = q31;
    return true;
  };
  if (name == "raster_10hz") {
    return take(generated::raster_10hz::kControllerF32, generated::raster_10hz::kControllerQ31);
  }
  if (name == "raster_25hz") {
    return take(generated::raster_25hz::kControllerF32, generated::raster_25hz::kControllerQ31);
  }
  if (name == "raster_10hz_harmonic") {
    return take(generated::raster_10hz_harmonic::kControllerF32,
                generated::raster_10hz_harmonic::kControllerQ31);
  }
  if (name == "raster_25hz_harmonic") {
    return take(generated::raster_25hz_harmonic::kControllerF32,
                generated::raster_25hz_harmonic::kControllerQ31);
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
#ifdef NANOSERVO_SIM_HAVE_PAPER_50HZ_HARMONIC
  // The multi-mode internal model (tools/designs/paper-50hz-harmonic.toml, paper-5hz-harmonic).
  if (name == "paper_50hz_harmonic") {
    set.coefficients.f32 = generated::paper_50hz_harmonic::kControllerF32;
    set.coefficients.q31 = generated::paper_50hz_harmonic::kControllerQ31;
    return set;
  }
#endif
#ifdef NANOSERVO_SIM_HAVE_PAPER_5HZ_HARMONIC
  if (name == "paper_5hz_harmonic") {
    set.coefficients.f32 = generated::paper_5hz_harmonic::kControllerF32;
    set.coefficients.q31 = generated::paper_5hz_harmonic::kControllerQ31;
    return set;
  }
#endif
  if (raster_controller(name, set)) return set;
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
