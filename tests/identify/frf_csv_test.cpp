// frf.csv: the round trip is exact, and each bad input is refused naming its line and column.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "nanoservo/identify/fit/frf_csv.hpp"

namespace nanoservo::identify {
namespace {

FrfData sample_data() {
  FrfData data;
  data.comments = {"excitation: 3 points, 20..2000 Hz", "board: virtual"};
  for (int i = 0; i < 3; ++i) {
    FrfPoint p;
    p.frequency_hz = 20.0 * std::pow(10.0, i);
    p.amplitude_v = 0.5 + 0.1 * i;
    p.u = {0.5, -1e-3 * i};
    p.y = {1.234567890123e-6 / (i + 1), -3.3e-7};
    p.g = p.y / p.u;
    p.g_sigma = 1e-9 * (i + 1);
    p.distortion = 0.01 / 3.0;
    p.periods = 4 + i;
    if (i != 1) p.linearity = -0.0123 * i;
    data.points.push_back(p);
  }
  return data;
}

std::string text_of(const FrfData& data) {
  std::ostringstream out;
  write_frf_csv(out, data);
  return out.str();
}

FrfData parse(const std::string& text, std::size_t min_points = 3) {
  std::istringstream in(text);
  return parse_frf_csv(in, "frf.csv", min_points);
}

// The text with data row `row` (0-based) replaced.
std::string with_row(std::size_t row, const std::string& replacement) {
  std::istringstream in(text_of(sample_data()));
  std::string line, out;
  std::size_t data_row = 0;
  bool header_seen = false;
  while (std::getline(in, line)) {
    if (header_seen && data_row++ == row) line = replacement;
    if (line == kFrfHeader) header_seen = true;
    out += line + "\n";
  }
  return out;
}

std::string refusal(const std::string& text, std::size_t min_points = 3) {
  try {
    (void)parse(text, min_points);
  } catch (const FrfError& error) {
    return error.what();
  }
  return "accepted";
}

TEST(FrfCsv, RoundTripIsExact) {
  const FrfData written = sample_data();
  const FrfData read = parse(text_of(written));
  EXPECT_EQ(read.comments, written.comments);
  ASSERT_EQ(read.points.size(), written.points.size());
  for (std::size_t i = 0; i < read.points.size(); ++i) {
    const FrfPoint& a = read.points[i];
    const FrfPoint& b = written.points[i];
    EXPECT_EQ(a.frequency_hz, b.frequency_hz);
    EXPECT_EQ(a.amplitude_v, b.amplitude_v);
    EXPECT_EQ(a.u, b.u);
    EXPECT_EQ(a.y, b.y);
    EXPECT_EQ(a.g, b.g);
    EXPECT_EQ(a.g_sigma, b.g_sigma);
    EXPECT_EQ(a.distortion, b.distortion);
    EXPECT_EQ(a.periods, b.periods);
    EXPECT_EQ(a.linearity, b.linearity);
  }
}

TEST(FrfCsv, AcceptsCrlfLineEnds) {
  std::string text = text_of(sample_data());
  std::string crlf;
  for (const char c : text) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  EXPECT_EQ(parse(crlf).points.size(), 3U);
}

// Row 1 (0-based) of the sample is file line 4: two comments, the header, row 0.
TEST(FrfCsv, RefusesNan) {
  EXPECT_EQ(refusal(with_row(1, "200,0.6,0.5,0,1e-7,0,2e-7,nan,1e-9,0,5,")),
            "frf.csv:5: g_im: nan is not finite");
}

TEST(FrfCsv, RefusesInfinity) {
  EXPECT_EQ(refusal(with_row(1, "200,0.6,0.5,0,inf,0,2e-7,0,1e-9,0,5,")),
            "frf.csv:5: y_re: inf is not finite");
}

TEST(FrfCsv, RefusesDuplicateFrequency) {
  EXPECT_EQ(refusal(with_row(1, "20,0.6,0.5,0,1e-7,0,2e-7,0,1e-9,0,5,")),
            "frf.csv:5: frequency_hz 20 is not above the previous row's 20 (duplicate or "
            "non-monotonic)");
}

TEST(FrfCsv, RefusesDecreasingFrequency) {
  EXPECT_NE(refusal(with_row(2, "100,0.6,0.5,0,1e-7,0,2e-7,0,1e-9,0,5,"))
                .find("frf.csv:6: frequency_hz 100"),
            std::string::npos);
}

TEST(FrfCsv, RefusesNonPositiveSigma) {
  EXPECT_EQ(refusal(with_row(0, "20,0.6,0.5,0,1e-7,0,2e-7,0,0,0,5,")),
            "frf.csv:4: g_sigma: 0 must be positive");
}

TEST(FrfCsv, RefusesFractionalPeriods) {
  EXPECT_EQ(refusal(with_row(0, "20,0.6,0.5,0,1e-7,0,2e-7,0,1e-9,0,5.5,")),
            "frf.csv:4: periods: '5.5' is not a positive integer");
}

TEST(FrfCsv, RefusesMissingField) {
  EXPECT_EQ(refusal(with_row(0, "20,0.6,0.5,0,1e-7,0,2e-7,0,1e-9,0,5")),
            "frf.csv:4: 11 fields, the header has 12");
}

TEST(FrfCsv, RefusesEmptyNumber) {
  EXPECT_EQ(refusal(with_row(0, "20,,0.5,0,1e-7,0,2e-7,0,1e-9,0,5,")),
            "frf.csv:4: amplitude_v: '' is not a number");
}

TEST(FrfCsv, RefusesWrongHeader) {
  EXPECT_EQ(refusal("# c\nfrequency,g\n20,1\n"),
            "frf.csv:2: expected the header line '" + std::string(kFrfHeader) + "'");
}

TEST(FrfCsv, RefusesMissingHeader) {
  EXPECT_EQ(refusal("# only a comment\n"),
            "frf.csv: no header line '" + std::string(kFrfHeader) + "'");
}

TEST(FrfCsv, RefusesFewerPointsThanParameters) {
  EXPECT_EQ(refusal(text_of(sample_data()), 4),
            "frf.csv: 3 frequency points, fewer than the model's 4 parameters");
}

TEST(FrfCsv, MissingFileIsNamed) {
  try {
    (void)read_frf_csv("/no-such-dir/frf.csv", 4);
    FAIL() << "accepted a missing file";
  } catch (const FrfError& error) {
    EXPECT_EQ(std::string(error.what()), "/no-such-dir/frf.csv: cannot open");
  }
}

}  // namespace
}  // namespace nanoservo::identify
