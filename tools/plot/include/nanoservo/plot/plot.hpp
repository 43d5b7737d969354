#pragma once
// A small gnuplot front end for the design tool and the simulator: describe a figure as data,
// get a PNG. gnuplot (gnuplot-nox) runs as a child process; the data travel inline as
// datablocks, so no temporary files are left behind.
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace nanoservo::plot {

class PlotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Style { kLines, kPoints, kLinesPoints, kDashed, kSteps };

struct Series {
  std::string title;  // legend entry; empty means no legend entry
  std::vector<double> x;
  std::vector<double> y;
  Style style = Style::kLines;
  double line_width = 1.5;
  std::string color;  // gnuplot colour name or "#rrggbb"; empty picks the next default colour
  int point_type =
      7;  // gnuplot pointtype for kPoints / kLinesPoints (7 = filled circle, 2 = cross)
};

// Shorthand that keeps -Wmissing-field-initializers quiet at call sites.
[[nodiscard]] inline Series series(std::string title, std::vector<double> x, std::vector<double> y,
                                   Style style = Style::kLines, std::string color = {}) {
  Series out;
  out.title = std::move(title);
  out.x = std::move(x);
  out.y = std::move(y);
  out.style = style;
  out.color = std::move(color);
  return out;
}

struct Axis {
  std::string label;
  bool log_scale = false;
  std::optional<double> min;
  std::optional<double> max;
};

// A horizontal or vertical reference line (saturation bound, Nyquist frequency, ...).
struct ReferenceLine {
  enum class Orientation { kHorizontal, kVertical } orientation = Orientation::kHorizontal;
  double at = 0.0;
  std::string color = "gray40";
};

struct Figure {
  std::string title;
  Axis x;
  Axis y;
  std::vector<Series> series;
  std::vector<ReferenceLine> reference_lines;
  bool equal_aspect = false;                  // pole-zero maps, Nyquist/Popov plots
  std::string legend_position = "top right";  // gnuplot `set key` position words
  // The key on a white box over the curves: for dense traces (50 periods of a sine) that fill
  // the graph and run through the key's text. Off, the key is transparent and hides no point.
  bool legend_box = false;
};

// Several figures stacked on one page (multiplot), for example a signal and its zoom-in.
struct Page {
  std::vector<Figure> panels;
  int columns = 1;
  int width_px = 1000;
  int height_px = 650;
};

// Titles and labels are gnuplot enhanced text ("e_m" has a subscript m). Text that must print
// as typed, such as a user's scenario name ("my_run" printed as "my" with a subscript r), goes
// through literal(): the enhanced-text operators _ ^ { } @ & ~ get their escape.
[[nodiscard]] std::string literal(const std::string& text);

// The gnuplot script that draws the page into `png` (exposed for tests and debugging).
[[nodiscard]] std::string gnuplot_script(const Page& page, const std::filesystem::path& png);

// Renders the page to a PNG file. Uses the pngcairo terminal when this gnuplot has it,
// else png. Throws PlotError (naming the file) when gnuplot is missing, fails, or a series is
// malformed (x and y of different length, non-finite values on a log axis, ...).
void write_png(const Page& page, const std::filesystem::path& png);
inline void write_png(const Figure& figure, const std::filesystem::path& png) {
  write_png(Page{{figure}}, png);
}

// Log-spaced and linear grids, the usual x axes of the plots.
[[nodiscard]] std::vector<double> logspace(double first, double last, std::size_t count);
[[nodiscard]] std::vector<double> linspace(double first, double last, std::size_t count);

}  // namespace nanoservo::plot
