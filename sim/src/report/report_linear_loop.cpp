#include "report_linear_loop.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "nanoservo/design/lti/transfer_function.hpp"
#include "nanoservo/design/model/discrete_design.hpp"
#include "nanoservo/design/realize/delta_system.hpp"
#include "nanoservo/numeric/quantize.hpp"

namespace nanoservo::sim {
namespace {

namespace realize = design::realize;

constexpr double kMicro = 1e6;  // the firmware's position unit is µm, the plant's m

// The δ-form elements of one realized block. Q31 sections run on fractions of the block's
// input and output full scales (coefficients.hpp, ControllerScaling), float32 on µm and V.
template <class Section>
void append_block(const CascadeCoefficients<Section>& block, double input_full_scale,
                  double output_full_scale, std::vector<realize::DeltaElement>& chain) {
  const std::size_t first = chain.size();
  for (std::size_t i = 0; i < static_cast<std::size_t>(block.section_count); ++i) {
    chain.push_back(realize::section_state_space(numeric::dequantize(block.sections[i])));
  }
  if (chain.size() == first) return;
  chain[first].b /= input_full_scale;
  chain[first].d /= input_full_scale;
  chain.back().c *= output_full_scale;
  chain.back().d *= output_full_scale;
}

template <class Section>
std::vector<realize::DeltaElement> controller_chain(const ControllerCoefficients<Section>& c,
                                                    bool q31) {
  const double error_fs = q31 ? static_cast<double>(c.scaling.error_full_scale_um) : 1.0;
  const double voltage_fs = q31 ? static_cast<double>(c.scaling.voltage_full_scale_v) : 1.0;
  std::vector<realize::DeltaElement> chain;
  append_block(c.k, error_fs, voltage_fs, chain);                 // e [µm] -> u_lin [V]
  append_block(c.internal_model, voltage_fs, voltage_fs, chain);  // u_lin -> u [V]
  return chain;
}

}  // namespace

LinearLoopSetup linear_loop_setup(const Scenario& scenario, const std::string& numeric) {
  LinearLoopSetup s;
  s.numeric = numeric;
  s.sample_rate_hz = scenario.sample_rate_hz;
  s.computation_delay_samples = scenario.actuator.computation_delay ? 1 : 0;
  return s;
}

stage::StagePhysics case_physics(const CaseSpec& spec) {
  return stage::with_load(
      stage::with_variation(stage::kIdentifiedPhysics, spec.resonance_scale, spec.damping_factor),
      spec.load_g * 1e-3);
}

LinearLoopCheck check_linear_loop(const ControllerSet& controller,
                                  const stage::StagePhysics& true_stage,
                                  const LinearLoopSetup& setup) {
  const bool q31 = setup.numeric == "q31";
  if (q31 ? !controller.coefficients.has_q31 : !controller.coefficients.has_f32) {
    throw ScenarioError("controller " + controller.origin + " has no " + setup.numeric +
                        " coefficients");
  }
  std::vector<realize::DeltaElement> chain =
      q31 ? controller_chain(controller.coefficients.q31, true)
          : controller_chain(controller.coefficients.f32, false);
  for (int d = 0; d < setup.computation_delay_samples; ++d)
    chain.push_back(realize::delay_element());
  // ZOH of the true stage, realized as the design pipeline realizes the nominal one.
  const stage::StageCoefficients g = coefficients(true_stage);
  const double t = 1.0 / setup.sample_rate_hz;
  const design::model::Zpk plant = design::model::zoh_zpk(
      design::lti::TransferFunction::continuous_descending({g.b0}, {1.0, g.a2, g.a1, g.a0}), t);
  chain.push_back(realize::from_state_space(design::model::cascade_state_space(plant), kMicro));

  LinearLoopCheck out;
  out.max_real_rad_s = -HUGE_VAL;
  for (const std::complex<double> z :
       realize::delta_poles(realize::interconnect(chain, true).a_delta)) {
    out.max_pole_radius = std::max(out.max_pole_radius, std::abs(z));
    if (std::abs(z) > 1e-12) {
      out.max_real_rad_s = std::max(out.max_real_rad_s, std::log(std::abs(z)) / t);
    }
  }
  out.stable = out.max_pole_radius < 1.0;
  return out;
}

LinearStabilityRange linear_stability_range(const ControllerSet& controller,
                                            const LinearLoopSetup& setup,
                                            LinearStabilityRange grid) {
  const auto stable = [&](const stage::StagePhysics& p) {
    return check_linear_loop(controller, p, setup).stable;
  };
  grid.max_stable_load_g = -1.0;
  const int loads = static_cast<int>(std::floor(grid.load_max_g / grid.load_step_g + 1e-9));
  for (int i = 0; i <= loads; ++i) {
    const double load_g = i * grid.load_step_g;
    if (!stable(stage::with_load(stage::kIdentifiedPhysics, load_g * 1e-3))) break;
    grid.max_stable_load_g = load_g;
  }
  grid.stable_scale_min = grid.stable_scale_max = 0.0;
  if (!stable(stage::kIdentifiedPhysics)) return grid;
  const auto scale_stable = [&](double r) {
    return stable(stage::with_variation(stage::kIdentifiedPhysics, r, 1.0));
  };
  const auto steps_within = [&](double bound) {
    return static_cast<int>(std::floor(std::abs(bound - 1.0) / grid.scale_step + 1e-9));
  };
  int below = 0;
  while (below < steps_within(grid.scale_min) && scale_stable(1.0 - (below + 1) * grid.scale_step))
    ++below;
  int above = 0;
  while (above < steps_within(grid.scale_max) && scale_stable(1.0 + (above + 1) * grid.scale_step))
    ++above;
  const double lo = 1.0 - below * grid.scale_step;
  const double hi = 1.0 + above * grid.scale_step;
  grid.stable_scale_min = lo;
  grid.stable_scale_max = hi;
  return grid;
}

}  // namespace nanoservo::sim
