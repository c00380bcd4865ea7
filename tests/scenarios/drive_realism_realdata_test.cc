// The simulator against the two real drives of ../shared/data, where no city model covers the
// streets (issue 16, "what a real vehicle's receiver sees and the model does not"): the Kowloon
// u-blox F9P drive (hk-kowloon-f9p-rtk-2021) and the Berlin u-blox drive
// (berlin-smartloc-potsdamer-2016), each simulated along its reference trajectory with that
// day's broadcast ephemerides, in open sky, with and without the clutter model (sim/clutter.h).
//
//  - The clutter model and each drive's installation offset are fitted (FitClutterModel) on one
//    file, Kowloon; the fit must reproduce the built-in `hk-urban` model.
//  - Each drive is simulated with its receiver model, its own installation offset (fitted on
//    its own file: the antenna and cable are the installation's, not the street's) and the
//    `hk-urban` clutter, and compared with the real file: C/N0 medians by elevation band,
//    satellites tracked per epoch, wls-fde's horizontal median error. Kowloon is the file the
//    model was fitted on; Berlin is the check on a file the fit never saw.
// The tables printed are those of docs/validation.md, "The drives".
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/measurement.h"
#include "canyon/gnss/orbit.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/rinex_obs.h"
#include "canyon/gnss/spp.h"
#include "canyon/gnss/statistics.h"
#include "canyon/scenarios/runner.h"
#include "canyon/scenarios/scenario.h"
#include "canyon/sim/clutter.h"
#include "canyon/sim/receiver_model.h"
#include "drive_truth.h"
#include "rtklib_peer.h"
#include "test_paths.h"

