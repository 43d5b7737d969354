// The Q31 node-scaling rule (controller_realization.hpp): every internal node's full scale holds
// a stated bound, the bounds are real worst cases (a sign-matched input drives the node to
// its L1 bound without overflow), and the shipped paper tables take a full error-bound sample
// without saturating (a 5 Hz table scaled for the simulated peak only saturated K on the first 20
// nm error sample).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "nanoservo/control/tracking_controller.hpp"
#include "nanoservo/design/realize/codegen.hpp"
#include "nanoservo/design/realize/controller_realization.hpp"
#include "nanoservo/design/realize/section_math.hpp"
#include "nanoservo/generated/paper_50hz.hpp"
#include "nanoservo/generated/paper_5hz.hpp"
#include "nanoservo/numeric/cascade.hpp"
#include "paper_loop_fixture.hpp"

namespace nanoservo::design::realize {
namespace {

const ControllerRealization& realized(double f0) {
  static const ControllerRealization r50 = realize_controller(testing::paper_loop(50.0, 2e4).input);
  static const ControllerRealization r5 = realize_controller(testing::paper_loop(5.0, 2e4).input);
  return f0 == 50.0 ? r50 : r5;
}

TEST(NodeScaling, EveryInternalNodeHoldsItsBound) {
  const RealizationOptions options;
  for (double f0 : {50.0, 5.0}) {
    const ControllerRealization& r = realized(f0);
    ASSERT_TRUE(r.accepted) << f0;
    const nlohmann::json blocks = blocks_json(r);
    for (std::size_t b = 0; b < r.blocks.size(); ++b) {
      const BlockReport& block = r.blocks[b];
      for (std::size_t i = 0; i + 1 < block.sections.size(); ++i) {
        const SectionReport& s = block.sections[i];
        SCOPED_TRACE(std::to_string(f0) + " Hz " + block.name + " node " + std::to_string(i));
        std::printf("%g Hz %s[%zu]: full scale %.4g, bound %.4g (%s), headroom %.3g\n", f0,
                    block.name.c_str(), i, s.node_full_scale, s.node_bound,
                    s.l1_applicable ? "L1" : "closed loop", s.node_full_scale / s.node_bound);
        EXPECT_FALSE(s.block_output);
        EXPECT_GT(s.node_bound, 0.0);
        EXPECT_GE(s.node_full_scale, s.node_bound);
        EXPECT_GE(s.node_full_scale, s.node_peak);
        if (b == 0 && s.l1_applicable) {
          // K ahead of its near-DC poles: the stated error bound and 2x the closed-loop bound.
          EXPECT_GT(s.node_l1_bound, 0.0);
          EXPECT_GE(s.node_bound, s.node_l1_bound);
          EXPECT_GE(s.node_bound, options.node_margin * s.node_peak);
        } else if (!s.l1_applicable && b < 2) {
          // Closed loop: the measurement perturbation term is there and the margin holds.
          EXPECT_GT(s.node_measurement_l1, 0.0);
          EXPECT_GE(s.node_full_scale, options.node_margin * s.node_bound);
        }
        const double headroom =
            blocks[block.name]["sections"][i]["q31_scaling"]["headroom"].get<double>();
        EXPECT_NEAR(headroom, s.node_full_scale / s.node_bound, 1e-12 * headroom);
        EXPECT_GE(headroom, 1.0);
      }
    }
  }
}

// Impulse response of a cascade of realized (normalized) sections, by their δ state spaces.
std::vector<double> impulse_response(const BlockReport& block, std::size_t last, std::size_t n) {
  std::vector<double> h(n, 0.0);
  std::vector<DeltaStateSpace> ss;
  std::vector<Eigen::VectorXd> x;
  for (std::size_t i = 0; i <= last; ++i) {
    ss.push_back(section_state_space(block.sections[i].q31.realized));
    x.push_back(Eigen::VectorXd::Zero(ss.back().a_delta.rows()));
  }
  for (std::size_t k = 0; k < n; ++k) {
    double v = k == 0 ? 1.0 : 0.0;
    for (std::size_t i = 0; i <= last; ++i) {
      const double y = (ss[i].c * x[i])(0) + ss[i].d(0, 0) * v;
      x[i] += ss[i].a_delta * x[i] + ss[i].b * v;
      v = y;
    }
    h[k] = v;
  }
  return h;
}

// The worst case of rule (a): an input of ±(the block's stated input bound) with the sign of
// the time-reversed impulse response drives node j to L1 × bound at the last sample (K: the
// error bound, internal model: the voltage full scale, θ: the ũ bound). The firmware's Q31
// kernels must get there without one saturation and land on the L1 bound (a full scale below
// the bound would clamp and miss it).
TEST(NodeScaling, SignMatchedWorstCaseInputReachesTheBoundWithoutOverflow) {
  for (double f0 : {50.0, 5.0}) {
    const ControllerRealization& r = realized(f0);
    const std::array<const CascadeCoefficients<SectionQ31>*, 5> tables = {
        &r.q31.k, &r.q31.internal_model, &r.q31.theta1, &r.q31.theta2, &r.q31.theta2_wp};
    int checked = 0;
    for (std::size_t b = 0; b < r.blocks.size(); ++b) {
      const BlockReport& block = r.blocks[b];
      EXPECT_GT(block.input_bound, 0.0) << block.name;
      for (std::size_t j = 0; j + 1 < block.sections.size() && block.sections[j].l1_applicable;
           ++j) {
        constexpr std::size_t kSamples = 3000;
        const std::vector<double> h = impulse_response(block, j, kSamples);
        CascadeCoefficients<SectionQ31> prefix = *tables[b];
        prefix.section_count = static_cast<std::uint8_t>(j + 1);
        numeric::Cascade<Q31> cascade;
        ASSERT_EQ(cascade.configure(prefix), numeric::QuantizeStatus::kOk);
        const double fraction = block.input_bound / block.input_full_scale;
        const auto x =
            static_cast<std::int32_t>(std::min(std::lround(fraction * 0x1p31), long{2147483647}));
        std::uint32_t saturations = 0;
        std::int32_t out = 0;
        for (std::size_t n = 0; n < kSamples; ++n) {
          out = cascade.step(h[kSamples - 1 - n] >= 0.0 ? x : -x, saturations);
        }
        const double reached = std::abs(static_cast<double>(out)) * 0x1p-31;  // of full scale
        const double l1_fraction =
            block.sections[j].node_l1_bound / block.sections[j].node_full_scale;
        std::printf("%g Hz %s[%zu]: worst-case node %.4f of full scale (L1 bound %.4f), sat %u\n",
                    f0, block.name.c_str(), j, reached, l1_fraction, saturations);
        EXPECT_EQ(saturations, 0U) << f0 << " Hz " << block.name << "[" << j << "]";
        EXPECT_LE(l1_fraction, 1.0);
        EXPECT_NEAR(reached, l1_fraction, 1e-3 * l1_fraction + 1e-6);
        ++checked;
      }
    }
    EXPECT_GE(checked, 6) << f0;  // K's three biquads, the IM's zero section, θ's first stages
  }
}

// A 5 Hz Q31 table scaled for the simulated peak only saturated K's third section on the first
// tracking sample (e = 20 nm). A whole error-bound sample (2 µm) followed by a few more
// passes every node of K and the internal model without a clamp, in both shipped designs.
// Mode none: the impulse drives u below σ1 by several volts, an excess beyond the θ filters'
// stated 1 V (they are checked on their own above).
template <class Controller>
void expect_error_bound_sample_is_held(const Controller& c, const char* name) {
  const RealizationOptions options;
  TrackingController<Q31> controller;
  ASSERT_EQ(controller.configure(c), ConfigureStatus::kOk) << name;
  controller.set_mode(AntiwindupMode::kNone);
  const double pfs = static_cast<double>(c.scaling.position_full_scale_um);
  const auto r = static_cast<std::int32_t>(std::lround(options.error_bound_um / pfs * 0x1p31));
  for (int n = 0; n < 4; ++n) controller.step(n == 0 ? r : 0, 0);
  EXPECT_EQ(controller.saturation_count(), 0U) << name;
  EXPECT_EQ(controller.error_clip_count(), 0U) << name;
}

TEST(NodeScaling, ShippedTablesHoldAFullErrorBoundSample) {
  expect_error_bound_sample_is_held(generated::paper_5hz::kControllerQ31, "paper_5hz");
  expect_error_bound_sample_is_held(generated::paper_50hz::kControllerQ31, "paper_50hz");
}

}  // namespace
}  // namespace nanoservo::design::realize
