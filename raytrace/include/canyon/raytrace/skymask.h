// Skymasks: for a point in a city, the elevation of the building boundary at every azimuth,
// i.e. the lowest elevation above which the sky is open. Shadow matching and NLOS exclusion
// compare satellites against it (a satellite below the mask at its azimuth is blocked).
//
// Azimuths are clockwise from north in the point's own local horizon (or the mesh's, per
// SkymaskOptions::horizon, as for line of sight in los.h); elevations in radians.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "canyon/raytrace/los.h"
#include "canyon/raytrace/scene.h"

namespace canyon::raytrace {

// How the boundary elevation is searched at each azimuth (docs/raytrace.md, "Skymask").
enum class SkymaskSearch {
  // Bisection over [0, max_elevation] at every azimuth independently: 1 + ceil(log2(90 deg /
  // resolution)) rays per azimuth (11 at 0.1 deg), packets of 16 adjacent azimuths.
  kBisection,
  // Start from the previous azimuth's bracket, gallop outwards until the boundary is bracketed,
  // then bisect: 1-3 rays where the boundary is smooth. Lanes of a packet walk separate
  // sectors of the circle (one point) or separate points (a grid).
  kBracketed,
};

struct SkymaskOptions {
  // Azimuth spacing; 2 pi / step must be a whole number (1 deg gives 361 values, 0..360).
  double azimuth_step_rad = 1.0 * gnss::kDegToRad;
  // The boundary is bracketed to this width and reported at the bracket's midpoint, so the
  // error against the exact boundary is at most half of it (for a boundary below which every
  // elevation is blocked; see docs/raytrace.md for overhangs).
  double elevation_resolution_rad = 0.1 * gnss::kDegToRad;
  SkymaskSearch search = SkymaskSearch::kBracketed;
  // Packets of 16 rays (rtcOccluded16) or one ray at a time (rtcOccluded1); same rays, same
  // answers. Kept as an option for the benchmark's comparison.
  bool packets = true;
  AzElHorizon horizon = AzElHorizon::kReceiver;
  double t_near_m = 0.01;  // as LosOptions::t_near_m

  std::string Validate() const;  // "" or "SkymaskOptions::azimuth_step_rad = ..., must ..."
  // 2 pi / azimuth_step_rad (360 at 1 deg); Validate() first.
  int NumDistinctAzimuths() const;
};

struct Skymask {
  double azimuth_step_rad = 1.0 * gnss::kDegToRad;
  // elevation_rad[k] is the boundary at azimuth k * step, k = 0 .. 2 pi / step inclusive (the
  // last value repeats the first, as in the UrbanNav files). 0 = open down to the horizon.
  std::vector<double> elevation_rad;
  // Occlusion rays it took (diagnostics and benchmarks; 0 for a skymask read from a file).
  std::uint64_t rays_traced = 0;

  // The boundary at any azimuth (wrapped into [0, 2 pi)), linearly interpolated between the two
  // neighbouring samples. 0 for an empty skymask.
  double ElevationAt(double azimuth_rad) const;
  // True when the direction is below the boundary at its azimuth.
  bool IsBlocked(const gnss::AzEl& direction) const;
};

// The skymask of one point (mesh ENU m). Options must be valid (asserted).
Skymask ComputeSkymask(const Scene& scene,
                       const Eigen::Vector3d& point_enu,
                       const SkymaskOptions& options = {});

// Skymasks of many points on `threads` threads (0: the hardware's; parallel::ThreadCount).
// result[i] belongs to points_enu[i]; the result does not depend on the thread count. Nearby
// points are traced together, 16 to a packet (list grid points in scan order).
std::vector<Skymask> ComputeSkymasks(const Scene& scene,
                                     std::span<const Eigen::Vector3d> points_enu,
                                     const SkymaskOptions& options = {},
                                     int threads = 0);

// A regular grid over an ENU rectangle at a height above the mesh's ENU up = 0.
struct EnuGrid {
  Eigen::Vector2d min_en = Eigen::Vector2d::Zero();  // south-west corner, m
  Eigen::Vector2d max_en = Eigen::Vector2d::Zero();  // north-east corner, m
  double spacing_m = 1.0;
  double up_m = 1.5;

  std::string Validate() const;  // "" or "EnuGrid::spacing_m = 0, must be > 0"
};

// Points min_en + (i, j) * spacing for every i, j with the point inside the rectangle (a
// 1e-9 m tolerance), rows south to north, each row west to east.
std::vector<Eigen::Vector3d> GridPoints(const EnuGrid& grid);

}  // namespace canyon::raytrace
