// Triangle references in scenario files: the keys, their checks, the slew model
// (triangle_drive.hpp) and the scan indices (scan_metrics.hpp) on a synthetic signal.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "scan_metrics.hpp"
#include "scenario.hpp"
#include "triangle_drive.hpp"

namespace nanoservo::sim {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_scenario(text, "bad.toml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

const std::string kTriangle =
    "name = \"x\"\n[reference]\nwaveform = \"triangle\"\namplitude_um = 40.0\n"
    "offset_um = 50.0\nfrequency_hz = 10.0\n";

TEST(TriangleReference, RasterScenariosAreTrianglesOver80um) {
  for (const char* name : {"raster-10hz", "raster-25hz", "raster-50hz"}) {
    const Scenario s = load_scenario(name);
    EXPECT_EQ(s.reference.waveform, "triangle") << name;
    EXPECT_DOUBLE_EQ(2.0 * s.reference.amplitude_um, 80.0) << name;
    EXPECT_DOUBLE_EQ(s.reference.scan_fraction, 0.8) << name;
    EXPECT_EQ(s.stage.preset, "paper") << name;
  }
  const Scenario sine = parse_scenario("name = \"x\"\n", "x.toml");
  EXPECT_EQ(sine.reference.waveform, "sine");
  EXPECT_DOUBLE_EQ(parse_scenario(kTriangle, "x.toml").reference.scan_fraction, 0.8);
}

TEST(TriangleReference, ScanFractionOutsideZeroToOneIsRejected) {
  for (const char* value : {"0.0", "-0.5", "1.25"}) {
    EXPECT_NE(error_of(kTriangle + "scan_fraction = " + value + "\n")
                  .find("bad.toml: [reference] scan_fraction: must lie in (0, 1]"),
              std::string::npos)
        << value;
  }
  EXPECT_EQ(error_of(kTriangle + "scan_fraction = 1.0\n"), "");
  EXPECT_NE(error_of("name = \"x\"\n[reference]\nscan_fraction = 0.5\n")
                .find("scan_fraction: applies to waveform = \"triangle\" only"),
            std::string::npos);
  EXPECT_NE(error_of(kTriangle + "turnaround_fraction = 1.5\n")
                .find("[reference] turnaround_fraction: must lie in [0, 1]"),
            std::string::npos);
}

// On a line the drive is (a0 r + a1 v)/b0 (triangle_drive.hpp): for 10 ... 90 um at 50 Hz,
// v = 8000 um/s, the falling line's bottom end needs (3.52e10·10e-6 − 1.09e7·8e-3)/5.13e5.
TEST(TriangleReference, SharpTriangleDriveIsTheLineEndsOfTheIdentifiedStage) {
  const TriangleDrive d = triangle_drive(40.0, 50.0, 50.0, 0.0);
  EXPECT_DOUBLE_EQ(d.line_velocity_um_s, 8000.0);
  EXPECT_NEAR(d.u_min_v, (3.52e10 * 10e-6 - 1.09e7 * 8e-3) / 5.13e5, 1e-12);
  EXPECT_NEAR(d.u_max_v, (3.52e10 * 90e-6 + 1.09e7 * 8e-3) / 5.13e5, 1e-12);
  EXPECT_DOUBLE_EQ(d.turnaround_accel_um_s2, 0.0);
}

// The slowest 80 um triangle the 10 V actuator cannot drive: the falling line reaches r = 10 um
// at v with 10e-6·a0 = a1·v, v = 32 294 um/s, 202 Hz. Just below it runs, just above it is
// refused, naming the key, the drive and the bounds.
TEST(TriangleReference, TriangleTheActuatorCannotFollowIsRejected) {
  const double limit_hz = 10e-6 * 3.52e10 / 1.09e7 / (4.0 * 40e-6);
  EXPECT_NEAR(limit_hz, 201.8, 0.1);
  const auto at = [&](double hz) {
    return error_of(
        "name = \"x\"\n[reference]\nwaveform = \"triangle\"\namplitude_um = 40.0\n"
        "offset_um = 50.0\nfrequency_hz = " +
        std::to_string(hz) + "\n");
  };
  EXPECT_EQ(at(0.99 * limit_hz), "");
  const std::string message = at(1.01 * limit_hz);
  EXPECT_NE(message.find("bad.toml: [reference] frequency_hz: the triangle 50 +- 40 um"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("outside the actuator's [0, 10] V"), std::string::npos) << message;
  // The sine of the same range never needs that drive at its extremes (its velocity is 0
  // there): the check is the triangle's.
  EXPECT_EQ(error_of("name = \"x\"\n[reference]\namplitude_um = 40.0\noffset_um = 50.0\n"
                     "frequency_hz = 205.0\n"),
            "");
}

// Rounding lets a triangle down to the stroke's floor run: 0 ... 100 um sharp needs a negative
// drive on every falling line's end; with half of each line turning the velocity is gone by
// then.
TEST(TriangleReference, RoundingKeepsTheDriveInsideTheActuatorRange) {
  EXPECT_LT(triangle_drive(50.0, 50.0, 10.0, 0.0).u_min_v, 0.0);
  const TriangleDrive rounded = triangle_drive(50.0, 50.0, 10.0, 0.5);
  EXPECT_GE(rounded.u_min_v, 0.0);
  EXPECT_LE(rounded.u_max_v, 10.0);
  // The blend's peak acceleration, 2π f v / ρ (unit_waveforms.hpp).
  EXPECT_NEAR(rounded.turnaround_accel_um_s2, 2.0 * M_PI * 10.0 * rounded.line_velocity_um_s / 0.5,
              1e-9 * rounded.turnaround_accel_um_s2);
}

// e = the phase's distance from the line centre, in um per quarter period: over the central
// fraction s of each line the largest |e| is s, and the RMS of a uniform ramp over [0, s] is
// s/√3 (1000 samples a period, both lines, the window's bounds honoured).
TEST(ScanIndices, CentralPartOfEachLineOfASyntheticSignal) {
  for (const double s : {0.8, 0.5, 1.0}) {
    ScanAccumulator acc(1000, 2999, s);
    for (std::int64_t n = 0; n < 5000; ++n) {
      const double periods = static_cast<double>(n) / 1000.0;
      const auto phase = static_cast<std::uint32_t>(
          std::llround(std::fmod(periods, 1.0) * 4294967296.0) & 0xFFFFFFFFLL);
      const double x = std::fmod(periods + 0.25, 0.5) - 0.25;  // from the centre, periods
      const double e_um = n < 1000 || n > 2999 ? 1e3 : std::abs(x) * 4.0;
      acc.add(n, phase, e_um);
    }
    const ScanIndices i = acc.indices();
    EXPECT_NEAR(i.e_m_nm, s * 1e3, 1e3 * 4.0 / 1000.0) << s;  // within one sample's step
    EXPECT_NEAR(i.l2_nm, s / std::sqrt(3.0) * 1e3, 2.0) << s;
    EXPECT_NEAR(static_cast<double>(i.samples), s * 2000.0, 5.0) << s;
  }
}

TEST(ScanIndices, LineCentresAreTheTriangleZeroCrossings) {
  const ScanLine line(0.5);
  EXPECT_TRUE(line.imaged(0U));            // rising line's centre
  EXPECT_TRUE(line.imaged(0x80000000U));   // falling line's centre
  EXPECT_FALSE(line.imaged(0x40000000U));  // peak
  EXPECT_FALSE(line.imaged(0xC0000000U));  // trough
  EXPECT_TRUE(line.imaged(0x20000000U));   // exactly a quarter line from the centre: the edge
  EXPECT_FALSE(line.imaged(0x20000001U));
  EXPECT_TRUE(ScanLine(1.0).imaged(0x40000000U));
}

}  // namespace
}  // namespace nanoservo::sim
