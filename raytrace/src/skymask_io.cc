// Skymask CSV files (UrbanNav and azimuth-elevation forms) and the polar PNG.
#include "canyon/raytrace/skymask_io.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "canyon/gnss/csv.h"

namespace canyon::raytrace {
namespace {

using gnss::kDegToRad;
using gnss::kRadToDeg;

std::string_view Trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return s.substr(b, e - b);
}

// A finite decimal number over the whole trimmed token (std::from_chars; no NaN, no infinity,
// no trailing text).
std::optional<double> ParseNumber(std::string_view token) {
  token = Trim(token);
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return std::nullopt;
  double value = 0.0;
  const auto [ptr, ec] =
      std::from_chars(token.data(), token.data() + token.size(), value, std::chars_format::general);
  if (ec != std::errc() || ptr != token.data() + token.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

std::string Quote(std::string_view s) {
  std::string out = "'";
  for (char ch : s) out += (ch >= 0x20 && ch < 0x7f) ? ch : '?';
  return out + "'";
}

// Lines of a text with their 1-based numbers; blank lines and '#' comments skipped.
template <typename F>
void ForEachLine(std::string_view text, F&& f) {
  int number = 0;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    ++number;
    const std::string_view line = Trim(text.substr(start, end - start));
    if (!line.empty() && line.front() != '#') f(number, line);
    if (end == text.size()) break;
    start = end + 1;
  }
}

// Fixed-point text with `digits` decimals (std::to_chars: locale-free and several times faster
// than printf, which matters for grids of millions of values).
std::string Fixed(double value, int digits) {
  char buf[64];
  const auto [end, ec] =
      std::to_chars(buf, buf + sizeof buf, value, std::chars_format::fixed, digits);
  return ec == std::errc() ? std::string(buf, end) : std::string("nan");
}

// An azimuth in degrees as a column label: 0, 1, ..., 0.5, 1.5 ...
std::string AzimuthLabel(int k, int per_circle) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", 360.0 * k / per_circle);
  return buf;
}

// Checks a number against [lo, hi]; reports it at (line, field) otherwise.
std::optional<double> NumberIn(std::string_view token,
                               double lo,
                               double hi,
                               int line,
                               const std::string& field,
                               gnss::DiagnosticSink& sink) {
  const std::optional<double> value = ParseNumber(token);
  if (!value) {
    sink.Add(line, field, "expected a number, got " + Quote(token));
    return std::nullopt;
  }
  if (!(*value >= lo && *value <= hi)) {
    sink.Add(line,
             field,
             "must be in [" + Fixed(lo, 0) + ", " + Fixed(hi, 0) + "], got " + std::string(token));
    return std::nullopt;
  }
  return value;
}

}  // namespace

void WriteUrbanNavCsv(std::ostream& out, std::span<const LocatedSkymask> masks) {
  const std::size_t values = masks.empty() ? 361 : masks.front().mask.elevation_rad.size();
  const int per_circle = static_cast<int>(values) - 1;
  out << "lat_deg,lon_deg,height_m";
  for (int k = 0; k <= per_circle; ++k) out << ",el_deg_az" << AzimuthLabel(k, per_circle);
  out << '\n';
  std::string line;
  for (const LocatedSkymask& m : masks) {
    line = Fixed(m.position.lat_rad * kRadToDeg, 9) + ',' +
           Fixed(m.position.lon_rad * kRadToDeg, 9) + ',' + Fixed(m.position.height_m, 3);
    for (double e : m.mask.elevation_rad) line += ',' + Fixed(e * kRadToDeg, 3);
    out << line << '\n';
  }
}

