// Ray-tracing benchmarks: raw Embree against canyon's Scene, line of sight and skymasks, on a
// generated city and on the Munich (Sionna RT, OpenStreetMap) scene of ../shared/data.
//
// Every ray count is reported as a rate counter (rays/s). BM_Overhead times raw rtcOccluded1
// and canyon's calls on the same rays in the same iterations and reports canyon's overhead in
// percent. Skymasks are timed per point (1 thread) and over a grid (ComputeSkymasks, 2 threads).
//
//   build/bench/raytrace_bench                                   # everything
//   build/bench/raytrace_bench --benchmark_filter='Overhead|Skymask'
//   /usr/bin/time -v build/bench/raytrace_bench --benchmark_filter=SkymaskGrid/munich  # memory
#include <embree3/rtcore.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "canyon/citymodels/city_mesh.h"
#include "canyon/citymodels/load.h"
#include "canyon/gnss/constants.h"
#include "canyon/raytrace/los.h"
#include "canyon/raytrace/scene.h"
#include "canyon/raytrace/skymask.h"

namespace {

using namespace canyon;
using Eigen::Vector3d;

// ---------------------------------------------------------------------------------------------
// Scenes.

void AddQuad(citymodels::CityMesh& mesh,
             const Vector3d& a,
             const Vector3d& b,
             const Vector3d& c,
             const Vector3d& d,
             std::int32_t building,
             int tessellation) {
  // A t x t grid of quads over a-b-c-d (bilinear), two triangles each.
  const int t = tessellation;
  auto at = [&](int i, int j) {
    const double u = static_cast<double>(i) / t, v = static_cast<double>(j) / t;
    return Vector3d((1 - v) * ((1 - u) * a + u * b) + v * ((1 - u) * d + u * c));
  };
  for (int i = 0; i < t; ++i) {
    for (int j = 0; j < t; ++j) {
      mesh.AddTriangle(
          at(i, j), at(i + 1, j), at(i + 1, j + 1), building, citymodels::Material::kConcrete);
      mesh.AddTriangle(
          at(i, j), at(i + 1, j + 1), at(i, j + 1), building, citymodels::Material::kConcrete);
    }
  }
}

// blocks x blocks buildings of 30 m x 30 m footprint, 15 m streets, heights 8..80 m from a
// fixed pseudo-random sequence, every face cut into tessellation^2 quads (the same geometry
// with more triangles, to see how time grows with the triangle count), and a ground plane.
citymodels::CityMesh GeneratedCity(int blocks, int tessellation) {
  citymodels::CityMesh mesh;
  mesh.origin = gnss::Geodetic{22.2998 * gnss::kDegToRad, 114.1782 * gnss::kDegToRad, 0.0};
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> height(8.0, 80.0);
  const double pitch = 45.0, size = 30.0;
  const double half = 0.5 * blocks * pitch;
  for (int i = 0; i < blocks; ++i) {
    for (int j = 0; j < blocks; ++j) {
      std::string name = "b";  // appended, not "b" + string: GCC 12 warns on that (-Wrestrict)
      name += std::to_string(i * blocks + j);
      const std::int32_t b = mesh.AddBuilding(name);
      const double x0 = -half + i * pitch + 7.5, y0 = -half + j * pitch + 7.5;
      const double x1 = x0 + size, y1 = y0 + size, z1 = height(rng);
      using V = Vector3d;
      const int t = tessellation;
      AddQuad(mesh, V(x0, y0, 0), V(x0, y0, z1), V(x0, y1, z1), V(x0, y1, 0), b, t);
      AddQuad(mesh, V(x1, y0, 0), V(x1, y1, 0), V(x1, y1, z1), V(x1, y0, z1), b, t);
      AddQuad(mesh, V(x0, y0, 0), V(x1, y0, 0), V(x1, y0, z1), V(x0, y0, z1), b, t);
      AddQuad(mesh, V(x0, y1, 0), V(x0, y1, z1), V(x1, y1, z1), V(x1, y1, 0), b, t);
      AddQuad(mesh, V(x0, y0, z1), V(x1, y0, z1), V(x1, y1, z1), V(x0, y1, z1), b, t);
    }
  }
  const std::int32_t ground = mesh.AddBuilding("ground");
  AddQuad(mesh,
          Vector3d(-half, -half, 0),
          Vector3d(half, -half, 0),
          Vector3d(half, half, 0),
          Vector3d(-half, half, 0),
          ground,
          1);
  return mesh;
}

const std::string kMunich = "munich-osm-mesh/munich.xml";

struct BenchScene {
  std::unique_ptr<raytrace::Scene> scene;
  std::string skip_reason;          // non-empty: the scene is unavailable
  std::vector<Vector3d> receivers;  // random street points at 1.5 m
};

// Random points at 1.5 m above the ground that are outdoors (nothing straight above them),
// inside the central 80 % of the scene's footprint.
std::vector<Vector3d> StreetReceivers(const raytrace::Scene& scene, std::size_t n) {
  const citymodels::Bounds b = scene.mesh().ComputeBounds();
  const Vector3d lo = b.min_enu + 0.1 * b.Size(), hi = b.max_enu - 0.1 * b.Size();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x(lo.x(), hi.x()), y(lo.y(), hi.y());
  std::vector<Vector3d> points;
  while (points.size() < n) {
    raytrace::Ray up;
    up.origin_enu = Vector3d(x(rng), y(rng), b.min_enu.z() + 1.5);
    up.direction_enu = Vector3d::UnitZ();
    if (!scene.Occluded(up)) points.push_back(up.origin_enu);
  }
  return points;
}

const BenchScene& GetScene(const std::string& name) {
  static std::map<std::string, BenchScene> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  BenchScene& s = cache[name];
  citymodels::CityMesh mesh;
  if (name == "munich") {
    const std::string path = std::string(CANYON_SHARED_DATA_DIR) + "/" + kMunich;
    if (!std::filesystem::exists(path)) {
      s.skip_reason = "missing " + path;
      return s;
    }
    citymodels::LoadOptions options;
    // munich-osm-mesh/NOTES.md: origin about 48.1381 N, 11.5761 E; x east, y north, z up.
    options.origin = gnss::Geodetic{48.1381 * gnss::kDegToRad, 11.5761 * gnss::kDegToRad, 520.0};
    auto loaded = citymodels::LoadCityModel(path, options);
    if (!loaded.ok()) {
      s.skip_reason = "cannot load " + path + ": " + loaded.errors.front().ToString();
      return s;
    }
    mesh = std::move(loaded.value);
  } else {
    // "city<blocks>x<tessellation>"
    int blocks = 20, tessellation = 1;
    std::sscanf(name.c_str(), "city%dx%d", &blocks, &tessellation);
    mesh = GeneratedCity(blocks, tessellation);
  }
  std::string error;
  s.scene = raytrace::Scene::Build(mesh, &error);
  if (!s.scene) {
    s.skip_reason = "Scene::Build failed: " + error;
    return s;
  }
  s.receivers = StreetReceivers(*s.scene, 256);
  return s;
}

// The same random rays in every form: receivers in streets, uniform upper-hemisphere
// directions.
struct RaySet {
  std::vector<RTCRay> embree;
  std::vector<raytrace::Ray> canyon;
  std::vector<raytrace::LosQuery> los;
};

RaySet MakeRays(const BenchScene& s, std::size_t n) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> uz(0.0, 1.0), uphi(0.0, 2.0 * gnss::kPi);
  std::uniform_int_distribution<std::size_t> pick(0, s.receivers.size() - 1);
  RaySet set;
  for (std::size_t i = 0; i < n; ++i) {
    const Vector3d& rx = s.receivers[pick(rng)];
    const double z = uz(rng), phi = uphi(rng), r = std::sqrt(1.0 - z * z);
    const Vector3d d(r * std::cos(phi), r * std::sin(phi), z);
    raytrace::Ray ray;
    ray.origin_enu = rx;
    ray.direction_enu = d;
    ray.t_near = 0.01;
    ray.t_far = std::numeric_limits<double>::infinity();
    set.canyon.push_back(ray);
    RTCRay e;
    e.org_x = static_cast<float>(rx.x());
    e.org_y = static_cast<float>(rx.y());
    e.org_z = static_cast<float>(rx.z());
    e.tnear = 0.01f;
    e.dir_x = static_cast<float>(d.x());
    e.dir_y = static_cast<float>(d.y());
    e.dir_z = static_cast<float>(d.z());
    e.time = 0.0f;
    e.tfar = std::numeric_limits<float>::infinity();
    e.mask = 0xFFFFFFFFu;
    e.id = static_cast<unsigned>(i);
    e.flags = 0;
    set.embree.push_back(e);
    // The AzEl of the same direction in the mesh frame (LOS then traces exactly this ray).
    set.los.push_back(raytrace::LosQuery{rx, gnss::AzElFromEnu(d)});
  }
  return set;
}

