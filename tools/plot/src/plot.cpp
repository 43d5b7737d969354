#include "nanoservo/plot/plot.hpp"

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <locale>
#include <sstream>
#include <string_view>

namespace nanoservo::plot {
namespace {

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

const char* style_words(Style style) {
  switch (style) {
    case Style::kLines:
      return "lines";
    case Style::kPoints:
      return "points";
    case Style::kLinesPoints:
      return "linespoints";
    case Style::kDashed:
      return "lines dashtype 2";
    case Style::kSteps:
      return "steps";
  }
  return "lines";
}

void check_series(const Figure& figure, const Series& series) {
  const std::string where = "figure '" + figure.title + "', series '" + series.title + "'";
  if (series.x.size() != series.y.size()) {
    throw PlotError(where + ": x has " + std::to_string(series.x.size()) + " points, y has " +
                    std::to_string(series.y.size()));
  }
  for (std::size_t i = 0; i < series.x.size(); ++i) {
    // NaN is allowed: gnuplot leaves a gap there. Infinities are not.
    if (std::isinf(series.x[i]) || std::isinf(series.y[i])) {
      throw PlotError(where + ": infinite value at point " + std::to_string(i));
    }
  }
}

void axis_commands(std::ostringstream& s, const char* name, const Axis& axis) {
  s << "set " << name << "label " << quoted(axis.label) << "\n";
  if (axis.log_scale) {
    s << "set logscale " << name << "\nset format " << name << " \"10^{%T}\"\n";
  } else {
    s << "unset logscale " << name << "\nset format " << name << " \"%g\"\n";
  }
  const auto bound = [](const std::optional<double>& value) {
    if (!value) return std::string("*");
    char text[32];
    std::snprintf(text, sizeof text, "%.9g", *value);
    return std::string(text);
  };
  s << "set " << name << "range [" << bound(axis.min) << ":" << bound(axis.max) << "]\n";
}

void figure_commands(std::ostringstream& s, const Figure& figure, std::size_t index) {
  for (std::size_t k = 0; k < figure.series.size(); ++k) {
    const Series& series = figure.series[k];
    check_series(figure, series);
    s << "$d" << index << "_" << k << " << EOD\n";
    for (std::size_t i = 0; i < series.x.size(); ++i) {
      if (std::isnan(series.x[i]) || std::isnan(series.y[i])) {
        s << "\n";  // a blank line breaks the curve
        continue;
      }
      char line[64];
      std::snprintf(line, sizeof line, "%.9g %.9g\n", series.x[i], series.y[i]);
      s << line;
    }
    s << "EOD\n";
  }
  s << "set title " << quoted(figure.title) << "\n";
  axis_commands(s, "x", figure.x);
  axis_commands(s, "y", figure.y);
  // Stated either way: multiplot panels inherit the previous panel's key settings.
  s << "set key " << figure.legend_position
    << (figure.legend_box ? " opaque box" : " noopaque nobox") << "\n";
  s << (figure.equal_aspect ? "set size ratio -1\n" : "set size noratio\n");
  s << "unset arrow\n";
  for (const ReferenceLine& line : figure.reference_lines) {
    char at[32];
    std::snprintf(at, sizeof at, "%.9g", line.at);
    if (line.orientation == ReferenceLine::Orientation::kHorizontal) {
      s << "set arrow from graph 0, first " << at << " to graph 1, first " << at;
    } else {
      s << "set arrow from first " << at << ", graph 0 to first " << at << ", graph 1";
    }
    s << " nohead dashtype 3 linecolor rgb " << quoted(line.color) << "\n";
  }
  if (figure.series.empty()) {
    s << "plot NaN notitle\n";
    return;
  }
  s << "plot ";
  for (std::size_t k = 0; k < figure.series.size(); ++k) {
    const Series& series = figure.series[k];
    if (k > 0) s << ", \\\n     ";
    s << "$d" << index << "_" << k << " using 1:2 with " << style_words(series.style)
      << " linewidth " << series.line_width;
    if (series.style == Style::kPoints || series.style == Style::kLinesPoints) {
      s << " pointtype " << series.point_type;
    }
    if (!series.color.empty()) s << " linecolor rgb " << quoted(series.color);
    s << (series.title.empty() ? std::string(" notitle") : " title " + quoted(series.title));
  }
  s << "\n";
}

bool gnuplot_has_pngcairo() {
  static const bool has = [] {
    FILE* pipe = popen("gnuplot -e \"set terminal\" 2>&1", "r");
    if (pipe == nullptr) return false;
    std::string text;
    char buffer[512];
    while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) text += buffer;
    pclose(pipe);
    return text.find("pngcairo") != std::string::npos;
  }();
  return has;
}

}  // namespace

std::string literal(const std::string& text) {
  std::string out;
  for (char c : text) {
    // One backslash here; quoted() doubles it inside the script's double-quoted string.
    if (std::string_view("_^{}@&~").find(c) != std::string_view::npos) out += '\\';
    out += c;
  }
  return out;
}

std::string gnuplot_script(const Page& page, const std::filesystem::path& png) {
  if (page.panels.empty()) throw PlotError(png.string() + ": a page needs at least one figure");
  if (page.columns < 1) throw PlotError(png.string() + ": columns must be at least 1");
  std::ostringstream s;
  s.imbue(std::locale::classic());
  if (gnuplot_has_pngcairo()) {
    s << "set terminal pngcairo enhanced font \"sans,10\" size " << page.width_px << ","
      << page.height_px << "\n";
  } else {
    s << "set terminal png enhanced size " << page.width_px << "," << page.height_px << "\n";
  }
  s << "set output " << quoted(png.string()) << "\n";
  s << "set grid\nset encoding utf8\n";
  const std::size_t columns = static_cast<std::size_t>(page.columns);
  const std::size_t rows = (page.panels.size() + columns - 1) / columns;
  if (page.panels.size() > 1) s << "set multiplot layout " << rows << "," << columns << "\n";
  for (std::size_t i = 0; i < page.panels.size(); ++i) figure_commands(s, page.panels[i], i);
  if (page.panels.size() > 1) s << "unset multiplot\n";
  s << "set output\n";
  return s.str();
}

void write_png(const Page& page, const std::filesystem::path& png) {
  const std::string script = gnuplot_script(page, png);
  FILE* pipe = popen("gnuplot >/dev/null", "w");
  if (pipe == nullptr) throw PlotError(png.string() + ": cannot start gnuplot");
  const bool written = std::fwrite(script.data(), 1, script.size(), pipe) == script.size();
  const int status = pclose(pipe);
  if (!written || status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw PlotError(png.string() + ": gnuplot failed (exit status " + std::to_string(status) + ")");
  }
  std::error_code ec;
  if (!std::filesystem::exists(png, ec) || std::filesystem::file_size(png, ec) == 0) {
    throw PlotError(png.string() + ": gnuplot wrote no image");
  }
}

std::vector<double> logspace(double first, double last, std::size_t count) {
  std::vector<double> out(count);
  if (count == 1) return {first};
  const double a = std::log10(first);
  const double b = std::log10(last);
  for (std::size_t i = 0; i < count; ++i) {
    out[i] = std::pow(10.0, a + (b - a) * static_cast<double>(i) / static_cast<double>(count - 1));
  }
  return out;
}

std::vector<double> linspace(double first, double last, std::size_t count) {
  std::vector<double> out(count);
  if (count == 1) return {first};
  for (std::size_t i = 0; i < count; ++i) {
    out[i] = first + (last - first) * static_cast<double>(i) / static_cast<double>(count - 1);
  }
  return out;
}

}  // namespace nanoservo::plot