gnss::Parsed<std::vector<LocatedSkymask>> ParseUrbanNavCsv(std::string_view text,
                                                           const std::string& file_name) {
  gnss::DiagnosticSink sink(file_name);
  gnss::Parsed<std::vector<LocatedSkymask>> result;
  std::size_t expected_fields = 0;  // set by the header or the first data line
  ForEachLine(text, [&](int number, std::string_view line) {
    const std::vector<std::string_view> fields = gnss::SplitCsvFields(line, gnss::CsvSpaces::kTrim);
    // The header is a first line whose first column is named lat...; anything else is data.
    std::string first_field(fields.front().substr(0, 3));
    std::transform(
        first_field.begin(), first_field.end(), first_field.begin(), [](unsigned char ch) {
          return static_cast<char>(std::tolower(ch));
        });
    const bool header =
        first_field == "lat" && result.value.empty() && expected_fields == 0 && sink.empty();
    if (header) {
      if (fields.size() < 5) {
        sink.Add(number, "header", "expected lat, lon, height and at least 2 elevations");
        return;
      }
      expected_fields = fields.size();
      const int per_circle = static_cast<int>(fields.size()) - 4;
      for (int k = 0; k <= per_circle; ++k) {
        const std::string want = "el_deg_az" + AzimuthLabel(k, per_circle);
        const std::string_view got = fields[static_cast<std::size_t>(k) + 3];
        if (got.substr(0, 9) == "el_deg_az" && got != want) {
          sink.Add(number,
                   "header",
                   "column " + std::to_string(k + 4) + " should be " + want + " for " +
                       std::to_string(per_circle + 1) + " elevations, got " + Quote(got));
          return;
        }
      }
      return;
    }
    if (expected_fields == 0) {
      if (fields.size() < 5) {
        sink.Add(number,
                 "line",
                 "expected lat, lon, height and at least 2 elevations, got " +
                     std::to_string(fields.size()) + " fields");
        return;
      }
      expected_fields = fields.size();
    }
    if (fields.size() != expected_fields) {
      sink.Add(number,
               "line",
               "expected " + std::to_string(expected_fields) + " fields (lat, lon, height, " +
                   std::to_string(expected_fields - 3) + " elevations), got " +
                   std::to_string(fields.size()));
      return;
    }
    const std::size_t before = sink.size();
    const auto lat = NumberIn(fields[0], -90.0, 90.0, number, "lat_deg", sink);
    const auto lon = NumberIn(fields[1], -180.0, 360.0, number, "lon_deg", sink);
    const auto height = NumberIn(fields[2], -1e5, 1e5, number, "height_m", sink);
    LocatedSkymask m;
    const int per_circle = static_cast<int>(expected_fields) - 4;
    m.mask.azimuth_step_rad = 2.0 * gnss::kPi / per_circle;
    m.mask.elevation_rad.resize(expected_fields - 3);
    for (std::size_t k = 3; k < fields.size(); ++k) {
      const auto el = NumberIn(
          fields[k],
          -90.0,
          90.0,
          number,
          "elevation at azimuth " + AzimuthLabel(static_cast<int>(k - 3), per_circle) + " deg",
          sink);
      if (el) m.mask.elevation_rad[k - 3] = *el * kDegToRad;
    }
    if (sink.size() != before) return;
    m.position = gnss::Geodetic{*lat * kDegToRad, *lon * kDegToRad, *height};
    result.value.push_back(std::move(m));
  });
  result.errors = sink.Take();
  return result;
}

void WriteAzimuthElevationCsv(std::ostream& out, const Skymask& mask) {
  out << "Azimuth_angle_deg,Elevation_angle_deg\n";
  const int per_circle = static_cast<int>(mask.elevation_rad.size()) - 1;
  for (int k = 0; k <= per_circle; ++k) {
    out << Fixed(360.0 * k / per_circle, 2) << ','
        << Fixed(mask.elevation_rad[static_cast<std::size_t>(k)] * kRadToDeg, 2) << '\n';
  }
}