namespace canyon::scenarios {
namespace {

using canyon::testing::SharedDataPath;
using gnss::Constellation;
using gnss::kDegToRad;

constexpr double kMaskDeg = 5.0;
const std::vector<double> kBandEdgesDeg = {5, 15, 30, 45, 60, 90.1};

struct Drive {
  std::string name;
  std::string obs, truth;
  std::vector<std::string> navs;
  std::string model;                          // the receiver model it is simulated with
  std::vector<Constellation> systems;         // recorded and simulated
  bool kowloon = false;
};

std::vector<Drive> Drives() {
  return {{"Kowloon F9P drive", canyon::testing::kKowloonObs, canyon::testing::kKowloonTruth,
           canyon::testing::kKowloonNavs, "ublox-f9p",
           {Constellation::kGps, Constellation::kGlonass, Constellation::kGalileo,
            Constellation::kBeidou},
           true},
          {"Berlin u-blox drive", canyon::testing::kBerlinObs, canyon::testing::kBerlinTruth,
           canyon::testing::kBerlinNavs, "ublox-m8t",
           {Constellation::kGps, Constellation::kGlonass},
           false}};
}

bool Simulated(const Drive& d, Constellation c) {
  return std::find(d.systems.begin(), d.systems.end(), c) != d.systems.end();
}

canyon::testing::Trajectory TruthOf(const Drive& d) {
  return d.kowloon ? canyon::testing::ReadKowloonTruth(SharedDataPath(d.truth))
                   : canyon::testing::ReadBerlinTruth(SharedDataPath(d.truth));
}

// One satellite of a simulated system above the mask at the truth position of an epoch:
// its elevation and the C/N0 the file has for it (NaN: not tracked).
struct Visible {
  std::size_t epoch = 0;
  gnss::SatId sat;
  double elevation_rad = 0.0;
  double cn0_dbhz = NAN;
};

struct FileView {
  std::vector<Visible> visible;
  std::size_t epochs = 0;
  std::set<gnss::SatId> tracked_ever;
  std::vector<double> wls_fde_h_m;
};

FileView View(const Drive& d,
              const gnss::ObsData& obs,
              const gnss::NavData& nav,
              const canyon::testing::Trajectory& truth) {
  FileView v;
  gnss::EphemerisSelectionOptions selection;
  selection.require_healthy = false;  // as the simulator: receivers track unhealthy satellites
  const auto preferences = gnss::SignalPreferences::SingleFrequencyDefaults();
  std::vector<gnss::SatId> sats;
  for (const auto& [sat, list] : nav.kepler) sats.push_back(sat);
  for (const auto& [sat, list] : nav.glonass) sats.push_back(sat);
  for (const gnss::ObsEpoch& epoch : obs.epochs) {
    if (!epoch.IsObservation()) continue;
    const auto rx = truth.At(epoch.time);
    if (!rx) continue;
    std::map<gnss::SatId, double> cn0;
    for (const gnss::CodeMeasurement& m :
         gnss::ExtractCodeMeasurements(obs.header, epoch, preferences)) {
      if (m.cn0_dbhz && Simulated(d, m.sat.constellation)) cn0[m.sat] = *m.cn0_dbhz;
    }
    for (const gnss::SatId& sat : sats) {
      if (!Simulated(d, sat.constellation)) continue;
      const auto s = gnss::SatelliteAtReception(nav, sat, epoch.time, 2.2e7, *rx, selection);
      if (!s) continue;
      const double el = gnss::AzElFromEcef(*rx, s->sat.pos_ecef).elevation_rad;
      if (el < kMaskDeg * kDegToRad) continue;
      const auto it = cn0.find(sat);
      v.visible.push_back({v.epochs, sat, el, it == cn0.end() ? NAN : it->second});
      if (it != cn0.end()) v.tracked_ever.insert(sat);
    }
    ++v.epochs;
  }
  const gnss::SppSolver solver(gnss::SppOptions{});
  for (const gnss::SppSolution& s : gnss::SolveObservations(solver, obs, nav, preferences)) {
    const auto rx = truth.At(s.time);
    if (!rx || !gnss::HasPosition(s.status)) continue;
    v.wls_fde_h_m.push_back(canyon::testing::HorizontalErrorM(*rx, s.rx_pos_ecef));
  }
  return v;
}

// The fit's samples: every visible satellite the receiver tracked at least once in the file
// (those it never tracks, like BeiDou GEOs some firmware ignores, say nothing of the street).
std::vector<sim::ClutterSample> Samples(const FileView& v, const sim::ReceiverModel& model) {
  std::vector<sim::ClutterSample> out;
  for (const Visible& x : v.visible) {
    if (!v.tracked_ever.count(x.sat)) continue;
    const double open_sky = model.OpenSkyCn0_dbhz(x.sat.constellation, x.elevation_rad);
    sim::ClutterSample s;
    s.elevation_rad = x.elevation_rad;
    if (std::isfinite(x.cn0_dbhz)) s.loss_db = open_sky - x.cn0_dbhz;
    s.max_trackable_loss_db = open_sky - model.tracking.tracking_threshold_dbhz;
    out.push_back(s);
  }
  return out;
}

std::vector<double> BandEdgesRad() {
  std::vector<double> e;
  for (double d : kBandEdgesDeg) e.push_back(d * kDegToRad);
  return e;
}

struct Loaded {
  gnss::ObsData obs;
  gnss::NavData nav;
  canyon::testing::Trajectory truth;
  FileView view;
};

Loaded Load(const Drive& d) {
  Loaded l;
  auto obs = gnss::ReadRinexObsFile(SharedDataPath(d.obs));
  EXPECT_TRUE(obs.ok()) << d.obs;
  std::vector<std::string> navs;
  for (const auto& n : d.navs) navs.push_back(SharedDataPath(n));
  auto nav = gnss::ReadRinexNavFiles(navs);
  EXPECT_TRUE(nav.ok()) << d.name;
  l.obs = std::move(obs.value);
  l.nav = std::move(nav.value);
  l.truth = TruthOf(d);
  l.view = View(d, l.obs, l.nav, l.truth);
  return l;
}

// Simulates the drive along its truth: open sky, the receiver model with the installation
// offset, the given clutter model ("none" or a built-in name), 1 Hz over the file's span.
gnss::ObsData SimulateDrive(const Drive& d,
                            const Loaded& l,
                            double cn0_offset_db,
                            const std::string& clutter,
                            const std::string& dir_name) {
  const auto dir = canyon::testing::MakeTempDir(dir_name);
  gnss::GpsTime start, end;
  bool first = true;
  for (const gnss::ObsEpoch& e : l.obs.epochs) {
    if (!e.IsObservation() || !l.truth.At(e.time)) continue;
    if (first) start = e.time;
    end = e.time;
    first = false;
  }
  // Whole seconds inside the span the truth covers.
  const double start_s = std::ceil(start.ns() * 1e-9);
  start = gnss::GpsTime::FromNs(static_cast<std::int64_t>(start_s) * 1000000000LL);
  const double duration_s = std::floor((end - start));
  {
    std::ofstream csv(dir / "trajectory.csv");
    csv << "t_s,lat_deg,lon_deg,height_m\n";
    csv.precision(12);
    for (int t = 0; t <= static_cast<int>(duration_s); ++t) {
      const auto p = l.truth.At(start + static_cast<double>(t), 2.0);
      EXPECT_TRUE(p.has_value()) << d.name << " t " << t;
      if (!p) break;
      const gnss::Geodetic g = gnss::GeodeticFromEcef(*p);
      csv << t << "," << g.lat_rad / kDegToRad << "," << g.lon_rad / kDegToRad << ","
          << g.height_m << "\n";
    }
  }
  std::string systems, navs, excluded;
  for (Constellation c : d.systems) {
    systems += std::string(systems.empty() ? "" : ", ") + std::string(1, gnss::ToRinexLetter(c));
  }
  for (const auto& n : d.navs) navs += "    - " + SharedDataPath(n) + "\n";
  // Satellites of the simulated systems with an ephemeris that the receiver never tracked.
  std::set<gnss::SatId> visible;
  for (const Visible& v : l.view.visible) visible.insert(v.sat);
  for (const gnss::SatId& s : visible) {
    if (!l.view.tracked_ever.count(s)) excluded += (excluded.empty() ? "" : ", ") + s.ToString();
  }
  const gnss::CivilTime civil = gnss::CivilFromGpsTime(start, gnss::TimeSystem::kGpst);
  char start_text[64];
  std::snprintf(start_text, sizeof start_text, "%04d-%02d-%02d %02d:%02d:%02d", civil.year,
                civil.month, civil.day, civil.hour, civil.minute,
                static_cast<int>(civil.second_ns / 1000000000LL));
  std::string yaml = "name: drive\ntime: {start: \"" + std::string(start_text) +
                     "\", duration_s: " + std::to_string(static_cast<int>(duration_s)) +
                     ", interval_s: 1}\nconstellations: [" + systems +
                     "]\nephemeris:\n  source: rinex\n  files:\n" + navs +
                     "receivers:\n  - {id: CAR, model: " + d.model +
                     ", trajectory: trajectory.csv, cn0_offset_dbhz: " +
                     std::to_string(cn0_offset_db) + ", exclude_satellites: [" + excluded +
                     "]}\nmodels: {elevation_mask_deg: " + std::to_string(kMaskDeg) +
                     ", clutter: " + clutter + "}\nseed: 1\n";
  const auto scenario = ParseScenario(yaml, "drive.yaml", dir.string());
  EXPECT_TRUE(scenario.ok()) << (scenario.errors.empty() ? "" : scenario.errors.front().ToString())
                             << "\n" << yaml;
  RunOptions options;
  options.threads = 2;
  const auto run = RunScenario(scenario.value, dir.string(), options);
  EXPECT_TRUE(run.ok()) << (run.errors.empty() ? "" : run.errors.front().ToString());
  if (!run.ok()) return {};
  auto simulated = gnss::ReadRinexObsFile(run.value.files.observation_paths.at(0));
  EXPECT_TRUE(simulated.ok());
  return std::move(simulated.value);
}

// The per-band C/N0 medians and tracked counts of two views, printed and compared.
struct Comparison {
  int bands_compared = 0, bands_within = 0;
  double tracked_real = 0, tracked_sim = 0;
  double wls_real_m = NAN, wls_sim_m = NAN;
};

Comparison Compare(const std::string& what, const FileView& real, const FileView& sim) {
  Comparison c;
  std::printf("%s: C/N0 median by elevation band (dB-Hz), real / canyon\n"
              "| elevation | n real / sim | median real / sim | difference |\n|---|---|---|---|\n",
              what.c_str());
  for (std::size_t b = 0; b + 1 < kBandEdgesDeg.size(); ++b) {
    std::vector<double> r, s;
    const auto take = [&](const FileView& v, std::vector<double>& out) {
      for (const Visible& x : v.visible) {
        const double el = x.elevation_rad / kDegToRad;
        if (std::isfinite(x.cn0_dbhz) && el >= kBandEdgesDeg[b] && el < kBandEdgesDeg[b + 1]) {
          out.push_back(x.cn0_dbhz);
        }
      }
    };
    take(real, r);
    take(sim, s);
    const double mr = gnss::Median(r), ms = gnss::Median(s);
    std::printf("| %g-%g deg | %zu / %zu | %.1f / %.1f | %+.1f |\n", kBandEdgesDeg[b],
                std::min(90.0, kBandEdgesDeg[b + 1]), r.size(), s.size(), mr, ms, ms - mr);
    if (r.size() >= 100 && s.size() >= 100) {
      ++c.bands_compared;
      c.bands_within += std::abs(ms - mr) <= 3.0;
    }
  }
  const auto tracked = [](const FileView& v) {
    std::size_t n = 0;
    for (const Visible& x : v.visible) n += std::isfinite(x.cn0_dbhz);
    return v.epochs ? static_cast<double>(n) / v.epochs : 0.0;
  };
  c.tracked_real = tracked(real);
  c.tracked_sim = tracked(sim);
  c.wls_real_m = gnss::Median(real.wls_fde_h_m);
  c.wls_sim_m = gnss::Median(sim.wls_fde_h_m);
  std::printf("%s: tracked per epoch real %.1f, canyon %.1f (%+.0f %%); bands within 3 dB: %d of "
              "%d; wls-fde horizontal median real %.2f m, canyon %.2f m\n",
              what.c_str(), c.tracked_real, c.tracked_sim,
              100.0 * (c.tracked_sim / c.tracked_real - 1.0), c.bands_within, c.bands_compared,
              c.wls_real_m, c.wls_sim_m);
  return c;
}

sim::ClutterFit FitDrive(const Drive& d, const Loaded& l) {
  const sim::ReceiverModel model = *sim::ReceiverModelByName(d.model);
  const sim::ClutterFit fit = sim::FitClutterModel(Samples(l.view, model), BandEdgesRad());
  std::printf("%s: clutter fit over %zu visible satellite-epochs (%zu untracked): installation "
              "offset %+.2f dB, clear spread %.2f dB, shadowed loss %.2f +- %.2f dB, shadowed "
              "share",
              d.name.c_str(), fit.num_samples, fit.num_untracked, fit.cn0_offset_db,
              fit.model.clear_sd_db, fit.model.loss_mean_db, fit.model.loss_sd_db);
  for (std::size_t i = 0; i < fit.model.shadowed_probability.size(); ++i) {
    std::printf(" %.0f deg: %.3f", fit.model.elevation_from_rad[i] / kDegToRad,
                fit.model.shadowed_probability[i]);
  }
  std::printf("\n");
  return fit;
}

class DriveRealism : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const Drive& d : Drives()) {
      CANYON_REQUIRE_SHARED_DATA(d.obs);
      CANYON_REQUIRE_SHARED_DATA(d.truth);
      for (const auto& n : d.navs) CANYON_REQUIRE_SHARED_DATA(n);
    }
  }
};

