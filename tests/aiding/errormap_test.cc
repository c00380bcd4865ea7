// The predicted positioning-error map (aiding/errormap.h, errormap_io.h): tiles merged equal the
// map computed at once, byte for byte and on any thread count; the map predicts the error of
// noisy simulated receivers (the five receivers of scenarios/files/five-receivers.yaml, and a
// 20 x 20 grid by rank correlation); closed forms under an open sky and inside a building; the
// look-up; the CSV read back; located errors.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/aiding/errormap.h"
#include "canyon/aiding/errormap_io.h"
#include "canyon/citymodels/city_mesh.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "canyon/raytrace/facets.h"
#include "canyon/raytrace/scene.h"
#include "canyon/scenarios/runner.h"
#include "canyon/scenarios/scenario.h"
#include "canyon/sim/constellation.h"
#include "test_paths.h"

namespace canyon::aiding {
namespace {

using gnss::kDegToRad;
namespace fs = std::filesystem;

std::string FiveReceiversPath() { return canyon::testing::ScenarioFile("five-receivers.yaml"); }

// five-receivers.yaml prepared once (city, scene, facets, edges, ephemerides), shortened to
// `duration_s`.
scenarios::PreparedScenario PrepareFiveReceivers(double duration_s) {
  const auto scenario = scenarios::LoadScenarioFile(FiveReceiversPath());
  EXPECT_TRUE(scenario.ok()) << (scenario.errors.empty() ? "" : scenario.errors[0].ToString());
  scenarios::RunOptions run;
  run.duration_s = duration_s;
  run.threads = 2;
  auto prepared = scenarios::PrepareScenario(scenario.value, run);
  EXPECT_TRUE(prepared.ok()) << (prepared.errors.empty() ? "" : prepared.errors[0].ToString());
  return std::move(prepared.value);
}

// The map options of the five-receivers scenario: its origin, start, systems, receiver model,
// elevation mask; the prediction's models (diffraction as asked).
ErrorMapOptions FiveReceiversMapOptions(const scenarios::PreparedScenario& p, bool diffraction) {
  ErrorMapOptions o;
  o.origin = p.mesh->origin;
  o.start = p.options.start;
  o.systems = p.options.systems;
  o.receiver = p.receivers.front().model;
  o.elevation_mask_rad = p.options.elevation_mask_rad;
  o.models.diffraction = diffraction;
  o.height_m = 1.5;
  o.threads = 2;
  return o;
}

std::string CsvOf(const ErrorMap& map) {
  std::ostringstream out;
  WriteErrorMapCsv(out, map);
  return out.str();
}

// Spearman's rank correlation, ties given their mean rank.
std::vector<double> Ranks(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> rank(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    for (std::size_t k = i; k <= j; ++k) rank[order[k]] = 0.5 * static_cast<double>(i + j);
    i = j + 1;
  }
  return rank;
}
double Spearman(const std::vector<double>& a, const std::vector<double>& b) {
  const std::vector<double> ra = Ranks(a), rb = Ranks(b);
  const double n = static_cast<double>(a.size());
  const double ma = std::accumulate(ra.begin(), ra.end(), 0.0) / n;
  const double mb = std::accumulate(rb.begin(), rb.end(), 0.0) / n;
  double sab = 0.0, saa = 0.0, sbb = 0.0;
  for (std::size_t i = 0; i < ra.size(); ++i) {
    sab += (ra[i] - ma) * (rb[i] - mb);
    saa += (ra[i] - ma) * (ra[i] - ma);
    sbb += (rb[i] - mb) * (rb[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

struct Actual {
  double mean_m = std::numeric_limits<double>::quiet_NaN();  // over the epochs with a fix
  int fixes = 0, epochs = 0;
};
Actual MeanOf(const std::vector<double>& errors) {
  Actual a;
  a.epochs = static_cast<int>(errors.size());
  double sum = 0.0;
  for (const double e : errors) {
    if (std::isnan(e)) continue;
    sum += e;
    ++a.fixes;
  }
  if (a.fixes > 0) a.mean_m = sum / a.fixes;
  return a;
}

// "good" / "medium" / "bad" of an error, or "no-fix".
std::string ClassName(const ErrorClassThresholds& t, const Actual& a) {
  return a.fixes > 0 ? std::string(ToString(t.Classify(a.mean_m))) : "no-fix";
}

// ---------------------------------------------------------------------------------------------
// Sharding and threads.

TEST(ErrorMap, FourTilesMergedEqualTheMapAtOnceByteForByte) {
  const scenarios::PreparedScenario p = PrepareFiveReceivers(60.0);
  ErrorMapOptions o = FiveReceiversMapOptions(p, /*diffraction=*/false);
  o.grid = ErrorMapGrid{-60.0, -50.0, 60.0, 50.0, 4.0};  // 30 x 25: rows do not split evenly
  o.window_s = 20.0;
  o.step_s = 10.0;
  const ErrorMapResult whole = ComputeErrorMap(o, p.nav, p.city());
  ASSERT_EQ(whole.map.points.size(), 30u * 25u);
  EXPECT_GT(whole.stats.fixed, 10u);
  EXPECT_GT(whole.stats.inside_building, 10u);

  std::vector<ErrorMap> tiles;
  std::vector<std::string> names;
  for (int i = 4; i >= 1; --i) {  // in any order
    ErrorMapOptions t = o;
    t.tile = ErrorMapTile{i, 4};
    t.threads = i % 2 + 1;  // 1 or 2 threads
    t.points_per_batch = 5 + i;
    ErrorMapResult r = ComputeErrorMap(t, p.nav, p.city());
    const auto [begin, end] = TileRows(25, t.tile);
    EXPECT_EQ(r.map.row_begin, begin);
    EXPECT_EQ(r.map.row_end, end);
    // Each tile through its CSV, as `canyon errormap merge` reads it.
    ErrorMap shape = r.map;
    shape.points.clear();
    auto read = ReadErrorMapCsv(CsvOf(r.map), "tile" + std::to_string(i), shape);
    ASSERT_TRUE(read.ok()) << read.errors[0].ToString();
    tiles.push_back(std::move(read.value));
    names.push_back("tile" + std::to_string(i));
  }
  const auto merged = MergeErrorMapTiles(tiles, names);
  ASSERT_TRUE(merged.ok()) << merged.errors[0].ToString();
  const std::string at_once = CsvOf(whole.map), joined = CsvOf(merged.value);
  EXPECT_EQ(joined.size(), at_once.size());
  EXPECT_TRUE(joined == at_once) << "the merged CSV differs from the map computed at once";
  std::printf("map of %zu points: %zu inside, %zu fix, %zu no fix; CSV %zu bytes, identical\n",
              whole.stats.points,
              whole.stats.inside_building,
              whole.stats.fixed,
              whole.stats.no_fix,
              at_once.size());
}

TEST(ErrorMap, SameBytesOnOneTwoAndFourThreadsAndAnyBatch) {
  const scenarios::PreparedScenario p = PrepareFiveReceivers(10.0);
  ErrorMapOptions o = FiveReceiversMapOptions(p, /*diffraction=*/false);
  o.grid = ErrorMapGrid{-40.0, -40.0, 40.0, 40.0, 5.0};
  o.threads = 1;
  o.points_per_batch = 1;
  const ErrorMapResult first = ComputeErrorMap(o, p.nav, p.city());
  const std::string one = CsvOf(first.map);
  EXPECT_EQ(first.stats.threads, 1);
  for (const auto& [threads, batch] : {std::pair{2, 64}, {4, 3}, {4, 1}, {2, 7}}) {
    o.threads = threads;
    o.points_per_batch = batch;
    const ErrorMapResult r = ComputeErrorMap(o, p.nav, p.city());
    EXPECT_TRUE(CsvOf(r.map) == one) << threads << " threads, batches of " << batch;
    EXPECT_EQ(r.stats.rays, first.stats.rays) << threads << " threads, batches of " << batch;
    EXPECT_EQ(r.stats.receiver_epochs, first.stats.receiver_epochs);
  }
}

// An exception in the work (here the progress callback, on the calling thread, in the middle
// of the batches) reaches the caller on any thread count; before the one parallel loop it
// terminated the process.
TEST(ErrorMap, AnExceptionInTheWorkReachesTheCaller) {
  const scenarios::PreparedScenario p = PrepareFiveReceivers(10.0);
  ErrorMapOptions o = FiveReceiversMapOptions(p, /*diffraction=*/false);
  o.grid = ErrorMapGrid{-40.0, -40.0, 40.0, 40.0, 5.0};
  o.points_per_batch = 2;
  for (const int threads : {1, 2, 4}) {
    o.threads = threads;
    std::size_t calls = 0;
    const auto progress = [&](std::size_t done, std::size_t total) {
      if (++calls == 3 && done < total) throw std::runtime_error("stopped by the progress");
    };
    try {
      ComputeErrorMap(o, p.nav, p.city(), progress);
      ADD_FAILURE() << threads << " threads: no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "stopped by the progress") << threads << " threads";
    }
  }
}

TEST(ErrorMapTile, RowsPartitionTheGridInOrder) {
  for (const int rows : {1, 7, 25, 250}) {
    for (const int count : {1, 2, 3, 4, 9}) {
      int next = 0;
      for (int i = 1; i <= count; ++i) {
        const auto [begin, end] = TileRows(rows, ErrorMapTile{i, count});
        EXPECT_EQ(begin, next);
        EXPECT_LE(begin, end);
        next = end;
      }
      EXPECT_EQ(next, rows);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The map predicts reality.

// At each receiver of five-receivers.yaml: the map's class against the class of that receiver's
// actual LS error, the mean over 120 s of the scenario as written (noise, atmosphere residuals,
// diffraction). The map is computed around each receiver (5 x 5 points, 2 m) over the same
// 120 s every 10 s, and read at the receiver.
TEST(ErrorMap, FiveReceiversClassEqualsTheirActualLsClass) {
  constexpr double kSpan_s = 120.0;
  const scenarios::PreparedScenario p = PrepareFiveReceivers(kSpan_s);
  const sim::SimulationResult actual_run = sim::Simulate(p.receivers, p.nav, p.city(), p.options);
  const ErrorMapOptions base = FiveReceiversMapOptions(p, /*diffraction=*/true);
  const gnss::SppSolver solver([&] {
    gnss::SppOptions s = base.spp;
    s.systems = p.options.systems;
    return s;
  }());
  const gnss::LocalEnuFrame frame(p.mesh->origin);
  std::printf("%-4s %-32s %-32s %-28s\n",
              "rx",
              "predicted, diffraction on",
              "predicted, diffraction off",
              "actual LS, 120 s, noisy");
  int agree = 0, agree_off = 0;
  for (std::size_t i = 0; i < p.receivers.size(); ++i) {
    const Eigen::Vector3d truth_ecef = p.receivers[i].motion.StateAt(0.0).pos_ecef;
    const Eigen::Vector3d enu = frame.EnuFromEcef(truth_ecef);
    const Actual actual =
        MeanOf(HorizontalErrors(actual_run.receivers[i], p.nav, solver, truth_ecef));
    std::string predicted[2];
    char text[2][64];
    for (const bool diffraction : {true, false}) {
      ErrorMapOptions o = base;
      o.models.diffraction = diffraction;
      o.window_s = kSpan_s;
      o.step_s = 10.0;
      o.grid = ErrorMapGrid{enu.x() - 5.0, enu.y() - 5.0, enu.x() + 5.0, enu.y() + 5.0, 2.0};
      const ErrorMapResult r = ComputeErrorMap(o, p.nav, p.city());
      const std::optional<ErrorLookup> at =
          r.map.Lookup(gnss::GeodeticFromEcef(truth_ecef), LookupMethod::kBilinear);
      ASSERT_TRUE(at.has_value());
      ASSERT_NE(at->state, PointState::kInsideBuilding);
      const int k = diffraction ? 0 : 1;
      predicted[k] = at->state == PointState::kFix ? std::string(ToString(at->error_class))
                                                   : std::string("no-fix");
      const ErrorMapPoint& centre = *r.map.At(at->row, at->col);
      // How many of the 25 points within +-4 m share the receiver's class (the map's spatial
      // sensitivity there).
      int same = 0;
      for (const ErrorMapPoint& q : r.map.points) same += CsvClassOf(q) == CsvClassOf(centre);
      std::snprintf(text[k],
                    sizeof text[k],
                    "%6.1f m %-6s %2d/%d fix, %2d/25",
                    at->error_m,
                    predicted[k].c_str(),
                    centre.fixes,
                    centre.epochs,
                    same);
    }
    const std::string actual_class = ClassName(base.thresholds, actual);
    char actual_text[64];
    std::snprintf(actual_text,
                  sizeof actual_text,
                  "%6.1f m %-6s (%d/%d fix)",
                  actual.mean_m,
                  actual_class.c_str(),
                  actual.fixes,
                  actual.epochs);
    std::printf(
        "%-4s %-32s %-32s %-28s\n", p.receivers[i].id.c_str(), text[0], text[1], actual_text);
    agree += predicted[0] == actual_class;
    agree_off += predicted[1] == actual_class;
    EXPECT_EQ(predicted[0], actual_class) << p.receivers[i].id;
  }
  std::printf(
      "class agreement: %d/5 with diffraction, %d/5 without (no-fix is its own class); "
      "k/25: points of the 5 x 5 map around the receiver (2 m) of its class\n",
      agree,
      agree_off);
}

// The predicted map against independent noisy simulations at its outdoor points: static
// receivers of the map's model (1 Hz over the map's window, noise and atmosphere residuals on,
// another seed and other receiver ids), each one's mean LS error beside the predicted one. No
// fix ranks as the largest error (ties at the mean rank).
struct RankAgreement {
  std::size_t points = 0;  // outdoor points simulated
  int both_no_fix = 0, only_predicted_no_fix = 0, only_actual_no_fix = 0, same_class = 0;
  double rho = 0.0;                // Spearman, no fix = largest
  std::size_t fixed_in_both = 0;   // points with a fix in both
  double rho_fixed = 0.0;          // Spearman over those
};

RankAgreement AgainstNoisySimulations(const scenarios::PreparedScenario& p,
                                      const ErrorMapOptions& o,
                                      const ErrorMapResult& predicted,
                                      int rows,
                                      int cols,
                                      std::uint64_t seed,
                                      const std::string& id_prefix) {
  sim::SimulationOptions noisy = p.options;
  noisy.seed = seed;
  noisy.threads = 2;
  noisy.models.diffraction = true;
  noisy.models.noise = true;
  noisy.models.atmosphere_residuals = true;
  std::vector<sim::ReceiverSetup> setups;
  std::vector<std::size_t> slots;
  std::vector<Eigen::Vector3d> truth;
  for (int row = 0; row < rows; ++row) {
    for (int col = 0; col < cols; ++col) {
      const std::size_t slot = static_cast<std::size_t>(row) * static_cast<std::size_t>(cols) +
                               static_cast<std::size_t>(col);
      if (predicted.map.points[slot].state == PointState::kInsideBuilding) continue;
      sim::ReceiverSetup rx;
      rx.id = id_prefix + std::to_string(slot);
      rx.model = p.receivers.front().model;
      const gnss::Geodetic g = predicted.map.PointGeodetic(row, col);
      rx.motion = sim::ReceiverMotion::Static(g);
      setups.push_back(rx);
      slots.push_back(slot);
      truth.push_back(gnss::EcefFromGeodetic(g));
    }
  }
  RankAgreement r;
  r.points = setups.size();
  if (setups.empty()) return r;
  const sim::SimulationResult runs = sim::Simulate(setups, p.nav, p.city(), noisy);
  gnss::SppOptions spp = o.spp;
  spp.systems = o.systems;
  const gnss::SppSolver solver(spp);
  const double kNoFix = 1e9;  // ranks above every error
  std::vector<double> pred, act, pred_fixed, act_fixed;
  for (std::size_t k = 0; k < setups.size(); ++k) {
    const ErrorMapPoint& m = predicted.map.points[slots[k]];
    const Actual a = MeanOf(HorizontalErrors(runs.receivers[k], p.nav, solver, truth[k]));
    const double pe = m.state == PointState::kFix ? m.error_m : kNoFix;
    const double ae = a.fixes > 0 ? a.mean_m : kNoFix;
    pred.push_back(pe);
    act.push_back(ae);
    if (pe < kNoFix && ae < kNoFix) {
      pred_fixed.push_back(pe);
      act_fixed.push_back(ae);
    }
    r.both_no_fix += pe == kNoFix && ae == kNoFix;
    r.only_predicted_no_fix += pe == kNoFix && ae < kNoFix;
    r.only_actual_no_fix += pe < kNoFix && ae == kNoFix;
    const std::string pc =
        m.state == PointState::kFix ? std::string(ToString(m.error_class)) : std::string("no-fix");
    r.same_class += pc == ClassName(o.thresholds, a);
  }
  r.rho = Spearman(pred, act);
  r.fixed_in_both = pred_fixed.size();
  r.rho_fixed = pred_fixed.size() > 2 ? Spearman(pred_fixed, act_fixed) : 0.0;
  return r;
}

// Over a 20 x 20 grid of the five-receivers city (10 m spacing, diffraction on, 30 s): Spearman's
// rank correlation between the predicted error (every 10 s) and the mean LS error of independent
// noisy simulations at the same points, >= 0.7; the correlation over the points with a fix in
// both is printed too.
TEST(ErrorMap, RankCorrelationWithNoisySimulationsOverAGrid) {
  constexpr double kSpan_s = 30.0;
  const scenarios::PreparedScenario p = PrepareFiveReceivers(kSpan_s);
  ErrorMapOptions o = FiveReceiversMapOptions(p, /*diffraction=*/true);
  o.grid = ErrorMapGrid{-100.0, -100.0, 100.0, 100.0, 10.0};
  o.window_s = kSpan_s;
  o.step_s = 10.0;
  const ErrorMapResult predicted = ComputeErrorMap(o, p.nav, p.city());
  ASSERT_EQ(predicted.map.points.size(), 400u);
  const RankAgreement r = AgainstNoisySimulations(p, o, predicted, 20, 20, 20240917, "noisy-");
  std::printf(
      "grid 20 x 20 at 10 m: %zu outdoor points; no fix in both %d, only predicted %d, only "
      "actual %d\nSpearman (no fix = largest) %.3f over %zu points; over the %zu points with a "
      "fix in both %.3f; same class (no-fix its own) %d/%zu\n",
      r.points, r.both_no_fix, r.only_predicted_no_fix, r.only_actual_no_fix, r.rho, r.points,
      r.fixed_in_both, r.rho_fixed, r.same_class, r.points);
  EXPECT_GE(r.rho, 0.7);
}

// Issue 16: the same on a dense city of LoD1 structures (the lod1-stress preset: tiered
// 200-260 m towers as overlapping prisms on 5-10 m podiums, touching and overlapping blocks,
// courtyards), a 15 x 15 grid at 12 m over its 200 m, GPS + GLONASS, 30 s: Spearman >= 0.7 as
// on the generated city above, also over the points with a fix in both. The time of the map is
// printed (the closing note's figure).
TEST(ErrorMap, RankCorrelationOnADenseLod1City) {
  constexpr double kSpan_s = 30.0;
  constexpr char kScenario[] = R"(name: lod1-stress
city:
  generate: {preset: lod1-stress, seed: 1, size_m: 200}
  origin: {lat_deg: 22.2984, lon_deg: 114.1792, height_m: 0}
time:
  start: "2020-06-03 03:00:00"
  duration_s: 30
  interval_s: 1
constellations: [G, R]
receivers:
  - {id: RX1, model: ublox-m8t, lat_deg: 22.2984, lon_deg: 114.1792, height_m: 1.5}
models: {diffraction: true, noise: true, atmosphere_residuals: true}
seed: 5
)";
  const auto scenario = scenarios::ParseScenario(kScenario, "lod1-stress.yaml", "");
  ASSERT_TRUE(scenario.ok()) << scenario.errors.front().ToString();
  scenarios::RunOptions run;
  run.threads = 2;
  const auto prepared = scenarios::PrepareScenario(scenario.value, run);
  ASSERT_TRUE(prepared.ok()) << prepared.errors.front().ToString();
  const scenarios::PreparedScenario& p = prepared.value;
  ErrorMapOptions o = FiveReceiversMapOptions(p, /*diffraction=*/true);
  constexpr int kSide = 15;
  o.grid = ErrorMapGrid{-90.0, -90.0, 90.0, 90.0, 12.0};
  o.window_s = kSpan_s;
  o.step_s = 10.0;
  const auto t0 = std::chrono::steady_clock::now();
  const ErrorMapResult predicted = ComputeErrorMap(o, p.nav, p.city());
  const double map_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(predicted.map.points.size(), static_cast<std::size_t>(kSide * kSide));
  const RankAgreement r = AgainstNoisySimulations(p, o, predicted, kSide, kSide, 20261222, "dense-");
  ASSERT_GT(r.points, 50u);
  std::printf("lod1-stress grid %d x %d at 12 m: %zu outdoor points, the map in %.1f s on 2 "
              "threads; no fix in both %d; Spearman (no fix = largest) %.3f, over the %zu points "
              "with a fix in both %.3f; same class %d/%zu\n",
              kSide, kSide, r.points, map_s, r.both_no_fix, r.rho, r.fixed_in_both, r.rho_fixed,
              r.same_class, r.points);
  EXPECT_GE(r.rho, 0.7);
  // Not carried by the no-fix points alone: most points have a fix, and those rank alike too.
  EXPECT_GE(r.fixed_in_both, r.points / 2);
  EXPECT_GE(r.rho_fixed, 0.7);
}

// ---------------------------------------------------------------------------------------------
// Closed forms.

// Synthesized GPS + Galileo ephemerides around 2020-06-03 03:00 GPST.
gnss::NavData OpenSkyNav(const gnss::GpsTime& t0) {
  sim::SyntheticNavOptions nav;
  nav.toe = t0;
  nav.end = t0 + 3600.0;
  nav.seed = 3;
  return sim::SynthesizeNavData(*gnss::ParseConstellationSet("GE"), nav);
}

TEST(ErrorMap, OpenSkyEveryPointGoodAndEqualToAnIndependentSpp) {
  const gnss::GpsTime t0 = gnss::GpsTimeFromCivil(gnss::CivilTime{2020, 6, 3, 3, 0, 0});
  const gnss::NavData nav = OpenSkyNav(t0);
  ErrorMapOptions o;
  o.origin = gnss::Geodetic{22.3 * kDegToRad, 114.17 * kDegToRad, 10.0};
  o.grid = ErrorMapGrid{-50.0, -50.0, 50.0, 50.0, 20.0};
  o.height_m = 11.5;
  o.start = t0;
  o.window_s = 30.0;
  o.step_s = 15.0;
  o.systems = *gnss::ParseConstellationSet("GE");
  const ErrorMapResult r = ComputeErrorMap(o, nav, sim::CityPropagation{});
  ASSERT_EQ(r.map.points.size(), 25u);
  EXPECT_EQ(r.stats.fixed, 25u);
  EXPECT_EQ(r.stats.by_class[0], 25u);
  EXPECT_EQ(r.stats.rays, 0u);  // no city, no ray
  gnss::SppOptions spp = o.spp;
  spp.systems = o.systems;
  const gnss::SppSolver solver(spp);
  sim::SimulationOptions so;
  so.start = t0;
  so.duration_s = 30.0;
  so.interval_s = 15.0;
  so.systems = o.systems;
  so.models = PredictionModels();
  so.threads = 1;
  double worst_m = 0.0;
  for (int row = 0; row < 5; ++row) {
    for (int col = 0; col < 5; ++col) {
      const ErrorMapPoint& m = *r.map.At(row, col);
      ASSERT_EQ(m.state, PointState::kFix);
      EXPECT_EQ(m.epochs, 3);
      EXPECT_EQ(m.fixes, 3);
      EXPECT_EQ(m.nlos, 0.0);
      EXPECT_GE(m.satellites, 8.0);
      // The same point simulated alone under another id (another receiver clock), positioned
      // with the same SPP: the same error to the pseudoranges' 1 mm rounding.
      sim::ReceiverSetup rx;
      rx.id = "independent";
      rx.model = o.receiver;
      const gnss::Geodetic g = r.map.PointGeodetic(row, col);
      rx.motion = sim::ReceiverMotion::Static(g);
      const sim::SimulationResult alone = sim::Simulate({rx}, nav, sim::CityPropagation{}, so);
      const Eigen::Vector3d g_ecef = gnss::EcefFromGeodetic(g);
      const Actual a = MeanOf(ExpectedHorizontalErrors(alone.receivers[0], nav, solver, g_ecef));
      EXPECT_NEAR(m.error_m, a.mean_m, 2e-3) << row << "," << col;
      // No noise, no residual: the noise-free error is only the 1 mm rounding, and the map's
      // error is the expected thermal noise alone, sigma_h of open-sky C/N0 (> 40 dB-Hz: DLL
      // noise well under a metre) through an open-sky geometry.
      const Actual bias = MeanOf(HorizontalErrors(alone.receivers[0], nav, solver, g_ecef));
      EXPECT_LT(bias.mean_m, 0.01);
      EXPECT_GT(m.error_m, 0.05);
      EXPECT_LT(m.error_m, 1.5);
      worst_m = std::max(worst_m, m.error_m);
    }
  }
  std::printf("open sky: 25/25 good, largest predicted error (expected noise) %.4f m\n", worst_m);
}

// A 40 m box east of the origin: a point inside it is marked and skipped; the street beside it
// is simulated.
TEST(ErrorMap, PointInsideABuildingIsMarkedAndNotSimulated) {
  citymodels::CityMesh mesh;
  mesh.origin = gnss::Geodetic{22.3 * kDegToRad, 114.17 * kDegToRad, 0.0};
  const std::int32_t b = mesh.AddBuilding("box");
  const auto quad =
      [&](Eigen::Vector3d p0, Eigen::Vector3d p1, Eigen::Vector3d p2, Eigen::Vector3d p3) {
        mesh.AddTriangle(p0, p1, p2, b, citymodels::Material::kConcrete);
        mesh.AddTriangle(p0, p2, p3, b, citymodels::Material::kConcrete);
      };
  using V = Eigen::Vector3d;
  const double x0 = 10, x1 = 50, y0 = -20, y1 = 20, z1 = 40;  // counter-clockwise from outside
  quad(V(x0, y0, 0), V(x0, y0, z1), V(x0, y1, z1), V(x0, y1, 0));
  quad(V(x1, y0, 0), V(x1, y1, 0), V(x1, y1, z1), V(x1, y0, z1));
  quad(V(x0, y0, 0), V(x1, y0, 0), V(x1, y0, z1), V(x0, y0, z1));
  quad(V(x0, y1, 0), V(x0, y1, z1), V(x1, y1, z1), V(x1, y1, 0));
  quad(V(x0, y0, z1), V(x1, y0, z1), V(x1, y1, z1), V(x0, y1, z1));
  quad(V(x0, y0, 0), V(x0, y1, 0), V(x1, y1, 0), V(x1, y0, 0));
  std::string error;
  const auto scene = raytrace::Scene::Build(mesh, &error);
  ASSERT_TRUE(scene) << error;
  const raytrace::FacetSet facets = raytrace::FacetSet::Build(mesh);
  sim::CityPropagation city;
  city.scene = scene.get();
  city.facets = &facets;
  const gnss::GpsTime t0 = gnss::GpsTimeFromCivil(gnss::CivilTime{2020, 6, 3, 3, 0, 0});
  const gnss::NavData nav = OpenSkyNav(t0);
  ErrorMapOptions o;
  o.origin = mesh.origin;
  o.grid = ErrorMapGrid{-10.0, -10.0, 30.0, 10.0, 20.0};  // points (0, 0) and (20, 0)
  o.height_m = 1.5;
  o.start = t0;
  o.systems = *gnss::ParseConstellationSet("GE");
  const ErrorMapResult r = ComputeErrorMap(o, nav, city);
  ASSERT_EQ(r.map.points.size(), 2u);
  EXPECT_EQ(r.map.At(0, 1)->state, PointState::kInsideBuilding);
  EXPECT_EQ(r.map.At(0, 1)->epochs, 0);
  EXPECT_EQ(CsvClassOf(*r.map.At(0, 1)), "inside");
  EXPECT_NE(r.map.At(0, 0)->state, PointState::kInsideBuilding);
  EXPECT_EQ(r.map.At(0, 0)->epochs, 1);
  EXPECT_EQ(r.stats.inside_building, 1u);
  EXPECT_GT(r.stats.rays, 0u);
  const auto inside = r.map.Lookup(20.0, 0.0);
  ASSERT_TRUE(inside);
  EXPECT_EQ(inside->state, PointState::kInsideBuilding);
}

// ---------------------------------------------------------------------------------------------
// Look-up, classes, options.

// A map whose errors are a plane in (east, north): bilinear look-up is exact inside, nearest
// returns the cell's point, outside is nullopt, a no-fix corner falls back to the nearest.
TEST(ErrorMapLookup, BilinearIsExactOnAPlaneAndNearestIsTheCell) {
  ErrorMap map;
  map.grid = ErrorMapGrid{0.0, 0.0, 40.0, 30.0, 10.0};  // points at 5, 15, 25, 35 / 5, 15, 25
  map.row_begin = 0;
  map.row_end = 3;
  const auto plane = [](double e, double n) { return 1.0 + 0.2 * e + 0.5 * n; };
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 4; ++col) {
      ErrorMapPoint p;
      p.state = PointState::kFix;
      p.error_m = plane(map.grid.EastOf(col), map.grid.NorthOf(row));
      p.error_class = map.thresholds.Classify(p.error_m);
      map.points.push_back(p);
    }
  }
  const auto at = map.Lookup(12.0, 21.0);
  ASSERT_TRUE(at);
  EXPECT_TRUE(at->interpolated);
  EXPECT_NEAR(at->error_m, plane(12.0, 21.0), 1e-12);
  EXPECT_EQ(at->error_class, ErrorClass::kMedium);  // 1 + 2.4 + 10.5 = 13.9 m
  EXPECT_EQ(at->row, 2);
  EXPECT_EQ(at->col, 1);
  const auto nearest = map.Lookup(12.0, 21.0, LookupMethod::kNearest);
  ASSERT_TRUE(nearest);
  EXPECT_FALSE(nearest->interpolated);
  EXPECT_DOUBLE_EQ(nearest->error_m, plane(15.0, 25.0));
  // Between the outermost points and the area's edge: clamped to the edge points.
  EXPECT_NEAR(map.Lookup(1.0, 2.0)->error_m, plane(5.0, 5.0), 1e-12);
  EXPECT_NEAR(map.Lookup(39.0, 10.0)->error_m, plane(35.0, 10.0), 1e-12);
  // Beyond half a spacing outside the outermost points: outside the map.
  EXPECT_FALSE(map.Lookup(-0.1 - 5.0, 10.0));
  EXPECT_FALSE(map.Lookup(10.0, 35.1));
  // A corner without a fix: the nearest point's own values.
  map.points[1 * 4 + 1] = ErrorMapPoint{PointState::kNoFix};
  const auto fallback = map.Lookup(12.0, 21.0);
  ASSERT_TRUE(fallback);
  EXPECT_FALSE(fallback->interpolated);
  EXPECT_DOUBLE_EQ(fallback->error_m, plane(15.0, 25.0));
  const auto no_fix = map.Lookup(14.0, 16.0);
  ASSERT_TRUE(no_fix);
  EXPECT_EQ(no_fix->state, PointState::kNoFix);
  EXPECT_EQ(no_fix->error_class, ErrorClass::kBad);
  // By geodetic position: the same through the origin's frame.
  map.origin = gnss::Geodetic{22.3 * kDegToRad, 114.17 * kDegToRad, 0.0};
  const gnss::LocalEnuFrame frame(map.origin);
  const auto geo =
      map.Lookup(gnss::GeodeticFromEcef(frame.EcefFromEnu(Eigen::Vector3d(12, 21, 0))));
  ASSERT_TRUE(geo);
  EXPECT_NEAR(geo->error_m, fallback->error_m, 1e-9);
}

TEST(ErrorClassThresholds, ClassesOfThePaper) {
  const ErrorClassThresholds t;
  EXPECT_EQ(t.Classify(0.0), ErrorClass::kGood);
  EXPECT_EQ(t.Classify(4.999), ErrorClass::kGood);
  EXPECT_EQ(t.Classify(5.0), ErrorClass::kMedium);
  EXPECT_EQ(t.Classify(15.0), ErrorClass::kMedium);
  EXPECT_EQ(t.Classify(15.001), ErrorClass::kBad);
  EXPECT_EQ(t.Classify(std::numeric_limits<double>::quiet_NaN()), ErrorClass::kBad);
  EXPECT_EQ((ErrorClassThresholds{-1.0, 15.0}).Validate(),
            "ErrorClassThresholds::good_below_m = -1, must be > 0");
  EXPECT_EQ((ErrorClassThresholds{5.0, 4.0}).Validate(),
            "ErrorClassThresholds::bad_above_m = 4, must be >= good_below_m (5)");
}

TEST(ErrorMapGrid, CellCentresAndValidation) {
  const ErrorMapGrid g{-250.0, -250.0, 250.0, 250.0, 2.0};
  EXPECT_EQ(g.NumCols(), 250);
  EXPECT_EQ(g.NumRows(), 250);
  EXPECT_EQ(g.NumPoints(), 62500u);
  EXPECT_DOUBLE_EQ(g.EastOf(0), -249.0);
  EXPECT_DOUBLE_EQ(g.NorthOf(249), 249.0);
  EXPECT_EQ((ErrorMapGrid{0, 0, 10.5, 10, 2.0}).NumCols(), 5);  // the remainder is dropped
  EXPECT_EQ((ErrorMapGrid{0, 0, 10, 10, 0.0}).Validate(),
            "ErrorMapGrid::spacing_m = 0, must be > 0");
  EXPECT_EQ((ErrorMapGrid{0, 0, 1, 10, 2.0}).Validate(),
            "ErrorMapGrid: the area (1 x 10 m) holds no cell of spacing_m = 2");
  EXPECT_NE((ErrorMapGrid{10, 0, 0, 10, 2.0}).Validate(), "");
  EXPECT_EQ((ErrorMapTile{5, 4}).Validate(),
            "ErrorMapTile = 5/4, must be i/N with 1 <= i <= N <= 100000");
  ErrorMapOptions o;
  o.grid = ErrorMapGrid{0, 0, 10, 10, 2.0};
  EXPECT_EQ(o.Validate(), "");
  o.step_s = 0.0;
  EXPECT_EQ(o.Validate(), "ErrorMapOptions::step_s = 0, must be in (0, 3600]");
}

// ---------------------------------------------------------------------------------------------
// The CSV read back: located errors; merging checks.

ErrorMap SmallMap() {
  ErrorMap m;
  m.origin = gnss::Geodetic{22.3 * kDegToRad, 114.17 * kDegToRad, 0.0};
  m.grid = ErrorMapGrid{0.0, 0.0, 20.0, 20.0, 10.0};
  m.row_begin = 0;
  m.row_end = 2;
  m.points = {ErrorMapPoint{PointState::kFix, 3.25, ErrorClass::kGood, 7.0, 1.5, 2, 2},
              ErrorMapPoint{PointState::kNoFix,
                            std::numeric_limits<double>::quiet_NaN(),
                            ErrorClass::kBad,
                            3.0,
                            2.0,
                            0,
                            2},
              ErrorMapPoint{},
              ErrorMapPoint{PointState::kFix, 40.5, ErrorClass::kBad, 5.0, 4.0, 1, 2}};
  return m;
}

// The PNG's options: each invalid member named with its value, returned by WriteErrorMapPng
// before it writes anything; valid options give the file.
TEST(ErrorMapPng, OptionsNameTheInvalidMemberAndNothingIsWritten) {
  EXPECT_EQ(ErrorMapPngOptions{}.Validate(), "");
  ErrorMapPngOptions o;
  o.cell_px = -1;
  EXPECT_EQ(o.Validate(), "ErrorMapPngOptions::cell_px = -1, must be in [0, 1000]");
  o = ErrorMapPngOptions();
  o.max_map_px = 8;
  EXPECT_EQ(o.Validate(), "ErrorMapPngOptions::max_map_px = 8, must be in [16, 20000]");
  o = ErrorMapPngOptions();
  o.max_error_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(o.Validate(),
            "ErrorMapPngOptions::max_error_m = nan, must be >= 0 (0: twice the bad threshold)");
  const fs::path dir =
      fs::temp_directory_path() / ("canyon-test-errormap-png-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "map.png").string();
  EXPECT_EQ(WriteErrorMapPng(SmallMap(), nullptr, path, o), o.Validate());
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(WriteErrorMapPng(SmallMap(), nullptr, path, ErrorMapPngOptions{}), "");
  EXPECT_TRUE(fs::exists(path));
  fs::remove_all(dir);
}

TEST(ErrorMapCsv, RoundTripsAndReportsEveryBadLine) {
  const ErrorMap m = SmallMap();
  const std::string csv = CsvOf(m);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), ErrorMapCsvHeader());
  EXPECT_NE(csv.find("\n0,0,5.000,5.000,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",3.250,good,7.00,1.50,2,2\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",,no-fix,3.00,2.00,0,2\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",,inside,,,0,0\n"), std::string::npos) << csv;
  ErrorMap shape = m;
  shape.points.clear();
  const auto back = ReadErrorMapCsv(csv, "m.csv", shape);
  ASSERT_TRUE(back.ok()) << back.errors[0].ToString();
  EXPECT_EQ(CsvOf(back.value), csv);

  std::string bad = csv;
  bad.replace(bad.find("good"), 4, "fine");
  bad.replace(bad.find("40.500"), 6, "4x.5");
  const auto errors = ReadErrorMapCsv(bad, "m.csv", shape);
  ASSERT_EQ(errors.errors.size(), 2u);
  EXPECT_EQ(errors.errors[0].ToString(),
            "m.csv:2: class: expected good, medium, bad, no-fix or inside, got 'fine'");
  EXPECT_EQ(errors.errors[1].ToString(),
            "m.csv:5: error_m: expected a number >= 0 for class bad, got '4x.5'");
  const auto truncated = ReadErrorMapCsv(csv.substr(0, csv.rfind("1,1,")), "m.csv", shape);
  ASSERT_EQ(truncated.errors.size(), 1u);
  EXPECT_EQ(truncated.errors[0].ToString(), "m.csv:4: line: the tile has 4 points, the file 3");
}

TEST(MergeErrorMapTiles, MissingDuplicateAndForeignTilesAreErrors) {
  ErrorMap whole = SmallMap();
  ErrorMap t1 = whole, t2 = whole;
  t1.tile = ErrorMapTile{1, 2};
  t1.row_end = 1;
  t1.points.resize(2);
  t2.tile = ErrorMapTile{2, 2};
  t2.row_begin = 1;
  t2.points.erase(t2.points.begin(), t2.points.begin() + 2);
  const auto ok = MergeErrorMapTiles({t2, t1}, {"b", "a"});
  ASSERT_TRUE(ok.ok()) << ok.errors[0].ToString();
  EXPECT_EQ(CsvOf(ok.value), CsvOf(whole));

  const auto missing = MergeErrorMapTiles({t1}, {"a"});
  ASSERT_EQ(missing.errors.size(), 1u);
  EXPECT_EQ(missing.errors[0].ToString(), "a: tiles: missing tile(s) 2/2");
  const auto twice = MergeErrorMapTiles({t1, t1, t2}, {"a", "a2", "b"});
  ASSERT_EQ(twice.errors.size(), 1u);
  EXPECT_EQ(twice.errors[0].ToString(), "a2: tile: tile 1/2 is also in a");
  ErrorMap other = t2;
  other.grid.spacing_m = 5.0;
  const auto foreign = MergeErrorMapTiles({t1, other}, {"a", "c"});
  ASSERT_EQ(foreign.errors.size(), 1u);
  EXPECT_EQ(foreign.errors[0].ToString(),
            "c: grid: not the map of a (area, spacing, origin, height or thresholds differ)");
}

}  // namespace
}  // namespace canyon::aiding
