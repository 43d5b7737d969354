// `nanoservo design FILE.toml --out DIR`: the whole design toolchain behind one command; and
// `nanoservo design --controller-table DESIGNS --out DIR`, the table of every design's header.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "cli_support.hpp"
#include "nanoservo/design/model/pipeline.hpp"
#include "nanoservo/design/model/report.hpp"
#include "nanoservo/design/realize/codegen.hpp"
#include "nanoservo/design/realize/controller_table.hpp"
#include "nanoservo/plot/plot.hpp"
#include "subcommands.hpp"

namespace nanoservo::cli {
namespace {

struct DesignOptions {
  std::string file;
  std::string controller_table;  // a directory of design files, instead of `file`
  std::string out;
  bool no_plots = false;
  bool quiet = false;
};

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw UserError("cannot write " + path.string());
}

void run(const DesignOptions& options) {
  namespace model = nanoservo::design::model;
  const auto progress = [&](const std::string& line) {
    if (!options.quiet) std::fprintf(stderr, "design: %s\n", line.c_str());
  };
  // The design takes about a second: an --out that cannot be written is refused before it.
  check_output_target(options.out);
  model::DesignResult result;
  try {
    const model::DesignSpec spec = model::parse_design_file(options.file);
    progress("read " + options.file + " (" + spec.name + ")");
    result = model::run_design(spec, progress);
  } catch (const model::DesignInputError& error) {
    throw UserError(error.what());
  }
  // Output only after the design was accepted; StagedOutputDir makes the directory appear whole.
  StagedOutputDir out(options.out);
  const nlohmann::json json = model::design_json(result);
  write_text(out.path("design.json"), json.dump(2) + "\n");
  write_text(out.path("controller.hpp"),
             nanoservo::design::realize::generate_header(result.realization, result.symbol));
  const std::vector<std::uint8_t> blob =
      nanoservo::design::realize::generate_blob(result.realization);
  {
    std::ofstream bin(out.path("controller.bin"), std::ios::binary);
    bin.write(reinterpret_cast<const char*>(blob.data()),
              static_cast<std::streamsize>(blob.size()));
    if (!bin) throw UserError("cannot write " + out.path("controller.bin").string());
  }
  if (!options.no_plots) {
    progress("plots (gnuplot)");
    try {
      (void)model::write_plots(result, out.staging());
    } catch (const nanoservo::plot::PlotError& error) {
      throw UserError(std::string("plots: ") + error.what());
    }
  }
  out.commit();
  const auto& loop = result.loop;
  std::printf(
      "%s: %s K%s, slowest mode %.1f rad/s, |S|max %.3f, bandwidth %.0f Hz, |S(2f)| %.3f, "
      "|S(3f)| %.3f, Q31 IM error %.3g mHz, max load %.0f g -> %s\n",
      result.spec.name.c_str(), result.stabilizer.method.c_str(),
      result.stabilizer.fallback ? " (FALLBACK)" : "", loop.slowest_pole_real_rad_s,
      loop.max_sensitivity, loop.bandwidth_hz, loop.s_at_2f, loop.s_at_3f,
      1e3 * result.realization.verify_q31.internal_model_error_hz,
      1e3 * result.robustness.max_stable_load_kg, options.out.c_str());
}

// The symbol a design file's header is generated and checked in under. The checked-in header is
// named after the file (tests/design-model/CMakeLists.txt) and its namespace after [design] name,
// so a file whose two differ would be listed under a header that does not exist.
std::string design_symbol(const std::filesystem::path& file) {
  namespace model = nanoservo::design::model;
  const std::string name = [&] {
    try {
      return model::parse_design_file(file).name;
    } catch (const model::DesignInputError& error) {
      throw UserError(error.what());
    }
  }();
  const std::string symbol = model::symbol_name(name);
  if (symbol != model::symbol_name(file.stem().string())) {
    throw UserError(file.string() + ": [design] name '" + name +
                    "' is not the file's name: the generated header is named after the file");
  }
  if (symbol + ".hpp" == nanoservo::design::realize::kControllerTableFile) {
    throw UserError(file.string() + ": [design] name '" + name + "' is the table's own header");
  }
  return symbol;
}

// Every design file (*.toml) in `dir`, by symbol; two files of one symbol are refused.
std::vector<std::string> design_symbols(const std::filesystem::path& dir) {
  std::error_code ec;
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && entry.path().extension() == ".toml") {
      files.push_back(entry.path());
    }
  }
  if (ec) throw UserError("--controller-table " + dir.string() + ": " + ec.message());
  if (files.empty()) {
    throw UserError("--controller-table " + dir.string() + ": no design file (*.toml) in it");
  }
  std::sort(files.begin(), files.end());
  std::vector<std::string> symbols;
  for (const std::filesystem::path& file : files) {
    const std::string symbol = design_symbol(file);
    if (std::find(symbols.begin(), symbols.end(), symbol) != symbols.end()) {
      throw UserError(file.string() + ": symbol '" + symbol + "' is another design file's too");
    }
    symbols.push_back(symbol);
  }
  return symbols;
}

