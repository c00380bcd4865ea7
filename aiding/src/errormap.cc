// The predicted positioning-error map (errormap.h).
//
// Work is split into batches of points_per_batch consecutive outdoor points of the tile (row
// major); each batch is one sim::Simulate call on one thread, the batches shared by the worker
// threads of parallel::ParallelFor. Each point writes only its own slot, and its
// simulation depends only on its (row, col) (the receiver id keys every stream and hash of the
// simulator), so neither the thread count nor the batching changes a bit of the map.
#include "canyon/aiding/errormap.h"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <thread>

#include <Eigen/Geometry>

#include "canyon/gnss/constants.h"
#include "canyon/parallel/parallel_for.h"
#include "canyon/raytrace/los.h"
#include "canyon/raytrace/scene.h"

namespace canyon::aiding {
namespace {

std::string ReceiverId(int row, int col) {
  char id[32];
  std::snprintf(id, sizeof id, "r%dc%d", row, col);
  return id;
}

struct GridPoint {
  int row = 0, col = 0;
  std::size_t slot = 0;  // into ErrorMap::points
  gnss::Geodetic geodetic;
};

}  // namespace

std::string_view ToString(ErrorClass c) {
  switch (c) {
    case ErrorClass::kGood:
      return "good";
    case ErrorClass::kMedium:
      return "medium";
    case ErrorClass::kBad:
      return "bad";
  }
  return "?";
}

std::string_view ToString(PointState s) {
  switch (s) {
    case PointState::kFix:
      return "fix";
    case PointState::kNoFix:
      return "no-fix";
    case PointState::kInsideBuilding:
      return "inside";
  }
  return "?";
}

ErrorClass ErrorClassThresholds::Classify(double error_m) const {
  if (error_m < good_below_m) return ErrorClass::kGood;
  if (error_m <= bad_above_m) return ErrorClass::kMedium;
  return ErrorClass::kBad;  // also NaN
}

std::string ErrorClassThresholds::Validate() const {
  char buf[160];
  if (!(good_below_m > 0.0 && std::isfinite(good_below_m))) {
    std::snprintf(
        buf, sizeof buf, "ErrorClassThresholds::good_below_m = %g, must be > 0", good_below_m);
    return buf;
  }
  if (!(bad_above_m >= good_below_m && std::isfinite(bad_above_m))) {
    std::snprintf(buf,
                  sizeof buf,
                  "ErrorClassThresholds::bad_above_m = %g, must be >= good_below_m (%g)",
                  bad_above_m,
                  good_below_m);
    return buf;
  }
  return "";
}

int ErrorMapGrid::NumCols() const {
  if (!(spacing_m > 0.0) || !(east_m > west_m)) return 0;
  const double n = std::floor((east_m - west_m) / spacing_m + 1e-9);
  return n < 2e9 ? static_cast<int>(n) : 0;
}

int ErrorMapGrid::NumRows() const {
  if (!(spacing_m > 0.0) || !(north_m > south_m)) return 0;
  const double n = std::floor((north_m - south_m) / spacing_m + 1e-9);
  return n < 2e9 ? static_cast<int>(n) : 0;
}

std::string ErrorMapGrid::Validate() const {
  char buf[200];
  for (const double v : {west_m, south_m, east_m, north_m}) {
    if (!std::isfinite(v) || std::abs(v) > 1e6) {
      return "ErrorMapGrid: the area's bounds must be finite and within 1000 km of the origin";
    }
  }
  if (!(spacing_m > 0.0 && std::isfinite(spacing_m))) {
    std::snprintf(buf, sizeof buf, "ErrorMapGrid::spacing_m = %g, must be > 0", spacing_m);
    return buf;
  }
  if (!(east_m > west_m) || !(north_m > south_m)) {
    std::snprintf(buf,
                  sizeof buf,
                  "ErrorMapGrid: the area (west %g, south %g, east %g, north %g m) must have "
                  "west < east and south < north",
                  west_m,
                  south_m,
                  east_m,
                  north_m);
    return buf;
  }
  if (NumCols() < 1 || NumRows() < 1) {
    std::snprintf(buf,
                  sizeof buf,
                  "ErrorMapGrid: the area (%g x %g m) holds no cell of spacing_m = %g",
                  east_m - west_m,
                  north_m - south_m,
                  spacing_m);
    return buf;
  }
  if (static_cast<double>(NumCols()) * NumRows() > 1e8) {
    std::snprintf(buf,
                  sizeof buf,
                  "ErrorMapGrid: %d x %d points, more than 1e8; use a larger spacing_m",
                  NumCols(),
                  NumRows());
    return buf;
  }
  return "";
}

std::string ErrorMapTile::Validate() const {
  if (!(count >= 1 && count <= 100000 && index >= 1 && index <= count)) {
    return "ErrorMapTile = " + std::to_string(index) + "/" + std::to_string(count) +
           ", must be i/N with 1 <= i <= N <= 100000";
  }
  return "";
}

std::pair<int, int> TileRows(int num_rows, const ErrorMapTile& tile) {
  const auto edge = [&](int i) {
    return static_cast<int>(static_cast<std::int64_t>(i) * num_rows / tile.count);
  };
  return {edge(tile.index - 1), edge(tile.index)};
}

sim::ModelSwitches PredictionModels() {
  sim::ModelSwitches m;
  m.reflections = true;
  m.double_reflections = false;
  m.diffraction = false;
  m.multipath = true;
  m.atmosphere_residuals = false;
  m.noise = false;
  return m;
}

std::string ErrorMapOptions::Validate() const {
  char buf[200];
  if (!(std::abs(origin.lat_rad) <= gnss::kPi / 2 && std::abs(origin.lon_rad) <= 2 * gnss::kPi &&
        std::isfinite(origin.height_m))) {
    return "ErrorMapOptions::origin: latitude, longitude or height out of range";
  }
  if (std::string e = grid.Validate(); !e.empty()) return e;
  if (std::string e = tile.Validate(); !e.empty()) return e;
  if (!(height_m >= -500.0 && height_m <= 100000.0)) {
    std::snprintf(
        buf, sizeof buf, "ErrorMapOptions::height_m = %g, must be in [-500, 100000]", height_m);
    return buf;
  }
  if (!(window_s >= 0.0 && window_s <= 86400.0)) {
    std::snprintf(
        buf, sizeof buf, "ErrorMapOptions::window_s = %g, must be in [0, 86400]", window_s);
    return buf;
  }
  if (!(step_s > 0.0 && step_s <= 3600.0)) {
    std::snprintf(buf, sizeof buf, "ErrorMapOptions::step_s = %g, must be in (0, 3600]", step_s);
    return buf;
  }
  if (!(elevation_mask_rad >= 0.0 && elevation_mask_rad < gnss::kPi / 2)) {
    return "ErrorMapOptions::elevation_mask_rad must be in [0, pi/2)";
  }
  bool any_system = false;
  for (const auto c : {gnss::Constellation::kGps,
                       gnss::Constellation::kGlonass,
                       gnss::Constellation::kGalileo,
                       gnss::Constellation::kBeidou}) {
    any_system = any_system || systems[gnss::Index(c)];
  }
  if (!any_system) {
    return "ErrorMapOptions::systems: none of GPS, GLONASS, Galileo, BeiDou (the simulated ones)";
  }
  if (models.double_reflections && !models.reflections) {
    return "ErrorMapOptions::models.double_reflections needs models.reflections";
  }
  if (std::string e = receiver.Validate(); !e.empty()) return e;
  if (std::string e = spp.Validate(); !e.empty()) return e;
  if (std::string e = thresholds.Validate(); !e.empty()) return e;
  if (threads < 0) return "ErrorMapOptions::threads must be >= 0";
  if (points_per_batch < 1) return "ErrorMapOptions::points_per_batch must be >= 1";
  return "";
}

const ErrorMapPoint* ErrorMap::At(int row, int col) const {
  if (row < row_begin || row >= row_end || col < 0 || col >= grid.NumCols()) return nullptr;
  return &points[static_cast<std::size_t>(row - row_begin) *
                     static_cast<std::size_t>(grid.NumCols()) +
                 static_cast<std::size_t>(col)];
}

gnss::Geodetic ErrorMap::PointGeodetic(int row, int col) const {
  const gnss::LocalEnuFrame frame(origin);
  gnss::Geodetic g = gnss::GeodeticFromEcef(
      frame.EcefFromEnu(Eigen::Vector3d(grid.EastOf(col), grid.NorthOf(row), 0.0)));
  g.height_m = height_m;
  return g;
}

std::optional<ErrorLookup> ErrorMap::Lookup(double east_m,
                                            double north_m,
                                            LookupMethod method) const {
  const int cols = grid.NumCols(), rows = grid.NumRows();
  const double s = grid.spacing_m;
  // Continuous grid coordinates: u = 0 at column 0's point, 1 at column 1's, ...
  const double u = (east_m - grid.west_m) / s - 0.5;
  const double v = (north_m - grid.south_m) / s - 0.5;
  if (!(u >= -1.0 && u <= cols && v >= -1.0 && v <= rows)) return std::nullopt;
  const double uc = std::clamp(u, 0.0, static_cast<double>(cols - 1));
  const double vc = std::clamp(v, 0.0, static_cast<double>(rows - 1));
  const int col = std::clamp(static_cast<int>(std::lround(uc)), 0, cols - 1);
  const int row = std::clamp(static_cast<int>(std::lround(vc)), 0, rows - 1);
  const ErrorMapPoint* nearest = At(row, col);
  if (nearest == nullptr) return std::nullopt;  // a row of another tile
  ErrorLookup out;
  out.row = row;
  out.col = col;
  out.state = nearest->state;
  out.error_m = nearest->error_m;
  out.error_class = nearest->error_class;
  if (method == LookupMethod::kNearest) return out;

  const int c0 = std::min(static_cast<int>(std::floor(uc)), std::max(cols - 2, 0));
  const int r0 = std::min(static_cast<int>(std::floor(vc)), std::max(rows - 2, 0));
  const int c1 = std::min(c0 + 1, cols - 1), r1 = std::min(r0 + 1, rows - 1);
  const ErrorMapPoint* corners[4] = {At(r0, c0), At(r0, c1), At(r1, c0), At(r1, c1)};
  for (const ErrorMapPoint* p : corners) {
    if (p == nullptr || p->state != PointState::kFix) return out;
  }
  const double fu = c1 > c0 ? uc - c0 : 0.0, fv = r1 > r0 ? vc - r0 : 0.0;
  out.error_m = (1 - fv) * ((1 - fu) * corners[0]->error_m + fu * corners[1]->error_m) +
                fv * ((1 - fu) * corners[2]->error_m + fu * corners[3]->error_m);
  out.error_class = thresholds.Classify(out.error_m);
  out.state = PointState::kFix;
  out.interpolated = true;
  return out;
}

std::optional<ErrorLookup> ErrorMap::Lookup(const gnss::Geodetic& position,
                                            LookupMethod method) const {
  const gnss::LocalEnuFrame frame(origin);
  const Eigen::Vector3d enu = frame.EnuFromEcef(gnss::EcefFromGeodetic(position));
  return Lookup(enu.x(), enu.y(), method);
}

namespace {

// The horizontal variance (m^2) that the noise sigmas of the used satellites give the
// solution through its weighted least squares (ExpectedHorizontalErrors).
double NoiseHorizontalVariance_m2(const gnss::SppSolution& s,
                                  const std::map<gnss::SatId, double>& noise_sigma_m) {
  std::array<int, gnss::kNumConstellations> clock_column;
  clock_column.fill(-1);
  int columns = 3;
  std::vector<const gnss::SatelliteResult*> used;
  for (const gnss::SatelliteResult& r : s.satellites) {
    if (r.use != gnss::MeasurementUse::kUsed) continue;
    used.push_back(&r);
    int& c = clock_column[static_cast<std::size_t>(gnss::Index(r.sat.constellation))];
    if (c < 0) c = columns++;
  }
  const int n = static_cast<int>(used.size());
  if (n < columns) return 0.0;
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(n, columns);
  Eigen::VectorXd w(n), noise_var(n);
  for (int i = 0; i < n; ++i) {
    const gnss::SatelliteResult& r = *used[static_cast<std::size_t>(i)];
    const double ce = std::cos(r.azel.elevation_rad);
    h.row(i).head<3>() << -ce * std::sin(r.azel.azimuth_rad), -ce * std::cos(r.azel.azimuth_rad),
        -std::sin(r.azel.elevation_rad);
    h(i, clock_column[static_cast<std::size_t>(gnss::Index(r.sat.constellation))]) = 1.0;
    w(i) = r.sigma_m > 0 ? 1.0 / (r.sigma_m * r.sigma_m) : 1.0;
    const auto it = noise_sigma_m.find(r.sat);
    const double sigma = it == noise_sigma_m.end() ? 0.0 : it->second;
    noise_var(i) = sigma * sigma;
  }
  const Eigen::MatrixXd htw = h.transpose() * w.asDiagonal();
  const Eigen::LDLT<Eigen::MatrixXd> normal(htw * h);
  if (normal.info() != Eigen::Success) return 0.0;
  const Eigen::MatrixXd g = normal.solve(htw);  // columns x n
  const Eigen::MatrixXd cov = g * noise_var.asDiagonal() * g.transpose();
  return std::max(0.0, cov(0, 0) + cov(1, 1));
}

// HorizontalErrors and ExpectedHorizontalErrors: one SPP of the run, each fix's error against
// the truth, with or without the expected noise.
std::vector<double> FixErrors(const sim::ReceiverRun& run,
                              const gnss::NavData& nav,
                              const gnss::SppSolver& solver,
                              const Eigen::Vector3d& truth_ecef,
                              bool expected_noise) {
  const std::vector<gnss::SppSolution> solutions = gnss::SolveObservations(
      solver, run.obs, nav, gnss::SignalPreferences::SingleFrequencyDefaults());
  // The noise sigma of every tracked satellite, per epoch (labels are epoch by epoch).
  std::vector<std::map<gnss::SatId, double>> sigmas(expected_noise ? solutions.size() : 0);
  for (const sim::SatelliteLabel& l : run.labels) {
    if (l.tracked && l.epoch < sigmas.size()) sigmas[l.epoch][l.sat] = l.code_noise_sigma_m;
  }
  const gnss::LocalEnuFrame truth(gnss::GeodeticFromEcef(truth_ecef));
  std::vector<double> errors;
  errors.reserve(solutions.size());
  for (std::size_t i = 0; i < solutions.size(); ++i) {
    const gnss::SppSolution& s = solutions[i];
    if (!gnss::HasPosition(s.status)) {
      errors.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    const Eigen::Vector3d e = truth.EnuFromEcef(s.rx_pos_ecef);
    errors.push_back(expected_noise ? std::sqrt(e.x() * e.x() + e.y() * e.y() +
                                                NoiseHorizontalVariance_m2(s, sigmas[i]))
                                    : std::hypot(e.x(), e.y()));
  }
  return errors;
}

}  // namespace

std::vector<double> HorizontalErrors(const sim::ReceiverRun& run,
                                     const gnss::NavData& nav,
                                     const gnss::SppSolver& solver,
                                     const Eigen::Vector3d& truth_ecef) {
  return FixErrors(run, nav, solver, truth_ecef, /*expected_noise=*/false);
}

std::vector<double> ExpectedHorizontalErrors(const sim::ReceiverRun& run,
                                             const gnss::NavData& nav,
                                             const gnss::SppSolver& solver,
                                             const Eigen::Vector3d& truth_ecef) {
  return FixErrors(run, nav, solver, truth_ecef, /*expected_noise=*/true);
}

ErrorMapResult ComputeErrorMap(const ErrorMapOptions& options,
                               const gnss::NavData& nav,
                               const sim::CityPropagation& city,
                               const ErrorMapProgress& progress) {
  assert(options.Validate().empty());
  const auto t0 = std::chrono::steady_clock::now();
  ErrorMapResult result;
  ErrorMap& map = result.map;
  map.origin = options.origin;
  map.grid = options.grid;
  map.tile = options.tile;
  map.height_m = options.height_m;
  map.thresholds = options.thresholds;
  const int cols = options.grid.NumCols();
  std::tie(map.row_begin, map.row_end) = TileRows(options.grid.NumRows(), options.tile);
  const std::size_t num_points =
      static_cast<std::size_t>(map.row_end - map.row_begin) * static_cast<std::size_t>(cols);
  map.points.assign(num_points, ErrorMapPoint{});
  if (city.scene != nullptr) {
    [[maybe_unused]] const gnss::Geodetic& mesh_origin = city.scene->mesh().origin;
    assert(std::abs(mesh_origin.lat_rad - options.origin.lat_rad) < 1e-12 &&
           std::abs(mesh_origin.lon_rad - options.origin.lon_rad) < 1e-12 &&
           std::abs(mesh_origin.height_m - options.origin.height_m) < 1e-6);
  }

  // The simulation of every batch: the epochs of the window, the prediction's models, one
  // thread (the batches are the parallel work).
  sim::SimulationOptions sim_options;
  sim_options.start = options.start;
  sim_options.duration_s = options.window_s;
  sim_options.interval_s = options.step_s;
  sim_options.systems = options.systems;
  sim_options.models = options.models;
  sim_options.elevation_mask_rad = options.elevation_mask_rad;
  sim_options.seed = options.seed;
  sim_options.threads = 1;
  assert(sim_options.Validate().empty());
  // The map needs pseudoranges and C/N0 only: no carrier phase or Doppler columns (they do not
  // change the pseudoranges; the tracking state is the same).
  sim::ReceiverModel receiver = options.receiver;
  receiver.outputs_carrier_phase = false;
  receiver.outputs_doppler = false;
  gnss::SppOptions spp = options.spp;
  for (std::size_t c = 0; c < spp.systems.size(); ++c) {
    spp.systems[c] = spp.systems[c] && options.systems[c];
  }
  const gnss::SppSolver solver(spp);

  // Every point of the tile, row major.
  const gnss::LocalEnuFrame frame(options.origin);
  std::vector<GridPoint> all;
  all.reserve(num_points);
  for (int row = map.row_begin; row < map.row_end; ++row) {
    for (int col = 0; col < cols; ++col) {
      GridPoint p;
      p.row = row;
      p.col = col;
      p.slot = all.size();
      all.push_back(p);
    }
  }

  // Batches of points_per_batch consecutive points: geodetic position, the building test, the
  // simulation of the outdoor ones and their SPP.
  const std::size_t batch = static_cast<std::size_t>(options.points_per_batch);
  const std::size_t num_batches = (all.size() + batch - 1) / batch;
  std::atomic<std::size_t> done{0};
  std::atomic<std::uint64_t> rays{0};
  std::atomic<std::size_t> receiver_epochs{0};
  // Progress from the calling thread only (ErrorMapProgress); it runs batches too.
  const std::thread::id caller = std::this_thread::get_id();
  parallel::ParallelFor(num_batches, options.threads, [&](std::size_t b) {
    const std::uint64_t rays_before = raytrace::RaysTracedOnThisThread();
    const std::size_t first = b * batch, last = std::min(all.size(), first + batch);
    std::vector<sim::ReceiverSetup> setups;
    std::vector<const GridPoint*> simulated;
    std::vector<Eigen::Vector3d> truth_ecef;
    for (std::size_t i = first; i < last; ++i) {
      GridPoint& p = all[i];
      p.geodetic = gnss::GeodeticFromEcef(frame.EcefFromEnu(
          Eigen::Vector3d(options.grid.EastOf(p.col), options.grid.NorthOf(p.row), 0.0)));
      p.geodetic.height_m = options.height_m;
      const Eigen::Vector3d ecef = gnss::EcefFromGeodetic(p.geodetic);
      if (city.scene != nullptr && raytrace::InsideBuilding(*city.scene, frame.EnuFromEcef(ecef))) {
        continue;  // stays kInsideBuilding
      }
      sim::ReceiverSetup rx;
      rx.id = ReceiverId(p.row, p.col);
      rx.model = receiver;
      rx.motion = sim::ReceiverMotion::Static(p.geodetic);
      setups.push_back(std::move(rx));
      simulated.push_back(&p);
      truth_ecef.push_back(ecef);
    }
    if (!setups.empty()) {
      const sim::SimulationResult sim = sim::Simulate(setups, nav, city, sim_options);
      receiver_epochs += sim.receiver_epochs;
      for (std::size_t k = 0; k < setups.size(); ++k) {
        const sim::ReceiverRun& run = sim.receivers[k];
        ErrorMapPoint& out = map.points[simulated[k]->slot];
        const std::vector<double> errors =
            FixErrors(run, nav, solver, truth_ecef[k], options.expected_noise);
        double sum_m = 0.0;
        for (const double e : errors) {
          if (std::isnan(e)) continue;
          sum_m += e;
          ++out.fixes;
        }
        out.epochs = static_cast<int>(run.truth.size());
        double tracked = 0.0, nlos = 0.0;
        for (const sim::ReceiverTruth& t : run.truth) tracked += t.num_tracked;
        for (const sim::SatelliteLabel& l : run.labels) {
          if (l.tracked && (l.signal_class == sim::SignalClass::kNlos ||
                            l.signal_class == sim::SignalClass::kDiffracted)) {
            nlos += 1.0;
          }
        }
        const double n = std::max(1, out.epochs);
        out.satellites = tracked / n;
        out.nlos = nlos / n;
        if (out.fixes > 0) {
          out.state = PointState::kFix;
          out.error_m = sum_m / out.fixes;
          out.error_class = options.thresholds.Classify(out.error_m);
        } else {
          out.state = PointState::kNoFix;
          out.error_class = ErrorClass::kBad;
        }
      }
    }
    rays += raytrace::RaysTracedOnThisThread() - rays_before;
    const std::size_t now = done += last - first;
    if (progress && std::this_thread::get_id() == caller) progress(now, all.size());
  });
  if (progress) progress(all.size(), all.size());

  ErrorMapStats& stats = result.stats;
  stats.points = map.points.size();
  for (const ErrorMapPoint& p : map.points) {
    switch (p.state) {
      case PointState::kInsideBuilding:
        ++stats.inside_building;
        break;
      case PointState::kNoFix:
        ++stats.no_fix;
        break;
      case PointState::kFix:
        ++stats.fixed;
        ++stats.by_class[static_cast<std::size_t>(p.error_class)];
        break;
    }
  }
  stats.receiver_epochs = receiver_epochs;
  stats.rays = rays;
  stats.threads = parallel::ThreadCount(options.threads);
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace canyon::aiding
