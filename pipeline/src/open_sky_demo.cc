// The open-sky demo (open_sky_demo.h).
#include "canyon/pipeline/open_sky_demo.h"

#include <cmath>
#include <filesystem>
#include <random>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/rinex_obs.h"
#include "canyon/gnss/spp.h"
#include "canyon/gnss/statistics.h"
#include "canyon/sim/constellation.h"
#include "canyon/sim/open_sky.h"

namespace canyon::pipeline {
namespace {

struct DemoReceiver {
  const char* id;
  double lat_deg, lon_deg;
};
// Receiver positions of the five-receiver TST experiment (DESIGN.md).
constexpr DemoReceiver kReceivers[] = {
    {"RX1", 22.298332, 114.179559},
    {"RX2", 22.297950, 114.179175},
    {"RX3", 22.298299, 114.178953},
    {"RX4", 22.298739, 114.179484},
    {"RX5", 22.298650, 114.178760},
};

struct ErrorStats {
  std::size_t epochs = 0;
  std::vector<double> horizontal_m;
  double h_sum_m = 0.0, v_sum_m = 0.0;
};

// SPP (wls-fde defaults) of an observation file read back from disk, against a static truth.
ErrorStats SolveAgainstTruth(const gnss::ObsData& obs,
                             const gnss::NavData& nav,
                             const Eigen::Vector3d& truth_ecef) {
  const gnss::SppSolver solver(gnss::SppOptions{});
  const auto solutions =
      gnss::SolveObservations(solver, obs, nav, gnss::SignalPreferences::SingleFrequencyDefaults());
  const gnss::LocalEnuFrame truth(gnss::GeodeticFromEcef(truth_ecef));
  ErrorStats stats;
  stats.epochs = solutions.size();
  for (const auto& s : solutions) {
    if (!gnss::HasPosition(s.status)) continue;
    const Eigen::Vector3d e = truth.EnuFromEcef(s.rx_pos_ecef);
    stats.horizontal_m.push_back(std::hypot(e.x(), e.y()));
    stats.h_sum_m += stats.horizontal_m.back();
    stats.v_sum_m += std::abs(e.z());
  }
  return stats;
}

}  // namespace

OpenSkyDemoResult RunOpenSkyDemo(const OpenSkyDemoOptions& a) {
  namespace fs = std::filesystem;
  OpenSkyDemoResult out;
  std::error_code ec;
  fs::create_directories(a.out_dir, ec);
  if (ec) {
    out.errors.push_back({a.out_dir, 0, "", "cannot create the folder: " + ec.message()});
    out.write_failed = true;
    return out;
  }
  const gnss::GpsTime t0 = gnss::GpsTimeFromCivil(gnss::CivilTime{2020, 6, 3, 3, 0, 0});
  const gnss::GpsTime t_end = t0 + a.duration_s;

  // Broadcast ephemerides of synthetic GPS, GLONASS, Galileo and BeiDou constellations.
  sim::SyntheticNavOptions nav_options;
  nav_options.toe = t0;
  nav_options.end = t_end;
  nav_options.seed = a.seed;
  const auto systems = gnss::ParseConstellationSet("GREC");
  gnss::NavData nav = sim::SynthesizeNavData(*systems, nav_options);
  out.nav_path = (fs::path(a.out_dir) / "demo.nav").string();
  if (const std::string err = gnss::WriteRinexNavFile(nav, out.nav_path); !err.empty()) {
    out.errors.push_back({out.nav_path, 0, "", err});
    out.write_failed = true;
    return out;
  }
  std::mt19937_64 rng(a.seed);
  for (const DemoReceiver& r : kReceivers) {
    sim::SimulatedReceiver rx;
    rx.id = r.id;
    rx.rx_pos_ecef = gnss::EcefFromGeodetic(
        gnss::Geodetic{r.lat_deg * gnss::kDegToRad, r.lon_deg * gnss::kDegToRad, 10.0});
    gnss::ObsData obs;
    obs.header = sim::OpenSkyHeader(rx, nav);
    obs.header.interval_s = a.interval_s;
    for (gnss::GpsTime t = t0; t <= t_end; t = t + a.interval_s) {
      obs.epochs.push_back(sim::SimulateOpenSkyEpoch(rx, nav, t, t0, sim::OpenSkyOptions{}, rng));
    }
    const std::string obs_path = (fs::path(a.out_dir) / (std::string(r.id) + ".obs")).string();
    if (const std::string err = gnss::WriteRinexObsFile(obs, obs_path); !err.empty()) {
      out.errors.push_back({obs_path, 0, "", err});
      out.write_failed = true;
      return out;
    }
    // Read back what was written, exactly as `canyon solve` would.
    const auto obs_read = gnss::ReadRinexObsFile(obs_path);
    const auto nav_read = gnss::ReadRinexNavFile(out.nav_path);
    if (!obs_read.ok() || !nav_read.ok()) {
      out.errors = obs_read.errors;
      out.errors.insert(out.errors.end(), nav_read.errors.begin(), nav_read.errors.end());
      return out;
    }
    const ErrorStats s = SolveAgainstTruth(obs_read.value, nav_read.value, rx.rx_pos_ecef);
    OpenSkyDemoReceiver& row = out.receivers.emplace_back();
    row.id = r.id;
    row.epochs = s.epochs;
    row.solved = s.horizontal_m.size();
    if (row.solved > 0) {
      const double n = static_cast<double>(row.solved);
      row.h_median_m = gnss::Median(s.horizontal_m);
      row.h_mean_m = s.h_sum_m / n;
      row.v_mean_m = s.v_sum_m / n;
    }
  }
  return out;
}

}  // namespace canyon::pipeline
