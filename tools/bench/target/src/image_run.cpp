#include "nanoservo/bench_target/image_run.hpp"

#include <array>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "cli_support.hpp"
#include "nanoservo/bench_target/trace.hpp"

namespace nanoservo::bench_target {

namespace fs = std::filesystem;

std::string shell_quote(const std::string& text) {
  std::string quoted = "'";
  for (const char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::string run_command(const std::string& command, const std::string& what) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) throw std::runtime_error(what + ": cannot start: " + command);
  std::string output;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) output.append(buffer.data(), n);
  const int status = pclose(pipe);
  if (status != 0) {
    throw std::runtime_error(what + " failed (status " + std::to_string(status) + "): " + command +
                             "\n" + output.substr(0, 2000));
  }
  return output;
}

namespace {

const FunctionSymbol* function_at(const std::vector<FunctionSymbol>& symbols, std::uint32_t pc) {
  for (const FunctionSymbol& s : symbols)
    if (pc >= s.address && pc < s.address + s.size) return &s;
  return nullptr;
}

std::uint32_t find_symbol(const std::vector<FunctionSymbol>& symbols, const std::string& name,
                          const fs::path& elf) {
  for (const FunctionSymbol& s : symbols)
    if (s.name == name) return s.address;
  throw cli::UserError("image " + elf.string() + ": no symbol '" + name +
                       "' (not a nanoservo benchmark image?)");
}

// Functions a region ran, other than the one it returns to (the benchmark driver).
std::uint32_t code_bytes(const std::vector<std::uint32_t>& pcs,
                         const std::vector<FunctionSymbol>& symbols) {
  if (pcs.empty()) return 0;
  const FunctionSymbol* caller = function_at(symbols, pcs.front());
  std::set<const FunctionSymbol*> touched;
  for (const std::uint32_t pc : pcs) {
    const FunctionSymbol* f = function_at(symbols, pc);
    if (f != nullptr && f != caller) touched.insert(f);
  }
  std::uint32_t bytes = 0;
  for (const FunctionSymbol* f : touched) bytes += f->size;
  return bytes;
}

}  // namespace

void require_image(const ImageSpec& spec) {
  if (!fs::is_regular_file(spec.elf)) {
    throw cli::UserError(spec.option + " " + spec.elf.string() +
                         ": no such file (the host build makes the " + spec.target +
                         " image when arm-none-eabi-g++ is installed: tools/bench/target)");
  }
}

ImageResult run_image(const ImageSpec& spec, const Tools& tools, const CycleModel& fast,
                      const CycleModel& flash_miss, const fs::path& scratch) {
  require_image(spec);
  ImageResult result;
  result.spec = spec;

  std::istringstream nm_output(run_command(
      tools.nm + " -S -C --defined-only " + shell_quote(spec.elf.string()), "arm-none-eabi-nm"));
  const std::vector<FunctionSymbol> symbols = parse_function_symbols(nm_output);
  const std::uint32_t begin = find_symbol(symbols, "bench_begin", spec.elf);
  const std::uint32_t end = find_symbol(symbols, "bench_end", spec.elf);
  std::istringstream objdump_output(run_command(
      tools.objdump + " -d " + shell_quote(spec.elf.string()), "arm-none-eabi-objdump"));
  const auto disassembly = parse_disassembly(objdump_output);

  const fs::path log = scratch / (spec.target + "-exec.log");
  const std::string console =
      run_command("timeout 120 " + tools.qemu + " -M " + spec.machine +
                      " -nographic -monitor none -semihosting-config enable=on,target=native"
                      " -singlestep -d exec,nochain -D " +
                      shell_quote(log.string()) + " -kernel " + shell_quote(spec.elf.string()),
                  "qemu (" + spec.machine + ")");
  if (console.find("\nend\n") == std::string::npos) {
    throw std::runtime_error(spec.target + " benchmark image did not finish:\n" + console);
  }
  std::ifstream trace(log);
  const auto regions = regions_between_markers(trace, begin, end);
  trace.close();
  fs::remove(log);

  // Console: labels and figures.
  std::istringstream lines(console);
  std::string line;
  std::map<unsigned, CaseResult> labelled;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string first;
    words >> first;
    if (first == "bench") {
      std::getline(words, result.controller);
      if (!result.controller.empty() && result.controller.front() == ' ')
        result.controller.erase(0, 1);
    } else if (first == "case") {
      CaseResult c;
      std::string what;
      words >> c.id >> what;
      if (what == "calibration") continue;
      if (what == "stage") {
        c.kind = "stage";
        words >> c.numeric >> c.sections;
      } else if (what == "cascade") {
        std::string saturation;
        c.kind = "cascade";
        words >> c.numeric >> saturation >> c.sections;
        c.saturated = saturation == "sat";
      } else {
        std::string saturation, u_m, u_tilde;
        c.kind = "step";
        c.numeric = what;
        words >> c.aw >> saturation >> u_m >> u_tilde;
        c.saturated = saturation == "sat";
        c.output_saturated = std::stoul(u_tilde, nullptr, 16) != 0U;
      }
      labelled[c.id] = c;
    } else if (first == "stack" || first == "static" || first == "comparison_sections") {
      std::string format;
      std::uint32_t value = 0;
      if (first == "comparison_sections") {
        words >> value;
      } else {
        words >> format >> value;
      }
      result.figures[first + (format.empty() ? "" : " " + format)] = value;
    }
  }
  if (regions.size() != labelled.size() + 1) {
    throw std::runtime_error(spec.target + ": trace has " + std::to_string(regions.size()) +
                             " marker regions, console lists " +
                             std::to_string(labelled.size() + 1));
  }
  const auto calibration_fast = estimate_cycles(regions[0], end, disassembly, fast);
  const auto calibration_slow = estimate_cycles(regions[0], end, disassembly, flash_miss);
  result.calibration_instructions = regions[0].size();
  for (auto& [id, c] : labelled) {
    if (id >= regions.size()) throw std::runtime_error("case id out of range in console output");
    const auto& pcs = regions[id];
    const auto e_fast = estimate_cycles(pcs, end, disassembly, fast);
    const auto e_slow = estimate_cycles(pcs, end, disassembly, flash_miss);
    c.instructions = pcs.size() - regions[0].size();
    c.cycles = e_fast.cycles - calibration_fast.cycles;
    c.cycles_flash_miss = e_slow.cycles - calibration_slow.cycles;
    c.code_bytes = code_bytes(pcs, symbols);
    result.unknown_mnemonics.insert(e_fast.unknown_mnemonics.begin(),
                                    e_fast.unknown_mnemonics.end());
    result.cases.push_back(c);
  }
  return result;
}

}  // namespace nanoservo::bench_target
