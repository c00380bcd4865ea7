// Predicted positioning-error map (PEM): for every point of a grid over an area and a time (or a
// window of epochs), the horizontal error that single-point positioning would have there, from
// measurements simulated in the city model, and its class good / medium / bad.
//
// The method is the predicted positioning-error map of the collaborative-positioning paper
// (Zhang, Wen & Hsu, "Collaborative GNSS positioning with the aids of 3D city models"; DESIGN.md,
// paper 1): ray-trace the satellites' signals at each candidate position, position with the
// simulated (NLOS-delayed, multipath-distorted) pseudoranges as a receiver would, and keep the
// error of that solution from the true position; its classes are < 5 m good, 5-15 m medium,
// > 15 m bad. Here the ray tracing and measurement model are canyon's simulator
// (sim/generator.h: LOS, image-method reflections, optional UTD diffraction, the receiver's
// correlators and tracking thresholds) and the positioning is gnss::SppSolver (LS by default).
//
// Per grid point:
//   1. the point is the centre of a grid cell, at an ellipsoidal height; a point inside a
//      building (the ray straight up leaves a closed volume through its back) is marked and not
//      simulated;
//   2. one static sim::ReceiverSetup there, simulated over the epochs start, start + step, ...,
//      start + window with thermal noise and atmosphere residuals OFF (a prediction is
//      deterministic: the only errors left are those the city causes, plus the geometry);
//   3. SPP of each epoch's simulated observations (in memory, no RINEX), horizontal error
//      = |(east, north)| of the solution in the true position's horizon;
//   4. error_m = the mean over the epochs with a fix; no epoch with a fix is its own outcome,
//      kNoFix (counted as bad by the classes: a receiver there has no position).
//
// Determinism: a point's simulation is keyed by its grid row and column alone (receiver id
// "r<row>c<col>"), so the map is the same bytes whatever the thread count, the batching of
// points into simulations, or the split of the grid into tiles (TileRows).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/ephemeris.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/sat_id.h"
#include "canyon/gnss/spp.h"
#include "canyon/gnss/time.h"
#include "canyon/sim/generator.h"
#include "canyon/sim/receiver_model.h"

namespace canyon::aiding {

// The classes of the collaborative-positioning paper (DESIGN.md): < 5 m good, 5-15 m medium,
// > 15 m bad.
enum class ErrorClass : std::uint8_t { kGood, kMedium, kBad };
std::string_view ToString(ErrorClass c);  // "good", "medium", "bad"

struct ErrorClassThresholds {
  double good_below_m = 5.0;  // error < good_below_m: good
  double bad_above_m = 15.0;  // error > bad_above_m: bad; medium in between (both ends)

  ErrorClass Classify(double error_m) const;  // NaN: bad
  std::string Validate() const;  // "" or "ErrorClassThresholds::good_below_m = -1, must be > 0"
};

// A rectangle of the city model's ENU frame (metres east and north of its origin) cut into
// square cells of spacing_m; the grid points are the cell centres. Columns run west to east,
// rows south to north: point (row, col) is at (west + (col + 1/2) s, south + (row + 1/2) s).
// A side that is not a whole number of cells drops the remainder on the east / north side
// (a 1e-9 m tolerance), so 500 m at 2 m gives 250 columns.
struct ErrorMapGrid {
  double west_m = 0.0, south_m = 0.0, east_m = 0.0, north_m = 0.0;
  double spacing_m = 2.0;

  int NumCols() const;
  int NumRows() const;
  std::size_t NumPoints() const {
    return static_cast<std::size_t>(NumCols()) * static_cast<std::size_t>(NumRows());
  }
  double EastOf(int col) const { return west_m + (col + 0.5) * spacing_m; }
  double NorthOf(int row) const { return south_m + (row + 0.5) * spacing_m; }
  // "" or a message naming the first invalid member: finite bounds, west < east, south <
  // north, spacing > 0, at least one cell each way, at most 1e8 points.
  std::string Validate() const;
  friend bool operator==(const ErrorMapGrid&, const ErrorMapGrid&) = default;
};

// Tile `index` of `count` (1-based: 1/4 .. 4/4): a contiguous band of grid rows, so tiles can
// be computed on separate machines and merged (MergeErrorMapTiles).
struct ErrorMapTile {
  int index = 1;
  int count = 1;
  std::string Validate() const;  // 1 <= index <= count <= 100000
  friend bool operator==(const ErrorMapTile&, const ErrorMapTile&) = default;
};
// Rows [first, second) of the tile: [floor((index - 1) R / count), floor(index R / count)) of R
// rows. The tiles of a count partition the rows in order; a tile may be empty when count > R.
std::pair<int, int> TileRows(int num_rows, const ErrorMapTile& tile);

// The propagation models of a prediction: reflections and multipath on, diffraction off (about
// 30 times slower; docs/simulator.md, "Performance"), and no thermal noise or atmosphere
// residuals, so that the map is deterministic.
sim::ModelSwitches PredictionModels();

struct ErrorMapOptions {
  // The WGS-84 origin of the grid's ENU frame. With a city it must be the mesh's origin (the
  // simulator takes receivers to the mesh frame; Validate cannot check it, ComputeErrorMap
  // asserts it).
  gnss::Geodetic origin;
  ErrorMapGrid grid;
  ErrorMapTile tile;
  double height_m = 1.5;  // ellipsoidal height of every grid point, m

