#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "nanoservo/plot/plot.hpp"

namespace nanoservo::plot {
namespace {

// Each test writes into a directory of its own below the test binary's build directory, named
// by the test and the process: ctest -j runs these tests side by side, and two build trees or
// two ctest runs may run the same test at once, so a shared path let one run read or remove
// another's PNG.
class Plot : public ::testing::Test {
 protected:
  void SetUp() override {
    const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::path(NANOSERVO_PLOT_SCRATCH_DIR) /
           (std::string(test->name()) + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path scratch(const std::string& name) const { return dir_ / name; }

 private:
  std::filesystem::path dir_;
};

TEST_F(Plot, WritesAPngWithTheSignature) {
  Figure figure;
  figure.title = "sine";
  figure.x = {"t (s)", false, {}, {}};
  figure.y = {"y", false, {}, {}};
  Series sine = series("sin", linspace(0.0, 1.0, 200), {});
  for (double t : sine.x) sine.y.push_back(std::sin(2.0 * M_PI * 3.0 * t));
  figure.series.push_back(sine);
  figure.reference_lines.push_back({ReferenceLine::Orientation::kHorizontal, 0.5, "red"});
  const auto png = scratch("sine.png");
  std::filesystem::remove(png);
  write_png(figure, png);
  std::ifstream in(png, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  EXPECT_GT(std::filesystem::file_size(png), 1000u);
}

TEST_F(Plot, MultiPanelLogAxesAndGaps) {
  Page page;
  Figure bode;
  bode.title = "log";
  bode.x = {"f (Hz)", true, 1.0, 1e4};
  bode.y = {"|S|", true, {}, {}};
  Series s = series("S", logspace(1.0, 1e4, 50), {}, Style::kDashed);
  for (double f : s.x) s.y.push_back(f / (f + 100.0));
  s.y[10] = std::nan("");  // a gap must not break the plot
  bode.series.push_back(s);
  page.panels = {bode, bode};
  const auto png = scratch("two.png");
  write_png(page, png);
  EXPECT_TRUE(std::filesystem::exists(png));
  const std::string script = gnuplot_script(page, png);
  EXPECT_NE(script.find("set multiplot layout 2,1"), std::string::npos);
  EXPECT_NE(script.find("set logscale x"), std::string::npos);
}

TEST_F(Plot, ABoxedLegendIsDrawnOverTheCurvesAndOnlyThere) {
  // Dense traces ran through a transparent key and made its text unreadable; a boxed key must
  // not carry over to the next panel of a page, where it would hide points.
  Figure dense;
  dense.title = "dense";
  dense.legend_position = "bottom left";
  dense.legend_box = true;
  dense.series.push_back(series("y", {0.0, 1.0}, {0.0, 1.0}));
  Figure sparse = dense;
  sparse.legend_box = false;
  const std::string script = gnuplot_script(Page{.panels = {dense, sparse}}, scratch("key.png"));
  const std::size_t boxed = script.find("set key bottom left opaque box\n");
  ASSERT_NE(boxed, std::string::npos) << script;
  EXPECT_NE(script.find("set key bottom left noopaque nobox\n", boxed), std::string::npos)
      << script;
}

// A user's scenario name "my_run{x" printed as "my" with a subscript "r", then "unx".
TEST_F(Plot, LiteralTextEscapesTheEnhancedTextOperators) {
  EXPECT_EQ(literal("my_run{x}^2 @&~ plain-1.0"), "my\\_run\\{x\\}\\^2 \\@\\&\\~ plain-1.0");
  Figure figure;
  figure.title = literal("my_run") + ": e_m";
  figure.series.push_back(series("y", {0.0, 1.0}, {0.0, 1.0}));
  const std::string script = gnuplot_script(Page{.panels = {figure}}, scratch("literal.png"));
  // The escape survives quoting (doubled), the markup of e_m stays markup.
  EXPECT_NE(script.find("set title \"my\\\\_run: e_m\"\n"), std::string::npos) << script;
  write_png(figure, scratch("literal.png"));
}

TEST_F(Plot, RejectsMismatchedSeriesNamingIt) {
  Figure figure;
  figure.title = "bad";
  figure.series.push_back(series("short", {1.0, 2.0}, {1.0}));
  try {
    write_png(figure, scratch("bad.png"));
    FAIL() << "expected PlotError";
  } catch (const PlotError& error) {
    EXPECT_NE(std::string(error.what()).find("short"), std::string::npos);
  }
}

TEST_F(Plot, Grids) {
  const auto g = logspace(1.0, 1000.0, 4);
  ASSERT_EQ(g.size(), 4u);
  EXPECT_NEAR(g[1], 10.0, 1e-12);
  EXPECT_NEAR(g[3], 1000.0, 1e-9);
  const auto l = linspace(0.0, 1.0, 5);
  EXPECT_DOUBLE_EQ(l[2], 0.5);
}

}  // namespace
}  // namespace nanoservo::plot
