// The identification's files (fit_outputs.hpp) and the higher-order models: fit.json carries
// what the design files' [plant] needs, identified.toml is a design file, and a plant with a
// zero is recovered with --order 4 --excess 3.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "nanoservo/design/model/design_spec.hpp"
#include "nanoservo/identify/fit/fit_outputs.hpp"
#include "nanoservo/stage/stage_physics.hpp"
#include "synthetic_frf.hpp"

namespace nanoservo::identify {
namespace {

const std::filesystem::path kTemplate =
    std::filesystem::path(NANOSERVO_DESIGNS_DIR) / "paper-50hz.toml";

FrfData exact_data(const PlantCoefficients& truth, double relative_sigma) {
  FrfData data;
  std::vector<double> omega;
  for (int k = 0; k < 40; ++k) {
    omega.push_back(2.0 * std::numbers::pi * 20.0 * std::pow(250.0, k / 39.0));
  }
  const Eigen::VectorXcd h = sampled_response(truth, SamplingModel{}, omega);
  for (std::size_t k = 0; k < omega.size(); ++k) {
    FrfPoint p;
    p.frequency_hz = omega[k] / (2.0 * std::numbers::pi);
    p.amplitude_v = 1.0;
    p.u = 1.0;
    p.g = h(static_cast<Eigen::Index>(k));
    p.y = p.g;
    p.g_sigma = relative_sigma * std::abs(p.g);
    p.periods = 10;
    data.points.push_back(p);
  }
  return data;
}

TEST(FitOutputs, FitJsonCarriesThePlantItsIntervalsAndTheExcitation) {
  const DesignTemplate t = read_design_template(kTemplate);
  const FrfData data = testing::synthetic_frf({150.0, 1.0, 1.0});
  const PlantFit fit = fit_plant(data, fit_options_for(t, ModelStructure{}));
  const nlohmann::json j = fit_json(data, fit, "paper-50hz.toml");
  for (const char* key : {"a2", "a1", "a0", "b0"}) {
    EXPECT_TRUE(j["fitted"].contains(key)) << key;
    EXPECT_LT(j["intervals_95"][key]["low"].get<double>(), j["fitted"][key].get<double>());
    EXPECT_GT(j["intervals_95"][key]["high"].get<double>(), j["fitted"][key].get<double>());
  }
  EXPECT_EQ(j["excitation"]["comments"].size(), data.comments.size());
  EXPECT_EQ(j["points"].size(), 40U);
  EXPECT_EQ(j["sampling"]["computation_delay_samples"].get<int>(), 1);
  // The bound covers every point's envelope (|residual| + 2 sigma) with the fit's overbound.
  for (const PointResidual& p : fit.points) {
    EXPECT_GE(fit.weight.magnitude(2.0 * std::numbers::pi * p.frequency_hz), p.envelope);
  }
}

TEST(FitOutputs, IdentifiedTomlIsTheTemplateWithThePlantAndTheBound) {
  const DesignTemplate t = read_design_template(kTemplate);
  const FrfData data = testing::synthetic_frf({150.0, 1.0, 1.0});
  const PlantFit fit = fit_plant(data, fit_options_for(t, ModelStructure{}));
  const design::model::DesignSpec s =
      design::model::parse_design_text(identified_design_text(t, fit, "frf.csv"), "id.toml");
  EXPECT_EQ(s.name, "identified");
  EXPECT_NEAR(s.plant.a2, fit.fitted.a[2], 1e-9 * s.plant.a2);
  EXPECT_NEAR(s.plant.b0, fit.fitted.b[0], 1e-9 * s.plant.b0);
  EXPECT_NEAR(s.uncertainty.k0, fit.weight.k0, 1e-9 * s.uncertainty.k0);
  // Weights, bounds and sampling stay the template's.
  EXPECT_EQ(s.w1.gain, t.spec.w1.gain);
  EXPECT_EQ(s.actuator.sigma2_v, t.spec.actuator.sigma2_v);
  EXPECT_EQ(s.uncertainty.alpha_s, t.spec.uncertainty.alpha_s);
  EXPECT_EQ(s.stabilizer.hinf.w3, t.spec.stabilizer.hinf.w3);
}

TEST(FitOutputs, WritesTheFilesIntoTheGivenDirectory) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "nanoservo-identify-fit-outputs-test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const DesignTemplate t = read_design_template(kTemplate);
  const stage::StageCoefficients c = stage::kIdentifiedStage;
  const FrfData data = exact_data({{c.a0, c.a1, c.a2}, {c.b0}}, 1e-4);
  const PlantFit fit = fit_plant(data, fit_options_for(t, ModelStructure{}));
  const auto files = write_fit_outputs(dir, data, fit, t, "frf.csv", false);
  EXPECT_EQ(files, (std::vector<std::string>{"frf.csv", "fit.json", "identified.toml"}));
  EXPECT_EQ(read_frf_csv(dir / "frf.csv", 4).points.size(), 40U);
  std::filesystem::remove_all(dir);
}

// G = b0 (1 + s/z) / ((1 + s/p) A3(s)): the paper stage with a zero at 3 kHz and a pole at
// 1.5 kHz, fitted with --order 4 --excess 3.
TEST(HigherOrder, APlantWithAZeroIsRecovered) {
  const stage::StageCoefficients c = stage::kIdentifiedStage;
  const double z = 2.0 * std::numbers::pi * 3000.0, p = 2.0 * std::numbers::pi * 1500.0;
  // (s + p)(s³ + a2 s² + a1 s + a0), numerator b0 (p/z)(s + z).
  const PlantCoefficients truth{{p * c.a0, c.a0 + p * c.a1, c.a1 + p * c.a2, c.a2 + p},
                                {c.b0 * p, c.b0 * p / z}};
  ModelStructure structure;
  structure.order = 4;
  structure.excess = 3;
  FitOptions options;
  options.structure = structure;
  const PlantFit fit = fit_plant(exact_data(truth, 1e-5), options);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(fit.fitted.a[i] / truth.a[i], 1.0, 1e-5) << i;
  for (std::size_t j = 0; j < 2; ++j) EXPECT_NEAR(fit.fitted.b[j] / truth.b[j], 1.0, 1e-5) << j;
  // Design files take the third-order plant only.
  EXPECT_THROW((void)identified_design_text(read_design_template(kTemplate), fit, "frf.csv"),
               FitRefused);
}

}  // namespace
}  // namespace nanoservo::identify