  // The epochs start, start + step_s, ... <= start + window_s (GPST receiver time tags).
  gnss::GpsTime start;
  double window_s = 0.0;  // 0: the single epoch `start`
  double step_s = 10.0;

  // Constellations simulated and used by SPP (QZSS, SBAS, NavIC are never simulated).
  std::array<bool, gnss::kNumConstellations> systems = {
      true, true, true, true, false, false, false};
  sim::ReceiverModel receiver = *sim::ReceiverModelByName("ublox-m8t");
  sim::ModelSwitches models = PredictionModels();
  double elevation_mask_rad = 5.0 * gnss::kDegToRad;  // of the simulation
  std::uint64_t seed = 1;  // matters only with models.noise or models.atmosphere_residuals

  // The positioning a receiver runs: LS by default (the collaborative paper's baseline).
  // Its `systems` are ANDed with `systems` above.
  gnss::SppOptions spp = [] {
    gnss::SppOptions o;
    o.method = gnss::SppMethod::kLs;
    return o;
  }();
  ErrorClassThresholds thresholds;
  // Add the thermal noise a receiver would see to the noise-free error: each fix's error is
  // sqrt(e_h^2 + sigma_h^2), sigma_h^2 the horizontal variance of the position that the DLL
  // noise of the used satellites (sim::SatelliteLabel::code_noise_sigma_m, from their C/N0)
  // gives through the solver's weighted least squares (ExpectedHorizontalErrors). Off: the
  // noise-free error alone (Zhang & Hsu 2018 as published).
  bool expected_noise = true;

  int threads = 0;  // 0: the hardware's; the map does not depend on it
  // Receivers per sim::Simulate call. Small batches keep the simulator's per-receiver state
  // (~0.6 MB for GPS + GLONASS) that is allocated and freed per call under glibc's trim
  // threshold: with 8 or more, glibc returns the memory to the kernel after every call and
  // faults it in again, 4-5 times slower (bench/README.md, "The error map").
  int points_per_batch = 4;

  // "" or a message naming the first invalid member.
  std::string Validate() const;
};

enum class PointState : std::uint8_t {
  kFix,             // at least one epoch with an SPP fix; error_m is their mean
  kNoFix,           // simulated, no epoch with a fix (too few satellites, singular geometry)
  kInsideBuilding,  // not simulated
};
std::string_view ToString(PointState s);  // "fix", "no-fix", "inside"

struct ErrorMapPoint {
  PointState state = PointState::kInsideBuilding;
  // Mean horizontal error of the epochs with a fix, m (NaN unless kFix).
  double error_m = std::numeric_limits<double>::quiet_NaN();
  ErrorClass error_class = ErrorClass::kBad;  // from error_m; kBad for kNoFix and inside
  // Means per epoch: satellites tracked (with a pseudorange), and of them those received
  // without the direct ray (NLOS reflections and diffractions). 0 inside buildings.
  double satellites = 0.0;
  double nlos = 0.0;
  int fixes = 0;   // epochs with an SPP fix
  int epochs = 0;  // epochs simulated (0 inside buildings)

