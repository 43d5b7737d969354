#pragma once
// Runs one benchmark image under QEMU with the instruction trace on, and turns the trace into
// per-case instruction counts and cycle estimates.
#include <cstdint>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "nanoservo/bench_target/cycle_model.hpp"

namespace nanoservo::bench_target {

struct Tools {
  std::string qemu = "qemu-system-arm";
  std::string nm = "arm-none-eabi-nm";
  std::string objdump = "arm-none-eabi-objdump";
};

struct ImageSpec {
  std::string target;   // "cortex-m4f" or "cortex-m3"
  std::string machine;  // "mps2-an386" or "mps2-an385"
  Core core = Core::kCortexM4;
  std::filesystem::path elf;
  std::string option;  // the command-line flag that chose elf, for error messages
};

// One measured region, labelled from the console line the image printed for it.
struct CaseResult {
  unsigned id = 0;
  std::string kind;                // "step", "cascade" or "stage"
  std::string numeric;             // "f32" / "q31" (step), kernel name (cascade), stage name
  std::string aw;                  // "none" / "wp" / "robust" (step)
  bool saturated = false;          // the case's input drives the output into the actuator bound
  bool output_saturated = false;   // step: u_tilde != 0 as the image reported it
  unsigned sections = 0;           // cascade
  std::uint64_t instructions = 0;  // marker overhead subtracted
  std::uint64_t cycles = 0;        // zero-wait-state estimate, overhead subtracted
  std::uint64_t cycles_flash_miss = 0;
  std::uint32_t code_bytes = 0;  // sizes of the functions the region executed
};

struct ImageResult {
  ImageSpec spec;
  std::string controller;  // which coefficient tables the image ran
  std::vector<CaseResult> cases;
  std::map<std::string, std::uint32_t> figures;  // "stack f32", "static q31", ...
  std::uint64_t calibration_instructions = 0;
  std::set<std::string> unknown_mnemonics;
};

// Throws cli::UserError naming spec.option when spec.elf is not a file.
void require_image(const ImageSpec& spec);

// Throws cli::UserError (missing image or tool) or std::runtime_error (the run failed).
ImageResult run_image(const ImageSpec& spec, const Tools& tools, const CycleModel& fast,
                      const CycleModel& flash_miss, const std::filesystem::path& scratch);

// Runs a command, returns its standard output; throws if it cannot run or exits non-zero.
std::string run_command(const std::string& command, const std::string& what);
std::string shell_quote(const std::string& text);

}  // namespace nanoservo::bench_target
