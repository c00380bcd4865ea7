// The error map as a PNG (errormap_io.h, WriteErrorMapPng): OpenCV draws, north up.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <Eigen/Geometry>

#include "canyon/aiding/errormap_io.h"

namespace canyon::aiding {
namespace {

const cv::Scalar kWhite(255, 255, 255), kBlack(0, 0, 0), kText(30, 30, 30);
const cv::Vec3b kInsideColour(205, 205, 205), kNoFixColour(0, 0, 0);
const cv::Scalar kRoofColour(120, 120, 120);

// The turbo colour map (Mikhailov 2019, OpenCV's COLORMAP_TURBO) as a 256-entry table.
cv::Mat TurboTable() {
  cv::Mat gray(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) gray.at<std::uint8_t>(0, i) = static_cast<std::uint8_t>(i);
  cv::Mat table;
  cv::applyColorMap(gray, table, cv::COLORMAP_TURBO);
  return table;
}

cv::Vec3b ColourOf(const cv::Mat& table, double error_m, double max_error_m) {
  const double t = std::clamp(error_m / max_error_m, 0.0, 1.0);
  return table.at<cv::Vec3b>(0, static_cast<int>(std::lround(t * 255.0)));
}

void Text(cv::Mat& image, const std::string& s, cv::Point at, double scale = 0.42) {
  cv::putText(image, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, kText, 1, cv::LINE_AA);
}

std::string Metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, v == std::floor(v) ? "%.0f" : "%.1f", v);
  return buf;
}

}  // namespace

std::string ErrorMapPngOptions::Validate() const {
  if (!(cell_px >= 0 && cell_px <= 1000)) {
    return "ErrorMapPngOptions::cell_px = " + std::to_string(cell_px) + ", must be in [0, 1000]";
  }
  if (!(max_map_px >= 16 && max_map_px <= 20000)) {
    return "ErrorMapPngOptions::max_map_px = " + std::to_string(max_map_px) +
           ", must be in [16, 20000]";
  }
  if (!(max_error_m >= 0.0 && std::isfinite(max_error_m))) {
    return "ErrorMapPngOptions::max_error_m = " + std::to_string(max_error_m) +
           ", must be >= 0 (0: twice the bad threshold)";
  }
  return "";
}

