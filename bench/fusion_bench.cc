// The factor graphs of fusion/ on real files, on one core: fgo per epoch in its sliding window
// (against the window's length, with and without the marginal covariance), fgo's batch over
// a whole drive, and sdm-fgo per epoch with a city model. Every case reports ms_per_epoch and
// realtime_x, the rate it keeps against the file's own (10 Hz for fgo, 1 Hz for sdm-fgo: the
// issue's goals) — realtime_x > 1 is faster than real time.
// Real files come from ../shared/data; cases whose files are missing are skipped.
#include <chrono>
#include <filesystem>
#include <memory>

#include <benchmark/benchmark.h>

#include "canyon/citymodels/load.h"
#include "canyon/fusion/gnss_graph.h"
#include "canyon/fusion/sdm_graph.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/rinex_obs.h"
#include "canyon/raytrace/scene.h"
#include "drive_truth.h"
#include "shared_datasets.h"

namespace {

using namespace canyon;

std::string Shared(const std::string& rel) {
  return std::string(CANYON_SHARED_DATA_DIR) + "/" + rel;
}

struct Recording {
  bool ok = false;
  gnss::ObsData obs;
  gnss::NavData nav;
  std::vector<std::pair<gnss::GpsTime, std::vector<gnss::CodeMeasurement>>> epochs;
};

// Loaded once per file.
const Recording& Load(const std::string& obs_rel, const std::vector<std::string>& nav_rel) {
  static std::map<std::string, std::unique_ptr<Recording>> cache;
  auto& slot = cache[obs_rel];
  if (slot) return *slot;
  slot = std::make_unique<Recording>();
  if (!std::filesystem::exists(Shared(obs_rel))) return *slot;
  auto obs = gnss::ReadRinexObsFile(Shared(obs_rel));
  std::vector<std::string> navs;
  for (const auto& n : nav_rel) navs.push_back(Shared(n));
  auto nav = gnss::ReadRinexNavFiles(navs);
  if (!obs.ok() || !nav.ok()) return *slot;
  slot->obs = std::move(obs.value);
  slot->nav = std::move(nav.value);
  const auto prefs = gnss::SignalPreferences::SingleFrequencyDefaults();
  for (const auto& e : slot->obs.epochs) {
    if (!e.IsObservation() || !e.has_time) continue;
    slot->epochs.emplace_back(e.time, gnss::ExtractCodeMeasurements(slot->obs.header, e, prefs));
  }
  slot->ok = true;
  return *slot;
}

const Recording& Berlin() { return Load(testing::kBerlinObs, testing::kBerlinNavs); }
const Recording& Kowloon() { return Load(testing::kKowloonObs, testing::kKowloonNavs); }

void Report(benchmark::State& state, double seconds, std::size_t epochs, double rate_hz) {
  const double per_epoch = seconds / static_cast<double>(epochs);
  state.counters["ms_per_epoch"] = per_epoch * 1e3;
  state.counters["realtime_x"] = 1.0 / (per_epoch * rate_hz);
  state.counters["epochs"] = static_cast<double>(epochs);
}

// fgo's window over the whole Berlin drive (5 Hz), epoch by epoch, as the live server runs it.
void BM_FgoWindowBerlin(benchmark::State& state) {
  const Recording& r = Berlin();
  if (!r.ok) return state.SkipWithError("missing the Berlin drive in ../shared/data");
  fusion::FgoOptions o;
  o.mode = fusion::FgoMode::kWindow;
  o.window_s = static_cast<double>(state.range(0));
  o.covariance = state.range(1) != 0;
  double seconds = 0.0;
  for (auto _ : state) {
    fusion::FgoSolver solver(o);
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& [t, m] : r.epochs) benchmark::DoNotOptimize(solver.AddEpoch(t, m, r.nav));
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  Report(state, seconds / static_cast<double>(state.iterations()), r.epochs.size(), 10.0);
}
BENCHMARK(BM_FgoWindowBerlin)
    ->ArgNames({"window_s", "covariance"})
    ->Args({10, 0})
    ->Args({30, 0})
    ->Args({60, 0})
    ->Args({30, 1})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

// fgo's batch: every epoch of a drive in one graph (with the covariances of every epoch).
void BM_FgoBatch(benchmark::State& state, const Recording& (*recording)(), double rate_hz) {
  const Recording& r = recording();
  if (!r.ok) return state.SkipWithError("missing the drive in ../shared/data");
  fusion::FgoOptions o;
  o.mode = fusion::FgoMode::kBatch;
  o.covariance = state.range(0) != 0;
  double seconds = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(fusion::SolveObservationsFgo(
        o, r.obs, r.nav, gnss::SignalPreferences::SingleFrequencyDefaults()));
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  Report(state, seconds / static_cast<double>(state.iterations()), r.epochs.size(), rate_hz);
}
BENCHMARK_CAPTURE(BM_FgoBatch, berlin, &Berlin, 10.0)
    ->ArgNames({"covariance"})
    ->Arg(0)
    ->Arg(1)
    ->Iterations(1)
    ->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_FgoBatch, kowloon, &Kowloon, 10.0)
    ->ArgNames({"covariance"})
    ->Arg(1)
    ->Iterations(3)
    ->Unit(benchmark::kMillisecond);

// sdm-fgo's window epoch by epoch on the HK TST F9P file with the PolyU model (1 Hz), the
// first 300 epochs: the tracker's shadow matching, the two windows (with and without the
// position factors) and the C/N0 calibration.
void BM_SdmFgoWindowHkTst(benchmark::State& state) {
  const Recording& r = Load(testing::kHkTstObs, testing::kHkTstNavs);
  const std::string model = Shared("hk-tst-model/tst_enu.obj");
  if (!r.ok || !std::filesystem::exists(model)) {
    return state.SkipWithError("missing the HK TST file or model in ../shared/data");
  }
  citymodels::LoadOptions load;
  load.origin = gnss::Geodetic{22.2998 * gnss::kDegToRad, 114.1782 * gnss::kDegToRad, 0.0};
  const auto mesh = citymodels::LoadCityModel(model, load);
  std::string error;
  const auto scene = raytrace::Scene::Build(mesh.value, &error);
  fusion::SdmFgoOptions o;
  o.fgo.mode = fusion::FgoMode::kWindow;
  o.fgo.window_s = static_cast<double>(state.range(0));
  o.tracker.sdm.height_above_ground_m = 4.89;
  o.tracker.sdm.grid.threads = 1;
  const std::size_t n = std::min<std::size_t>(300, r.epochs.size());
  double seconds = 0.0;
  for (auto _ : state) {
    fusion::SdmFgoSolver solver(*scene, o);
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < n; ++k) {
      benchmark::DoNotOptimize(solver.AddEpoch(r.epochs[k].first, r.epochs[k].second, r.nav));
    }
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  Report(state, seconds / static_cast<double>(state.iterations()), n, 1.0);
}
BENCHMARK(BM_SdmFgoWindowHkTst)
    ->ArgNames({"window_s"})
    ->Arg(10)
    ->Arg(30)
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
