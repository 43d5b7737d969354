#pragma once
// frf.csv: a measured frequency response, one row per excitation frequency (tools/design/
// README.md, "Plant identification", the file's columns). Written by the board-side
// identification and read back by the fit, so both ends share this one reader and writer.
#include <complex>
#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace nanoservo::identify {

// Bad frf.csv content or file: the message names the file and the line.
class FrfError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct FrfPoint {
  double frequency_hz = 0.0;
  double amplitude_v = 0.0;
  std::complex<double> u;   // drive bin [V], peak-amplitude convention (2/N) sum u[n] e^{-jwnT}
  std::complex<double> y;   // encoder bin [m], same convention
  std::complex<double> g;   // Y/U [m/V], raw: no ZOH or computation-delay correction
  double g_sigma = 0.0;     // standard error of g [m/V], > 0
  double distortion = 0.0;  // (|Y(2f)| + |Y(3f)|) / |Y(f)|
  long periods = 0;         // excitation periods integrated
  std::optional<double> linearity;  // |G(a2)|/|G(a1)| - 1, when measured at two amplitudes
};

struct FrfData {
  std::vector<std::string> comments;  // the '#' lines, without "# " (excitation, board, ...)
  std::vector<FrfPoint> points;       // strictly increasing frequency_hz
};

// The one header line the file must carry after its comments.
inline constexpr const char* kFrfHeader =
    "frequency_hz,amplitude_v,u_re,u_im,y_re,y_im,g_re,g_im,g_sigma,distortion,periods,linearity";

// Parses frf.csv text; source names it in messages. Refuses (FrfError "source:line: ..."):
// a missing or wrong header, a row without 12 fields, a field that is not a finite number
// (NaN, inf, empty where a number is required), frequency_hz, amplitude_v or g_sigma not
// positive, periods not a positive integer, a negative distortion, a frequency not above the
// previous one (non-monotonic or duplicate), and fewer rows than min_points (the model's
// parameter count: a fit needs at least as many points as parameters).
FrfData parse_frf_csv(std::istream& in, const std::string& source, std::size_t min_points);
FrfData read_frf_csv(const std::filesystem::path& path, std::size_t min_points);

// The same file format; numbers with 17 significant digits, so a read after a write gives the
// same doubles. Throws FrfError if the file cannot be written.
void write_frf_csv(std::ostream& out, const FrfData& data);
void write_frf_csv(const std::filesystem::path& path, const FrfData& data);

}  // namespace nanoservo::identify
