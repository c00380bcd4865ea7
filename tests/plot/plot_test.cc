// Charts: ticks, the axis mapping against the pixels drawn, equal aspect, the legend, gaps,
// clipping, determinism and the PNG file.
#include "canyon/plot/plot.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace canyon::plot {
namespace {

constexpr Colour kWhite{255, 255, 255};

bool IsWhite(const Colour& c) { return c == kWhite; }

Colour At(const RenderedChart& r, double x_px, double y_px) {
  return r.image.At(static_cast<int>(std::lround(x_px)), static_cast<int>(std::lround(y_px)));
}

// A chart with fixed ranges x [0, 10], y [0, 5], no grid and no legend, so that every coloured
// pixel inside the plot area is a series'.
Chart Bare() {
  Chart c;
  c.options.x.min = 0.0;
  c.options.x.max = 10.0;
  c.options.y.min = 0.0;
  c.options.y.max = 5.0;
  c.options.grid = false;
  c.options.legend = LegendPlace::kHidden;
  return c;
}

Series Line(std::vector<double> x, std::vector<double> y, Colour colour, double width_px = 3.0) {
  Series s;
  s.x = std::move(x);
  s.y = std::move(y);
  s.colour = colour;
  s.line_width_px = width_px;
  return s;
}

TEST(NiceTicks, LooseTicksCoverTheRangeAtOneTwoFiveSteps) {
  const Ticks a = NiceTicks(0.0, 9.3, 6, true);
  EXPECT_EQ(a.step, 2.0);
  EXPECT_EQ(a.values, (std::vector<double>{0, 2, 4, 6, 8, 10}));
  const Ticks b = NiceTicks(-3.7, 12.2, 8, true);
  EXPECT_EQ(b.step, 2.0);
  EXPECT_EQ(b.values.front(), -4.0);
  EXPECT_EQ(b.values.back(), 14.0);
  const Ticks c = NiceTicks(0.013, 0.087, 5, false);  // within the range
  EXPECT_DOUBLE_EQ(c.step, 0.02);
  ASSERT_EQ(c.values.size(), 4u);
  EXPECT_DOUBLE_EQ(c.values.front(), 0.02);
  EXPECT_DOUBLE_EQ(c.values.back(), 0.08);
  const Ticks d = NiceTicks(0.0, 986.0, 10, true);
  EXPECT_EQ(d.step, 100.0);
  EXPECT_EQ(d.values.back(), 1000.0);
  // Every step is 1, 2 or 5 times a power of ten, for any range.
  for (double range = 1e-3; range < 1e6; range *= 1.37) {
    for (int target = 3; target <= 12; ++target) {
      const double step = NiceStep(range, target);
      const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
      EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 ||
                  std::abs(mantissa - 5) < 1e-9)
          << range << " " << target << " " << step;
      const Ticks t = NiceTicks(-0.3 * range, 0.7 * range, target, true);
      EXPECT_LE(t.values.front(), -0.3 * range);
      EXPECT_GE(t.values.back(), 0.7 * range);
      EXPECT_LE(t.values.size(), static_cast<std::size_t>(2 * target + 2));
    }
  }
}

TEST(FormatTick, DecimalsFromTheStepAndNoNegativeZero) {
  EXPECT_EQ(FormatTick(10.0, 5.0), "10");
  EXPECT_EQ(FormatTick(0.1 * 3, 0.1), "0.3");
  EXPECT_EQ(FormatTick(2.5, 2.5), "2.5");
  EXPECT_EQ(FormatTick(0.25, 0.25), "0.25");
  EXPECT_EQ(FormatTick(-20.0, 10.0), "-20");
  EXPECT_EQ(FormatTick(-1e-12, 0.5), "0.0");
  EXPECT_EQ(FormatTick(-0.0, 1.0), "0");
  EXPECT_EQ(FormatTick(0.04, 0.02), "0.04");
}