std::string WriteErrorMapPng(const ErrorMap& map,
                             const citymodels::CityMesh* mesh,
                             const std::string& path,
                             const ErrorMapPngOptions& options) {
  if (std::string e = options.Validate(); !e.empty()) return e;
  const int cols = map.grid.NumCols(), rows = map.grid.NumRows();
  if (cols < 1 || rows < 1) return "the map has no point";
  const int k = options.cell_px > 0 ? options.cell_px
                                    : std::max(1, options.max_map_px / std::max(cols, rows));
  const double max_error_m =
      options.max_error_m > 0.0 ? options.max_error_m : 2.0 * map.thresholds.bad_above_m;
  const int map_w = cols * k, map_h = rows * k;
  const int margin = 12, title_h = options.title.empty() ? 0 : 26, footer_h = 34;
  const int bar_w = 18, bar_gap = 14, label_w = 70;
  const int bar_h = std::max(map_h, 240);
  const int width = margin + map_w + bar_gap + bar_w + label_w + margin;
  const int height = margin + title_h + std::max(map_h, bar_h + 70) + footer_h + margin;
  cv::Mat image(height, width, CV_8UC3, kWhite);
  const cv::Point map_at(margin, margin + title_h);
  if (!options.title.empty()) Text(image, options.title, cv::Point(margin, margin + 16), 0.5);

  // The heat map: each grid cell a k x k square; rows of other tiles stay white.
  const cv::Mat table = TurboTable();
  cv::Mat cells(map_h, map_w, CV_8UC3, kWhite);
  for (int row = map.row_begin; row < map.row_end; ++row) {
    for (int col = 0; col < cols; ++col) {
      const ErrorMapPoint& p = *map.At(row, col);
      const cv::Vec3b colour = p.state == PointState::kFix
                                   ? ColourOf(table, p.error_m, max_error_m)
                                   : (p.state == PointState::kNoFix ? kNoFixColour : kInsideColour);
      cells(cv::Rect(col * k, (rows - 1 - row) * k, k, k)).setTo(colour);
    }
  }
  // Building footprints: the upward-facing triangles (roofs) of the mesh projected, in the
  // map's ENU frame (pixel x from west, y from north).
  if (mesh != nullptr) {
    const double s = map.grid.spacing_m;
    const auto pixel = [&](const Eigen::Vector3d& p) {
      return cv::Point2d((p.x() - map.grid.west_m) / s * k,
                         (map.grid.south_m + rows * s - p.y()) / s * k);
    };
    constexpr int kShift = 4;  // sub-pixel vertices for fillConvexPoly
    for (const Eigen::Vector3i& t : mesh->triangles) {
      const Eigen::Vector3d& a = mesh->vertices_enu[static_cast<std::size_t>(t[0])];
      const Eigen::Vector3d& b = mesh->vertices_enu[static_cast<std::size_t>(t[1])];
      const Eigen::Vector3d& c = mesh->vertices_enu[static_cast<std::size_t>(t[2])];
      const Eigen::Vector3d n = (b - a).cross(c - a);
      if (!(n.z() > 0.5 * n.norm())) continue;  // walls, undersides
      cv::Point pts[3];
      const Eigen::Vector3d* v[3] = {&a, &b, &c};
      for (int i = 0; i < 3; ++i) {
        const cv::Point2d q = pixel(*v[i]);
        pts[i] = cv::Point(static_cast<int>(std::lround(q.x * (1 << kShift))),
                           static_cast<int>(std::lround(q.y * (1 << kShift))));
      }
      cv::fillConvexPoly(cells, pts, 3, kRoofColour, cv::LINE_8, kShift);
    }
  }
  cells.copyTo(image(cv::Rect(map_at.x, map_at.y, map_w, map_h)));
  cv::rectangle(image, cv::Rect(map_at.x - 1, map_at.y - 1, map_w + 2, map_h + 2), kBlack);

  // The colour bar: 0 at the bottom, max_error_m at the top, labels every 5 m (or a tenth of
  // the range), the class thresholds as black lines.
  const cv::Point bar_at(map_at.x + map_w + bar_gap, map_at.y + 26);
  Text(image, "error (m)", cv::Point(bar_at.x - 4, bar_at.y - 14));
  for (int y = 0; y < bar_h; ++y) {
    const double e = max_error_m * (1.0 - (y + 0.5) / bar_h);
    cv::line(image,
             cv::Point(bar_at.x, bar_at.y + y),
             cv::Point(bar_at.x + bar_w - 1, bar_at.y + y),
             cv::Scalar(ColourOf(table, e, max_error_m)));
  }
  cv::rectangle(image, cv::Rect(bar_at.x - 1, bar_at.y - 1, bar_w + 2, bar_h + 2), kBlack);
  const auto bar_y = [&](double e) {
    return bar_at.y + static_cast<int>(std::lround((1.0 - e / max_error_m) * (bar_h - 1)));
  };
  const double tick = max_error_m <= 40.0 ? 5.0 : std::ceil(max_error_m / 8.0);
  for (double e = 0.0; e <= max_error_m + 1e-9; e += tick) {
    const int y = bar_y(e);
    cv::line(image, cv::Point(bar_at.x + bar_w, y), cv::Point(bar_at.x + bar_w + 3, y), kBlack);
    Text(image,
         Metres(e) + (e + tick > max_error_m + 1e-9 ? "+" : ""),
         cv::Point(bar_at.x + bar_w + 6, y + 4));
  }
  for (const double e : {map.thresholds.good_below_m, map.thresholds.bad_above_m}) {
    if (e > max_error_m) continue;
    const int y = bar_y(e);
    cv::line(image, cv::Point(bar_at.x - 3, y), cv::Point(bar_at.x + bar_w + 2, y), kBlack, 2);
  }
  // Legend of the colours that are not errors.
  const int legend_y = bar_at.y + bar_h + 16;
  cv::rectangle(image, cv::Rect(bar_at.x, legend_y, 12, 12), cv::Scalar(kNoFixColour), cv::FILLED);
  Text(image, "no fix", cv::Point(bar_at.x + 17, legend_y + 10));
  cv::rectangle(image, cv::Rect(bar_at.x, legend_y + 18, 12, 12), kRoofColour, cv::FILLED);
  Text(image, "building", cv::Point(bar_at.x + 17, legend_y + 28));
  cv::rectangle(
      image, cv::Rect(bar_at.x, legend_y + 36, 12, 12), cv::Scalar(kInsideColour), cv::FILLED);
  Text(image, "inside", cv::Point(bar_at.x + 17, legend_y + 46));

  // The extent and the classes under the map.
  char footer[200];
  std::snprintf(footer,
                sizeof footer,
                "east %.0f..%.0f m, north %.0f..%.0f m, %g m cells; good < %s m, bad > %s m",
                map.grid.west_m,
                map.grid.west_m + cols * map.grid.spacing_m,
                map.grid.south_m,
                map.grid.south_m + rows * map.grid.spacing_m,
                map.grid.spacing_m,
                Metres(map.thresholds.good_below_m).c_str(),
                Metres(map.thresholds.bad_above_m).c_str());
  Text(image, footer, cv::Point(margin, height - margin - 8));

  try {
    if (!cv::imwrite(path, image)) return "cannot write the PNG";
  } catch (const cv::Exception& e) {
    return std::string("cannot write the PNG: ") + e.what();
  }
  return "";
}

}  // namespace canyon::aiding
