// Predicted error map benchmarks (aiding/errormap.h): a 500 m x 500 m map at 2 m spacing
// (250 x 250 = 62,500 points) at one epoch over the city of scenarios/files/five-receivers.yaml
// (generated "hongkong", 4,308 triangles; GPS + GLONASS synthesized ephemerides, u-blox M8T),
// and, in the same run, raw Embree (rtcOccluded1) casting as many rays on the same scene with
// the same number of threads.
//
// Each case is one whole aiding::ComputeErrorMap call (Iterations(1), real time: the map starts
// its own threads). Counters: points_per_s; map_rays_per_s, the Embree rays the map traced
// (raytrace::RaysTracedOnThisThread: line of sight, reflection and diffraction legs, the
// inside-building test) per second of the map's wall time; raw_rays_per_s, rtcOccluded1 on
// the same number of rays, split over the same threads; ray_share, the fraction of the map's
// time those rays take in raw Embree (the rest is the simulator's and SPP's own work). The raw
// rays are the map's line-of-sight rays: from every outdoor grid point towards every satellite
// above the 5 deg mask, cycled until the count is reached (reflection and diffraction legs are
// shorter, finite segments, so raw Embree on them would be a little faster still).
//
//   build/bench/errormap_bench                                   # all cases (~75 s)
//   build/bench/errormap_bench --benchmark_filter='diffraction:0'
//   /usr/bin/time -v build/tools/canyon errormap --scenario scenarios/files/five-receivers.yaml
//       --area -250 -250 250 250 --spacing-m 2 --threads 2 --out /tmp/em   # peak memory
#include <embree3/rtcore.h>
#include <malloc.h>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_scenarios.h"

#include "canyon/aiding/errormap.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/orbit.h"
#include "canyon/parallel/parallel_for.h"
#include "canyon/raytrace/scene.h"
#include "canyon/scenarios/runner.h"
#include "canyon/scenarios/scenario.h"

namespace {

using namespace canyon;
using bench::FiveReceivers;

// The map's line-of-sight rays as raw Embree rays: every outdoor point towards every satellite
// above the mask at the epoch (directions in the origin's horizon: < 0.003 deg off within 250 m).
std::vector<RTCRay> LineOfSightRays(const aiding::ErrorMap& map,
                                    const gnss::NavData& nav,
                                    const gnss::GpsTime& t,
                                    const std::array<bool, gnss::kNumConstellations>& systems,
                                    double mask_rad) {
  const gnss::LocalEnuFrame frame(map.origin);
  std::vector<Eigen::Vector3d> directions;
  gnss::EphemerisSelectionOptions selection;
  selection.require_healthy = false;
  const auto add = [&](const gnss::SatId& sat) {
    if (!systems[gnss::Index(sat.constellation)]) return;
    const auto state = gnss::BroadcastSatState(nav, sat, t, selection);
    if (!state) return;
    const gnss::AzEl azel = gnss::AzElFromEcef(frame.origin_ecef(), state->pos_ecef);
    if (azel.elevation_rad >= mask_rad) directions.push_back(gnss::EnuUnitFromAzEl(azel));
  };
  for (const auto& [sat, list] : nav.kepler) add(sat);
  for (const auto& [sat, list] : nav.glonass) add(sat);
  std::vector<RTCRay> rays;
  for (int row = map.row_begin; row < map.row_end; ++row) {
    for (int col = 0; col < map.grid.NumCols(); ++col) {
      if (map.At(row, col)->state == aiding::PointState::kInsideBuilding) continue;
      const Eigen::Vector3d p =
          frame.EnuFromEcef(gnss::EcefFromGeodetic(map.PointGeodetic(row, col)));
      for (const Eigen::Vector3d& d : directions) {
        RTCRay r{};
        r.org_x = static_cast<float>(p.x());
        r.org_y = static_cast<float>(p.y());
        r.org_z = static_cast<float>(p.z());
        r.dir_x = static_cast<float>(d.x());
        r.dir_y = static_cast<float>(d.y());
        r.dir_z = static_cast<float>(d.z());
        r.tnear = 0.01f;
        r.tfar = std::numeric_limits<float>::infinity();
        r.mask = 0xFFFFFFFFu;
        rays.push_back(r);
      }
    }
  }
  return rays;
}

// rtcOccluded1 on `count` rays (the set cycled) split over `threads` threads; wall seconds.
double RawOccluded(RTCScene scene,
                   const std::vector<RTCRay>& rays,
                   std::uint64_t count,
                   int threads,
                   std::uint64_t* occluded) {
  std::vector<std::uint64_t> hits(static_cast<std::size_t>(threads), 0);
  const auto work = [&](int t) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    const std::uint64_t begin = count * static_cast<std::uint64_t>(t) / threads;
    const std::uint64_t end = count * static_cast<std::uint64_t>(t + 1) / threads;
    std::uint64_t h = 0;
    for (std::uint64_t i = begin; i < end; ++i) {
      RTCRay ray = rays[i % rays.size()];  // rtcOccluded1 overwrites tfar
      rtcOccluded1(scene, &context, &ray);
      h += ray.tfar < 0.0f;
    }
    hits[static_cast<std::size_t>(t)] = h;
  };
  const auto t0 = std::chrono::steady_clock::now();
  parallel::ParallelFor(static_cast<std::size_t>(threads), threads,
                        [&](std::size_t t) { work(static_cast<int>(t)); });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  *occluded = 0;
  for (const std::uint64_t h : hits) *occluded += h;
  return seconds;
}

