// The whole realization on a paper-data loop: scaling, quantization, re-verification, and code
// generation determinism.
#include <gtest/gtest.h>

#include <cstdio>

#include "nanoservo/blob/coefficient_blob.hpp"
#include "nanoservo/design/realize/codegen.hpp"
#include "nanoservo/design/realize/controller_realization.hpp"
#include "paper_loop_fixture.hpp"

namespace nanoservo::design::realize {
namespace {

const ControllerRealization& realized(double f0) {
  static const ControllerRealization r50 = realize_controller(testing::paper_loop(50.0, 2e4).input);
  static const ControllerRealization r5 = realize_controller(testing::paper_loop(5.0, 2e4).input);
  return f0 == 50.0 ? r50 : r5;
}

void print(const ControllerRealization& r, double f0) {
  for (const FormatVerification* v : {&r.verify_f32, &r.verify_q31}) {
    std::printf(
        "%g Hz %s: stable %d max|z| %.9f tau %.3g ms, IM %.9f Hz (err %.3e mHz), max section "
        "radius %.12f, lemma2 %.3e (with band %.3e), u noise %.3e V, sat %u clips %u, "
        "track %.3g um, |u-u_double| %.3e V\n",
        f0, v == &r.verify_f32 ? "f32" : "q31", v->stable, v->closed_loop_max_radius,
        v->slowest_time_constant_s * 1e3, v->internal_model_hz, v->internal_model_error_hz * 1e3,
        v->max_section_pole_radius, v->lemma2_max_rel_residual, v->lemma2_max_rel_residual_full,
        v->noise_u_rms_v_per_lsb, v->saturations, v->error_clips, v->max_tracking_error_um,
        v->max_u_deviation_v);
  }
  for (const BlockReport& b : r.blocks) {
    std::printf("  %s (err f32 %.2e q31 %.2e):", b.name.c_str(), b.realized_max_rel_error_f32,
                b.realized_max_rel_error_q31);
    for (const SectionReport& s : b.sections) {
      std::printf(" [%s/%s pe %.1e/%.1e fs %.3g ng %.3g/%.3g]", kind_name(s.f32.kind),
                  kind_name(s.q31.kind), s.f32.pole_error, s.q31.pole_error, s.node_full_scale,
                  s.noise_gain_f32, s.noise_gain_q31);
    }
    std::printf("\n");
  }
  for (const std::string& why : r.refusals) std::printf("  refused: %s\n", why.c_str());
  std::printf("  double tracking %.3g um, designed lemma2 %.3e\n", r.double_max_tracking_error_um,
              r.designed_lemma2_max_rel_residual);
}

TEST(RealizeController, PaperLoopIsAcceptedInBothFormats) {
  for (double f0 : {50.0, 5.0}) {
    const ControllerRealization& r = realized(f0);
    print(r, f0);
    EXPECT_TRUE(r.accepted) << f0;
    for (const FormatVerification* v : {&r.verify_f32, &r.verify_q31}) {
      EXPECT_TRUE(v->stable);
      EXPECT_EQ(v->saturations, 0U);
      EXPECT_EQ(v->error_clips, 0U);
      EXPECT_FALSE(v->nonfinite);
      EXPECT_LT(v->max_section_pole_radius, 1.0 + 1e-12);
    }
    EXPECT_LE(std::abs(r.verify_f32.internal_model_error_hz), 1e-3);
    EXPECT_LE(std::abs(r.verify_q31.internal_model_error_hz), 1e-4);
    // The internal model is always a δ section with c1 = c0, the near-DC pair of K never a biquad.
    for (const SectionReport& s : r.blocks[1].sections) {
      if (s.plan.internal_model) {
        EXPECT_EQ(s.f32.kind, SectionKind::kDelta2);
        EXPECT_EQ(s.q31.kind, SectionKind::kDelta2);
      }
    }
    for (const SectionReport& s : r.blocks[0].sections) {
      if (s.plan.poles.size() == 2 && std::abs(1.0 - s.plan.poles[1]) < 1e-3 &&
          std::abs(1.0 - s.plan.poles[0]) < 1e-3) {
        EXPECT_NE(s.f32.kind, SectionKind::kBiquad);
        EXPECT_NE(s.q31.kind, SectionKind::kBiquad);
      }
    }
  }
}

TEST(RealizeController, GeneratedOutputIsDeterministic) {
  const ControllerRealization& r = realized(50.0);
  const std::string header = generate_header(r, "paper_test");
  const ControllerRealization again = realize_controller(testing::paper_loop(50.0, 2e4).input);
  EXPECT_EQ(header, generate_header(again, "paper_test"));
  EXPECT_EQ(generate_blob(r), generate_blob(again));
  EXPECT_EQ(blocks_json(r).dump(), blocks_json(again).dump());
  EXPECT_NE(header.find("FNV-1a-64 0123456789abcdef"), std::string::npos);
  EXPECT_NE(header.find("kControllerQ31"), std::string::npos);
  // The blob decodes back into exactly the realized tables.
  const std::vector<std::uint8_t> bytes = generate_blob(r);
  std::vector<std::byte> raw(bytes.size());
  for (std::size_t i = 0; i < bytes.size(); ++i) raw[i] = static_cast<std::byte>(bytes[i]);
  blob::CoefficientSet set;
  const blob::BlobResult decoded = blob::decode_coefficient_blob(raw, &set);
  ASSERT_TRUE(decoded.ok()) << blob::to_string(decoded.error);
  ASSERT_TRUE(set.has_f32 && set.has_q31);
  EXPECT_EQ(set.f32.k.sections[0].c, r.f32.k.sections[0].c);
  EXPECT_EQ(set.q31.internal_model.sections[1].mantissa, r.q31.internal_model.sections[1].mantissa);
}

}  // namespace
}  // namespace nanoservo::design::realize