  friend bool operator==(const ErrorMapPoint&, const ErrorMapPoint&) = default;
};

// How ErrorMap::Lookup reads between grid points.
enum class LookupMethod {
  kNearest,   // the point of the cell containing the position
  kBilinear,  // bilinear in error_m between the four surrounding points when all four have a
              // fix; else (a building or a no-fix point among them) the nearest point
};

struct ErrorLookup {
  PointState state = PointState::kInsideBuilding;
  double error_m = std::numeric_limits<double>::quiet_NaN();
  ErrorClass error_class = ErrorClass::kBad;  // of error_m (kBad for no fix and inside)
  bool interpolated = false;                  // bilinear (else a grid point's own values)
  int row = 0, col = 0;                       // the nearest grid point
};

// A computed map, or one tile of it (rows [row_begin, row_end)).
struct ErrorMap {
  gnss::Geodetic origin;
  ErrorMapGrid grid;
  ErrorMapTile tile;
  int row_begin = 0, row_end = 0;
  double height_m = 1.5;
  ErrorClassThresholds thresholds;
  std::vector<ErrorMapPoint> points;  // row-major: (row - row_begin) * NumCols() + col

  // The point of (row, col); null when that row is not in this map.
  const ErrorMapPoint* At(int row, int col) const;
  // Geodetic position of a grid point (at height_m).
  gnss::Geodetic PointGeodetic(int row, int col) const;

  // The predicted error at a position: east, north in the grid's ENU frame (m), or WGS-84
  // (its height ignored). nullopt when the position is outside the map: beyond the outermost
  // grid points by more than half a spacing, or in a row this tile does not hold. Between the
  // outermost points and the area's edge the edge points are used (clamped). kBilinear over a
  // cell whose corners are not all in this tile falls back to the nearest point.
  std::optional<ErrorLookup> Lookup(double east_m,
                                    double north_m,
                                    LookupMethod method = LookupMethod::kBilinear) const;
  std::optional<ErrorLookup> Lookup(const gnss::Geodetic& position,
                                    LookupMethod method = LookupMethod::kBilinear) const;
};

struct ErrorMapStats {
  std::size_t points = 0;  // in the tile
  std::size_t inside_building = 0;
  std::size_t fixed = 0;                  // kFix
  std::size_t no_fix = 0;                 // kNoFix
  std::array<std::size_t, 3> by_class{};  // kFix points per ErrorClass
  std::size_t receiver_epochs = 0;        // simulated
  std::uint64_t rays = 0;                 // Embree rays traced (raytrace::RaysTracedOnThisThread)
  double seconds = 0.0;                   // wall time of ComputeErrorMap
  int threads = 0;  // threads that worked: parallel::ThreadCount(ErrorMapOptions::threads)
};

struct ErrorMapResult {
  ErrorMap map;
  ErrorMapStats stats;
};

// Called with (points done, points of the tile) from the calling thread as the work advances.
using ErrorMapProgress = std::function<void(std::size_t, std::size_t)>;

// Computes the tile options.tile of the map. `nav` must cover the epochs; `city` is all null for
// an open sky (no building, no point inside one). Options must be valid (asserted).
ErrorMapResult ComputeErrorMap(const ErrorMapOptions& options,
                               const gnss::NavData& nav,
                               const sim::CityPropagation& city,
                               const ErrorMapProgress& progress = {});

// The SPP horizontal errors (m) of a simulated receiver's epochs against a static true position:
// one entry per observation epoch, NaN where SPP has no fix. The map's step 3; public so the
// tests can compare predictions with noisy runs positioned the same way.
std::vector<double> HorizontalErrors(const sim::ReceiverRun& run,
                                     const gnss::NavData& nav,
                                     const gnss::SppSolver& solver,
                                     const Eigen::Vector3d& truth_ecef);

// The same with the expected thermal noise added per fix (ErrorMapOptions::expected_noise):
// sqrt(e_h^2 + sigma_h^2) with sigma_h^2 = [G diag(sigma_i^2) G^T]_ee + [..]_nn, G = (H^T W
// H)^-1 H^T W the solver's weighted least squares at the fix (H: line-of-sight unit vectors in
// ENU and one clock column per constellation, W = 1 / sigma_m^2 of the solver's weighting) and
// sigma_i the DLL noise of each used satellite at its C/N0 (Kaplan & Hegarty 2006, eq. 5.73).
// The run is best simulated without noise; the expectation of the squared error is then what
// a noisy receiver would get (the bias and the zero-mean noise add in quadrature).
std::vector<double> ExpectedHorizontalErrors(const sim::ReceiverRun& run,
                                             const gnss::NavData& nav,
                                             const gnss::SppSolver& solver,
                                             const Eigen::Vector3d& truth_ecef);

}  // namespace canyon::aiding
