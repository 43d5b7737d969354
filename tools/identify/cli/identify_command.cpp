// `nanoservo identify --frf FILE --out DIR`: a measured frequency response to a plant model,
// its uncertainty bound and a design file (tools/design/README.md, "Plant identification").
#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>

#include "cli_support.hpp"
#include "default_template.hpp"
#include "nanoservo/design/model/design_spec.hpp"
#include "nanoservo/identify/fit/fit_outputs.hpp"
#include "nanoservo/plot/plot.hpp"
#include "subcommands.hpp"

namespace nanoservo::cli {
namespace {

struct IdentifyOptions {
  std::string frf;
  std::string out;
  std::string template_file;
  int order = 3;
  std::optional<int> excess;  // default: the order (an all-pole plant)
  bool no_plots = false;
};

identify::DesignTemplate design_template(const IdentifyOptions& o) {
  if (o.template_file.empty()) {
    return identify::design_template_from_text(kDefaultTemplateName, kDefaultTemplateText);
  }
  return identify::read_design_template(o.template_file);
}

void print_summary(const identify::PlantFit& fit, const identify::FrfData& data,
                   const std::string& source, const std::vector<std::string>& files,
                   const std::string& out) {
  std::printf(
      "identify: %s (%zu points, %.4g-%.4g Hz): Levenberg-Marquardt %d iterations, "
      "residual variance %.3g, rms relative residual %.3g\n",
      source.c_str(), data.points.size(), data.points.front().frequency_hz,
      data.points.back().frequency_hz, fit.lm_iterations, fit.residual_variance,
      fit.rms_relative_residual);
  for (const identify::CoefficientEstimate& c : fit.coefficients) {
    std::printf("  %s = %.6g +- %.3g (95 %%, %.3g %%)\n", c.name.c_str(), c.value, c.half_width_95,
                100.0 * c.half_width_95 / std::abs(c.value));
  }
  const auto& w = fit.weight;
  std::printf("  W(s) = %.4g (1 + %.4g s) / (s^3 + %.4g s^2 + %.4g s + %.4g)  (40)\n", w.k0,
              w.alpha_s, w.alpha2, w.alpha1, w.alpha0);
  std::string names;
  for (const std::string& f : files) names += (names.empty() ? "" : " ") + f;
  std::printf("  -> %s (%s)\n", out.c_str(), names.c_str());
}

// Fits a measurement and writes the files: the one path for --frf and for a run on a board,
// which hands its measurement in here.
void fit_and_write(const identify::FrfData& data, const std::string& source,
                   const identify::DesignTemplate& design, const IdentifyOptions& o) {
  identify::ModelStructure structure;
  structure.order = o.order;
  structure.excess = o.excess.value_or(o.order);
  identify::PlantFit fit;
  try {
    fit = identify::fit_plant(data, identify::fit_options_for(design, structure));
  } catch (const identify::FitRefused& e) {
    throw UserError(source + ": " + e.what());
  } catch (const identify::FrfError& e) {
    throw UserError(source + ": " + e.what());
  }
  StagedOutputDir out(o.out);
  std::vector<std::string> files;
  try {
    files = identify::write_fit_outputs(out.staging(), data, fit, design, source, !o.no_plots);
  } catch (const plot::PlotError& e) {
    throw UserError(std::string("plots: ") + e.what());
  } catch (const identify::FitRefused& e) {
    throw UserError(e.what());
  }
  out.commit();
  print_summary(fit, data, source, files, o.out);
}

void run(const IdentifyOptions& o) {
  if (o.frf.empty()) throw UserError("--frf FILE is required (the measured frequency response)");
  check_output_target(o.out);
  identify::DesignTemplate design;
  try {
    design = design_template(o);
  } catch (const design::model::DesignInputError& e) {
    throw UserError(std::string("--template: ") + e.what());
  }
  identify::ModelStructure structure;
  structure.order = o.order;
  structure.excess = o.excess.value_or(o.order);
  try {
    identify::check_structure(structure);
  } catch (const identify::FitRefused& e) {
    throw UserError(e.what());
  }
  // The measurement: from --frf here; a run on a board produces the same FrfData and hands it
  // to fit_and_write as well.
  identify::FrfData data;
  try {
    data = identify::read_frf_csv(o.frf, static_cast<std::size_t>(structure.parameters()));
  } catch (const identify::FrfError& e) {
    throw UserError(e.what());
  }
  fit_and_write(data, std::filesystem::path(o.frf).filename().string(), design, o);
}

}  // namespace

void add_identify_command(CLI::App& app) {
  auto o = std::make_shared<IdentifyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "identify",
      "Fit a plant model to a measured frequency response (frf.csv: Y/U of a stepped-sine\n"
      "lock-in, u the drive computed at tick k, y the encoder sample of tick k). The model is\n"
      "G(s) = b0/(s^3 + a2 s^2 + a1 s + a0), or --order/--excess, sampled as the loop samples it\n"
      "(ZOH and the template's computation delay): Levy, Sanathanan-Koerner, then\n"
      "Levenberg-Marquardt weighted by g_sigma. Writes DIR/frf.csv, DIR/fit.json (coefficients,\n"
      "95 % intervals, residuals, coherence, the bound W (40)), DIR/identified.toml (the\n"
      "template with the fitted [plant] and [uncertainty], for `nanoservo design`; third-order\n"
      "plants only) and DIR/bode.png.\n"
      "On bad input (a malformed csv, NaN, non-monotonic or duplicate frequencies, fewer points\n"
      "than parameters) or a fit that is refused (not converged, an unstable pole, b0 <= 0)\n"
      "nothing is written and the exit code is 2.");
  cmd->add_option("--frf", o->frf, "the measured frequency response (frf.csv format)")
      ->type_name("FILE");
  cmd->add_option("--out", o->out, "output directory")->type_name("DIR")->required();
  cmd->add_option("--template", o->template_file,
                  "design file whose weights, bounds and sampling the identified design keeps "
                  "(default: the shipped paper-50hz.toml, built in)")
      ->type_name("FILE");
  cmd->add_option("--order", o->order, "poles of G (1-8; default 3)")->type_name("N");
  cmd->add_option("--excess", o->excess,
                  "pole-zero excess of G (1 to the order; default: the order, no zeros)")
      ->type_name("N");
  cmd->add_flag("--no-plots", o->no_plots, "skip bode.png (gnuplot)");
  cmd->callback([o] { run(*o); });
}

}  // namespace nanoservo::cli