gnss::Parsed<Skymask> ParseAzimuthElevationCsv(std::string_view text,
                                               const std::string& file_name) {
  gnss::DiagnosticSink sink(file_name);
  std::vector<double> azimuths_deg, elevations_deg;
  std::vector<int> line_numbers;
  bool first = true;
  ForEachLine(text, [&](int number, std::string_view line) {
    const std::vector<std::string_view> fields = gnss::SplitCsvFields(line, gnss::CsvSpaces::kTrim);
    if (first && !ParseNumber(fields.front())) {  // the header
      first = false;
      return;
    }
    first = false;
    if (fields.size() != 2) {
      sink.Add(number,
               "line",
               "expected azimuth,elevation, got " + std::to_string(fields.size()) + " fields");
      return;
    }
    const auto az = NumberIn(fields[0], 0.0, 360.0, number, "Azimuth_angle_deg", sink);
    const auto el = NumberIn(fields[1], -90.0, 90.0, number, "Elevation_angle_deg", sink);
    if (az && el) {
      azimuths_deg.push_back(*az);
      elevations_deg.push_back(*el);
      line_numbers.push_back(number);
    }
  });
  gnss::Parsed<Skymask> result;
  if (sink.empty()) {
    // Equal steps from 0 to 360.
    const std::size_t n = azimuths_deg.size();
    if (n < 2) {
      sink.Add(0, "", "expected at least 2 rows (azimuths 0 and 360), got " + std::to_string(n));
    } else {
      const int per_circle = static_cast<int>(n) - 1;
      for (std::size_t k = 0; k < n; ++k) {
        const double want = 360.0 * static_cast<double>(k) / per_circle;
        if (std::abs(azimuths_deg[k] - want) > 1e-3) {
          sink.Add(line_numbers[k],
                   "Azimuth_angle_deg",
                   "expected " + Fixed(want, 3) + " (" + std::to_string(n) +
                       " rows in equal steps from 0 to 360), got " + Fixed(azimuths_deg[k], 3));
          break;
        }
      }
      result.value.azimuth_step_rad = 2.0 * gnss::kPi / per_circle;
      for (double e : elevations_deg) result.value.elevation_rad.push_back(e * kDegToRad);
    }
  }
  result.errors = sink.Take();
  return result;
}

gnss::Parsed<std::string> ReadTextFile(const std::string& path) {
  gnss::Parsed<std::string> result;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    result.errors.push_back(gnss::Diagnostic{path, 0, "", "cannot open the file"});
    return result;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  result.value = ss.str();
  return result;
}

std::string SkymaskPngOptions::Validate() const {
  if (!(size_px >= 64 && size_px <= 8192)) {
    return "SkymaskPngOptions::size_px = " + std::to_string(size_px) + ", must be in [64, 8192]";
  }
  if (!(ring_step_rad > 0.0 && major_ring_step_rad > 0.0)) {
    return "SkymaskPngOptions: ring steps must be > 0";
  }
  return "";
}

double SkyplotRadiusPx(const SkymaskPngOptions& options) { return 0.44 * options.size_px; }

std::array<double, 2> SkyplotPixel(const gnss::AzEl& direction, const SkymaskPngOptions& options) {
  // Zenith at the centre, the radius linear in zenith angle; north up (-row), east right (+col).
  const double centre = 0.5 * options.size_px;
  const double rho = SkyplotRadiusPx(options) * (1.0 - direction.elevation_rad / (0.5 * gnss::kPi));
  return {centre + rho * std::sin(direction.azimuth_rad),
          centre - rho * std::cos(direction.azimuth_rad)};
}