constexpr std::size_t kRays = 1 << 16;

// Raw Embree, rtcOccluded1 in a loop: the baseline.
std::size_t RawOccluded1(RTCScene scene, const std::vector<RTCRay>& rays) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  std::size_t hits = 0;
  for (const RTCRay& r : rays) {
    RTCRay ray = r;  // rtcOccluded1 overwrites tfar
    rtcOccluded1(scene, &context, &ray);
    hits += ray.tfar < 0.0f;
  }
  return hits;
}

#define CANYON_SCENE_OR_SKIP(state, name)                 \
  const BenchScene& bench_scene = GetScene(name);         \
  if (!bench_scene.scene) {                               \
    state.SkipWithError(bench_scene.skip_reason.c_str()); \
    return;                                               \
  }

void SetRayCounters(benchmark::State& state, std::size_t rays_per_iteration, std::size_t hits) {
  state.counters["rays_per_s"] = benchmark::Counter(
      static_cast<double>(rays_per_iteration) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
  state.counters["occluded_frac"] =
      static_cast<double>(hits) / static_cast<double>(rays_per_iteration);
}

// ---------------------------------------------------------------------------------------------
// Raw Embree: single rays, 16-wide packets, and the 1M stream, on the same rays.

void BM_RawEmbreeOccluded1(benchmark::State& state, const std::string& name) {
  CANYON_SCENE_OR_SKIP(state, name);
  const RaySet rays = MakeRays(bench_scene, kRays);
  const auto scene = static_cast<RTCScene>(bench_scene.scene->native_scene());
  std::size_t hits = 0;
  for (auto _ : state) benchmark::DoNotOptimize(hits = RawOccluded1(scene, rays.embree));
  SetRayCounters(state, kRays, hits);
  state.counters["triangles"] = static_cast<double>(bench_scene.scene->mesh().NumTriangles());
}

void BM_RawEmbreeOccluded16(benchmark::State& state, const std::string& name) {
  CANYON_SCENE_OR_SKIP(state, name);
  const RaySet rays = MakeRays(bench_scene, kRays);
  const auto scene = static_cast<RTCScene>(bench_scene.scene->native_scene());
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  alignas(64) int valid[16];
  for (int& v : valid) v = -1;
  RTCRay16 packet;
  std::size_t hits = 0;
  for (auto _ : state) {
    hits = 0;
    for (std::size_t b = 0; b < kRays; b += 16) {
      for (int i = 0; i < 16; ++i) {
        const RTCRay& r = rays.embree[b + static_cast<std::size_t>(i)];
        packet.org_x[i] = r.org_x;
        packet.org_y[i] = r.org_y;
        packet.org_z[i] = r.org_z;
        packet.tnear[i] = r.tnear;
        packet.dir_x[i] = r.dir_x;
        packet.dir_y[i] = r.dir_y;
        packet.dir_z[i] = r.dir_z;
        packet.time[i] = 0.0f;
        packet.tfar[i] = r.tfar;
        packet.mask[i] = r.mask;
        packet.id[i] = r.id;
        packet.flags[i] = 0;
      }
      rtcOccluded16(valid, scene, &context, &packet);
      for (int i = 0; i < 16; ++i) hits += packet.tfar[i] < 0.0f;
    }
    benchmark::DoNotOptimize(hits);
  }
  SetRayCounters(state, kRays, hits);
}

void BM_RawEmbreeOccluded1M(benchmark::State& state, const std::string& name) {
  CANYON_SCENE_OR_SKIP(state, name);
  const RaySet rays = MakeRays(bench_scene, kRays);
  const auto scene = static_cast<RTCScene>(bench_scene.scene->native_scene());
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  std::vector<RTCRay> stream = rays.embree;
  std::size_t hits = 0;
  for (auto _ : state) {
    // Streams of 256 rays (Embree packetises them internally).
    for (std::size_t i = 0; i < kRays; ++i) stream[i].tfar = rays.embree[i].tfar;
    for (std::size_t b = 0; b < kRays; b += 256) {
      rtcOccluded1M(scene, &context, stream.data() + b, 256, sizeof(RTCRay));
    }
    hits = 0;
    for (const RTCRay& r : stream) hits += r.tfar < 0.0f;
    benchmark::DoNotOptimize(hits);
  }
  SetRayCounters(state, kRays, hits);
}

// ---------------------------------------------------------------------------------------------
// canyon: Scene::Occluded, Scene::OccludedBatch, IsLineOfSight, LineOfSightBatch.

void BM_SceneOccluded(benchmark::State& state, const std::string& name) {
  CANYON_SCENE_OR_SKIP(state, name);
  const RaySet rays = MakeRays(bench_scene, kRays);
  std::size_t hits = 0;
  for (auto _ : state) {
    hits = 0;
    for (const raytrace::Ray& r : rays.canyon) hits += bench_scene.scene->Occluded(r);
    benchmark::DoNotOptimize(hits);
  }
  SetRayCounters(state, kRays, hits);
}

void BM_SceneOccludedBatch(benchmark::State& state, const std::string& name) {
  CANYON_SCENE_OR_SKIP(state, name);
  const RaySet rays = MakeRays(bench_scene, kRays);
  std::vector<std::uint8_t> out(kRays);
  std::size_t hits = 0;
  for (auto _ : state) {
    bench_scene.scene->OccludedBatch(rays.canyon, out);
    hits = 0;
    for (std::uint8_t o : out) hits += o;
    benchmark::DoNotOptimize(hits);
  }
  SetRayCounters(state, kRays, hits);
}

void BM_SceneIntersect(benchmark::State& state, const std::string& name) {
  CANYON_SCENE_OR_SKIP(state, name);
  const RaySet rays = MakeRays(bench_scene, kRays);
  std::size_t hits = 0;
  for (auto _ : state) {
    hits = 0;
    for (const raytrace::Ray& r : rays.canyon) hits += bench_scene.scene->Intersect(r).has_value();
    benchmark::DoNotOptimize(hits);
  }
  SetRayCounters(state, kRays, hits);
}

void BM_IsLineOfSight(benchmark::State& state, const std::string& name) {
  CANYON_SCENE_OR_SKIP(state, name);
  const RaySet rays = MakeRays(bench_scene, kRays);
  raytrace::LosOptions options;
  options.horizon = raytrace::AzElHorizon::kMesh;  // the same rays as the raw baseline
  std::size_t hits = 0;
  for (auto _ : state) {
    hits = 0;
    for (const raytrace::LosQuery& q : rays.los) {
      hits += !raytrace::IsLineOfSight(*bench_scene.scene, q.rx_enu, q.sat, options);
    }
    benchmark::DoNotOptimize(hits);
  }
  SetRayCounters(state, kRays, hits);
}

void BM_LineOfSightBatch(benchmark::State& state, const std::string& name) {
  CANYON_SCENE_OR_SKIP(state, name);
  const RaySet rays = MakeRays(bench_scene, kRays);
  std::vector<std::uint8_t> los(kRays);
  std::size_t hits = 0;
  for (auto _ : state) {
    raytrace::LineOfSightBatch(*bench_scene.scene, rays.los, los);
    hits = 0;
    for (std::uint8_t v : los) hits += v == 0;
    benchmark::DoNotOptimize(hits);
  }
  SetRayCounters(state, kRays, hits);
}

// Raw rtcOccluded1 and canyon's calls timed on the same rays in the same iterations, so the
// overhead is measured under the same cache and clock conditions; the order of the loops
// alternates between iterations so neither profits from running second. Counters: rays/s of
// each and canyon's overhead in percent of the matching raw time:
//  - occluded: Scene::Occluded (double Ray in, bool out) against raw rtcOccluded1 on
//    precomputed float rays;
//  - los: IsLineOfSight from an AzEl (mesh horizon) against raw Embree given the same AzEl,
//    i.e. computing the float direction with sin/cos itself (what a raw-Embree caller writes),
//    and, for reference, against the precomputed rays (los_vs_precomputed);
//  - los_rx_horizon: the default IsLineOfSight (AzEl in the receiver's horizon, rotated into
//    the mesh frame) against the same raw AzEl baseline;
//  - los_along: IsLineOfSightAlong (a mesh-frame direction, no trigonometry) against the
//    precomputed rays;
//  - batch: LineOfSightBatch (AzEl in) against raw rtcOccluded1M streams of the precomputed
//    rays, and against the raw AzEl loop (batch_vs_raw_azel).
void BM_Overhead(benchmark::State& state, const std::string& name) {
  CANYON_SCENE_OR_SKIP(state, name);
  const RaySet rays = MakeRays(bench_scene, kRays);
  const raytrace::Scene& scene = *bench_scene.scene;
  const auto native = static_cast<RTCScene>(scene.native_scene());
  raytrace::LosOptions mesh_horizon;
  mesh_horizon.horizon = raytrace::AzElHorizon::kMesh;
  std::vector<RTCRay> stream = rays.embree;
  std::vector<std::uint8_t> los(kRays);
  using Clock = std::chrono::steady_clock;
  enum { kRaw, kRawAzEl, kRawStream, kOccluded, kLos, kLosRx, kLosAlong, kBatch, kCount };
  double seconds[kCount] = {};
  std::size_t check = 0;
  auto run = [&](int which) {
    const auto t0 = Clock::now();
    switch (which) {
      case kRaw:
        check += RawOccluded1(native, rays.embree);
        break;
      case kRawAzEl: {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        for (std::size_t i = 0; i < kRays; ++i) {
          const gnss::AzEl& a = rays.los[i].sat;
          const double ce = std::cos(a.elevation_rad);
          RTCRay ray = rays.embree[i];
          ray.dir_x = static_cast<float>(ce * std::sin(a.azimuth_rad));
          ray.dir_y = static_cast<float>(ce * std::cos(a.azimuth_rad));
          ray.dir_z = static_cast<float>(std::sin(a.elevation_rad));
          rtcOccluded1(native, &context, &ray);
          check += ray.tfar < 0.0f;
        }
        break;
      }
      case kRawStream: {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        for (std::size_t i = 0; i < kRays; ++i) stream[i].tfar = rays.embree[i].tfar;
        for (std::size_t b = 0; b < kRays; b += 256) {
          rtcOccluded1M(native, &context, stream.data() + b, 256, sizeof(RTCRay));
        }
        for (const RTCRay& r : stream) check += r.tfar < 0.0f;
        break;
      }
      case kOccluded:
        for (const raytrace::Ray& r : rays.canyon) check += scene.Occluded(r);
        break;
      case kLos:
        for (const raytrace::LosQuery& q : rays.los) {
          check += !raytrace::IsLineOfSight(scene, q.rx_enu, q.sat, mesh_horizon);
        }
        break;
      case kLosRx:
        for (const raytrace::LosQuery& q : rays.los) {
          check += !raytrace::IsLineOfSight(scene, q.rx_enu, q.sat);
        }
        break;
      case kLosAlong:
        for (const raytrace::Ray& r : rays.canyon) {
          check +=
              !raytrace::IsLineOfSightAlong(scene, r.origin_enu, r.direction_enu, mesh_horizon);
        }
        break;
      case kBatch:
        raytrace::LineOfSightBatch(scene, rays.los, los, mesh_horizon);
        for (std::uint8_t v : los) check += v == 0;
        break;
    }
    seconds[which] += std::chrono::duration<double>(Clock::now() - t0).count();
  };
  bool forward = true;
  for (auto _ : state) {
    for (int k = 0; k < kCount; ++k) run(forward ? k : kCount - 1 - k);
    forward = !forward;
  }
  benchmark::DoNotOptimize(check);
  const double n = static_cast<double>(kRays) * static_cast<double>(state.iterations());
  auto pct = [&](int canyon, int raw) { return 100.0 * (seconds[canyon] / seconds[raw] - 1.0); };
  state.counters["raw_rays_per_s"] = n / seconds[kRaw];
  state.counters["raw_azel_rays_per_s"] = n / seconds[kRawAzEl];
  state.counters["raw_stream_rays_per_s"] = n / seconds[kRawStream];
  state.counters["occluded_rays_per_s"] = n / seconds[kOccluded];
  state.counters["los_rays_per_s"] = n / seconds[kLos];
  state.counters["los_rx_horizon_rays_per_s"] = n / seconds[kLosRx];
  state.counters["los_along_rays_per_s"] = n / seconds[kLosAlong];
  state.counters["batch_rays_per_s"] = n / seconds[kBatch];
  state.counters["los_along_overhead_pct"] = pct(kLosAlong, kRaw);
  state.counters["batch_vs_raw_azel_pct"] = pct(kBatch, kRawAzEl);
  state.counters["occluded_overhead_pct"] = pct(kOccluded, kRaw);
  state.counters["los_overhead_pct"] = pct(kLos, kRawAzEl);
  state.counters["los_vs_precomputed_pct"] = pct(kLos, kRaw);
  state.counters["los_rx_horizon_overhead_pct"] = pct(kLosRx, kRawAzEl);
  state.counters["batch_overhead_pct"] = pct(kBatch, kRawStream);
}

// ---------------------------------------------------------------------------------------------
// Skymasks: 1 deg azimuth step, 0.1 deg resolution unless the arguments say otherwise.

raytrace::SkymaskOptions SkymaskOptionsFor(int search, int packets) {
  raytrace::SkymaskOptions o;
  o.search =
      search == 0 ? raytrace::SkymaskSearch::kBracketed : raytrace::SkymaskSearch::kBisection;
  o.packets = packets != 0;
  return o;
}

// One point at a time on one thread. Args: search (0 bracketed, 1 bisection), packets (0/1).
void BM_Skymask(benchmark::State& state, const std::string& name) {
  CANYON_SCENE_OR_SKIP(state, name);
  const raytrace::SkymaskOptions options =
      SkymaskOptionsFor(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  std::uint64_t rays = 0, masks = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const raytrace::Skymask m = raytrace::ComputeSkymask(
        *bench_scene.scene, bench_scene.receivers[i++ % bench_scene.receivers.size()], options);
    rays += m.rays_traced;
    ++masks;
    benchmark::DoNotOptimize(m.elevation_rad.data());
  }
  state.counters["skymasks_per_s"] =
      benchmark::Counter(static_cast<double>(masks), benchmark::Counter::kIsRate);
  state.counters["rays_per_s"] =
      benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
  state.counters["rays_per_skymask"] = static_cast<double>(rays) / static_cast<double>(masks);
}

// ComputeSkymasks over a 16 x 16 grid at 2 m spacing around a street point, 1.5 m above the
// ground; Args: threads, search, packets. Real time, so the rate is per wall-clock second.
void BM_SkymaskGrid(benchmark::State& state, const std::string& name) {
  CANYON_SCENE_OR_SKIP(state, name);
  const int threads = static_cast<int>(state.range(0));
  const raytrace::SkymaskOptions options =
      SkymaskOptionsFor(static_cast<int>(state.range(1)), static_cast<int>(state.range(2)));
  std::vector<Vector3d> points;
  // Grid points among the street receivers: 256 random street points, in scan order of a
  // 2 m grid around each of 8 receivers (so packets get spatially coherent neighbours).
  for (std::size_t r = 0; r < 8; ++r) {
    const Vector3d& c = bench_scene.receivers[r];
    for (int j = 0; j < 8; ++j) {
      for (int i = 0; i < 8; ++i) points.push_back(c + Vector3d(2.0 * (i - 4), 2.0 * (j - 4), 0.0));
    }
  }
  std::uint64_t rays = 0, masks = 0;
  for (auto _ : state) {
    const std::vector<raytrace::Skymask> result =
        raytrace::ComputeSkymasks(*bench_scene.scene, points, options, threads);
    for (const raytrace::Skymask& m : result) rays += m.rays_traced;
    masks += result.size();
    benchmark::DoNotOptimize(result.data());
  }
  state.counters["skymasks_per_s"] =
      benchmark::Counter(static_cast<double>(masks), benchmark::Counter::kIsRate);
  state.counters["rays_per_s"] =
      benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
  state.counters["rays_per_skymask"] = static_cast<double>(rays) / static_cast<double>(masks);
}

// BVH build time against the triangle count.
void BM_SceneBuild(benchmark::State& state, const std::string& name) {
  citymodels::CityMesh mesh;
  if (name == "munich") {
    const BenchScene& s = GetScene("munich");
    if (!s.scene) {
      state.SkipWithError(s.skip_reason.c_str());
      return;
    }
    mesh = s.scene->mesh();
  } else {
    int blocks = 20, tessellation = 1;
    std::sscanf(name.c_str(), "city%dx%d", &blocks, &tessellation);
    mesh = GeneratedCity(blocks, tessellation);
  }
  for (auto _ : state) {
    std::string error;
    auto scene = raytrace::Scene::Build(mesh, &error);
    benchmark::DoNotOptimize(scene.get());
  }
  state.counters["triangles"] = static_cast<double>(mesh.NumTriangles());
}

// Scenes: the Munich scene (38,938 triangles), a 20 x 20 generated city (4,002 triangles), and
// the same city with every face cut into 4 x 4 and 16 x 16 quads (64,002 and 1,024,002).
const std::vector<std::string> kScenes = {"munich", "city20x1", "city20x4", "city20x16"};

void RegisterAll() {
  for (const std::string& s : kScenes) {
    benchmark::RegisterBenchmark(("BM_RawEmbreeOccluded1/" + s).c_str(), BM_RawEmbreeOccluded1, s);
    benchmark::RegisterBenchmark(
        ("BM_RawEmbreeOccluded16/" + s).c_str(), BM_RawEmbreeOccluded16, s);
    benchmark::RegisterBenchmark(
        ("BM_RawEmbreeOccluded1M/" + s).c_str(), BM_RawEmbreeOccluded1M, s);
    benchmark::RegisterBenchmark(("BM_SceneOccluded/" + s).c_str(), BM_SceneOccluded, s);
    benchmark::RegisterBenchmark(("BM_SceneOccludedBatch/" + s).c_str(), BM_SceneOccludedBatch, s);
    benchmark::RegisterBenchmark(("BM_SceneIntersect/" + s).c_str(), BM_SceneIntersect, s);
    benchmark::RegisterBenchmark(("BM_IsLineOfSight/" + s).c_str(), BM_IsLineOfSight, s);
    benchmark::RegisterBenchmark(("BM_LineOfSightBatch/" + s).c_str(), BM_LineOfSightBatch, s);
    benchmark::RegisterBenchmark(("BM_Overhead/" + s).c_str(), BM_Overhead, s)->MinTime(1.0);
    benchmark::RegisterBenchmark(("BM_Skymask/" + s).c_str(), BM_Skymask, s)
        ->ArgNames({"bisection", "packets"})
        ->Args({0, 1})
        ->Args({0, 0})
        ->Args({1, 1})
        ->Args({1, 0})
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_SkymaskGrid/" + s).c_str(), BM_SkymaskGrid, s)
        ->ArgNames({"threads", "bisection", "packets"})
        ->Args({2, 0, 1})
        ->Args({2, 0, 0})
        ->Args({1, 0, 1})
        ->Args({2, 1, 1})
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("BM_SceneBuild/" + s).c_str(), BM_SceneBuild, s)
        ->Unit(benchmark::kMillisecond);
  }
}

}  // namespace

int main(int argc, char** argv) {
  RegisterAll();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