// The fit on Kowloon is the built-in hk-urban model (to the rounding of its table).
TEST_F(DriveRealism, FitOnKowloonReproducesTheBuiltInModel) {
  const Drive d = Drives()[0];
  const Loaded l = Load(d);
  ASSERT_GT(l.view.epochs, 150u);
  const sim::ClutterFit fit = FitDrive(d, l);
  const sim::ClutterModel built_in = *sim::ClutterModelByName("hk-urban");
  ASSERT_EQ(fit.model.shadowed_probability.size(), built_in.shadowed_probability.size());
  for (std::size_t i = 0; i < built_in.shadowed_probability.size(); ++i) {
    EXPECT_NEAR(fit.model.elevation_from_rad[i], built_in.elevation_from_rad[i], 1e-9);
    EXPECT_NEAR(fit.model.shadowed_probability[i], built_in.shadowed_probability[i], 0.005) << i;
  }
  EXPECT_NEAR(fit.model.loss_mean_db, built_in.loss_mean_db, 0.05);
  EXPECT_NEAR(fit.model.loss_sd_db, built_in.loss_sd_db, 0.05);
  EXPECT_NEAR(fit.model.clear_sd_db, built_in.clear_sd_db, 0.05);
}

// Both drives simulated without and with the clutter model, against the real files.
TEST_F(DriveRealism, SimulatedDrivesAgainstTheRealOnes) {
  for (const Drive& d : Drives()) {
    const Loaded l = Load(d);
    ASSERT_GT(l.view.epochs, 150u) << d.name;
    // Kowloon: the offset fitted with the model; Berlin: the offset alone, hk-urban held.
    const sim::ClutterFit fit = FitDrive(d, l);
    const double offset_db =
        d.kowloon ? fit.cn0_offset_db
                  : sim::FitCn0Offset(Samples(l.view, *sim::ReceiverModelByName(d.model)),
                                      *sim::ClutterModelByName("hk-urban"));
    std::printf("%s: installation offset %+.2f dB\n", d.name.c_str(), offset_db);
    std::map<std::string, Comparison> by_clutter;
    for (const std::string clutter : {"none", "hk-urban"}) {
      const gnss::ObsData simulated =
          SimulateDrive(d, l, offset_db, clutter, "drive-" + clutter + (d.kowloon ? "-k" : "-b"));
      ASSERT_FALSE(simulated.epochs.empty()) << d.name << " " << clutter;
      const FileView sim_view = View(d, simulated, l.nav, l.truth);
      by_clutter[clutter] = Compare(d.name + ", clutter " + clutter, l.view, sim_view);
    }
    const Comparison& c = by_clutter.at("hk-urban");
    const Comparison& open_sky = by_clutter.at("none");
    // Open sky alone tracks more than the real receiver (the reason for the model), and the
    // model brings the count closer.
    EXPECT_GT(open_sky.tracked_sim, 1.15 * open_sky.tracked_real) << d.name;
    EXPECT_LT(std::abs(c.tracked_sim / c.tracked_real - 1.0),
              std::abs(open_sky.tracked_sim / open_sky.tracked_real - 1.0))
        << d.name;
    EXPECT_NEAR(c.tracked_sim / c.tracked_real, 1.0, 0.15) << d.name;
    if (d.kowloon) {
      // The file the model was fitted on: every band within 3 dB. (wls-fde is printed, not
      // held: no model of these streets gives the simulation its NLOS delays.)
      EXPECT_EQ(c.bands_within, c.bands_compared) << d.name;
      EXPECT_GE(c.bands_compared, 4) << d.name;
    } else {
      // The check on Berlin: the tracked count carries over, the C/N0 below 30 deg does not
      // (docs/validation.md, "The drives": Potsdamer Platz shadows less than Kowloon's streets;
      // the street's model is a city's, not a receiver's). Held here as found, so that a change
      // that moves it is seen: the 30-60 deg bands within 3 dB, the 5-30 deg ones 5 dB or more
      // too low.
      EXPECT_EQ(c.bands_within, 2) << d.name;
    }
  }
}

}  // namespace
}  // namespace canyon::scenarios
