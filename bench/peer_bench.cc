// canyon solve against RTKLIB's rnx2rtkp on the same files, both as whole processes (start-up,
// parsing, positioning, writing), in one run: wall time and peak resident memory of each, and
// their ratios as counters. rnx2rtkp runs single mode with the broadcast ionosphere and
// Saastamoinen (`-p 0` plus the same models canyon applies).

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include "child_run.h"
#include "shared_datasets.h"

namespace {

std::string Shared(const std::string& rel) {
  return std::string(CANYON_SHARED_DATA_DIR) + "/" + rel;
}

void BM_CanyonVsRtklib(benchmark::State& state,
                       const std::string& obs_rel,
                       const std::vector<std::string>& nav_rel,
                       int rtklib_navsys) {
  if (!std::filesystem::exists(Shared(obs_rel)) || !std::filesystem::exists("/usr/bin/rnx2rtkp")) {
    state.SkipWithError("real data or rnx2rtkp missing");
    return;
  }
  const auto dir = std::filesystem::temp_directory_path() / "canyon-peer-bench";
  std::filesystem::create_directories(dir);
  const std::string conf = (dir / "single.conf").string();
  {
    std::ofstream f(conf);
    f << "pos1-posmode=single\npos1-frequency=l1\npos1-elmask=15\npos1-ionoopt=brdc\n"
         "pos1-tropopt=saas\npos1-posopt5=on\npos1-navsys="
      << rtklib_navsys << "\n";
  }
  std::vector<std::string> canyon = {CANYON_BINARY,
                                     "solve",
                                     "-q",
                                     "--obs",
                                     Shared(obs_rel),
                                     "--out",
                                     (dir / "canyon.pos").string()};
  std::vector<std::string> rtklib = {
      "/usr/bin/rnx2rtkp", "-k", conf, "-o", (dir / "rtklib.pos").string(), Shared(obs_rel)};
  for (const auto& n : nav_rel) {
    canyon.push_back("--nav");
    canyon.push_back(Shared(n));
    rtklib.push_back(Shared(n));
  }
  double canyon_s = 0.0, rtklib_s = 0.0;
  long canyon_kb = 0, rtklib_kb = 0;
  for (auto _ : state) {
    const canyon::bench::RunStats c = canyon::bench::Run(canyon);
    const canyon::bench::RunStats r = canyon::bench::Run(rtklib);
    if (c.status != 0 || r.status != 0) {
      state.SkipWithError("a run failed");
      return;
    }
    canyon_s += c.wall_s;
    rtklib_s += r.wall_s;
    canyon_kb = std::max(canyon_kb, c.max_rss_kb);
    rtklib_kb = std::max(rtklib_kb, r.max_rss_kb);
    state.SetIterationTime(c.wall_s);
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["canyon_ms"] = 1e3 * canyon_s / n;
  state.counters["rtklib_ms"] = 1e3 * rtklib_s / n;
  state.counters["time_ratio"] = canyon_s / rtklib_s;
  state.counters["canyon_peak_MiB"] = static_cast<double>(canyon_kb) / 1024.0;
  state.counters["rtklib_peak_MiB"] = static_cast<double>(rtklib_kb) / 1024.0;
}

BENCHMARK_CAPTURE(BM_CanyonVsRtklib,
                  slac_gps,
                  canyon::testing::kSlacObs,
                  std::vector<std::string>{canyon::testing::kSlacNav},
                  1)
    ->UseManualTime()
    ->Iterations(20)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CanyonVsRtklib,
                  geonet_gps,
                  canyon::testing::kGeonet0759Obs,
                  std::vector<std::string>{canyon::testing::kGeonet0759Nav},
                  1)
    ->UseManualTime()
    ->Iterations(20)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(
    BM_CanyonVsRtklib, hk_all_systems, canyon::testing::kHkTstObs, canyon::testing::kHkTstNavs, 61)
    ->UseManualTime()
    ->Iterations(10)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
