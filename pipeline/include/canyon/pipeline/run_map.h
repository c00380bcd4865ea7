// The predicted error map of the offline run and the live server (aiding/errormap.h): computed
// over the scenario's receivers, or read from a folder `canyon errormap` or `canyon run` wrote
// (aiding/errormap_folder.h); and the empty scene of an open sky. docs/cli.md, "canyon run".
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "canyon/aiding/errormap.h"
#include "canyon/aiding/errormap_folder.h"
#include "canyon/citymodels/city_mesh.h"
#include "canyon/gnss/diagnostic.h"
#include "canyon/gnss/frames.h"
#include "canyon/raytrace/scene.h"
#include "canyon/scenarios/runner.h"

namespace canyon::pipeline {

// The map over the receivers: their bounding box (every point of a trajectory) plus
// margin_m on each side, spacing_m apart, at their mean ellipsoidal height, over the run's span
// (prepared.options) every step_s, with the scenario's propagation switches (reflections,
// double reflections, multipath, diffraction; never noise or atmosphere residuals), elevation
// mask, seed, constellations and the first receiver's model; LS positioning as ErrorMapOptions'
// defaults. `origin` is the grid's ENU frame: the mesh's with a city.
// The spacing grows by whole multiples of spacing_m until the grid has at most max_points
// (receivers kilometres apart would otherwise ask for millions of points).
struct RunMapGeometry {
  double margin_m = 60.0;
  double spacing_m = 4.0;
  double step_s = 60.0;
  std::size_t max_points = 62500;  // 1 km x 1 km at 4 m
};
// Without a city the prediction has nothing that varies over metres (only the geometry, over
// kilometres): at most 50 x 50 points.
inline constexpr std::size_t kOpenSkyMapPoints = 2500;
aiding::ErrorMapOptions RunErrorMapOptions(const scenarios::PreparedScenario& prepared,
                                           const gnss::Geodetic& origin,
                                           const RunMapGeometry& geometry,
                                           int threads);

// The origin of an open-sky run's empty scene and map: the centre of the receivers' bounding
// box (latitude and longitude), 1.5 m below their mean height, so that shadow matching's
// candidates (ShadowMatchingOptions: 1.5 m above the ground at the origin's height) stand at
// the receivers' height.
gnss::Geodetic OpenSkyOrigin(const scenarios::PreparedScenario& prepared);

// A scene without a building at `origin` (raytrace::Scene::Build takes an empty mesh: every
// ray misses), so that the 3D-aided methods run under an open sky: every candidate of shadow
// matching predicts every satellite visible, and no satellite is excluded as NLOS.
std::unique_ptr<raytrace::Scene> EmptyScene(const gnss::Geodetic& origin, std::string* error);

// The map a run positions with, and what its report and metadata say of it.
struct RunMap {
  aiding::ErrorMap map;
  aiding::ErrorMapMetadata metadata;  // computed: from the options and the scenario; read: its own
  std::string text;                   // how it was made, for report.md
  std::optional<aiding::ErrorMapStats> stats;  // of a computed map
  std::size_t epochs = 0;                      // of a computed map
};

// The map over the receivers (RunErrorMapOptions at RunMapGeometry's defaults; at most
// kOpenSkyMapPoints without a city), reporting (points done, points) to `progress`. Invalid
// options are a located error of `name` (the scenario's path): "NAME: error map: ...".
// `canyon run` and `canyon server` compute the map alike.
gnss::Parsed<RunMap> ComputeRunMap(const scenarios::PreparedScenario& p,
                                   const gnss::Geodetic& origin,
                                   int threads,
                                   const std::string& name,
                                   const aiding::ErrorMapProgress& progress);

// A map read from `dir` (aiding::ReadWholeErrorMapFolder), for the run: its text says so.
RunMap GivenRunMap(aiding::ErrorMapFolder folder, const std::string& dir);

// "50 x 40 points 4 m apart over east -60..140 m, north ... at 1.5 m height[, N epoch(s)
// every S s]" (epochs when > 0), for messages and the report.
std::string MapText(const aiding::ErrorMap& map, std::size_t epochs, double step_s);

// "" when the map's origin is `origin` (1e-9 rad, 1 mm), else what differs, for a message.
std::string OriginMismatch(const aiding::ErrorMap& map, const gnss::Geodetic& origin);

}  // namespace canyon::pipeline
