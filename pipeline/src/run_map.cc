#include "canyon/pipeline/run_map.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "canyon/gnss/constants.h"

namespace canyon::pipeline {
namespace {

// Every point a receiver occupies during the run: its static position, or its trajectory's.
std::vector<gnss::Geodetic> ReceiverPoints(const scenarios::ReceiverSpec& spec) {
  if (spec.position) return {*spec.position};
  std::vector<gnss::Geodetic> out;
  for (const scenarios::TrajectoryPoint& p : spec.trajectory) out.push_back(p.position);
  return out;
}

double MeanHeight_m(const scenarios::Scenario& s) {
  double sum_m = 0.0;
  std::size_t n = 0;
  for (const scenarios::ReceiverSpec& rx : s.receivers) {
    for (const gnss::Geodetic& g : ReceiverPoints(rx)) {
      sum_m += g.height_m;
      ++n;
    }
  }
  return n > 0 ? sum_m / static_cast<double>(n) : 0.0;
}

}  // namespace

aiding::ErrorMapOptions RunErrorMapOptions(const scenarios::PreparedScenario& prepared,
                                           const gnss::Geodetic& origin,
                                           const RunMapGeometry& geometry,
                                           int threads) {
  const scenarios::Scenario& s = prepared.scenario;
  aiding::ErrorMapOptions o;
  o.origin = origin;
  const gnss::LocalEnuFrame frame(origin);
  double west_m = 1e300, south_m = 1e300, east_m = -1e300, north_m = -1e300;
  for (const scenarios::ReceiverSpec& rx : s.receivers) {
    for (const gnss::Geodetic& g : ReceiverPoints(rx)) {
      const Eigen::Vector3d enu = frame.EnuFromEcef(gnss::EcefFromGeodetic(g));
      west_m = std::min(west_m, enu.x());
      east_m = std::max(east_m, enu.x());
      south_m = std::min(south_m, enu.y());
      north_m = std::max(north_m, enu.y());
    }
  }
  o.grid.west_m = west_m - geometry.margin_m;
  o.grid.south_m = south_m - geometry.margin_m;
  o.grid.east_m = east_m + geometry.margin_m;
  o.grid.north_m = north_m + geometry.margin_m;
  o.grid.spacing_m = geometry.spacing_m;
  if (o.grid.NumPoints() > geometry.max_points) {
    const double factor = std::ceil(std::sqrt(static_cast<double>(o.grid.NumPoints()) /
                                              static_cast<double>(geometry.max_points)));
    o.grid.spacing_m = geometry.spacing_m * factor;
    while (o.grid.NumPoints() > geometry.max_points) o.grid.spacing_m += geometry.spacing_m;
  }
  o.height_m = MeanHeight_m(s);
  o.start = prepared.options.start;
  o.window_s = prepared.options.duration_s;
  o.step_s = geometry.step_s;
  o.systems = prepared.options.systems;
  o.receiver = prepared.receivers.front().model;
  o.models = aiding::PredictionModels();
  o.models.reflections = s.models.reflections;
  o.models.double_reflections = s.models.double_reflections;
  o.models.multipath = s.models.multipath;
  o.models.diffraction = s.models.diffraction;
  o.elevation_mask_rad = s.models.elevation_mask_rad;
  o.seed = s.seed;
  o.threads = threads;
  return o;
}

gnss::Geodetic OpenSkyOrigin(const scenarios::PreparedScenario& prepared) {
  double lat_lo = 1e9, lat_hi = -1e9, lon_lo = 1e9, lon_hi = -1e9;
  for (const scenarios::ReceiverSpec& rx : prepared.scenario.receivers) {
    for (const gnss::Geodetic& g : ReceiverPoints(rx)) {
      lat_lo = std::min(lat_lo, g.lat_rad);
      lat_hi = std::max(lat_hi, g.lat_rad);
      lon_lo = std::min(lon_lo, g.lon_rad);
      lon_hi = std::max(lon_hi, g.lon_rad);
    }
  }
  return gnss::Geodetic{
      0.5 * (lat_lo + lat_hi), 0.5 * (lon_lo + lon_hi), MeanHeight_m(prepared.scenario) - 1.5};
}

std::unique_ptr<raytrace::Scene> EmptyScene(const gnss::Geodetic& origin, std::string* error) {
  citymodels::CityMesh mesh;
  mesh.origin = origin;
  return raytrace::Scene::Build(mesh, error);
}

std::string MapText(const aiding::ErrorMap& map, std::size_t epochs, double step_s) {
  char buf[400];
  std::snprintf(buf,
                sizeof buf,
                "%d x %d points %g m apart over east %.0f..%.0f m, north %.0f..%.0f m of the "
                "origin, at %.1f m height",
                map.grid.NumCols(),
                map.grid.NumRows(),
                map.grid.spacing_m,
                map.grid.west_m,
                map.grid.east_m,
                map.grid.south_m,
                map.grid.north_m,
                map.height_m);
  std::string s = buf;
  if (epochs > 0) {
    std::snprintf(buf, sizeof buf, ", %zu epoch(s) every %g s", epochs, step_s);
    s += buf;
  }
  return s;
}

gnss::Parsed<RunMap> ComputeRunMap(const scenarios::PreparedScenario& p,
                                   const gnss::Geodetic& origin,
                                   int threads,
                                   const std::string& name,
                                   const aiding::ErrorMapProgress& progress) {
  gnss::Parsed<RunMap> out;
  RunMapGeometry geometry;
  if (!p.mesh) geometry.max_points = kOpenSkyMapPoints;
  const aiding::ErrorMapOptions o = RunErrorMapOptions(p, origin, geometry, threads);
  if (const std::string invalid = o.Validate(); !invalid.empty()) {
    out.errors.push_back({name, 0, "error map", invalid});
    return out;
  }
  aiding::ErrorMapResult r = aiding::ComputeErrorMap(o, p.nav, p.city(), progress);
  RunMap& m = out.value;
  m.metadata = aiding::DescribeErrorMap(o);
  m.metadata.canyon_version = CANYON_VERSION;
  m.metadata.city = p.scenario.city;
  m.metadata.scenario_path = name;
  if (p.scenario.ephemeris.source == scenarios::EphemerisSpec::Source::kSynthesized) {
    m.metadata.nav_note =
        "synthesized by the scenario (seed " + std::to_string(p.scenario.seed) + ")";
  } else {
    m.metadata.nav_files = p.scenario.ephemeris.files;
  }
  m.epochs = aiding::EpochsOf(m.metadata);
  m.text = "computed, " + MapText(r.map, m.epochs, o.step_s) +
           ", LS positioning, the scenario's propagation models (diffraction " +
           (o.models.diffraction ? "on" : "off") + "), no noise, receiver model " + o.receiver.name;
  m.stats = r.stats;
  m.map = std::move(r.map);
  return out;
}

RunMap GivenRunMap(aiding::ErrorMapFolder folder, const std::string& dir) {
  RunMap m;
  m.text = "read from `" + dir + "` (" + MapText(folder.map, 0, 0.0) + ")";
  m.map = std::move(folder.map);
  m.metadata = std::move(folder.metadata);
  return m;
}

std::string OriginMismatch(const aiding::ErrorMap& map, const gnss::Geodetic& origin) {
  if (std::abs(map.origin.lat_rad - origin.lat_rad) <= 1e-9 &&
      std::abs(map.origin.lon_rad - origin.lon_rad) <= 1e-9 &&
      std::abs(map.origin.height_m - origin.height_m) <= 1e-3) {
    return "";
  }
  char buf[200];
  std::snprintf(buf,
                sizeof buf,
                "(%.9f, %.9f, %.3f m) against (%.9f, %.9f, %.3f m)",
                map.origin.lat_rad * gnss::kRadToDeg,
                map.origin.lon_rad * gnss::kRadToDeg,
                map.origin.height_m,
                origin.lat_rad * gnss::kRadToDeg,
                origin.lon_rad * gnss::kRadToDeg,
                origin.height_m);
  return buf;
}

}  // namespace canyon::pipeline