// Writes DIR/all_controllers.hpp from the listing only: no design runs, so it takes no time and
// does not depend on any design's numerics (realize/controller_table.hpp).
void run_controller_table(const DesignOptions& options) {
  check_output_target(options.out);
  const std::vector<std::string> symbols = design_symbols(options.controller_table);
  StagedOutputDir out(options.out);
  write_text(out.path(nanoservo::design::realize::kControllerTableFile),
             nanoservo::design::realize::generate_controller_table(symbols));
  out.commit();
  std::printf("%zu designs of %s -> %s/%s\n", symbols.size(), options.controller_table.c_str(),
              options.out.c_str(), nanoservo::design::realize::kControllerTableFile);
}

}  // namespace

void add_design_command(CLI::App& app) {
  auto options = std::make_shared<DesignOptions>();
  CLI::App* cmd = app.add_subcommand(
      "design",
      "Design the robust antiwindup tracking controller from a design file (TOML).\n"
      "Validates the file, builds the internal-model units, checks the paper's printed K,\n"
      "designs the antiwindup filters (Popov, f(gamma, beta)), synthesizes the H-infinity\n"
      "stabilizer (or, if that fails in the discrete loop, falls back to the paper-shape K and\n"
      "says so), analyzes the discrete loop at the file's sample rate with the ZOH plant and\n"
      "the computation delay, certifies robustness over the load/resonance set, realizes and\n"
      "quantizes the sections (float32, Q31) and re-verifies them. Writes DIR/design.json,\n"
      "DIR/controller.hpp, DIR/controller.bin and PNG plots. With --controller-table DESIGNS\n"
      "instead of a file, writes DIR/all_controllers.hpp: the table of every design file's\n"
      "generated controller by name. On any error nothing is written and the exit code is 2.");
  CLI::Option* file =
      cmd->add_option("file", options->file, "design file, e.g. tools/designs/paper-50hz.toml");
  CLI::Option* table = cmd->add_option(
      "--controller-table", options->controller_table,
      "directory of design files, e.g. tools/designs: write the table of their generated "
      "headers (firmware/generated/nanoservo/generated/all_controllers.hpp) instead");
  file->excludes(table);
  cmd->add_option("--out", options->out,
                  "output directory (created if missing; each file written replaces the one of "
                  "the same name, other files stay)")
      ->required();
  cmd->add_flag("--no-plots", options->no_plots, "skip the gnuplot figures");
  cmd->add_flag("-q,--quiet", options->quiet, "no progress lines on stderr");
  cmd->callback([options, file, table] {
    if (table->count() > 0) return run_controller_table(*options);
    if (file->count() == 0)
      throw UserError("design: a design file or --controller-table is required");
    run(*options);
  });
}

}  // namespace nanoservo::cli