namespace nanoservo::design::realize {
namespace {

TEST(RealizeController, RefusesWhatFailsAfterQuantization) {
  // A tolerance no quantized section can meet: every section fails the measured criterion and
  // the design is refused with the reason, not shipped.
  RealizationOptions strict;
  strict.tolerance.pole = 1e-13;
  strict.tolerance.zero = 1e-13;
  const ControllerRealization r = realize_controller(testing::paper_loop(50.0, 2e4).input, strict);
  EXPECT_FALSE(r.accepted);
  ASSERT_FALSE(r.refusals.empty());
  EXPECT_NE(r.refusals.front().find("realized pole error"), std::string::npos)
      << r.refusals.front();
}

TEST(RealizeController, RejectsLoopThatDivergesInDouble) {
  RealizationInput in = testing::paper_loop(50.0, 2e4).input;
  in.blocks.k.gain *= 40.0;  // far beyond the gain margin
  EXPECT_THROW(realize_controller(in), std::invalid_argument);
}

TEST(RealizeController, RejectsThetaThatIsNotStrictlyProper) {
  RealizationInput in = testing::paper_loop(50.0, 2e4).input;
  in.blocks.theta1.zeros.push_back(std::complex<double>(0.5, 0.0));
  EXPECT_THROW(realize_controller(in), std::invalid_argument);
}

// realize plans every block against the firmware's own cascade limit
// (numeric/section_coefficients.hpp kMaxSections), not a copy of it: K with kMaxSections more
// pairs of real poles and zeros (distinct, so none cancels) than the paper's is refused naming
// that limit, before any loop is run.
TEST(RealizeController, RefusesABlockBeyondTheFirmwaresSections) {
  RealizationInput in = testing::paper_loop(50.0, 2e4).input;
  for (std::size_t i = 0; i < 2 * kMaxSections; ++i) {
    const double p = -0.5 + 0.03 * static_cast<double>(i);
    in.blocks.k.poles.emplace_back(p, 0.0);
    in.blocks.k.zeros.emplace_back(p + 0.011, 0.0);
  }
  try {
    static_cast<void>(realize_controller(in));
    ADD_FAILURE() << "a K beyond kMaxSections was realized";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("block k: "), std::string::npos) << what;
    EXPECT_NE(what.find("more than the " + std::to_string(kMaxSections) + " the firmware holds"),
              std::string::npos)
        << what;
  }
}

}  // namespace
}  // namespace nanoservo::design::realize

namespace nanoservo::design::realize {
namespace {

TEST(RealizeController, SaysWhenTheLoopIsUnstableBeforeQuantization) {
  // The paper-shape K (designed in continuous time without the delays) does not stabilize the
  // 10 kHz loop with its two samples of delay: refused, and the reason says it is not the
  // quantization.
  const ControllerRealization r = realize_controller(testing::paper_loop(50.0, 1e4).input);
  EXPECT_FALSE(r.accepted);
  EXPECT_GT(r.designed_closed_loop_max_radius, 1.0);
  ASSERT_FALSE(r.refusals.empty());
  EXPECT_NE(r.refusals.front().find("unquantized closed loop is already unstable"),
            std::string::npos);
}

TEST(RealizeController, OtherRatesAndFrequenciesMeetTheTargets) {
  for (double fs : {2e4, 5e4}) {
    for (double f0 : {5.0, 200.0}) {
      const ControllerRealization r = realize_controller(testing::paper_loop(f0, fs).input);
      EXPECT_TRUE(r.accepted) << fs << " " << f0;
      EXPECT_LE(std::abs(r.verify_f32.internal_model_error_hz), f0 * 0x1p-25 * 1.01);
      EXPECT_LE(std::abs(r.verify_q31.internal_model_error_hz), f0 * 0x1p-32 * 1.01);
    }
  }
}

}  // namespace
}  // namespace nanoservo::design::realize

namespace nanoservo::design::realize {
namespace {

TEST(RealizeController, SaturatingReferenceKeepsTheKernelsInRange) {
  // σ2 = 6.75 V is below the ≈ 6.86 V the 100 µm peak needs: the actuator saturates
  // every period and θ1, θ2 run. The Q31 node scales still hold (no kernel saturation) and both
  // formats track like the double-precision loop: the quantized tables change the tracking error
  // by far less than 1 % of its 1.35 µm (rounding noise is ~1e-5 µm here).
  const ControllerRealization r = realize_controller(testing::paper_loop(50.0, 2e4, 6.75).input);
  EXPECT_TRUE(r.accepted);
  EXPECT_EQ(r.verify_q31.saturations, 0U);
  EXPECT_GT(r.double_max_tracking_error_um, 0.5);  // the saturation is really active
  for (const FormatVerification* v : {&r.verify_f32, &r.verify_q31}) {
    EXPECT_NEAR(v->max_tracking_error_um, r.double_max_tracking_error_um,
                0.01 * r.double_max_tracking_error_um);
  }
}

}  // namespace
}  // namespace nanoservo::design::realize