TEST(Chart, ValidateNamesTheMember) {
  Chart c;
  EXPECT_EQ(c.Validate(), "");
  c.options.width_px = 10;
  EXPECT_EQ(c.Validate(), "ChartOptions::width_px = 10, must be in [200, 10000]");
  c = Chart{};
  c.options.y.min = 3.0;
  c.options.y.max = 3.0;
  EXPECT_EQ(c.Validate(), "ChartOptions::y.max = 3.000000, must be > y.min = 3.000000");
  c = Chart{};
  c.series.push_back(Line({1, 2}, {1}, {0, 0, 0}));
  EXPECT_EQ(c.Validate(), "Chart::series[0]: x has 2 values, y 1");
  c.series[0].y = {1, 2};
  c.series[0].opacity = 0.0;
  EXPECT_EQ(c.Validate(), "Chart::series[0].opacity = 0.000000, must be in (0, 1]");
}

TEST(Chart, AxisMappingPutsTheRangeOnThePlotArea) {
  const RenderedChart r = Render(Bare());
  const ChartFrame& f = r.frame;
  EXPECT_EQ(r.image.width_px, 1200);
  EXPECT_EQ(r.image.height_px, 800);
  EXPECT_EQ(f.x_min, 0.0);
  EXPECT_EQ(f.x_max, 10.0);
  EXPECT_DOUBLE_EQ(f.PixelX(0.0), f.plot_left_px);
  EXPECT_DOUBLE_EQ(f.PixelX(10.0), f.plot_right_px);
  EXPECT_DOUBLE_EQ(f.PixelY(0.0), f.plot_bottom_px);
  EXPECT_DOUBLE_EQ(f.PixelY(5.0), f.plot_top_px);
  // A plot area that leaves room for the labels and uses most of the image.
  EXPECT_GT(f.plot_left_px, 40);
  EXPECT_GT(f.plot_right_px - f.plot_left_px, 1000);
  EXPECT_GT(f.plot_bottom_px - f.plot_top_px, 650);
  EXPECT_EQ(f.x_ticks, (std::vector<double>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10}));
  // The frame is drawn at the area's edge.
  EXPECT_FALSE(IsWhite(r.image.At(f.plot_left_px, (f.plot_top_px + f.plot_bottom_px) / 2)));
}

TEST(Chart, PixelsOfAKnownSeriesLandWhereTheMappingSays) {
  const Colour red{200, 0, 0}, blue{0, 0, 200};
  Chart c = Bare();
  c.series.push_back(Line({0.5, 9.5}, {3.0, 3.0}, red));   // horizontal at y = 3
  c.series.push_back(Line({4.0, 4.0}, {0.2, 4.8}, blue));  // vertical at x = 4
  const RenderedChart r = Render(c);
  const ChartFrame& f = r.frame;
  for (const double x : {1.0, 2.5, 6.0, 9.0}) {
    EXPECT_EQ(At(r, f.PixelX(x), f.PixelY(3.0)), red) << x;
    EXPECT_TRUE(IsWhite(At(r, f.PixelX(x), f.PixelY(3.0) - 5))) << x;
    EXPECT_TRUE(IsWhite(At(r, f.PixelX(x), f.PixelY(3.0) + 5))) << x;
  }
  for (const double y : {0.5, 1.5, 4.5}) {
    EXPECT_EQ(At(r, f.PixelX(4.0), f.PixelY(y)), blue) << y;
    EXPECT_TRUE(IsWhite(At(r, f.PixelX(4.0) + 5, f.PixelY(y)))) << y;
  }
  // Nothing drawn beyond the series' ends.
  EXPECT_TRUE(IsWhite(At(r, f.PixelX(0.2), f.PixelY(3.0))));
  EXPECT_TRUE(IsWhite(At(r, f.PixelX(4.0), f.PixelY(4.95))));
  // The later series is drawn over the earlier one where they cross.
  EXPECT_EQ(At(r, f.PixelX(4.0), f.PixelY(3.0)), blue);
}

