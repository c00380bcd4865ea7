// The simulator against a real receiver: scenarios/files/hk-f9p-static.yaml (the static u-blox
// F9P of ../shared/data/hk-tst-f9p-static-2020 at its surveyed point, PolyU's TST model, that
// day's HKSC ephemerides, the file's own time span) simulated, then both files measured the
// same way:
//  - every measurement (GPS, GLONASS, Galileo, BeiDou, first single-frequency code with a
//    C/N0) classified LOS / NLOS by canyon's line of sight through the TST model from the
//    surveyed point (as tests/raytrace/hk_tst_validation_realdata_test.cc does), mean C/N0
//    of each class;
//  - measurements per epoch;
//  - SPP (wls-fde, defaults) horizontal median error against the surveyed point.
// The table printed is the one in docs/validation.md, "Simulator against the real F9P".
#include <algorithm>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/measurement.h"
#include "canyon/gnss/orbit.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/rinex_obs.h"
#include "canyon/gnss/spp.h"
#include "canyon/gnss/statistics.h"
#include "canyon/plot/plot.h"
#include "canyon/raytrace/los.h"
#include "canyon/scenarios/runner.h"
#include "canyon/scenarios/scenario.h"
#include "rtklib_peer.h"
#include "scenario_files.h"
#include "los_classification.h"
#include "shared_datasets.h"
#include "test_paths.h"