std::string WriteSkymaskPng(const Skymask& mask,
                            const std::string& path,
                            const SkymaskPngOptions& options) {
  if (std::string invalid = options.Validate(); !invalid.empty()) return invalid;
  const int size = options.size_px;
  auto bgr = [](const std::array<std::uint8_t, 3>& rgb) {
    return cv::Vec3b(rgb[2], rgb[1], rgb[0]);
  };
  auto scalar = [](const std::array<std::uint8_t, 3>& rgb, double scale = 1.0) {
    return cv::Scalar(rgb[2] * scale, rgb[1] * scale, rgb[0] * scale);
  };
  cv::Mat image(size, size, CV_8UC3, scalar(options.background_rgb));
  const double centre = 0.5 * size, radius = SkyplotRadiusPx(options);
  const cv::Vec3b sky = bgr(options.sky_rgb), building = bgr(options.building_rgb);
  // Every pixel inside the horizon: the direction through its centre, blocked or not. Exact
  // to the pixel, and cheap (a size^2 loop of one interpolation each).
  for (int row = 0; row < size; ++row) {
    auto* pixels = image.ptr<cv::Vec3b>(row);
    for (int col = 0; col < size; ++col) {
      const double dx = col + 0.5 - centre, dy = centre - (row + 0.5);
      const double rho = std::hypot(dx, dy);
      if (rho > radius) continue;
      const gnss::AzEl direction{std::atan2(dx, dy), 0.5 * gnss::kPi * (1.0 - rho / radius)};
      pixels[col] = mask.IsBlocked(direction) ? building : sky;
    }
  }
  const cv::Point c(static_cast<int>(std::lround(centre)), static_cast<int>(std::lround(centre)));
  const cv::Scalar minor = scalar(options.grid_rgb), major = scalar(options.grid_rgb, 0.6);
  for (double el = options.ring_step_rad; el < 0.5 * gnss::kPi - 1e-9;
       el += options.ring_step_rad) {
    const bool is_major = std::abs(std::remainder(el, options.major_ring_step_rad)) < 1e-9;
    const int r = static_cast<int>(std::lround(radius * (1.0 - el / (0.5 * gnss::kPi))));
    cv::circle(image, c, r, is_major ? major : minor, 1, cv::LINE_AA);
  }
  for (double az = 0.0; az < 2.0 * gnss::kPi - 1e-9; az += options.major_ring_step_rad) {
    const cv::Point end(static_cast<int>(std::lround(centre + radius * std::sin(az))),
                        static_cast<int>(std::lround(centre - radius * std::cos(az))));
    cv::line(image, c, end, minor, 1, cv::LINE_AA);
  }
  cv::circle(image, c, static_cast<int>(std::lround(radius)), cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
  if (options.labels) {
    const double font = size / 600.0 * 0.7;
    const double label_r = radius + 0.045 * size;
    const char* names[] = {"N", "E", "S", "W"};
    for (int i = 0; i < 4; ++i) {
      const double az = i * 0.5 * gnss::kPi;
      int baseline = 0;
      const cv::Size text = cv::getTextSize(names[i], cv::FONT_HERSHEY_SIMPLEX, font, 2, &baseline);
      const cv::Point at(static_cast<int>(centre + label_r * std::sin(az) - 0.5 * text.width),
                         static_cast<int>(centre - label_r * std::cos(az) + 0.5 * text.height));
      cv::putText(
          image, names[i], at, cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
    }
    // Elevation labels along the north-east diagonal.
    for (double el = options.major_ring_step_rad; el < 0.5 * gnss::kPi - 1e-9;
         el += options.major_ring_step_rad) {
      const auto p = SkyplotPixel(gnss::AzEl{0.25 * gnss::kPi, el}, options);
      // A light halo under dark text, readable over sky and buildings alike.
      const std::string text = std::to_string(static_cast<int>(std::lround(el * kRadToDeg)));
      const cv::Point at(static_cast<int>(p[0]) + 3, static_cast<int>(p[1]) - 3);
      cv::putText(image,
                  text,
                  at,
                  cv::FONT_HERSHEY_SIMPLEX,
                  0.6 * font,
                  scalar(options.background_rgb),
                  3,
                  cv::LINE_AA);
      cv::putText(image,
                  text,
                  at,
                  cv::FONT_HERSHEY_SIMPLEX,
                  0.6 * font,
                  cv::Scalar(0, 0, 0),
                  1,
                  cv::LINE_AA);
    }
  }
  try {
    if (!cv::imwrite(path, image)) return "cannot write " + path;
  } catch (const cv::Exception& e) {
    return "cannot write " + path + ": " + e.what();
  }
  return "";
}

}  // namespace canyon::raytrace

namespace canyon::raytrace {

std::optional<RgbImage> ReadRgbImage(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;  // OpenCV would warn
  cv::Mat image;
  try {
    image = cv::imread(path, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  if (image.empty()) return std::nullopt;
  RgbImage out;
  out.width = image.cols;
  out.height = image.rows;
  out.rgb.resize(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height) * 3);
  for (int row = 0; row < image.rows; ++row) {
    const auto* pixels = image.ptr<cv::Vec3b>(row);
    for (int col = 0; col < image.cols; ++col) {
      const std::size_t i = (static_cast<std::size_t>(row) * static_cast<std::size_t>(out.width) +
                             static_cast<std::size_t>(col)) *
                            3;
      out.rgb[i] = pixels[col][2];
      out.rgb[i + 1] = pixels[col][1];
      out.rgb[i + 2] = pixels[col][0];
    }
  }
  return out;
}

}  // namespace canyon::raytrace
