// frf.csv reader and writer (frf_csv.hpp).
#include "nanoservo/identify/fit/frf_csv.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <istream>
#include <ostream>
#include <sstream>
#include <string_view>

namespace nanoservo::identify {
namespace {

constexpr std::size_t kColumns = 12;

class LineReader {
 public:
  LineReader(const std::string& source, std::size_t line) : source_(source), line_(line) {}

  [[noreturn]] void fail(const std::string& message) const {
    throw FrfError(source_ + ":" + std::to_string(line_) + ": " + message);
  }

  double number(std::string_view field, const char* column) const {
    double value = 0.0;
    const auto* end = field.data() + field.size();
    const auto [ptr, ec] = std::from_chars(field.data(), end, value);
    if (field.empty() || ec != std::errc() || ptr != end) {
      fail(std::string(column) + ": '" + std::string(field) + "' is not a number");
    }
    if (!std::isfinite(value))
      fail(std::string(column) + ": " + std::string(field) + " is not finite");
    return value;
  }

  double positive(std::string_view field, const char* column) const {
    const double value = number(field, column);
    if (value <= 0.0) fail(std::string(column) + ": " + std::string(field) + " must be positive");
    return value;
  }

  long count(std::string_view field, const char* column) const {
    long value = 0;
    const auto* end = field.data() + field.size();
    const auto [ptr, ec] = std::from_chars(field.data(), end, value);
    if (field.empty() || ec != std::errc() || ptr != end || value <= 0) {
      fail(std::string(column) + ": '" + std::string(field) + "' is not a positive integer");
    }
    return value;
  }

 private:
  const std::string& source_;
  std::size_t line_;
};

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(
        line.substr(start, comma == std::string_view::npos ? line.npos : comma - start));
    if (comma == std::string_view::npos) return fields;
    start = comma + 1;
  }
}

FrfPoint parse_row(std::string_view text, const LineReader& at) {
  const auto f = split_fields(text);
  if (f.size() != kColumns) {
    at.fail(std::to_string(f.size()) + " fields, the header has " + std::to_string(kColumns));
  }
  FrfPoint p;
  p.frequency_hz = at.positive(f[0], "frequency_hz");
  p.amplitude_v = at.positive(f[1], "amplitude_v");
  p.u = {at.number(f[2], "u_re"), at.number(f[3], "u_im")};
  p.y = {at.number(f[4], "y_re"), at.number(f[5], "y_im")};
  p.g = {at.number(f[6], "g_re"), at.number(f[7], "g_im")};
  p.g_sigma = at.positive(f[8], "g_sigma");
  p.distortion = at.number(f[9], "distortion");
  if (p.distortion < 0.0) at.fail("distortion: " + std::string(f[9]) + " must not be negative");
  p.periods = at.count(f[10], "periods");
  if (!f[11].empty()) p.linearity = at.number(f[11], "linearity");
  return p;
}

std::string_view trimmed(const std::string& line) {
  std::string_view view(line);
  if (!view.empty() && view.back() == '\r') view.remove_suffix(1);
  return view;
}

std::string number_text(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

}  // namespace

FrfData parse_frf_csv(std::istream& in, const std::string& source, std::size_t min_points) {
  FrfData data;
  std::string raw;
  std::size_t line = 0;
  bool header_seen = false;
  while (std::getline(in, raw)) {
    ++line;
    const std::string_view text = trimmed(raw);
    const LineReader at(source, line);
    if (!header_seen && !text.empty() && text.front() == '#') {
      std::string_view comment = text.substr(1);
      if (!comment.empty() && comment.front() == ' ') comment.remove_prefix(1);
      data.comments.emplace_back(comment);
      continue;
    }
    if (!header_seen) {
      if (text != kFrfHeader) at.fail("expected the header line '" + std::string(kFrfHeader) + "'");
      header_seen = true;
      continue;
    }
    if (text.empty()) at.fail("empty line");
    FrfPoint point = parse_row(text, at);
    if (!data.points.empty() && point.frequency_hz <= data.points.back().frequency_hz) {
      at.fail("frequency_hz " + number_text(point.frequency_hz) +
              " is not above the previous row's " + number_text(data.points.back().frequency_hz) +
              " (duplicate or non-monotonic)");
    }
    data.points.push_back(point);
  }
  if (!header_seen) throw FrfError(source + ": no header line '" + std::string(kFrfHeader) + "'");
  if (data.points.size() < min_points) {
    throw FrfError(source + ": " + std::to_string(data.points.size()) +
                   " frequency points, fewer than the model's " + std::to_string(min_points) +
                   " parameters");
  }
  return data;
}

FrfData read_frf_csv(const std::filesystem::path& path, std::size_t min_points) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    throw FrfError(path.string() + ": is a directory, not an frf.csv file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FrfError(path.string() + ": cannot open");
  return parse_frf_csv(in, path.string(), min_points);
}

void write_frf_csv(std::ostream& out, const FrfData& data) {
  for (const std::string& comment : data.comments) out << "# " << comment << '\n';
  out << kFrfHeader << '\n';
  for (const FrfPoint& p : data.points) {
    for (const double value : {p.frequency_hz, p.amplitude_v, p.u.real(), p.u.imag(), p.y.real(),
                               p.y.imag(), p.g.real(), p.g.imag(), p.g_sigma, p.distortion}) {
      out << number_text(value) << ',';
    }
    out << p.periods << ',';
    if (p.linearity) out << number_text(*p.linearity);
    out << '\n';
  }
}

void write_frf_csv(const std::filesystem::path& path, const FrfData& data) {
  std::ofstream out(path, std::ios::binary);
  write_frf_csv(out, data);
  out.flush();
  if (!out) throw FrfError("cannot write " + path.string());
}

}  // namespace nanoservo::identify