// Args: diffraction (0/1), threads.
void BM_ErrorMap500m(benchmark::State& state) {
  const scenarios::PreparedScenario* p = FiveReceivers();
  if (p == nullptr) {
    state.SkipWithError("five-receivers.yaml could not be prepared");
    return;
  }
  // As `canyon errormap` does (errormap_command.cc, KeepFreedMemory): glibc keeps the memory
  // the batches free instead of unmapping and faulting it in again.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  aiding::ErrorMapOptions o;
  o.origin = p->mesh->origin;
  o.grid = aiding::ErrorMapGrid{-250.0, -250.0, 250.0, 250.0, 2.0};
  o.start = p->options.start;
  o.systems = p->options.systems;
  o.receiver = p->receivers.front().model;
  o.elevation_mask_rad = p->options.elevation_mask_rad;
  o.models.diffraction = state.range(0) != 0;
  o.threads = static_cast<int>(state.range(1));
  aiding::ErrorMapResult r;
  for (auto _ : state) {
    r = aiding::ComputeErrorMap(o, p->nav, p->city());
    benchmark::DoNotOptimize(r.map.points.data());
  }
  const aiding::ErrorMapStats& s = r.stats;
  const std::vector<RTCRay> rays =
      LineOfSightRays(r.map, p->nav, o.start, o.systems, o.elevation_mask_rad);
  std::uint64_t occluded = 0;
  const double raw_s = RawOccluded(
      static_cast<RTCScene>(p->scene->native_scene()), rays, s.rays, o.threads, &occluded);
  const double map_rays_per_s = static_cast<double>(s.rays) / s.seconds;
  const double raw_rays_per_s = static_cast<double>(s.rays) / raw_s;
  state.counters["points"] = static_cast<double>(s.points);
  state.counters["points_per_s"] = static_cast<double>(s.points) / s.seconds;
  state.counters["map_s"] = s.seconds;
  state.counters["rays"] = static_cast<double>(s.rays);
  state.counters["map_rays_per_s"] = map_rays_per_s;
  state.counters["raw_rays_per_s"] = raw_rays_per_s;
  state.counters["raw_s"] = raw_s;
  state.counters["ray_share"] = raw_s / s.seconds;
  state.counters["inside"] = static_cast<double>(s.inside_building);
  state.counters["fix"] = static_cast<double>(s.fixed);
  state.counters["no_fix"] = static_cast<double>(s.no_fix);
  std::printf(
      "errormap 500 m x 500 m at 2 m, diffraction %s, %d thread(s): %zu points in %.2f s (%.0f "
      "points/s; %zu inside, %zu fix, %zu no fix); %.3g rays, map %.3g rays/s; raw rtcOccluded1 "
      "%.3g rays/s (%.2f s, %.0f %% occluded): the rays are %.1f %% of the map's time\n",
      o.models.diffraction ? "on" : "off",
      o.threads,
      s.points,
      s.seconds,
      static_cast<double>(s.points) / s.seconds,
      s.inside_building,
      s.fixed,
      s.no_fix,
      static_cast<double>(s.rays),
      map_rays_per_s,
      raw_rays_per_s,
      raw_s,
      100.0 * static_cast<double>(occluded) /
          static_cast<double>(std::max<std::uint64_t>(s.rays, 1)),
      100.0 * raw_s / s.seconds);
}
BENCHMARK(BM_ErrorMap500m)
    ->ArgNames({"diffraction", "threads"})
    ->Args({0, 1})
    ->Args({0, 2})
    ->Args({1, 2})
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