namespace canyon::scenarios {
namespace {

using canyon::testing::SharedDataPath;
using gnss::kDegToRad;

constexpr char kKml[] = "hk-tst-model/demo_HK_TST_fix.kml";

using Mean = canyon::testing::RunningMean;

struct FileStats {
  std::map<gnss::Constellation, std::pair<Mean, Mean>> cn0_by_system;  // LOS, NLOS
  Mean los_all, nlos_all;
  std::map<int, int> nlos_histogram;  // C/N0 of predicted-NLOS measurements, 4 dB-Hz bins
  Mean per_epoch;
  double spp_h_median_m = NAN;
  double spp_solved_fraction = 0.0;
};

// The statistics of one observation file at the surveyed point.
FileStats Measure(const gnss::ObsData& obs,
                  const gnss::NavData& nav,
                  const raytrace::Scene& scene,
                  const gnss::Geodetic& rx_geo) {
  FileStats stats;
  gnss::EphemerisSelectionOptions selection;
  selection.require_healthy = false;  // the receivers track unhealthy satellites too
  std::vector<int> per_epoch(obs.epochs.size(), 0);
  for (const auto& m : canyon::testing::ClassifyByLineOfSight(obs, nav, scene, rx_geo, selection)) {
    const gnss::Constellation c = m.sat.constellation;
    if (!(c == gnss::Constellation::kGps || c == gnss::Constellation::kGlonass ||
          c == gnss::Constellation::kGalileo || c == gnss::Constellation::kBeidou)) {
      continue;
    }
    ++per_epoch[m.epoch];
    auto& pair = stats.cn0_by_system[c];
    (m.los ? pair.first : pair.second).Add(m.cn0_dbhz);
    (m.los ? stats.los_all : stats.nlos_all).Add(m.cn0_dbhz);
    if (!m.los) ++stats.nlos_histogram[4 * static_cast<int>(std::floor(m.cn0_dbhz / 4.0))];
  }
  for (std::size_t k = 0; k < obs.epochs.size(); ++k) {
    if (obs.epochs[k].IsObservation()) stats.per_epoch.Add(per_epoch[k]);
  }
  const auto preferences = gnss::SignalPreferences::SingleFrequencyDefaults();
  const gnss::SppSolver solver(gnss::SppOptions{});
  const auto solutions = gnss::SolveObservations(solver, obs, nav, preferences);
  const gnss::LocalEnuFrame truth(rx_geo);
  std::vector<double> horizontal;
  for (const gnss::SppSolution& s : solutions) {
    if (!gnss::HasPosition(s.status)) continue;
    const Eigen::Vector3d e = truth.EnuFromEcef(s.rx_pos_ecef);
    horizontal.push_back(std::hypot(e.x(), e.y()));
  }
  stats.spp_h_median_m = gnss::Median(horizontal);
  stats.spp_solved_fraction =
      solutions.empty() ? 0.0 : static_cast<double>(horizontal.size()) / solutions.size();
  return stats;
}

// Pseudorange residuals after the clock, both files the same way: each first single-frequency
// code measurement minus its model at the surveyed point (SppSolver::ModelAt: geometry, Sagnac,
// satellite clock and group delay, Klobuchar, Saastamoinen), less the receiver clock of its
// clock group in that epoch, taken as the median residual of the group's predicted-LOS
// satellites (at least two; otherwise the group's epoch is left out). Class: canyon's line of
// sight through the model from the surveyed point.
struct Residual {
  double elevation_deg = 0.0;
  bool los = false;
  double residual_m = 0.0;
};

std::vector<Residual> ResidualsAfterTheClock(const gnss::ObsData& obs,
                                             const gnss::NavData& nav,
                                             const raytrace::Scene& scene,
                                             const gnss::Geodetic& rx_geo) {
  const Eigen::Vector3d rx_ecef = gnss::EcefFromGeodetic(rx_geo);
  const Eigen::Vector3d rx_enu = gnss::LocalEnuFrame(scene.mesh().origin).EnuFromEcef(rx_ecef);
  gnss::SppOptions options;
  options.elevation_mask_rad = 0.0;  // every satellite above the horizon gets its residual
  const gnss::SppSolver solver(options);
  const auto preferences = gnss::SignalPreferences::SingleFrequencyDefaults();
  std::vector<Residual> out;
  for (const gnss::ObsEpoch& epoch : obs.epochs) {
    if (!epoch.IsObservation()) continue;
    const auto measurements = gnss::ExtractCodeMeasurements(obs.header, epoch, preferences);
    const auto model = solver.ModelAt(epoch.time, measurements, nav, rx_ecef, {});
    std::map<int, std::vector<double>> los_by_group;
    std::vector<std::pair<const gnss::SatelliteResult*, bool>> sats;
    for (const gnss::SatelliteResult& r : model) {
      const gnss::Constellation c = r.sat.constellation;
      if (!r.HasSatellite() || r.azel.elevation_rad < 0.0 ||
          !(c == gnss::Constellation::kGps || c == gnss::Constellation::kGlonass ||
            c == gnss::Constellation::kGalileo || c == gnss::Constellation::kBeidou)) {
        continue;
      }
      const bool los = raytrace::IsLineOfSight(scene, rx_enu, r.azel);
      if (los) los_by_group[r.clock_group].push_back(r.residual_m);
      sats.push_back({&r, los});
    }
    for (const auto& [r, los] : sats) {
      const auto it = los_by_group.find(r->clock_group);
      if (it == los_by_group.end() || it->second.size() < 2) continue;
      out.push_back({r->azel.elevation_rad / kDegToRad, los, r->residual_m - gnss::Median(it->second)});
    }
  }
  return out;
}

struct ResidualStats {
  int n = 0;
  double median_m = NAN, p95_m = NAN;  // of |residual|
  std::array<double, 3> share_above = {NAN, NAN, NAN};  // 50, 100, 150 m
};

ResidualStats StatsOf(std::vector<double> abs_m) {
  ResidualStats s;
  s.n = static_cast<int>(abs_m.size());
  if (abs_m.empty()) return s;
  std::sort(abs_m.begin(), abs_m.end());
  s.median_m = gnss::Median(abs_m);
  s.p95_m = abs_m[static_cast<std::size_t>(0.95 * (abs_m.size() - 1))];
  const std::array<double, 3> bounds = {50.0, 100.0, 150.0};
  for (std::size_t b = 0; b < 3; ++b) {
    s.share_above[b] = 100.0 * static_cast<double>(std::count_if(abs_m.begin(), abs_m.end(),
                                                                 [&](double v) { return v > bounds[b]; })) /
                       abs_m.size();
  }
  return s;
}

// |residual| of a class in an elevation band [lo, hi) degrees.
std::vector<double> Select(const std::vector<Residual>& all, bool los, double lo, double hi) {
  std::vector<double> v;
  for (const Residual& r : all) {
    if (r.los == los && r.elevation_deg >= lo && r.elevation_deg < hi) v.push_back(std::abs(r.residual_m));
  }
  return v;
}

// The empirical CDF of v as a plot series (x: |residual| m, y: share %).
plot::Series Cdf(std::string name, std::vector<double> v, plot::Colour colour, bool dashed_like) {
  std::sort(v.begin(), v.end());
  plot::Series s;
  s.name = std::move(name);
  s.colour = colour;
  s.line_width_px = dashed_like ? 1.5 : 3.0;
  for (std::size_t i = 0; i < v.size(); i += std::max<std::size_t>(1, v.size() / 400)) {
    s.x.push_back(v[i]);
    s.y.push_back(100.0 * static_cast<double>(i + 1) / v.size());
  }
  if (!v.empty()) {
    s.x.push_back(v.back());
    s.y.push_back(100.0);
  }
  return s;
}

// One simulation of the scenario for every test of this file.
struct Simulated {
  std::string scenario_path;
  gnss::NavData nav;
  std::unique_ptr<raytrace::Scene> scene;
  gnss::ObsData real, simulated;
  bool ok = false;
};

const Simulated& Shared() {
  static const Simulated* shared = [] {
    auto* out = new Simulated;
    out->scenario_path = canyon::testing::ScenarioFile("hk-f9p-static.yaml");
    if (!canyon::testing::SharedDataPresent(kKml) ||
        !canyon::testing::SharedDataPresent(canyon::testing::kHkTstObs)) {
      return out;  // the tests skip
    }
    const auto scenario = canyon::testing::LoadRepositoryScenario("hk-f9p-static.yaml");
    if (!scenario.ok()) return out;
    const auto dir = canyon::testing::MakeTempDir("hk-f9p-realism");
    RunOptions options;
    options.threads = 2;
    const auto run = RunScenario(scenario.value, dir.string(), options);
    if (!run.ok()) return out;
    auto prepared = PrepareScenario(scenario.value);
    if (!prepared.ok() || prepared.value.scene == nullptr) return out;
    auto real = gnss::ReadRinexObsFile(SharedDataPath(canyon::testing::kHkTstObs));
    auto simulated = gnss::ReadRinexObsFile(run.value.files.observation_paths.at(0));
    if (!real.ok() || !simulated.ok()) return out;
    out->nav = std::move(prepared.value.nav);
    out->scene = std::move(prepared.value.scene);
    out->real = std::move(real.value);
    out->simulated = std::move(simulated.value);
    out->ok = true;
    return out;
  }();
  return *shared;
}

// Every test of this file: the shared data present, the scenario simulated once, the surveyed
// point.
class HkF9pRealism : public ::testing::Test {
 protected:
  void SetUp() override {
    CANYON_REQUIRE_SHARED_DATA(kKml);
    CANYON_REQUIRE_SHARED_DATA(canyon::testing::kHkTstObs);
    ASSERT_TRUE(Shared().ok) << "the scenario did not simulate or its files did not read back";
  }
  const Simulated& sim = Shared();
  const gnss::Geodetic rx_geo{canyon::testing::kHkTstTruthLatDeg * kDegToRad,
                              canyon::testing::kHkTstTruthLonDeg * kDegToRad,
                              canyon::testing::kHkTstTruthHeightM};
};

TEST_F(HkF9pRealism, SimulatedReceiverMatchesTheRealOne) {
  const std::string& scenario_path = sim.scenario_path;
  // Both files read back from disk and measured with the same scene and navigation data.
  const FileStats r = Measure(sim.real, sim.nav, *sim.scene, rx_geo);
  const FileStats s = Measure(sim.simulated, sim.nav, *sim.scene, rx_geo);

  std::printf("Simulated F9P (canyon, %s) against the real F9P at the TST point:\n",
              scenario_path.c_str());
  std::printf("| quantity | real F9P | canyon | difference | bound |\n|---|---|---|---|---|\n");
  const auto row = [](const char* what, double real_v, double sim_v, const char* bound) {
    std::printf("| %s | %.1f | %.1f | %+.1f | %s |\n", what, real_v, sim_v, sim_v - real_v, bound);
  };
  const auto& gps = gnss::Constellation::kGps;
  row("GPS L1 C/N0 of predicted-LOS satellites (dB-Hz)", r.cn0_by_system.at(gps).first.Value(),
      s.cn0_by_system.at(gps).first.Value(), "within 3");
  row("GPS L1 C/N0 of predicted-NLOS satellites (dB-Hz)", r.cn0_by_system.at(gps).second.Value(),
      s.cn0_by_system.at(gps).second.Value(), "within 3");
  for (const auto& [c, pair] : r.cn0_by_system) {
    if (c == gps || !s.cn0_by_system.count(c)) continue;
    const auto& sp = s.cn0_by_system.at(c);
    std::printf("| %s C/N0 LOS / NLOS (dB-Hz) | %.1f / %.1f (n %d / %d) | %.1f / %.1f (n %d / %d) "
                "| %+.1f / %+.1f | (printed) |\n",
                std::string(gnss::ToString(c)).c_str(), pair.first.Value(), pair.second.Value(),
                pair.first.n, pair.second.n, sp.first.Value(), sp.second.Value(), sp.first.n,
                sp.second.n, sp.first.Value() - pair.first.Value(),
                sp.second.Value() - pair.second.Value());
  }
  row("all systems C/N0 LOS (dB-Hz)", r.los_all.Value(), s.los_all.Value(), "(printed)");
  row("all systems C/N0 NLOS (dB-Hz)", r.nlos_all.Value(), s.nlos_all.Value(), "(printed)");
  row("measurements per epoch (GPS+GLONASS+Galileo+BeiDou)", r.per_epoch.Value(),
      s.per_epoch.Value(), "within 2");
  std::printf("| GPS LOS / NLOS measurements | %d / %d | %d / %d | | |\n",
              r.cn0_by_system.at(gps).first.n, r.cn0_by_system.at(gps).second.n,
              s.cn0_by_system.at(gps).first.n, s.cn0_by_system.at(gps).second.n);
  row("SPP wls-fde horizontal median error (m)", r.spp_h_median_m, s.spp_h_median_m,
      "ratio in [0.5, 2]");
  std::printf("| SPP epochs solved (%%) | %.1f | %.1f | | |\n", 100 * r.spp_solved_fraction,
              100 * s.spp_solved_fraction);

  std::printf("\nC/N0 of predicted-NLOS measurements, all systems (share per 4 dB-Hz bin):\n"
              "| C/N0 (dB-Hz) | real F9P | canyon |\n|---|---|---|\n");
  for (int lo = 0; lo < 60; lo += 4) {
    const auto share = [lo](const FileStats& f) {
      const auto it = f.nlos_histogram.find(lo);
      return it == f.nlos_histogram.end() ? 0.0 : 100.0 * it->second / f.nlos_all.n;
    };
    if (share(r) == 0.0 && share(s) == 0.0) continue;
    std::printf("| %d-%d | %.1f %% | %.1f %% |\n", lo, lo + 4, share(r), share(s));
  }

  EXPECT_NEAR(s.cn0_by_system.at(gps).first.Value(), r.cn0_by_system.at(gps).first.Value(), 3.0);
  EXPECT_NEAR(s.cn0_by_system.at(gps).second.Value(), r.cn0_by_system.at(gps).second.Value(),
              3.0);
  // The independent check of the data set's NOTES.md: 42.4 / 26.6 dB-Hz.
  EXPECT_NEAR(s.cn0_by_system.at(gps).first.Value(), 42.4, 3.0);
  EXPECT_NEAR(s.cn0_by_system.at(gps).second.Value(), 26.6, 3.0);
  EXPECT_NEAR(s.per_epoch.Value(), r.per_epoch.Value(), 2.0);
  EXPECT_GE(s.spp_h_median_m, 0.5 * r.spp_h_median_m);
  EXPECT_LE(s.spp_h_median_m, 2.0 * r.spp_h_median_m);
}

// Issue 16: simulated against real pseudorange residuals after the clock at the real F9P's
// point, by class and elevation band. Printed (docs/validation.md, "Residuals against the real
// F9P"), with a CDF figure when CANYON_FIGURES_DIR is set.
TEST_F(HkF9pRealism, PseudorangeResidualsByClassAndElevation) {
  const std::vector<Residual> real = ResidualsAfterTheClock(sim.real, sim.nav, *sim.scene, rx_geo);
  const std::vector<Residual> simulated =
      ResidualsAfterTheClock(sim.simulated, sim.nav, *sim.scene, rx_geo);
  ASSERT_GT(real.size(), 1000u);
  ASSERT_GT(simulated.size(), 1000u);
  std::printf("Pseudorange residuals after the clock (|r|), real F9P against canyon (%s):\n"
              "| class | elevation | n real / sim | median real / sim (m) | p95 real / sim (m) | "
              "> 50 m real / sim | > 100 m | > 150 m |\n|---|---|---|---|---|---|---|---|\n",
              sim.scenario_path.c_str());
  const std::vector<std::pair<double, double>> bands = {{0, 15}, {15, 30}, {30, 60}, {60, 90.1}, {0, 90.1}};
  std::array<ResidualStats, 2> all_nlos;
  for (const bool los : {true, false}) {
    for (const auto& [lo, hi] : bands) {
      const ResidualStats r = StatsOf(Select(real, los, lo, hi));
      const ResidualStats s = StatsOf(Select(simulated, los, lo, hi));
      if (!los && lo == 0 && hi > 90) all_nlos = {r, s};
      std::printf("| %s | %s | %d / %d | %.1f / %.1f | %.1f / %.1f | %.1f / %.1f %% | %.1f / %.1f %% | "
                  "%.2f / %.2f %% |\n",
                  los ? "LOS" : "NLOS",
                  hi > 90 && lo == 0 ? "all" : (std::to_string(static_cast<int>(lo)) + "-" +
                                                std::to_string(static_cast<int>(hi)) + " deg").c_str(),
                  r.n, s.n, r.median_m, s.median_m, r.p95_m, s.p95_m, r.share_above[0],
                  s.share_above[0], r.share_above[1], s.share_above[1], r.share_above[2],
                  s.share_above[2]);
    }
  }
  if (const char* dir = std::getenv("CANYON_FIGURES_DIR")) {
    plot::Chart chart;
    chart.options.title = "HK TST F9P point: |pseudorange residual| after the clock (real file vs canyon)";
    chart.options.x.title = "|residual| (m)";
    chart.options.x.min = 0.0;
    chart.options.x.max = 200.0;
    chart.options.y.title = "share of measurements (%)";
    chart.options.y.min = 0.0;
    chart.options.y.max = 100.0;
    chart.series.push_back(Cdf("LOS, real F9P", Select(real, true, 0, 91), {0, 90, 200}, false));
    chart.series.push_back(Cdf("LOS, canyon", Select(simulated, true, 0, 91), {120, 170, 255}, true));
    chart.series.push_back(Cdf("NLOS, real F9P", Select(real, false, 0, 91), {200, 40, 30}, false));
    chart.series.push_back(Cdf("NLOS, canyon", Select(simulated, false, 0, 91), {250, 150, 130}, true));
    ASSERT_EQ(chart.Validate(), "");
    const std::string path = (std::filesystem::path(dir) / "hk-f9p-residuals-cdf.png").string();
    EXPECT_EQ(plot::WritePng(plot::Render(chart).image, path), "");
    std::printf("wrote %s\n", path.c_str());
  }
  // The share above 150 m of all measurements, both files (printed: the simulated tail is
  // where canyon differs from the real receiver, docs/validation.md).
  const double real_share = all_nlos[0].share_above[2] * all_nlos[0].n / real.size();
  const double sim_share = all_nlos[1].share_above[2] * all_nlos[1].n / simulated.size();
  std::printf("residuals above 150 m: real %.2f %%, canyon %.2f %% of all measurements\n",
              real_share, sim_share);
  // Asserted: the LOS residuals, where the models (clock, atmosphere, tracking noise,
  // multipath) and not the city decide, agree: medians within 1 m, p95 within a factor 2.
  const ResidualStats real_los = StatsOf(Select(real, true, 0, 91));
  const ResidualStats sim_los = StatsOf(Select(simulated, true, 0, 91));
  EXPECT_NEAR(sim_los.median_m, real_los.median_m, 1.0);
  EXPECT_LE(sim_los.p95_m, 2.0 * real_los.p95_m);
  EXPECT_GE(sim_los.p95_m, 0.5 * real_los.p95_m);
}

// Issue 16's calibration figures for this file: C/N0 medians by elevation band and class, and
// the satellites tracked per epoch, real against simulated. Asserted: the bounds the issue sets
// for a calibrated model, C/N0 medians within 3 dB in every band with at least 100
// measurements in both files and tracked satellites within 15 %.
TEST_F(HkF9pRealism, Cn0ByElevationBandAndTrackedSatellites) {
  gnss::EphemerisSelectionOptions selection;
  selection.require_healthy = false;
  const auto real = canyon::testing::ClassifyByLineOfSight(sim.real, sim.nav, *sim.scene, rx_geo, selection);
  const auto simulated =
      canyon::testing::ClassifyByLineOfSight(sim.simulated, sim.nav, *sim.scene, rx_geo, selection);
  const auto cn0 = [](const std::vector<canyon::testing::ClassifiedMeasurement>& v, bool los,
                      double lo, double hi) {
    std::vector<double> out;
    for (const auto& m : v) {
      const double el = m.azel.elevation_rad / kDegToRad;
      if (m.los == los && el >= lo && el < hi) out.push_back(m.cn0_dbhz);
    }
    return out;
  };
  std::printf("C/N0 median by elevation band (dB-Hz), real F9P / canyon:\n"
              "| class | elevation | n real / sim | median real / sim | difference |\n|---|---|---|---|---|\n");
  int bands_within = 0, bands_compared = 0;
  std::vector<std::string> outside;
  for (const bool los : {true, false}) {
    for (const auto& [lo, hi] : std::vector<std::pair<double, double>>{
             {0, 15}, {15, 30}, {30, 45}, {45, 60}, {60, 90.1}}) {
      const std::vector<double> r = cn0(real, los, lo, hi);
      const std::vector<double> s = cn0(simulated, los, lo, hi);
      const std::string band = std::to_string(static_cast<int>(lo)) + "-" +
                               std::to_string(static_cast<int>(hi)) + " deg";
      const double dr = gnss::Median(r), ds = gnss::Median(s);
      std::printf("| %s | %s | %zu / %zu | %.1f / %.1f | %+.1f |\n", los ? "LOS" : "NLOS",
                  band.c_str(), r.size(), s.size(), dr, ds, ds - dr);
      if (r.size() >= 100 && s.size() >= 100) {
        ++bands_compared;
        if (std::abs(ds - dr) <= 3.0) {
          ++bands_within;
        } else {
          outside.push_back(std::string(los ? "LOS " : "NLOS ") + band);
        }
      }
    }
  }
  // Satellites tracked per epoch (GPS, GLONASS, Galileo, BeiDou above the horizon).
  const auto per_epoch = [](const std::vector<canyon::testing::ClassifiedMeasurement>& v,
                            std::size_t epochs) {
    return static_cast<double>(v.size()) / static_cast<double>(epochs);
  };
  std::size_t real_epochs = 0, sim_epochs = 0;
  for (const auto& e : sim.real.epochs) real_epochs += e.IsObservation();
  for (const auto& e : sim.simulated.epochs) sim_epochs += e.IsObservation();
  const double tracked_real = per_epoch(real, real_epochs);
  const double tracked_sim = per_epoch(simulated, sim_epochs);
  std::printf("tracked per epoch: real %.1f, canyon %.1f (%+.0f %%); C/N0 bands within 3 dB: %d of "
              "%d",
              tracked_real, tracked_sim, 100.0 * (tracked_sim / tracked_real - 1.0), bands_within,
              bands_compared);
  for (const std::string& o : outside) std::printf("; outside: %s", o.c_str());
  std::printf("\n");
  EXPECT_NEAR(tracked_sim / tracked_real, 1.0, 0.15);
  // Every band with data in both files, LOS and NLOS (the LOS curve is fitted to this file's
  // LOS measurements; the NLOS levels are not fitted).
  EXPECT_EQ(bands_within, bands_compared);
  EXPECT_GE(bands_compared, 8);
}

}  // namespace
}  // namespace canyon::scenarios