TEST(Chart, MarkersSitOnTheirPoints) {
  Chart c = Bare();
  Series s;
  s.x = {2.0, 5.0, 8.0};
  s.y = {1.0, 2.5, 4.0};
  s.line = false;
  s.colour = Colour{0, 150, 0};
  s.marker_size_px = 11.0;
  c.series.push_back(s);
  const RenderedChart r = Render(c);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(At(r, r.frame.PixelX(s.x[i]), r.frame.PixelY(s.y[i])), *s.colour) << i;
    EXPECT_TRUE(IsWhite(At(r, r.frame.PixelX(s.x[i]) + 10, r.frame.PixelY(s.y[i])))) << i;
  }
  // Without a line nothing lies between the points.
  EXPECT_TRUE(IsWhite(At(r, r.frame.PixelX(3.5), r.frame.PixelY(1.75))));
}

TEST(Chart, NanBreaksTheLineAndAutoRangesIgnoreIt) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Chart c;
  c.options.grid = false;
  c.options.legend = LegendPlace::kHidden;
  c.series.push_back(Line({0, 1, 2, 3, 4, 5}, {1, 1, 1, nan, 1, 1}, {200, 0, 0}));
  c.series.push_back(Line({nan}, {1e9}, {0, 0, 0}));  // no finite point
  c.options.y.include_zero = true;
  const RenderedChart auto_range = Render(c);
  EXPECT_EQ(auto_range.frame.x_min, 0.0);
  EXPECT_EQ(auto_range.frame.x_max, 5.0);
  EXPECT_EQ(auto_range.frame.y_min, 0.0);
  EXPECT_EQ(auto_range.frame.y_max, 1.0);
  c.options.y.max = 2.0;  // the line off the frame
  const RenderedChart r = Render(c);
  const ChartFrame& f = r.frame;
  EXPECT_EQ(At(r, f.PixelX(1.5), f.PixelY(1.0)), (Colour{200, 0, 0}));
  EXPECT_TRUE(IsWhite(At(r, f.PixelX(3.0), f.PixelY(1.0))));  // the gap around x = 3
  EXPECT_EQ(At(r, f.PixelX(4.5), f.PixelY(1.0)), (Colour{200, 0, 0}));
}

TEST(Chart, FarPointsAreClippedNotOverflowed) {
  Chart c = Bare();
  c.options.x.min = -1.0;
  // From (1, 1) to a spike at 1e12: the visible part is vertical above x = 1.
  c.series.push_back(Line({1.0, 1.0 + 1e-9, 9.0}, {1.0, 1e12, 1.0}, {200, 0, 0}));
  const RenderedChart r = Render(c);
  const ChartFrame& f = r.frame;
  for (const double y : {1.5, 3.0, 4.9}) {
    EXPECT_EQ(At(r, f.PixelX(1.0), f.PixelY(y)), (Colour{200, 0, 0})) << y;
  }
  EXPECT_TRUE(IsWhite(At(r, f.PixelX(0.5), f.PixelY(3.0))));
  // Nothing drawn outside the plot area, above it.
  for (int y = 0; y < f.plot_top_px - 1; ++y) {
    EXPECT_TRUE(IsWhite(r.image.At(static_cast<int>(std::lround(f.PixelX(1.0))), y))) << y;
  }
}

TEST(Chart, EqualAspectGivesOneScaleAndOneStep) {
  Chart c;
  c.options.equal_aspect = true;
  Series wide;
  wide.line = false;
  wide.x = {-50.0, 50.0, 10.0};
  wide.y = {-5.0, 5.0, 0.0};
  c.series.push_back(wide);
  Series truth;
  truth.name = "truth";
  truth.line = false;
  truth.marker = Marker::kStar;
  truth.colour = Colour{0, 0, 0};
  truth.x = {0.0};
  truth.y = {0.0};
  truth.highlight = true;
  truth.marker_size_px = 16.0;
  c.series.push_back(truth);
  const RenderedChart r = Render(c);
  const ChartFrame& f = r.frame;
  const double px_per_unit_x = f.PixelX(1.0) - f.PixelX(0.0);
  const double px_per_unit_y = f.PixelY(0.0) - f.PixelY(1.0);
  EXPECT_NEAR(px_per_unit_x, px_per_unit_y, 1e-9);
  EXPECT_EQ(f.tick_step_x, f.tick_step_y);
  EXPECT_LE(f.x_min, -50.0);
  EXPECT_GE(f.x_max, 50.0);
  // y was widened about its centre to keep the scale.
  EXPECT_NEAR(f.y_min + f.y_max, 0.0, 1e-9);
  EXPECT_GT(f.y_max - f.y_min, 50.0);
  // The truth star at the origin, in its colour, with the legend entry.
  EXPECT_EQ(At(r, f.PixelX(0.0), f.PixelY(0.0)), (Colour{0, 0, 0}));
  EXPECT_GT(f.legend_width_px, 0);
}

