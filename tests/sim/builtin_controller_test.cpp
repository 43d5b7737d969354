// builtin_controller (controller_source.hpp): a shipped design found by its name in the generated
// table (all_controllers.hpp, regenerated and diffed by
// design.generated.all_controllers_header_is_current), and for any other name the message that
// points at --controller.
#include <gtest/gtest.h>

#include <cstddef>
#include <string>
#include <string_view>
#include <type_traits>

#include "controller_source.hpp"
#include "nanoservo/generated/all_controllers.hpp"
#include "nanoservo/generated/paper_50hz.hpp"
#include "nanoservo/generated/raster_25hz_harmonic.hpp"
#include "scenario.hpp"

namespace nanoservo::sim {
namespace {

using generated::kAllControllers;

// The table is ordered and without duplicates (controller_table.hpp), checked at compile time.
constexpr bool strictly_sorted() {
  for (std::size_t i = 1; i < kAllControllers.size(); ++i) {
    if (!(std::string_view(kAllControllers[i - 1].name) < kAllControllers[i].name)) return false;
  }
  return true;
}
static_assert(strictly_sorted());

constexpr const generated::GeneratedController* row(std::string_view name) {
  for (const generated::GeneratedController& c : kAllControllers) {
    if (name == c.name) return &c;
  }
  return nullptr;
}

// A row points at the tables of the namespace it is named after.
static_assert(row("paper_50hz")->f32 == &generated::paper_50hz::kControllerF32);
static_assert(row("paper_50hz")->q31 == &generated::paper_50hz::kControllerQ31);
static_assert(row("raster_25hz_harmonic")->f32 == &generated::raster_25hz_harmonic::kControllerF32);
static_assert(row("raster_25hz_harmonic")->q31 == &generated::raster_25hz_harmonic::kControllerQ31);

// The k block, the bounds and the rate: a row mixed up with another design differs in these.
template <class Section>
void expect_same_tables(const ControllerCoefficients<Section>& got,
                        const ControllerCoefficients<Section>& want, const char* name) {
  EXPECT_EQ(got.sample_rate_hz, want.sample_rate_hz) << name;
  EXPECT_EQ(got.sigma1_v, want.sigma1_v) << name;
  EXPECT_EQ(got.sigma2_v, want.sigma2_v) << name;
  ASSERT_EQ(got.k.section_count, want.k.section_count) << name;
  for (std::size_t i = 0; i < want.k.section_count; ++i) {
    EXPECT_EQ(got.k.sections[i].kind, want.k.sections[i].kind) << name << " k section " << i;
    if constexpr (std::is_same_v<Section, SectionF32>) {
      EXPECT_EQ(got.k.sections[i].c, want.k.sections[i].c) << name << " k section " << i;
    } else {
      EXPECT_EQ(got.k.sections[i].mantissa, want.k.sections[i].mantissa) << name << " k " << i;
      EXPECT_EQ(got.k.sections[i].exponent, want.k.sections[i].exponent) << name << " k " << i;
    }
  }
}

TEST(BuiltinController, EveryGeneratedDesignIsFoundByItsName) {
  for (const generated::GeneratedController& row : kAllControllers) {
    const ControllerSet set = builtin_controller(row.name);
    EXPECT_TRUE(set.coefficients.has_f32 && set.coefficients.has_q31) << row.name;
    EXPECT_EQ(set.origin, std::string("generated ") + row.name +
                              " (firmware/generated/nanoservo/generated/" + row.name + ".hpp)");
    expect_same_tables(set.coefficients.f32, *row.f32, row.name);
    expect_same_tables(set.coefficients.q31, *row.q31, row.name);
  }
}

TEST(BuiltinController, ANameOutsideTheTableAsksForControllerDir) {
  try {
    (void)builtin_controller("paper_50hz_typo");
    FAIL() << "paper_50hz_typo was found";
  } catch (const ScenarioError& error) {
    EXPECT_STREQ(error.what(),
                 "controller 'paper_50hz_typo' is not in this build: "
                 "firmware/generated/nanoservo/generated/paper_50hz_typo.hpp has not been "
                 "generated yet; pass --controller DIR with a DIR/controller.bin written by "
                 "`nanoservo design --out DIR`");
  }
}

}  // namespace
}  // namespace nanoservo::sim
