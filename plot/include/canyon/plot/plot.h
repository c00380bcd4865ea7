// Charts as PNG images for reports and documentation: line / time-series charts and 2-D scatter
// charts (east/north metres at equal aspect), with axes, "nice" ticks, axis titles, a title and
// a legend. Drawn with OpenCV (anti-aliased lines, Hershey fonts), which stays behind this
// header: callers see plain values and an RGB image.
//
// One chart type serves both: a series with `line` joins its points, one without draws
// markers; `ChartOptions::equal_aspect` gives both axes the same units per pixel. Output is
// deterministic: the same chart gives the same pixels and the same PNG bytes.
//
// Text is drawn with OpenCV's Hershey fonts, which have printable ASCII only: other characters
// are drawn as '?'.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace canyon::plot {

struct Colour {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Colour&, const Colour&) = default;
};

// The Okabe-Ito palette (Okabe & Ito 2008, "Color Universal Design"), distinguishable under the
// common colour-vision deficiencies, without its yellow (too pale on white): blue, vermillion,
// bluish green, reddish purple, orange, sky blue, black; then again from the start.
Colour PaletteColour(std::size_t index);

enum class Marker { kNone, kCircle, kSquare, kTriangle, kDiamond, kCross, kPlus, kStar };
// Circle, square, triangle, diamond, cross, plus, then again from the start.
Marker PaletteMarker(std::size_t index);

// One named series of points in data units. Points whose x or y is not finite are skipped and
// break the line.
struct Series {
  std::string name;  // legend entry; "" keeps the series out of the legend
  std::vector<double> x, y;
  std::optional<Colour> colour;  // unset: PaletteColour(index of the series in the chart)
  bool line = true;              // join consecutive points
  double line_width_px = 2.0;
  // Unset: none for a line, PaletteMarker(index of the series) for points without a line.
  std::optional<Marker> marker;
  double marker_size_px = 7.0;  // the marker's width
  bool marker_filled = true;
  // (0, 1]: the series is drawn over what lies below with this weight (overlapping points of
  // one series do not add up), so that dense series leave the others visible.
  double opacity = 1.0;
  // Drawn after every other series, its markers outlined in black (a truth point).
  bool highlight = false;
};

struct AxisOptions {
  std::string title;
  // Unset: the data's extent (with include_zero, also 0) widened to the nearest ticks.
  std::optional<double> min, max;
  bool include_zero = false;
};

enum class LegendPlace { kAuto, kTopRight, kTopLeft, kBottomRight, kBottomLeft, kHidden };

struct ChartOptions {
  int width_px = 1200;
  int height_px = 800;
  std::string title;
  AxisOptions x, y;
  // kAuto: the corner of the plot area where the legend covers the fewest points.
  LegendPlace legend = LegendPlace::kAuto;
  bool grid = true;           // light lines at the ticks
  bool equal_aspect = false;  // one data unit is as many pixels on x as on y
  double font_scale = 1.0;    // every text, relative to the default sizes for 1200 x 800

  // "" or the first invalid member, e.g. "ChartOptions::width_px = 10, must be >= 200".
  std::string Validate() const;
};

struct Chart {
  ChartOptions options;
  std::vector<Series> series;

  // "" or the first problem: the options', or a series whose x and y differ in length or
  // whose style is out of range.
  std::string Validate() const;
};

// An image, 8-bit RGB, rows top to bottom.
struct Image {
  int width_px = 0, height_px = 0;
  std::vector<std::uint8_t> rgb;  // width_px * height_px * 3

  Colour At(int x_px, int y_px) const;
};

// Where the data went: pixel = PixelX(x), PixelY(y) (pixel centres at integer coordinates,
// x to the right, y down), the axis ranges and the ticks drawn.
struct ChartFrame {
  int plot_left_px = 0, plot_top_px = 0, plot_right_px = 0, plot_bottom_px = 0;  // inclusive
  double x_min = 0.0, x_max = 1.0, y_min = 0.0, y_max = 1.0;
  std::vector<double> x_ticks, y_ticks;
  double tick_step_x = 0.0, tick_step_y = 0.0;
  // The legend's box (empty when hidden or when no series has a name).
  int legend_left_px = 0, legend_top_px = 0, legend_width_px = 0, legend_height_px = 0;

  double PixelX(double x) const;
  double PixelY(double y) const;
};

struct RenderedChart {
  Image image;
  ChartFrame frame;
};

// Draws the chart. The chart must be valid (assert).
RenderedChart Render(const Chart& chart);

// PNG bytes of an image (zlib level 9, no time stamp, so the same image gives the same bytes).
std::vector<std::uint8_t> EncodePng(const Image& image);
// Writes the PNG; "" or why it could not be written.
std::string WritePng(const Image& image, const std::string& path);

// Ticks at "nice" round steps (1, 2 or 5 times a power of ten) over [min, max], about `target`
// of them: Heckbert, "Nice numbers for graph labels", Graphics Gems (1990). With `loose` the
// first and last tick lie at or beyond min and max (the axis is widened to them); otherwise
// every tick lies within [min, max].
struct Ticks {
  double step = 1.0;
  std::vector<double> values;
};
Ticks NiceTicks(double min, double max, int target, bool loose);
// The step alone: Heckbert's, NiceNumber(NiceNumber(range, false) / (target - 1), true).
double NiceStep(double range, int target);
// A number 1, 2 or 5 times a power of ten: the nearest to x > 0 (round), or the smallest at
// least x (Heckbert's nicenum). 1 for x <= 0.
double NiceNumber(double x, bool round);
// A tick label with as many decimals as the step needs ("0", "2.5", "-10", "0.25"), never "-0".
std::string FormatTick(double value, double step);

}  // namespace canyon::plot
