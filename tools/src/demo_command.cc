// canyon demo: the bundled demonstration on embedded defaults: `canyon run` on the five
// receivers of the TST experiment (Zhang, Wen & Hsu, collaborative positioning paper;
// scenarios/files/five-receivers.yaml, compiled in) in the generated Hong Kong city: simulated,
// the predicted error map, every method (ls, wls-fde, sdm, sdm-ne-wls, cp-dd2cc, cp-3dma) and
// their errors, one row per receiver and method. `--open-sky` runs the same five positions on
// four constellations without the city, solved with SPP (the first demo, kept for quick checks).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <random>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/rinex_obs.h"
#include "canyon/gnss/solution_io.h"
#include "canyon/gnss/spp.h"
#include "canyon/gnss/statistics.h"
#include "canyon/scenarios/scenario.h"
#include "canyon/sim/constellation.h"
#include "canyon/sim/open_sky.h"
#include "commands.h"
#include "embedded_scenarios.h"
#include "report.h"
#include "run_command.h"

namespace canyon::tools {
namespace {

struct DemoArgs {
  std::string out_dir = "canyon-demo";
  double duration_s = 600.0;
  double interval_s = 1.0;
  std::uint64_t seed = 1;
  bool open_sky = false;
  int threads = 0;
  bool quiet = false;
};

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

void PrintErrorColumns(const ErrorStats& s) {
  if (s.horizontal_m.empty()) {  // fewer than four satellites (plus one per extra system)
    std::printf(" %8zu %8d %12s %12s %10s\n", s.epochs, 0, "-", "-", "-");
    return;
  }
  const double n = static_cast<double>(s.horizontal_m.size());
  std::printf(" %8zu %8zu %12.2f %12.2f %10.2f\n", s.epochs, s.horizontal_m.size(),
              gnss::Median(s.horizontal_m), s.h_sum_m / n, s.v_sum_m / n);
}

// The five receivers in the generated city: `canyon run` on the compiled-in
// five-receivers.yaml, into the demo's folder (docs/cli.md, "canyon demo").
int RunCityDemo(const DemoArgs& a) {
  auto scenario = scenarios::ParseScenario(kFiveReceiversYaml, "five-receivers.yaml (built in)", ".");
  if (!scenario.ok()) {  // the file is tested; this is a build problem
    PrintErrors(scenario.errors);
    return kExitSoftware;
  }
  scenario.value.seed = a.seed;
  RunArgs run;
  run.run.out_dir = a.out_dir;
  run.run.threads = a.threads;
  run.run.duration_s = a.duration_s;
  run.quiet = a.quiet;
  return RunLoadedScenario(scenario.value, run, "canyon demo");
}

int RunOpenSkyDemo(const DemoArgs& a) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(a.out_dir, ec);
  if (ec) {
    std::cerr << "error: " << a.out_dir << ": cannot create the folder: " << ec.message() << '\n';
    return kExitCantCreate;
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
  const std::string nav_path = (fs::path(a.out_dir) / "demo.nav").string();
  if (const std::string err = gnss::WriteRinexNavFile(nav, nav_path); !err.empty()) {
    std::cerr << "error: " << err << '\n';
    return kExitCantCreate;
  }

  std::printf(
      "canyon demo: 5 receivers, open sky (no buildings yet), GPS + GLONASS + Galileo + "
      "BeiDou, %.0f s at "
      "%.0f Hz, wls-fde\n",
      a.duration_s,
      1.0 / a.interval_s);
  std::printf("%-4s %8s %8s %12s %12s %10s\n",
              "rx",
              "epochs",
              "solved",
              "h_median_m",
              "h_mean_m",
              "v_mean_m");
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
      std::cerr << "error: " << err << '\n';
      return kExitCantCreate;
    }
    // Read back what was written, exactly as `canyon solve` would.
    const auto obs_read = gnss::ReadRinexObsFile(obs_path);
    const auto nav_read = gnss::ReadRinexNavFile(nav_path);
    if (!obs_read.ok() || !nav_read.ok()) {
      PrintErrors(obs_read.errors);
      PrintErrors(nav_read.errors);
      return kExitSoftware;
    }
    std::printf("%-4s", r.id);
    PrintErrorColumns(SolveAgainstTruth(obs_read.value, nav_read.value, rx.rx_pos_ecef));
  }
  std::printf(
      "files: %s (RINEX 3.04 observation per receiver, demo.nav); solve one with\n"
      "  canyon solve --obs %s/RX1.obs --nav %s\n",
      a.out_dir.c_str(),
      a.out_dir.c_str(),
      nav_path.c_str());
  return kExitOk;
}

}  // namespace

void RegisterDemo(CLI::App& app, CommandRegistry& registry) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* sub = app.add_subcommand(
      "demo",
      "canyon run on the five receivers of the TST experiment in the generated Hong Kong city "
      "(five-receivers.yaml, built in): simulate, predict the error map, position with every "
      "method (ls ... cp-3dma), report the errors");
  auto* out = sub->add_option("--out", args->out_dir, "folder for the outputs (created if needed)")
                   ->capture_default_str();
  AddDeprecatedOption(sub, "--out-dir", "--out", args->out_dir, "canyon demo")->excludes(out);
  sub->add_option("--duration-s", args->duration_s, "span (s; at most the scenario's 600)")
      ->check(CLI::Range(1.0, 86400.0))
      ->capture_default_str();
  sub->add_option("--interval-s", args->interval_s, "epoch interval (s), with --open-sky")
      ->check(CLI::Range(0.05, 3600.0))
      ->capture_default_str();
  sub->add_option("--seed", args->seed, "random seed")->capture_default_str();
  sub->add_option("--threads", args->threads, "threads, 0 = all hardware threads (same output)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_flag("--open-sky", args->open_sky,
                "no city: the five positions under an open sky, GPS + GLONASS + Galileo + BeiDou");
  sub->add_flag("-q,--quiet", args->quiet, "no progress and no summary on stderr");
  sub->final_callback([&registry, args] {
    registry.Set([args] { return args->open_sky ? RunOpenSkyDemo(*args) : RunCityDemo(*args); });
  });
}

}  // namespace canyon::tools