TEST(Chart, ScatterSeriesGetDistinctMarkersAndColours) {
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_NE(PaletteMarker(i), PaletteMarker(i + 1));
    EXPECT_NE(PaletteColour(i), PaletteColour(i + 1));
    EXPECT_NE(PaletteColour(i), kWhite);
  }
  EXPECT_EQ(PaletteColour(0), PaletteColour(7));
}

// Pixels of one colour within a rectangle.
int CountColour(const Image& image, int x0, int y0, int w, int h, const Colour& colour) {
  int n = 0;
  for (int y = y0; y < y0 + h; ++y) {
    for (int x = x0; x < x0 + w; ++x) n += image.At(x, y) == colour;
  }
  return n;
}

// Dark (text) pixels within a rectangle.
int CountDark(const Image& image, int x0, int y0, int w, int h) {
  int n = 0;
  for (int y = y0; y < y0 + h; ++y) {
    for (int x = x0; x < x0 + w; ++x) {
      const Colour c = image.At(x, y);
      n += c.r < 90 && c.g < 90 && c.b < 90;
    }
  }
  return n;
}

TEST(Chart, LegendHasASwatchAndTheNameOfEachNamedSeries) {
  const Colour red{200, 0, 0}, green{0, 150, 0};
  Chart c;
  c.options.title = "Horizontal error";
  c.options.x.title = "time (s)";
  c.options.y.title = "error (m)";
  Series a = Line({0, 10}, {0, 1}, red);
  a.name = "wls-fde";
  Series b = Line({0, 10}, {1, 0}, green);
  b.name = "sdm-ne-wls";
  Series unnamed = Line({0, 10}, {0.5, 0.5}, {0, 0, 200});
  c.series = {a, b, unnamed};
  const RenderedChart r = Render(c);
  const ChartFrame& f = r.frame;
  ASSERT_GT(f.legend_width_px, 0);
  EXPECT_GE(f.legend_left_px, f.plot_left_px);
  EXPECT_LE(f.legend_left_px + f.legend_width_px, f.plot_right_px);
  EXPECT_GE(f.legend_top_px, f.plot_top_px);
  EXPECT_LE(f.legend_top_px + f.legend_height_px, f.plot_bottom_px);
  // Two rows: the swatches on the left, the names in dark text on the right.
  const int half = f.legend_height_px / 2;
  EXPECT_GT(CountColour(r.image, f.legend_left_px, f.legend_top_px, 60, half, red), 20);
  EXPECT_GT(CountColour(r.image, f.legend_left_px, f.legend_top_px + half, 60, half, green), 20);
  EXPECT_EQ(CountColour(r.image,
                        f.legend_left_px,
                        f.legend_top_px,
                        f.legend_width_px,
                        f.legend_height_px,
                        Colour{0, 0, 200}),
            0);  // the unnamed series has no entry (and the legend covers it)
  EXPECT_GT(
      CountDark(r.image, f.legend_left_px + 60, f.legend_top_px, f.legend_width_px - 60, half), 30);
  EXPECT_GT(
      CountDark(
          r.image, f.legend_left_px + 60, f.legend_top_px + half, f.legend_width_px - 60, half),
      30);
  // The titles are drawn: dark pixels above the plot area and left of the y labels.
  EXPECT_GT(CountDark(r.image, f.plot_left_px, 0, f.plot_right_px - f.plot_left_px, f.plot_top_px),
            100);
  EXPECT_GT(CountDark(r.image, 0, f.plot_top_px, 40, f.plot_bottom_px - f.plot_top_px), 50);

  c.series = {unnamed};
  EXPECT_EQ(Render(c).frame.legend_width_px, 0);
  c.series = {a};
  c.options.legend = LegendPlace::kHidden;
  EXPECT_EQ(Render(c).frame.legend_width_px, 0);
}

