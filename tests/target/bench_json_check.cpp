// Checks one claim on a bench.json written by `nanoservo bench` (see CMakeLists.txt). Every
// value checked was measured in that run; nothing here is a stored number except the limits the
// project sets (<= 400 and <= 280 instructions, not above the plain df2T cascade, a biquad in a
// cascade within 45 (Q31) and 16 (f32 on the M4F) instructions, the Q31 step below the
// CMSIS-style cascade; tools/design/README.md, "Acceptance bounds" and "MCU cost").
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace {

using nlohmann::json;
int failures = 0;

void expect(bool ok, const std::string& what) {
  if (!ok) {
    ++failures;
    std::fprintf(stderr, "FAILED: %s\n", what.c_str());
  }
}

const json* row(const json& report, const std::string& target, const std::string& numeric,
                const std::string& aw) {
  for (const json& r : report["rows"])
    if (r["target"] == target && r["numeric"] == numeric && r["aw"] == aw) return &r;
  return nullptr;
}

std::string name(const json& r) {
  return r["target"].get<std::string>() + " " + r["numeric"].get<std::string>() + " " +
         r["aw"].get<std::string>();
}

void check_structure(const json& report) {
  for (const std::string target : {"cortex-m4f", "cortex-m3"}) {
    for (const std::string numeric : {"f32", "q31"}) {
      std::uint64_t previous = 0;
      for (const std::string aw : {"none", "wp", "robust"}) {
        const json* r = row(report, target, numeric, aw);
        expect(r != nullptr, "row " + target + " " + numeric + " " + aw + " present");
        if (r == nullptr) continue;
        const auto instructions = (*r)["instructions_per_step"].get<std::uint64_t>();
        const auto cycles = (*r)["est_cycles_per_step"].get<std::uint64_t>();
        expect(instructions > 50, name(*r) + ": a control step executes more than 50 instructions");
        // Every instruction costs at least one cycle in the TRM tables.
        expect(cycles >= instructions, name(*r) + ": cycles >= instructions");
        expect((*r)["est_cycles_per_step_flash_miss"].get<std::uint64_t>() >= cycles,
               name(*r) + ": wait states only add cycles");
        const double pct = (*r)["budget_pct_at_170mhz"].get<double>();
        expect(std::abs(pct - 100.0 * static_cast<double>(cycles) / 8500.0) < 1e-9,
               name(*r) + ": budget share = cycles / 8500");
        expect((*r)["saturated_case_saturated"].get<bool>(),
               name(*r) + ": the saturated case drove u past the actuator bound");
        expect((*r)["unsaturated_case_unsaturated"].get<bool>(),
               name(*r) + ": the unsaturated case stayed inside the bounds");
        // W-P adds θ2_wp, robust adds θ1 and θ2: each mode executes strictly more.
        expect(instructions > previous, name(*r) + ": more work than the previous mode");
        previous = instructions;
        expect((*r)["code_bytes"].get<std::uint32_t>() > 0, name(*r) + ": code size measured");
        expect((*r)["stack_bytes_robust_step"].get<std::uint32_t>() > 0,
               name(*r) + ": stack measured");
        expect((*r)["static_ram_bytes"].get<std::uint32_t>() > 0,
               name(*r) + ": static RAM measured");
      }
    }
  }
  // The adaptive mode (tools/design/README.md, "Adaptive internal-model control") runs W-P's
  // θ2_wp, a second G_m and the estimator: more than W-P, measured on both cores and formats.
  for (const std::string target : {"cortex-m4f", "cortex-m3"}) {
    for (const std::string numeric : {"f32", "q31"}) {
      const json* a = row(report, target, numeric, "adaptive");
      const json* w = row(report, target, numeric, "wp");
      expect(a != nullptr, "row " + target + " " + numeric + " adaptive present");
      if (a == nullptr || w == nullptr) continue;
      expect((*a)["instructions_per_step"].get<std::uint64_t>() >
                 (*w)["instructions_per_step"].get<std::uint64_t>(),
             name(*a) + ": more work than W-P");
      expect((*a)["saturated_case_saturated"].get<bool>() &&
                 (*a)["unsaturated_case_unsaturated"].get<bool>(),
             name(*a) + ": both cases in their condition");
    }
  }
  int host_rows = 0;
  for (const json& r : report["rows"]) {
    if (r["target"] != "host") continue;
    ++host_rows;
    expect(r["host_ns_per_step"].get<double>() > 0.0, name(r) + ": host time measured");
  }
  expect(host_rows == 6, "six host rows (f32/q31 x none/wp/robust)");
  expect(!report["comparisons"].empty(), "comparison cascades measured");
}

void check_constant_time(const json& report, const std::string& target,
                         const std::string& numeric) {
  for (const std::string aw : {"none", "wp", "robust", "adaptive"}) {
    const json* r = row(report, target, numeric, aw);
    expect(r != nullptr, "row present");
    if (r == nullptr) continue;
    expect((*r)["instructions_per_step"] == (*r)["instructions_per_step_saturated"],
           name(*r) + ": same instruction count saturated (" +
               (*r)["instructions_per_step_saturated"].dump() + ") and unsaturated (" +
               (*r)["instructions_per_step"].dump() + ")");
  }
}

// The robust step with an injected test signal (injected_steps): measured for both cores and
// formats, the (un)saturated conditions held, and constant time where the plain step is
// (hardware float on the M4F, Q31 on both; soft-float f32 on the M3 is data-dependent libgcc).
void check_injected(const json& report) {
  int found = 0;
  for (const json& r : report["injected_steps"]) {
    ++found;
    const std::string what = name(r) + "+d";
    expect(r["saturated_case_saturated"].get<bool>(), what + ": the saturated case saturated");
    expect(r["unsaturated_case_unsaturated"].get<bool>(), what + ": the unsaturated case did not");
    const bool soft_float = r["target"] == "cortex-m3" && r["numeric"] == "f32";
    if (!soft_float) {
      expect(r["instructions_per_step"] == r["instructions_per_step_saturated"],
             what + ": same count saturated (" + r["instructions_per_step_saturated"].dump() +
                 ") and unsaturated (" + r["instructions_per_step"].dump() + ")");
    }
    expect(r["instructions_per_step"].get<std::uint64_t>() > 50, what + ": measured");
  }
  expect(found == 4, "four injected rows (cortex-m4f/cortex-m3 x f32/q31)");
}

// The injection generator costs the same in its delay, inside a pulse and between pulses
// (hardware float on the M4F, Q31 on both cores; soft-float f32 on the M3 is libgcc).
void check_injection_constant_time(const json& report) {
  for (const std::string target : {"cortex-m4f", "cortex-m3"}) {
    for (const std::string numeric : {"f32", "q31"}) {
      if (target == "cortex-m3" && numeric == "f32") continue;
      std::vector<std::uint64_t> counts;
      for (const std::string where : {"_delay", "_pulse", "_gap"}) {
        for (const json& st : report["stages"]) {
          if (st["target"] == target && st["stage"] == "injection_pulse_" + numeric + where) {
            counts.push_back(st["instructions"].get<std::uint64_t>());
          }
        }
      }
      const std::string what = target + " injection generator " + numeric;
      expect(counts.size() == 3, what + ": delay, pulse and gap measured");
      if (counts.size() == 3) {
        expect(counts[0] == counts[1] && counts[1] == counts[2],
               what + ": same count in the delay (" + std::to_string(counts[0]) +
                   "), in a pulse (" + std::to_string(counts[1]) + ") and between pulses (" +
                   std::to_string(counts[2]) + ")");
      }
    }
  }
}

const json* kernel(const json& report, const std::string& target, const std::string& numeric,
                   const std::string& stage) {
  for (const json& k : report["kernels_before_after"])
    if (k["target"] == target && k["numeric"] == numeric && k["stage"] == stage) return &k;
  return nullptr;
}

// Every stage and section was measured with both kernel forms on both cores, and no Q31 stage
// got slower (the M3's soft-float f32 runs the same C++ in both forms and is not compared).
void check_kernels_before_after(const json& report) {
  for (const std::string target : {"cortex-m4f", "cortex-m3"}) {
    for (const std::string numeric : {"f32", "q31"}) {
      for (const std::string stage : {"k", "internal_model", "theta1", "theta2", "section_biquad",
                                      "section_delta1", "section_delta2", "biquad_in_cascade"}) {
        const json* k = kernel(report, target, numeric, stage);
        const std::string what = target + " " + numeric + " " + stage;
        expect(k != nullptr, what + ": before and after measured");
        if (k == nullptr || numeric == "f32") continue;
        expect((*k)["instructions_after"].get<double>() < (*k)["instructions_before"].get<double>(),
               what + ": fewer instructions after (" + (*k)["instructions_after"].dump() +
                   ") than before (" + (*k)["instructions_before"].dump() + ")");
      }
    }
  }
}

// A biquad inside an unrolled cascade costs at most `limit` instructions (tools/design/README.md,
// "MCU cost").
void check_biquad(const json& report, const std::string& target, const std::string& numeric,
                  double limit) {
  const json* k = kernel(report, target, numeric, "biquad_in_cascade");
  expect(k != nullptr, target + " " + numeric + ": biquad in cascade measured");
  if (k == nullptr) return;
  const double n = (*k)["instructions_after"].get<double>();
  expect(n <= limit, target + " " + numeric + " biquad in cascade: " + std::to_string(n) +
                         " <= " + std::to_string(limit) + " instructions");
}

// The robust Q31 step within its instruction bound on one core.
void check_robust_q31_within(const json& report, const std::string& target, std::uint64_t limit) {
  const json* r = row(report, target, "q31", "robust");
  expect(r != nullptr, target + " q31 robust row present");
  if (r == nullptr) return;
  const auto n = (*r)["instructions_per_step"].get<std::uint64_t>();
  expect(n <= limit, "robust q31 step on " + target + ": " + std::to_string(n) +
                         " <= " + std::to_string(limit) + " instructions");
}

// The robust Q31 step stays below the CMSIS-style DF1 32x64 cascade of as many sections.
void check_q31_below_cmsis_style(const json& report) {
  int found = 0;
  for (const json& st : report["robust_step_before_after"]) {
    if (st["numeric"] != "q31") continue;
    ++found;
    expect(st["instructions_after"].get<std::uint64_t>() <
               st["cmsis_style_cascade_instructions"].get<std::uint64_t>(),
           st["target"].get<std::string>() + " robust q31 step " + st["instructions_after"].dump() +
               " < CMSIS-style cascade " + st["cmsis_style_cascade_instructions"].dump());
  }
  expect(found == 2, "robust q31 step before/after on both cores");
}

// The multi-mode designs' robust step (tools/design/README.md, "Multi-mode internal model"):
// one, three and five internal-model pairs (float32 on the M4F, Q31 on both cores), constant
// time, each saturated case saturated, and on the M4F float32 step the three-pair design
// ({1, 2, 3}) within 10 % of the 50 µs period at 170 MHz.
void check_harmonic_steps(const json& report) {
  for (const std::string target : {"cortex-m4f", "cortex-m3"}) {
    for (const std::string numeric : {"f32", "q31"}) {
      if (target == "cortex-m3" && numeric == "f32") continue;
      int rows = 0;
      for (const json& r : report["harmonic_steps"]) {
        if (r["target"] != target || r["numeric"] != numeric) continue;
        const int pairs = 2 * rows + 1;
        ++rows;
        const std::string what = target + " " + numeric + " " +
                                 std::to_string(r["internal_model_pairs"].get<int>()) + " pairs";
        expect(r["internal_model_pairs"].get<int>() == pairs, what + ": rows in order 1, 3, 5");
        expect(r["saturated_case_saturated"].get<bool>(), what + ": saturated case saturated");
        expect(r["unsaturated_case_unsaturated"].get<bool>(), what + ": unsaturated case inside");
        expect(r["constant_instruction_count"].get<bool>(), what + ": constant time");
        if (target == "cortex-m4f" && numeric == "f32" && pairs == 3) {
          expect(r["budget_pct_at_170mhz"].get<double>() <= 10.0,
                 what + ": within 10 % of the 50 us period at 170 MHz");
        }
      }
      expect(rows == 3, target + " " + numeric + ": rows for 1, 3 and 5 pairs");
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s bench.json <check>\n", argv[0]);
    return 2;
  }
  std::ifstream in(argv[1]);
  if (!in) {
    std::fprintf(stderr, "%s: cannot open\n", argv[1]);
    return 2;
  }
  const json report = json::parse(in);
  const std::string check = argv[2];
  if (check == "structure") {
    check_structure(report);
  } else if (check == "harmonic_steps") {
    check_harmonic_steps(report);
  } else if (check == "injected_steps") {
    check_injected(report);
  } else if (check == "injection_constant_time") {
    check_injection_constant_time(report);
  } else if (check == "constant_time_f32_m4f") {
    check_constant_time(report, "cortex-m4f", "f32");
  } else if (check == "constant_time_q31") {
    check_constant_time(report, "cortex-m4f", "q31");
    check_constant_time(report, "cortex-m3", "q31");
  } else if (check == "kernels_before_after") {
    check_kernels_before_after(report);
  } else if (check == "q31_biquad_within_45") {
    check_biquad(report, "cortex-m3", "q31", 45.0);
    check_biquad(report, "cortex-m4f", "q31", 45.0);
  } else if (check == "f32_biquad_m4f_within_16") {
    check_biquad(report, "cortex-m4f", "f32", 16.0);
  } else if (check == "robust_q31_within_800") {
    check_robust_q31_within(report, "cortex-m3", 800);
    check_robust_q31_within(report, "cortex-m4f", 800);
  } else if (check == "robust_q31_below_cmsis_style") {
    check_q31_below_cmsis_style(report);
  } else if (check == "robust_f32_m4f_within_280" || check == "robust_f32_m4f_within_400" ||
             check == "robust_f32_m4f_not_above_df2t") {
    const json* r = row(report, "cortex-m4f", "f32", "robust");
    expect(r != nullptr, "row present");
    if (r != nullptr) {
      const auto n = (*r)["instructions_per_step"].get<std::uint64_t>();
      if (check == "robust_f32_m4f_within_400") {
        expect(n <= 400,
               "robust f32 step on Cortex-M4F: " + std::to_string(n) + " <= 400 instructions");
      } else if (check == "robust_f32_m4f_within_280") {
        expect(n <= 280,
               "robust f32 step on Cortex-M4F: " + std::to_string(n) + " <= 280 instructions");
      } else {
        std::uint64_t df2t = 0;
        unsigned sections = 0;
        for (const json& c : report["comparisons"]) {
          if (c["target"] == "cortex-m4f" && c["kernel"] == "df2t_f32" &&
              c["sections"].get<unsigned>() > sections) {
            // The comparison case with the step's own section count is the largest one.
            sections = c["sections"].get<unsigned>();
            df2t = c["instructions_per_step"].get<std::uint64_t>();
          }
        }
        expect(df2t > 0, "df2T comparison measured");
        expect(n <= df2t, "robust f32 step " + std::to_string(n) +
                              " instructions <= df2T cascade of " + std::to_string(sections) +
                              " sections, " + std::to_string(df2t));
      }
    }
  } else {
    std::fprintf(stderr, "unknown check %s\n", check.c_str());
    return 2;
  }
  return failures == 0 ? 0 : 1;
}
