// `nanoservo bench`: the timing-budget benchmark. Runs the Cortex-M4F and Cortex-M3 benchmark
// images under QEMU with one trace line per executed instruction, counts the instructions of
// one control step per configuration, estimates cycles from the TRM timings, relates them to
// the 50 µs budget, and adds the host ns per step. Every number is measured in this run, except
// the robust step's "before" figures (kRobustStepBefore), stored from the commit before the
// ARMv7-M kernels; the kernels' before and after are both measured here.
#include <CLI/CLI.hpp>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "nanoservo/base/control_rate.hpp"
#include "nanoservo/bench_target/harmonic_steps.hpp"
#include "nanoservo/bench_target/host_step_benchmark.hpp"
#include "nanoservo/bench_target/image_run.hpp"
#include "subcommands.hpp"

namespace nanoservo::cli {

namespace {

namespace bt = nanoservo::bench_target;
namespace fs = std::filesystem;
using nlohmann::json;

struct Options {
  fs::path out;
  fs::path m4f_image = NANOSERVO_BENCH_DEFAULT_M4F_IMAGE;
  fs::path m3_image = NANOSERVO_BENCH_DEFAULT_M3_IMAGE;
  std::string qemu = "qemu-system-arm";
  std::string nm = "arm-none-eabi-nm";
  std::string objdump = "arm-none-eabi-objdump";
  std::vector<double> clocks_mhz{170.0, 150.0, 120.0, 100.0, 72.0, 48.0};
  double loop_rate_hz = static_cast<double>(kControlRateHz);
  unsigned refill_cycles = 2;
  unsigned flash_wait_states = 4;
  double host_min_time_s = 0.05;
  bool skip_host = false;
  bool quiet = false;
};

constexpr double kBudgetClockHz = 170.0e6;

// An executable path, or a name found on PATH (as the shell that runs it would look it up).
bool executable_found(const std::string& program) {
  if (program.find('/') != std::string::npos) return ::access(program.c_str(), X_OK) == 0;
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path != nullptr ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / program;
    if (fs::is_regular_file(candidate) && ::access(candidate.c_str(), X_OK) == 0) return true;
  }
  return false;
}

const bt::CaseResult* find_case(const bt::ImageResult& image, const std::string& numeric,
                                const std::string& aw, bool saturated) {
  for (const auto& c : image.cases)
    if (c.kind == "step" && c.numeric == numeric && c.aw == aw && c.saturated == saturated)
      return &c;
  return nullptr;
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

// Every option the run depends on, checked before anything is staged or run.
void check_options(const Options& o) {
  // !(x > 0) and isfinite also refuse NaN, which every comparison lets through.
  const auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  if (!positive(o.loop_rate_hz)) {
    throw UserError("--loop-rate " + fixed(o.loop_rate_hz, 1) + ": must be positive (Hz)");
  }
  if (o.refill_cycles < 1 || o.refill_cycles > 3)
    throw UserError("--refill-cycles: the TRM range is 1..3");
  if (o.flash_wait_states > 15)
    throw UserError("--flash-wait-states: FLASH_ACR LATENCY holds 0..15");
  for (double c : o.clocks_mhz)
    if (!positive(c)) throw UserError("--clocks " + fixed(c, 1) + ": must be positive (MHz)");
  if (!o.skip_host && !positive(o.host_min_time_s)) {
    throw UserError("--host-min-time " + fixed(o.host_min_time_s, 3) + ": must be positive (s)");
  }
  // A missing emulator failed after the output was staged, in a message that quoted the whole
  // QEMU command line and the hidden staging path.
  if (!executable_found(o.qemu)) {
    throw UserError("--qemu " + o.qemu + ": no such executable (on PATH or as a path)");
  }
}

// Each image runs about 45 s under QEMU's per-instruction trace: say what is running.
void progress(const Options& o, const std::string& line) {
  if (!o.quiet) std::fprintf(stderr, "bench: %s\n", line.c_str());
}

// Both benchmark images under QEMU, each with the zero-wait-state and the flash-miss cycle model.
std::vector<bt::ImageResult> run_images(const Options& o, const fs::path& scratch) {
  const bt::Tools tools{o.qemu, o.nm, o.objdump};
  const std::vector<bt::ImageSpec> specs{
      {"cortex-m4f", "mps2-an386", bt::Core::kCortexM4, o.m4f_image, "--m4f-image"},
      {"cortex-m3", "mps2-an385", bt::Core::kCortexM3, o.m3_image, "--m3-image"}};
  // Both images are checked before either runs, so a missing one fails at once.
  for (const auto& spec : specs) bt::require_image(spec);
  std::vector<bt::ImageResult> images;
  for (const auto& spec : specs) {
    progress(o, spec.target + " (" + spec.machine + "): " + spec.elf.string() +
                    " under QEMU, one trace line per instruction ...");
    const bt::CycleModel fast{spec.core, o.refill_cycles, 0};
    const bt::CycleModel miss{spec.core, o.refill_cycles, o.flash_wait_states};
    images.push_back(bt::run_image(spec, tools, fast, miss, scratch));
  }
  return images;
}

// The host's ns per step (Google Benchmark), none with --skip-host.
std::map<std::string, double> run_host_benchmark(const Options& o) {
  if (!o.skip_host)
    progress(o, "host: Google Benchmark, " + fixed(o.host_min_time_s, 3) + " s per case ...");
  return o.skip_host ? std::map<std::string, double>{} : bt::host_ns_per_step(o.host_min_time_s);
}

// bench.json's arrays and bench.txt's text, filled section by section.
struct BenchReport {
  json rows = json::array();
  json comparisons = json::array();
  json injected = json::array();
  json stages = json::array();
  json kernels = json::array();
  json steps = json::array();
  json harmonic = json::array();
  std::ostringstream table;
};

constexpr const char* kComparisonDefinition =
    "robust step = one noinline TrackingController<F32, layout of the benchmarked design>::step "
    "call (K, internal model, saturation, dead zone, theta1, theta2, signal stores, nonfinite "
    "probe, mode test, call/return), counted between the markers; compared with a plain "
    "df2T float32 cascade (5 vmul + 4 vadd per section in a loop over the sections, block size "
    "1, arm_biquad_cascade_df2T_f32 style, clean room) of as many sections as the robust step "
    "executes (K + internal model + theta1 + theta2), counted the same way. Both regions include "
    "reading their volatile inputs and writing the volatile result; the empty-region marker "
    "overhead is subtracted from both.";

void write_table_header(const std::vector<bt::ImageResult>& images, const Options& o,
                        std::ostringstream& table) {
  const double budget_cycles_170 = kBudgetClockHz / o.loop_rate_hz;
  table << "nanoservo bench: instructions per control step (QEMU "
        << "-singlestep -d exec,nochain"
        << ", exact dynamic count), cycles estimated from the Cortex-M3/M4 TRM timings\n";
  table << "controller: " << images.front().controller << "; loop " << fixed(o.loop_rate_hz, 0)
        << " Hz, budget " << fixed(1.0e6 / o.loop_rate_hz, 1)
        << " us = " << fixed(budget_cycles_170, 0) << " cycles at 170 MHz\n\n";
  table << std::left << std::setw(11) << "target" << std::setw(5) << "num" << std::setw(8) << "aw"
        << std::right << std::setw(8) << "instr" << std::setw(8) << "sat" << std::setw(7) << "const"
        << std::setw(9) << "cycles" << std::setw(10) << "cyc+WS" << std::setw(9) << "%@170"
        << std::setw(12) << "max kHz" << std::setw(8) << "code B" << std::setw(8) << "stack"
        << std::setw(8) << "static"
        << "\n";
}

// One configuration's row and table line: the larger of the unsaturated and the saturated
// step's cycles against the budget.
void add_budget_row(const bt::ImageResult& image, const std::string& numeric, const std::string& aw,
                    const Options& o, BenchReport& r) {
  const double budget_cycles_170 = kBudgetClockHz / o.loop_rate_hz;
  json& rows = r.rows;
  std::ostringstream& table = r.table;
  const auto* unsat = find_case(image, numeric, aw, false);
  const auto* sat = find_case(image, numeric, aw, true);
  if (unsat == nullptr || sat == nullptr) {
    throw std::runtime_error(image.spec.target + ": missing case " + numeric + "/" + aw);
  }
  const std::uint64_t cycles = std::max(unsat->cycles, sat->cycles);
  const std::uint64_t cycles_miss = std::max(unsat->cycles_flash_miss, sat->cycles_flash_miss);
  json budget = json::object();
  for (double mhz : o.clocks_mhz)
    budget[fixed(mhz, 0) + "MHz"] =
        100.0 * static_cast<double>(cycles) * o.loop_rate_hz / (mhz * 1.0e6);
  // 50% headroom: the step may use at most half of the period.
  const double max_rate_hz = 0.5 * kBudgetClockHz / static_cast<double>(cycles);
  json row = {
      {"target", image.spec.target},
      {"machine", image.spec.machine},
      {"numeric", numeric},
      {"aw", aw},
      {"instructions_per_step", unsat->instructions},
      {"instructions_per_step_saturated", sat->instructions},
      {"constant_instruction_count", unsat->instructions == sat->instructions},
      {"saturated_case_saturated", sat->output_saturated},
      {"unsaturated_case_unsaturated", !unsat->output_saturated},
      {"est_cycles_per_step", cycles},
      {"est_cycles_per_step_flash_miss", cycles_miss},
      {"budget_pct_at_170mhz", 100.0 * static_cast<double>(cycles) / budget_cycles_170},
      {"budget_pct_at_170mhz_flash_miss",
       100.0 * static_cast<double>(cycles_miss) / budget_cycles_170},
      {"budget_pct_by_clock", budget},
      {"max_loop_rate_hz_50pct_headroom_at_170mhz", max_rate_hz},
      {"code_bytes", unsat->code_bytes},
      {"stack_bytes_robust_step",
       image.figures.count("stack " + numeric) ? image.figures.at("stack " + numeric) : 0U},
      {"static_ram_bytes",
       image.figures.count("static " + numeric) ? image.figures.at("static " + numeric) : 0U},
      {"host_ns_per_step", nullptr}};
  rows.push_back(row);
  table << std::left << std::setw(11) << image.spec.target << std::setw(5) << numeric
        << std::setw(8) << aw << std::right << std::setw(8) << unsat->instructions << std::setw(8)
        << sat->instructions << std::setw(7)
        << (unsat->instructions == sat->instructions ? "yes" : "NO") << std::setw(9) << cycles
        << std::setw(10) << cycles_miss << std::setw(9)
        << fixed(100.0 * static_cast<double>(cycles) / budget_cycles_170, 2) << std::setw(12)
        << fixed(max_rate_hz / 1000.0, 1) << std::setw(8) << unsat->code_bytes << std::setw(8)
        << row["stack_bytes_robust_step"].get<std::uint32_t>() << std::setw(8)
        << row["static_ram_bytes"].get<std::uint32_t>() << "\n";
}

// The plain cascades the image ran for comparison, each with its count on a saturating input.
void add_cascade_comparisons(const bt::ImageResult& image, json& comparisons) {
  for (const auto& c : image.cases) {
    if (c.kind != "cascade" || c.saturated) continue;
    const bt::CaseResult* large = nullptr;
    for (const auto& d : image.cases)
      if (d.kind == "cascade" && d.saturated && d.numeric == c.numeric && d.sections == c.sections)
        large = &d;
    comparisons.push_back({{"target", image.spec.target},
                           {"kernel", c.numeric},
                           {"sections", c.sections},
                           {"instructions_per_step", c.instructions},
                           {"instructions_per_step_large_input", large ? large->instructions : 0U},
                           {"est_cycles_per_step", c.cycles},
                           {"code_bytes", c.code_bytes}});
  }
}

void add_budget_rows(const std::vector<bt::ImageResult>& images, const Options& o, BenchReport& r) {
  for (const auto& image : images) {
    for (const std::string numeric : {"f32", "q31"}) {
      for (const std::string aw : {"none", "wp", "robust", "adaptive"}) {
        add_budget_row(image, numeric, aw, o, r);
      }
    }
    add_cascade_comparisons(image, r.comparisons);
  }
}

// The robust step with a test signal injected ahead of the saturation (step(r, y, d), the
// paper's interference): its own rows, so the plain rows above stay the budget figures.
void add_injected_steps(const std::vector<bt::ImageResult>& images, BenchReport& r) {
  json& injected = r.injected;
  std::ostringstream& table = r.table;
  for (const auto& image : images) {
    for (const std::string numeric : {"f32", "q31"}) {
      const auto* unsat = find_case(image, numeric, "robust+d", false);
      const auto* sat = find_case(image, numeric, "robust+d", true);
      const auto* plain = find_case(image, numeric, "robust", false);
      if (unsat == nullptr || sat == nullptr || plain == nullptr) {
        throw std::runtime_error(image.spec.target + ": missing case " + numeric + "/robust+d");
      }
      injected.push_back({{"target", image.spec.target},
                          {"numeric", numeric},
                          {"aw", "robust"},
                          {"instructions_per_step", unsat->instructions},
                          {"instructions_per_step_saturated", sat->instructions},
                          {"constant_instruction_count", unsat->instructions == sat->instructions},
                          {"saturated_case_saturated", sat->output_saturated},
                          {"unsaturated_case_unsaturated", !unsat->output_saturated},
                          {"plain_step_instructions", plain->instructions},
                          {"est_cycles_per_step", std::max(unsat->cycles, sat->cycles)}});
    }
  }
  table << "\nrobust step with a test signal injected ahead of the saturation, step(r, y, d) "
           "(d read from a volatile; the generator's own cost is the injection_pulse stage):\n";
  for (const auto& row : injected) {
    table << "  " << std::left << std::setw(11) << row["target"].get<std::string>() << std::setw(5)
          << row["numeric"].get<std::string>() << std::right << std::setw(6)
          << row["instructions_per_step"].get<std::uint64_t>() << " instructions ("
          << row["instructions_per_step_saturated"].get<std::uint64_t>()
          << " saturated), plain step " << row["plain_step_instructions"].get<std::uint64_t>()
          << "\n";
  }
}

// Per-stage counts (each block of the step alone, and one section of each kind alone; every
// stage region also reads a volatile input and writes a volatile sink).
void add_stages(const std::vector<bt::ImageResult>& images, BenchReport& r) {
  json& stages = r.stages;
  std::ostringstream& table = r.table;
  for (const auto& image : images) {
    for (const auto& c : image.cases) {
      if (c.kind != "stage") continue;
      stages.push_back({{"target", image.spec.target},
                        {"stage", c.numeric},
                        {"sections", c.sections},
                        {"instructions", c.instructions}});
    }
  }
  if (!stages.empty()) {
    table << "\nper stage (stand-alone, incl. ~2 instructions of volatile input/output):\n";
    for (const auto& st : stages) {
      table << "  " << std::left << std::setw(11) << st["target"].get<std::string>()
            << std::setw(22) << st["stage"].get<std::string>() << std::right << std::setw(2)
            << st["sections"].get<unsigned>() << " sections: " << std::setw(5)
            << st["instructions"].get<std::uint64_t>() << " instructions\n";
    }
  }
}

const bt::CaseResult* find_stage(const bt::ImageResult& image, const std::string& name) {
  for (const auto& c : image.cases)
    if (c.kind == "stage" && c.numeric == name) return &c;
  return nullptr;
}

// A biquad's cost inside an unrolled cascade: three biquads minus one, halved (the stage's fixed
// cost, volatile I/O and call overhead, cancels).
double biquad_in_cascade(const bt::ImageResult& image, const std::string& prefix) {
  const auto* one = find_stage(image, prefix + "section_biquad");
  const auto* three = find_stage(image, prefix + "three_biquads");
  if (one == nullptr || three == nullptr) return 0.0;
  return 0.5 * (static_cast<double>(three->instructions) - static_cast<double>(one->instructions));
}

// Each stage and section with the firmware's kernels ("after") and the reference kernels
// ("before", hal/boards/mps2/bench/reference_stage.hpp), both measured in this run.
void add_kernel_comparison(const std::vector<bt::ImageResult>& images, BenchReport& r) {
  const std::vector<std::string> names{"k",
                                       "internal_model",
                                       "theta1",
                                       "theta2",
                                       "theta2_wp",
                                       "section_biquad",
                                       "section_delta1",
                                       "section_delta2",
                                       "three_biquads"};
  r.table << "\nkernels before (portable C++ reference) and after (firmware kernels), same run; "
             "biquad in cascade = (three biquads - one) / 2:\n";
  for (const auto& image : images) {
    for (const std::string numeric : {"f32", "q31"}) {
      for (const auto& name : names) {
        const auto* after = find_stage(image, numeric + "_" + name);
        const auto* before = find_stage(image, numeric + "_ref_" + name);
        if (after == nullptr || before == nullptr) continue;
        const double ratio =
            static_cast<double>(after->instructions) / static_cast<double>(before->instructions);
        r.kernels.push_back({{"target", image.spec.target},
                             {"numeric", numeric},
                             {"stage", name},
                             {"sections", after->sections},
                             {"instructions_before", before->instructions},
                             {"instructions_after", after->instructions},
                             {"ratio_after_to_before", ratio}});
        r.table << "  " << std::left << std::setw(11) << image.spec.target << std::setw(5)
                << numeric << std::setw(16) << name << std::right << std::setw(2) << after->sections
                << " sections: " << std::setw(5) << before->instructions << " -> " << std::setw(5)
                << after->instructions << " (x" << fixed(ratio, 2) << ")\n";
      }
      const double before = biquad_in_cascade(image, numeric + "_ref_");
      const double after = biquad_in_cascade(image, numeric + "_");
      if (before > 0.0 && after > 0.0) {
        r.kernels.push_back({{"target", image.spec.target},
                             {"numeric", numeric},
                             {"stage", "biquad_in_cascade"},
                             {"sections", 1},
                             {"instructions_before", before},
                             {"instructions_after", after},
                             {"ratio_after_to_before", after / before}});
        r.table << "  " << std::left << std::setw(11) << image.spec.target << std::setw(5)
                << numeric << std::setw(16) << "biquad in casc." << std::right
                << " 1 sections: " << std::setw(5) << fixed(before, 1) << " -> " << std::setw(5)
                << fixed(after, 1) << " (x" << fixed(after / before, 2) << ")\n";
      }
    }
  }
}

// The robust step before this kernel set (measured by this tool at commit 37b46a0, paper_50hz,
// the same images' sources otherwise) and now, each against the CMSIS-style cascade of the same
// section count measured in this run. The only stored figures of the report.
struct StepBaseline {
  const char* target;
  const char* numeric;
  std::uint64_t instructions;
};
constexpr std::array<StepBaseline, 4> kRobustStepBefore{{{"cortex-m4f", "f32", 337},
                                                         {"cortex-m4f", "q31", 1740},
                                                         {"cortex-m3", "f32", 6449},
                                                         {"cortex-m3", "q31", 1770}}};

std::uint64_t cascade_count(const bt::ImageResult& image, const std::string& kernel,
                            unsigned sections) {
  for (const auto& c : image.cases)
    if (c.kind == "cascade" && !c.saturated && c.numeric == kernel && c.sections == sections)
      return c.instructions;
  return 0;
}

void add_step_before_after(const std::vector<bt::ImageResult>& images, BenchReport& r) {
  r.table << "\nrobust step before (37b46a0, stored) and after (this run), and against the "
             "CMSIS-style cascade of as many sections (this run):\n";
  for (const auto& image : images) {
    const unsigned sections =
        image.figures.count("comparison_sections") ? image.figures.at("comparison_sections") : 0;
    for (const auto& b : kRobustStepBefore) {
      if (image.spec.target != b.target) continue;
      const std::string numeric = b.numeric;
      const auto* now = find_case(image, numeric, "robust", false);
      const std::uint64_t cascade =
          cascade_count(image, numeric == "f32" ? "df2t_f32" : "df1_32x64_q31", sections);
      if (now == nullptr || cascade == 0) continue;
      const double c = static_cast<double>(cascade);
      r.steps.push_back(
          {{"target", image.spec.target},
           {"numeric", numeric},
           {"aw", "robust"},
           {"instructions_before", b.instructions},
           {"instructions_after", now->instructions},
           {"cmsis_style_cascade_sections", sections},
           {"cmsis_style_cascade_instructions", cascade},
           {"ratio_before_to_cmsis_style", static_cast<double>(b.instructions) / c},
           {"ratio_after_to_cmsis_style", static_cast<double>(now->instructions) / c}});
      r.table << "  " << std::left << std::setw(11) << image.spec.target << std::setw(5) << numeric
              << std::right << std::setw(6) << b.instructions << " -> " << std::setw(5)
              << now->instructions << " instructions; CMSIS-style " << sections << " sections "
              << cascade << ": x" << fixed(static_cast<double>(b.instructions) / c, 2) << " -> x"
              << fixed(static_cast<double>(now->instructions) / c, 2) << "\n";
    }
  }
}

void add_host_rows(const std::map<std::string, double>& host, const Options& o, json& rows) {
  for (const std::string numeric : {"f32", "q31"}) {
    for (const std::string aw : {"none", "wp", "robust"}) {
      const auto found = host.find(numeric + "/" + aw);
      if (found == host.end()) continue;
      rows.push_back({{"target", "host"},
                      {"numeric", numeric},
                      {"aw", aw},
                      {"instructions_per_step", nullptr},
                      {"est_cycles_per_step", nullptr},
                      {"budget_pct_at_170mhz", nullptr},
                      {"host_ns_per_step", found->second},
                      {"host_budget_pct", 100.0 * found->second * 1.0e-9 * o.loop_rate_hz}});
    }
  }
}

void write_cascade_table(const json& comparisons, std::ostringstream& table) {
  table << "\nplain cascades for comparison (clean-room arm_biquad_cascade_df2T_f32 / "
           "arm_biquad_cas_df1_32x64_q31 style, block size 1):\n";
  for (const auto& c : comparisons) {
    table << "  " << std::left << std::setw(11) << c["target"].get<std::string>() << std::setw(15)
          << c["kernel"].get<std::string>() << std::right << std::setw(3)
          << c["sections"].get<unsigned>() << " sections: " << std::setw(5)
          << c["instructions_per_step"].get<std::uint64_t>() << " instructions ("
          << c["instructions_per_step_large_input"].get<std::uint64_t>()
          << " with saturating input), est. " << c["est_cycles_per_step"].get<std::uint64_t>()
          << " cycles\n";
  }
}

void write_host_table(const std::map<std::string, double>& host, std::ostringstream& table) {
  if (!host.empty()) {
    table << "\nhost (Google Benchmark, this machine):\n";
    for (const auto& [key, ns] : host)
      table << "  " << std::left << std::setw(12) << key << fixed(ns, 1) << " ns/step\n";
  }
}

// The cycle model's assumptions, and the instructions it has no timing for.
void write_assumptions(const std::vector<bt::ImageResult>& images, const Options& o,
                       std::ostringstream& table) {
  std::set<std::string> unknown;
  for (const auto& image : images)
    unknown.insert(image.unknown_mnemonics.begin(), image.unknown_mnemonics.end());
  table << "\nassumptions: zero-wait-state cycles (code in CCM SRAM or every fetch an ART "
           "accelerator hit); 'cyc+WS' adds "
        << o.flash_wait_states << " flash wait states to every taken branch (170 MHz, RM0440 "
        << "range 1 boost); pipeline refill P = " << o.refill_cycles
        << "; M3 long multiplies at their TRM maximum. max kHz: highest loop rate at which the "
           "step uses at most 50% of the period at 170 MHz. stack: measured by stack painting "
           "around one robust step. code B: sizes of the functions the step executed.\n";
  if (!unknown.empty()) {
    table << "unclassified instructions (counted as 1 cycle):";
    for (const auto& m : unknown) table << " " << m;
    table << "\n";
  }
}

json report_json(const std::vector<bt::ImageResult>& images, const Options& o,
                 const BenchReport& r) {
  json report = {
      {"method",
       "qemu-system-arm " +
           std::string(
               "-singlestep -d exec,nochain: one trace line per "
               "executed instruction, counted between the noinline markers bench_begin/bench_end, "
               "minus the empty-region overhead")},
      {"controller", images.front().controller},
      {"loop_rate_hz", o.loop_rate_hz},
      {"refill_cycles", o.refill_cycles},
      {"flash_wait_states", o.flash_wait_states},
      {"rows", r.rows},
      {"comparisons", r.comparisons},
      {"comparison_definition", kComparisonDefinition},
      {"stages", r.stages},
      {"kernels_before_after", r.kernels},
      {"robust_step_before_after", r.steps},
      {"injected_steps", r.injected},
      {"harmonic_steps", r.harmonic},
      {"marker_overhead_instructions",
       {{"cortex-m4f", images[0].calibration_instructions},
        {"cortex-m3", images[1].calibration_instructions}}}};
  return report;
}

// bench.json and bench.txt into the staged folder, then the folder into place.
void write_outputs(const json& report, const std::string& text, StagedOutputDir& out,
                   const Options& o) {
  {
    std::ofstream json_file(out.path("bench.json"));
    json_file << report.dump(2) << "\n";
    std::ofstream text_file(out.path("bench.txt"));
    text_file << text;
    if (!json_file || !text_file) throw UserError("--out " + o.out.string() + ": cannot write");
  }
  out.commit();
  std::fputs(text.c_str(), stdout);
  std::printf("\nwrote %s and %s\n", (o.out / "bench.json").string().c_str(),
              (o.out / "bench.txt").string().c_str());
}

void run(const Options& o) {
  check_options(o);
  StagedOutputDir out(o.out);
  const std::vector<bt::ImageResult> images = run_images(o, out.staging());
  const std::map<std::string, double> host = run_host_benchmark(o);
  BenchReport r;
  write_table_header(images, o, r.table);
  add_budget_rows(images, o, r);
  add_injected_steps(images, r);
  r.harmonic = bt::harmonic_steps(images, o.loop_rate_hz, kBudgetClockHz, r.table);
  r.table << "\ncomparison: " << kComparisonDefinition << "\n";
  add_stages(images, r);
  add_kernel_comparison(images, r);
  add_step_before_after(images, r);
  add_host_rows(host, o, r.rows);
  write_cascade_table(r.comparisons, r.table);
  write_host_table(host, r.table);
  write_assumptions(images, o, r.table);
  write_outputs(report_json(images, o, r), r.table.str(), out, o);
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto options = std::make_shared<Options>();
  CLI::App* bench = app.add_subcommand(
      "bench",
      "Timing budget: instructions per control step on Cortex-M4F/M3 (QEMU), cycle "
      "estimates, share of the loop period (50 us at the default --loop-rate 20000), host ns "
      "per step. Needs the bench images of the host build and qemu-system-arm; on bad input "
      "nothing is written and the exit code is 2.");
  bench->add_option("--out", options->out, "Directory for bench.json and bench.txt")->required();
  bench->add_option("--m4f-image", options->m4f_image, "Cortex-M4F benchmark image (.elf)")
      ->capture_default_str();
  bench->add_option("--m3-image", options->m3_image, "Cortex-M3 benchmark image (.elf)")
      ->capture_default_str();
  bench->add_option("--qemu", options->qemu, "qemu-system-arm executable")->capture_default_str();
  bench->add_option("--clocks", options->clocks_mhz, "Core clocks for the budget table, MHz")
      ->capture_default_str();
  bench->add_option("--loop-rate", options->loop_rate_hz, "Control loop rate, Hz")
      ->capture_default_str();
  bench
      ->add_option("--refill-cycles", options->refill_cycles,
                   "Pipeline refill P of a taken branch (TRM: 1..3)")
      ->capture_default_str();
  bench
      ->add_option("--flash-wait-states", options->flash_wait_states,
                   "Wait states added to each taken branch in the flash-miss estimate")
      ->capture_default_str();
  bench
      ->add_option("--host-min-time", options->host_min_time_s,
                   "Google Benchmark minimum time per host case, s")
      ->capture_default_str();
  bench->add_flag("--skip-host", options->skip_host, "Do not run the host benchmark");
  bench->add_flag("-q,--quiet", options->quiet, "No progress lines on stderr");
  bench->callback([options] {
    try {
      run(*options);
    } catch (const UserError&) {
      throw;
    } catch (const std::runtime_error& error) {
      throw UserError(std::string("bench: ") + error.what());
    }
  });
}

}  // namespace nanoservo::cli