TEST(Chart, AutoLegendAvoidsTheData) {
  Chart c;
  Series s;
  s.name = "points";
  s.line = false;
  // A cloud in the top-right quarter, one point at the bottom left to set the range.
  for (int i = 0; i < 100; ++i) {
    s.x.push_back(8.0 + 0.02 * i);
    s.y.push_back(8.0 + 0.02 * (i % 10) * 10);
  }
  s.x.push_back(0.0);
  s.y.push_back(0.0);
  c.series = {s};
  const ChartFrame top_right = Render(c).frame;
  EXPECT_LT(top_right.legend_left_px, (top_right.plot_left_px + top_right.plot_right_px) / 2);
  EXPECT_LT(top_right.legend_top_px, (top_right.plot_top_px + top_right.plot_bottom_px) / 2);
  c.options.legend = LegendPlace::kBottomRight;
  const ChartFrame fixed = Render(c).frame;
  EXPECT_GT(fixed.legend_left_px, (fixed.plot_left_px + fixed.plot_right_px) / 2);
  EXPECT_GT(fixed.legend_top_px, (fixed.plot_top_px + fixed.plot_bottom_px) / 2);
}

Chart Busy() {
  Chart c;
  c.options.title = "Determinism";
  c.options.x.title = "x";
  c.options.y.title = "y";
  for (int k = 0; k < 3; ++k) {
    Series s;
    s.name = "series " + std::to_string(k);
    s.line = k != 1;
    s.opacity = k == 2 ? 0.5 : 1.0;
    for (int i = 0; i < 500; ++i) {
      s.x.push_back(i * 0.1);
      s.y.push_back(std::sin(i * 0.05 + k) * (k + 1));
    }
    c.series.push_back(s);
  }
  return c;
}

TEST(Chart, SameChartSameBytes) {
  const RenderedChart a = Render(Busy()), b = Render(Busy());
  EXPECT_EQ(a.image.rgb, b.image.rgb);
  const std::vector<std::uint8_t> png_a = EncodePng(a.image), png_b = EncodePng(b.image);
  EXPECT_EQ(png_a, png_b);
  ASSERT_GT(png_a.size(), 8u);
  EXPECT_EQ(png_a[1], 'P');
  EXPECT_EQ(png_a[2], 'N');
  EXPECT_EQ(png_a[3], 'G');
  Chart other = Busy();
  other.series[0].y[100] += 1.0;
  EXPECT_NE(Render(other).image.rgb, a.image.rgb);
}

TEST(Chart, WritesThePngOrSaysWhy) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("canyon-plot-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const RenderedChart r = Render(Busy());
  const std::string path = (dir / "busy.png").string();
  EXPECT_EQ(WritePng(r.image, path), "");
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  EXPECT_EQ(bytes, EncodePng(r.image));
  EXPECT_LT(bytes.size(), 300'000u);
  EXPECT_EQ(WritePng(r.image, (dir / "no-such-folder" / "x.png").string())
                .rfind("cannot create the file: ", 0),
            0u);
  std::filesystem::remove_all(dir);
}

TEST(Chart, NonAsciiTextIsDrawnAsQuestionMarks) {
  Chart c = Busy();
  c.options.title = "\xce\x94 error";  // Greek capital delta in UTF-8
  const RenderedChart a = Render(c);
  c.options.title = "?? error";
  EXPECT_EQ(Render(c).image.rgb, a.image.rgb);
}

}  // namespace
}  // namespace canyon::plot
