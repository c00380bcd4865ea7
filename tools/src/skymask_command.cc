// canyon skymask: skymasks of a point or a grid of points from a city model, as UrbanNav CSV
// (and a polar PNG for a single point). Degrees exist here only, at the command line and in
// the files.
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "canyon/citymodels/load.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "canyon/raytrace/scene.h"
#include "canyon/raytrace/skymask.h"
#include "canyon/raytrace/skymask_io.h"
#include "commands.h"
#include "report.h"

namespace canyon::tools {
namespace {

using gnss::kDegToRad;

struct SkymaskArgs {
  bool strict = false;  // --strict (AddInputOptions)
  std::string model_path;
  std::vector<double> origin;  // lat_deg lon_deg height_m
  std::string up = "z";
  double lat_deg = 0.0, lon_deg = 0.0, height_m = 0.0;
  double grid_spacing_m = 0.0;
  std::vector<double> area;      // lat0 lon0 lat1 lon1 (deg)
  std::vector<double> enu_area;  // e0 n0 e1 n1 (m, the model's ENU frame)
  double az_step_deg = 1.0;
  double resolution_deg = 0.1;
  std::string search = "bracketed";
  int threads = 0;
  std::string out_path, png_path;
  bool quiet = false;
};

// The model's points for the grid form: each (e, n) of the ENU grid taken to the ellipsoidal
// height of --height, so every CSV line carries that height exactly.
void GridPointsAtHeight(const gnss::LocalEnuFrame& frame,
                        const raytrace::EnuGrid& grid,
                        double height_m,
                        std::vector<Eigen::Vector3d>& points_enu,
                        std::vector<gnss::Geodetic>& points_geo) {
  for (const Eigen::Vector3d& p : raytrace::GridPoints(grid)) {
    gnss::Geodetic g =
        gnss::GeodeticFromEcef(frame.EcefFromEnu(Eigen::Vector3d(p.x(), p.y(), 0.0)));
    g.height_m = height_m;
    points_geo.push_back(g);
    points_enu.push_back(frame.EnuFromEcef(gnss::EcefFromGeodetic(g)));
  }
}

// Checks the arguments that CLI11 cannot; "" or a usage message.
std::string CheckUsage(const SkymaskArgs& a, bool point_given, bool grid_given, bool height_given) {
  if (!a.origin.empty() && a.origin.size() != 3) return "--origin: expected LAT LON H";
  if (!point_given && !grid_given) {
    return "give a point (--lat, --lon, --height-m) or a grid (--spacing-m with --area or "
           "--enu-area, and --height-m)";
  }
  if (!height_given) {
    return point_given ? "--lat: needs --height-m (the point's ellipsoidal height)"
                       : "--spacing-m: needs --height-m (the grid's ellipsoidal height)";
  }
  if (grid_given) {
    if (!(a.grid_spacing_m > 0.0)) return "--spacing-m: must be > 0 m";
    if (a.area.empty() == a.enu_area.empty())
      return "the grid needs exactly one of --area and --enu-area";
    if (!a.png_path.empty()) return "--png draws a single point's skymask; not with a grid";
  } else if (!a.area.empty() || !a.enu_area.empty()) {
    return "--area and --enu-area need --spacing-m";
  }
  if (!(std::abs(a.lat_deg) <= 90.0)) return "--lat: must be in [-90, 90]";
  if (!(std::abs(a.lon_deg) <= 360.0)) return "--lon: must be in [-360, 360]";
  for (std::size_t i = 0; i < a.area.size(); i += 2) {
    if (!(std::abs(a.area[i]) <= 90.0 && std::abs(a.area[i + 1]) <= 360.0)) {
      return "--area: latitudes must be in [-90, 90] and longitudes in [-360, 360]";
    }
  }
  if (a.search != "bracketed" && a.search != "bisection") {
    return "--search: expected bracketed or bisection, got '" + a.search + "'";
  }
  if (a.threads < 0) return "--threads: must be >= 0 (0 = all hardware threads)";
  return "";
}

int RunSkymask(const SkymaskArgs& a, bool point_given, bool grid_given, bool height_given) {
  if (const std::string usage = CheckUsage(a, point_given, grid_given, height_given);
      !usage.empty()) {
    std::cerr << "canyon skymask: " << usage << '\n';
    return kExitUsage;
  }
  raytrace::SkymaskOptions options;
  options.azimuth_step_rad = a.az_step_deg * kDegToRad;
  options.elevation_resolution_rad = a.resolution_deg * kDegToRad;
  options.search = a.search == "bisection" ? raytrace::SkymaskSearch::kBisection
                                           : raytrace::SkymaskSearch::kBracketed;
  if (const std::string invalid = options.Validate(); !invalid.empty()) {
    std::cerr << "canyon skymask: --az-step-deg / --resolution-deg: " << invalid << '\n';
    return kExitUsage;
  }
  citymodels::LoadOptions load;
  if (!a.origin.empty()) {
    load.origin = gnss::Geodetic{a.origin[0] * kDegToRad, a.origin[1] * kDegToRad, a.origin[2]};
  }
  const auto up = citymodels::UpAxisFromString(a.up);
  if (!up) {
    std::cerr << "canyon skymask: --up: expected z or y, got '" << a.up << "'\n";
    return kExitUsage;
  }
  load.up_axis = *up;
  if (const std::string invalid = load.Validate(); !invalid.empty()) {
    std::cerr << "canyon skymask: --origin: " << invalid << '\n';
    return kExitUsage;
  }
  if (const int missing = CheckInputsExist({a.model_path}); missing != kExitOk) return missing;

  const auto start = std::chrono::steady_clock::now();
  load.strict = a.strict;
  const auto model = citymodels::LoadCityModel(a.model_path, load);
  PrintWarnings(model.warnings);
  if (!model.warnings.empty()) std::cerr << "canyon skymask: " << WarningCount(model.warnings.size()) << '\n';
  if (!model.ok()) {
    PrintErrors(model.errors);
    std::cerr << "canyon skymask: " << model.errors.size()
              << " error(s) in the model; no skymask\n";
    return kExitDataError;
  }
  std::string error;
  const auto scene = raytrace::Scene::Build(model.value, &error);
  if (!scene) {
    std::cerr << "error: " << a.model_path << ": " << error << '\n';
    return kExitDataError;
  }

  // The points, in the model's ENU frame, and their geodetic coordinates for the CSV.
  const gnss::LocalEnuFrame frame(model.value.origin);
  std::vector<Eigen::Vector3d> points_enu;
  std::vector<gnss::Geodetic> points_geo;
  if (grid_given) {
    raytrace::EnuGrid grid;
    grid.spacing_m = a.grid_spacing_m;
    Eigen::Vector2d c0, c1;
    if (!a.area.empty()) {
      const Eigen::Vector3d p0 = frame.EnuFromEcef(gnss::EcefFromGeodetic(
          gnss::Geodetic{a.area[0] * kDegToRad, a.area[1] * kDegToRad, 0.0}));
      const Eigen::Vector3d p1 = frame.EnuFromEcef(gnss::EcefFromGeodetic(
          gnss::Geodetic{a.area[2] * kDegToRad, a.area[3] * kDegToRad, 0.0}));
      c0 = p0.head<2>();
      c1 = p1.head<2>();
    } else {
      c0 = Eigen::Vector2d(a.enu_area[0], a.enu_area[1]);
      c1 = Eigen::Vector2d(a.enu_area[2], a.enu_area[3]);
    }
    grid.min_en = c0.cwiseMin(c1);
    grid.max_en = c0.cwiseMax(c1);
    if (const std::string invalid = grid.Validate(); !invalid.empty()) {
      std::cerr << "canyon skymask: --grid-spacing / --area: " << invalid << '\n';
      return kExitUsage;
    }
    GridPointsAtHeight(frame, grid, a.height_m, points_enu, points_geo);
  } else {
    const gnss::Geodetic g{a.lat_deg * kDegToRad, a.lon_deg * kDegToRad, a.height_m};
    points_geo.push_back(g);
    points_enu.push_back(frame.EnuFromEcef(gnss::EcefFromGeodetic(g)));
  }

  const auto traced = std::chrono::steady_clock::now();
  std::vector<raytrace::Skymask> masks =
      raytrace::ComputeSkymasks(*scene, points_enu, options, a.threads);
  const auto done = std::chrono::steady_clock::now();

  std::ofstream out;
  if (!OpenOutput(a.out_path, out)) return kExitCantCreate;
  std::vector<raytrace::LocatedSkymask> located(masks.size());
  for (std::size_t i = 0; i < masks.size(); ++i) {
    located[i] = raytrace::LocatedSkymask{points_geo[i], std::move(masks[i])};
  }
  raytrace::WriteUrbanNavCsv(out, located);
  out.flush();
  if (!out) {
    std::cerr << "error: " << a.out_path << ": write failed\n";
    return kExitCantCreate;
  }
  if (!a.png_path.empty()) {
    if (const std::string failed = raytrace::WriteSkymaskPng(located.front().mask, a.png_path);
        !failed.empty()) {
      std::cerr << "error: " << a.png_path << ": " << failed << '\n';
      return kExitCantCreate;
    }
  }
  if (!a.quiet) {
    const auto ms = [](auto d) { return std::chrono::duration<double, std::milli>(d).count(); };
    const Eigen::Vector3d& p = points_enu.front();
    const citymodels::Bounds bounds = model.value.ComputeBounds();
    std::cerr << "canyon skymask: " << located.size() << " point(s), " << model.value.NumTriangles()
              << " triangles; model and scene " << ms(traced - start) << " ms, skymasks "
              << ms(done - traced) << " ms\n";
    if (!grid_given && !bounds.empty &&
        !(p.x() >= bounds.min_enu.x() && p.x() <= bounds.max_enu.x() &&
          p.y() >= bounds.min_enu.y() && p.y() <= bounds.max_enu.y())) {
      std::cerr << "canyon skymask: warning: the point (ENU " << p.x() << ", " << p.y()
                << " m) is outside the model's footprint\n";
    }
  }
  return kExitOk;
}

}  // namespace

void RegisterSkymask(CLI::App& app, CommandRegistry& registry) {
  auto args = std::make_shared<SkymaskArgs>();
  CLI::App* sub = app.add_subcommand(
      "skymask",
      "Skymasks (building-boundary elevation per azimuth) from a city model, for one point or a "
      "grid, as UrbanNav CSV: lat_deg,lon_deg,height_m, then the elevations (deg) at azimuths "
      "0..360; a polar PNG for one point.");
  sub->add_option("--model", args->model_path, "city model (OBJ/PLY/glTF/KML/CityJSON/Mitsuba XML)")
      ->required();
  sub->add_option("--origin",
                  args->origin,
                  "LAT LON H: the WGS-84 point the model's local metres refer to (deg, deg, m)")
      ->expected(3);
  sub->add_option("--up", args->up, "which axis of a mesh file is up: z | y")
      ->capture_default_str();
  auto* lat = sub->add_option("--lat", args->lat_deg, "point latitude (deg)");
  auto* lon = sub->add_option("--lon", args->lon_deg, "point longitude (deg)");
  const char* cmd = "canyon skymask";
  auto* height = sub->add_option(
      "--height-m", args->height_m, "ellipsoidal height of the point or of the grid (m)");
  auto* old_height = AddDeprecatedOption(sub, "--height", "--height-m", args->height_m, cmd);
  auto* spacing = sub->add_option("--spacing-m",
                                  args->grid_spacing_m,
                                  "grid form: spacing of the points (m) in the model's ENU frame");
  auto* old_spacing =
      AddDeprecatedOption(sub, "--grid-spacing", "--spacing-m", args->grid_spacing_m, cmd);
  height->excludes(old_height);
  spacing->excludes(old_spacing);
  auto* area =
      sub->add_option(
             "--area", args->area, "grid form: LAT0 LON0 LAT1 LON1, opposite corners (deg)")
          ->expected(4);
  auto* enu_area = sub->add_option("--enu-area",
                                   args->enu_area,
                                   "grid form: E0 N0 E1 N1, opposite corners in the model's ENU "
                                   "frame (m)")
                       ->expected(4);
  area->excludes(enu_area);
  for (CLI::Option* grid : {spacing, old_spacing}) {
    lat->excludes(grid);
    lon->excludes(grid);
  }
  lat->needs(lon);
  lon->needs(lat);
  sub->add_option("--az-step-deg", args->az_step_deg, "azimuth step (deg); must divide 360")
      ->capture_default_str();
  sub->add_option("--resolution-deg",
                  args->resolution_deg,
                  "elevation resolution (deg); the error is at most half of it")
      ->capture_default_str();
  sub->add_option("--search", args->search, "bracketed | bisection")->capture_default_str();
  sub->add_option("--threads", args->threads, "threads, 0 = all hardware threads")
      ->capture_default_str();
  sub->add_option("--out", args->out_path, "UrbanNav CSV output")->required();
  sub->add_option("--png", args->png_path, "polar skyplot PNG of the point's skymask");
  sub->add_flag("-q,--quiet", args->quiet, "no summary on stderr");
  sub->final_callback([&registry, args, lat, spacing, old_spacing, height, old_height] {
    args->strict = registry.input().strict;
    const bool point_given = lat->count() > 0;
    const bool grid_given = spacing->count() + old_spacing->count() > 0;
    const bool height_given = height->count() + old_height->count() > 0;
    registry.Set([args, point_given, grid_given, height_given] {
      return RunSkymask(*args, point_given, grid_given, height_given);
    });
  });
}

}  // namespace canyon::tools
