// Measurement-simulator benchmarks: sim::Simulate on the five-receivers scenario
// (scenarios/files/five-receivers.yaml: five static u-blox M8T, GPS + GLONASS, 600 s at 1 Hz,
// in the generated "hongkong" city), how its cost grows with the receivers, the epochs and the
// propagation models, and the costs around it (city generation, scene, facet and edge sets,
// synthetic ephemerides, output files).
//
// The scenario is prepared once (scenarios::PrepareScenario) and shared by every case; each
// iteration is one whole sim::Simulate call. Simulation cases report receiver-epochs per second
// of wall time (`rx_epochs_per_s`, a rate counter; every case runs on real time, since the
// simulator starts its own threads) and the size of the result held in memory (`result_MB`:
// observations, truth and labels, from the vectors' capacities).
//
//   build/bench/sim_bench                                           # everything (~70 s)
//   build/bench/sim_bench --benchmark_filter=FiveReceivers         # the headline figure
//   build/bench/sim_bench --benchmark_filter='Receivers|Epochs'    # growth
//   /usr/bin/time -v build/tools/canyon simulate scenarios/files/five-receivers.yaml
//       --out /tmp/five --threads 2 -q                              # wall time and peak memory
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_scenarios.h"

#include "canyon/citymodels/generator.h"
#include "canyon/gnss/orbit.h"
#include "canyon/raytrace/diffraction.h"
#include "canyon/raytrace/edges.h"
#include "canyon/raytrace/facets.h"
#include "canyon/raytrace/los.h"
#include "canyon/raytrace/reflection.h"
#include "canyon/raytrace/scene.h"
#include "canyon/scenarios/runner.h"
#include "canyon/scenarios/scenario.h"
#include "canyon/sim/constellation.h"
#include "canyon/sim/correlator.h"
#include "canyon/sim/generator.h"
#include "canyon/sim/outputs.h"
#include "canyon/sim/propagation.h"

namespace {

using namespace canyon;
using bench::FiveReceivers;
using bench::ScenarioPath;

// Bytes the result holds (vector capacities; the header strings and small members left out).
std::size_t ResultBytes(const sim::SimulationResult& result) {
  std::size_t bytes = 0;
  for (const sim::ReceiverRun& run : result.receivers) {
    bytes += run.labels.capacity() * sizeof(sim::SatelliteLabel);
    bytes += run.truth.capacity() * sizeof(sim::ReceiverTruth);
    bytes += run.obs.epochs.capacity() * sizeof(gnss::ObsEpoch);
    for (const gnss::ObsEpoch& e : run.obs.epochs) {
      bytes += e.sats.capacity() * sizeof(gnss::SatObservation);
      for (const gnss::SatObservation& s : e.sats) {
        bytes += s.values.capacity() * sizeof(gnss::ObsValue);
      }
    }
  }
  return bytes;
}

// n receivers from the scenario's five: receiver i stands at the point of receiver i mod 5
// (so 10 receivers are the five points twice, with their own ids, clocks and noise).
std::vector<sim::ReceiverSetup> Receivers(const scenarios::PreparedScenario& p, int n) {
  std::vector<sim::ReceiverSetup> out;
  for (int i = 0; i < n; ++i) {
    sim::ReceiverSetup rx = p.receivers[static_cast<std::size_t>(i) % p.receivers.size()];
    if (i >= static_cast<int>(p.receivers.size())) rx.id.append(1, '-').append(std::to_string(i));
    out.push_back(std::move(rx));
  }
  return out;
}

// Which propagation a case traces (the model switches and the sets given to Simulate).
enum Propagation : int {
  kOpenSky = 0,        // no city: CityPropagation{}
  kLosOnly = 1,        // the city's line of sight; no reflections, no diffraction
  kReflections = 2,    // + single reflections
  kDiffraction = 3,    // + UTD diffraction: the scenario's own models
  kDoubleBounces = 4,  // + double reflections
};
const char* kPropagationNames[] = {
    "open-sky", "los-only", "reflections", "reflections+diffraction", "double-bounces"};

struct Case {
  std::vector<sim::ReceiverSetup> receivers;
  sim::CityPropagation city;
  sim::SimulationOptions options;
};

Case MakeCase(const scenarios::PreparedScenario& p,
              int num_receivers,
              double duration_s,
              int threads,
              Propagation propagation) {
  Case c;
  c.receivers = Receivers(p, num_receivers);
  c.options = p.options;
  c.options.duration_s = duration_s;
  c.options.threads = threads;
  c.city = p.city();
  sim::ModelSwitches& m = c.options.models;
  switch (propagation) {
    case kOpenSky:
      c.city = sim::CityPropagation{};
      break;
    case kLosOnly:
      m.reflections = m.double_reflections = m.diffraction = false;
      c.city.facets = nullptr;
      c.city.edges = nullptr;
      break;
    case kReflections:
      m.double_reflections = m.diffraction = false;
      c.city.edges = nullptr;
      break;
    case kDiffraction:
      break;
    case kDoubleBounces:
      m.double_reflections = true;
      break;
  }
  return c;
}

void RunSimulation(benchmark::State& state, const Case& c) {
  std::size_t receiver_epochs = 0, bytes = 0, labels = 0, tracked = 0;
  for (auto _ : state) {
    sim::SimulationResult result =
        sim::Simulate(c.receivers, FiveReceivers()->nav, c.city, c.options);
    receiver_epochs = result.receiver_epochs;
    state.PauseTiming();
    bytes = ResultBytes(result);
    labels = tracked = 0;
    for (const sim::ReceiverRun& run : result.receivers) {
      labels += run.labels.size();
      for (const sim::SatelliteLabel& l : run.labels) tracked += l.tracked ? 1 : 0;
    }
    benchmark::DoNotOptimize(result);
    result = {};  // freed outside the timed region
    state.ResumeTiming();
  }
  state.counters["rx_epochs_per_s"] = benchmark::Counter(
      static_cast<double>(receiver_epochs) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
  state.counters["rx_epochs"] = static_cast<double>(receiver_epochs);
  state.counters["labels"] = static_cast<double>(labels);
  state.counters["tracked"] = static_cast<double>(tracked);
  state.counters["result_MB"] = static_cast<double>(bytes) / 1e6;
}

// ---------------------------------------------------------------------------------------------
// (a) The scenario as written: five receivers, 600 s, on 1 and 2 threads.

void BM_FiveReceivers(benchmark::State& state) {
  const scenarios::PreparedScenario* p = FiveReceivers();
  if (p == nullptr) return state.SkipWithError("five-receivers.yaml could not be prepared");
  const Case c = MakeCase(*p,
                          static_cast<int>(p->receivers.size()),
                          p->options.duration_s,
                          static_cast<int>(state.range(0)),
                          kDiffraction);
  RunSimulation(state, c);
}
BENCHMARK(BM_FiveReceivers)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

// ---------------------------------------------------------------------------------------------
// (b) Growth: receivers (120 s, 2 threads), epochs (one receiver, 1 thread), and the
// propagation models (five receivers, 120 s, 1 thread; double bounces over 60 s).

void BM_Receivers(benchmark::State& state) {
  const scenarios::PreparedScenario* p = FiveReceivers();
  if (p == nullptr) return state.SkipWithError("five-receivers.yaml could not be prepared");
  RunSimulation(state,
                MakeCase(*p,
                         static_cast<int>(state.range(0)),
                         120.0,
                         static_cast<int>(state.range(1)),
                         kDiffraction));
}
BENCHMARK(BM_Receivers)
    ->ArgNames({"receivers", "threads"})
    ->Args({1, 2})
    ->Args({2, 2})
    ->Args({5, 2})
    ->Args({10, 2})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_Epochs(benchmark::State& state) {
  const scenarios::PreparedScenario* p = FiveReceivers();
  if (p == nullptr) return state.SkipWithError("five-receivers.yaml could not be prepared");
  RunSimulation(state, MakeCase(*p, 1, static_cast<double>(state.range(0)), 1, kDiffraction));
}
BENCHMARK(BM_Epochs)
    ->ArgName("duration_s")
    ->Arg(60)
    ->Arg(150)
    ->Arg(300)
    ->Arg(600)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_Propagation(benchmark::State& state) {
  const scenarios::PreparedScenario* p = FiveReceivers();
  if (p == nullptr) return state.SkipWithError("five-receivers.yaml could not be prepared");
  const auto propagation = static_cast<Propagation>(state.range(0));
  state.SetLabel(kPropagationNames[propagation]);
  const double duration_s = propagation == kDoubleBounces ? 60.0 : 120.0;
  RunSimulation(state, MakeCase(*p, 5, duration_s, 1, propagation));
}
BENCHMARK(BM_Propagation)
    ->ArgName("model")
    ->DenseRange(kOpenSky, kDoubleBounces)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// ---------------------------------------------------------------------------------------------
// The pieces of one satellite at one receiver and epoch (generator.cc, SimulateGeometry), on
// the receiver-satellite pairs of the scenario: its five receivers every 60 s over the 600 s,
// every satellite above the mask (blocked ones included). Counters are per pair (`pairs_per_s`)
// or per ray (`rays_per_s`); a receiver-epoch has ~16 pairs.

struct Pair {
  Eigen::Vector3d rx_enu;
  gnss::AzEl azel;
  sim::SignalSpec signal;
  bool los = false;
  std::vector<raytrace::ReflectionPath> reflections;
  std::vector<raytrace::DiffractionPath> diffractions;
  std::vector<sim::Ray> rays;  // direct (if LOS), reflections, diffractions, as the generator
};

const std::vector<Pair>* Pairs() {
  static const std::vector<Pair>* pairs = [] {
    const scenarios::PreparedScenario* p = FiveReceivers();
    if (p == nullptr) return static_cast<const std::vector<Pair>*>(nullptr);
    sim::SimulationOptions o = p->options;
    o.interval_s = 60.0;
    o.threads = 2;
    const sim::SimulationResult r = sim::Simulate(p->receivers, p->nav, p->city(), o);
    const gnss::LocalEnuFrame frame(p->mesh->origin);
    raytrace::ReflectionOptions reflection = o.reflection;
    reflection.max_order = 1;
    const sim::ReceiverModel& model = p->receivers.front().model;
    auto* out = new std::vector<Pair>;
    for (const sim::ReceiverRun& run : r.receivers) {
      for (const sim::SatelliteLabel& l : run.labels) {
        Pair pair;
        pair.rx_enu = frame.EnuFromEcef(run.truth[l.epoch].pos_ecef);
        pair.azel = l.azel;
        const int k = gnss::GlonassFrequencyNumber(p->nav, l.sat).value_or(0);
        pair.signal = sim::SimulatedSignal(l.sat.constellation, k);
        pair.los = raytrace::IsLineOfSight(*p->scene, pair.rx_enu, pair.azel, reflection.los);
        pair.reflections =
            raytrace::FindReflections(*p->scene, *p->facets, pair.rx_enu, pair.azel, reflection);
        pair.diffractions =
            raytrace::FindDiffractions(*p->scene, *p->edges, pair.rx_enu, pair.azel, o.diffraction);
        if (pair.los) pair.rays.push_back(sim::DirectRay());
        for (const auto& path : pair.reflections) {
          pair.rays.push_back(sim::ReflectionRay(
              path, pair.signal.carrier_hz, pair.azel.elevation_rad, model.antenna, o.propagation));
        }
        for (const auto& path : pair.diffractions) {
          pair.rays.push_back(sim::DiffractionRay(
              path, pair.signal.carrier_hz, pair.azel.elevation_rad, model.antenna, o.propagation));
        }
        out->push_back(std::move(pair));
      }
    }
    return static_cast<const std::vector<Pair>*>(out);
  }();
  return pairs;
}

void SetPairCounters(benchmark::State& state,
                     const std::vector<Pair>& pairs,
                     std::size_t count,
                     const char* per_pair_name) {
  state.counters["pairs_per_s"] = benchmark::Counter(
      static_cast<double>(pairs.size()) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
  state.counters["pairs"] = static_cast<double>(pairs.size());
  state.counters[per_pair_name] =
      static_cast<double>(count) / static_cast<double>(std::max<std::size_t>(pairs.size(), 1));
}

void BM_TraceLineOfSight(benchmark::State& state) {
  const std::vector<Pair>* pairs = Pairs();
  if (pairs == nullptr) return state.SkipWithError("five-receivers.yaml could not be prepared");
  const scenarios::PreparedScenario& p = *FiveReceivers();
  std::size_t clear = 0;
  for (auto _ : state) {
    clear = 0;
    for (const Pair& pair : *pairs) {
      clear += raytrace::IsLineOfSight(*p.scene, pair.rx_enu, pair.azel, p.options.reflection.los);
    }
    benchmark::DoNotOptimize(clear);
  }
  SetPairCounters(state, *pairs, clear, "los_fraction");
}
BENCHMARK(BM_TraceLineOfSight)->Unit(benchmark::kMillisecond);

void BM_TraceReflections(benchmark::State& state) {
  const std::vector<Pair>* pairs = Pairs();
  if (pairs == nullptr) return state.SkipWithError("five-receivers.yaml could not be prepared");
  const scenarios::PreparedScenario& p = *FiveReceivers();
  raytrace::ReflectionOptions options = p.options.reflection;
  options.max_order = static_cast<int>(state.range(0));
  std::size_t paths = 0;
  for (auto _ : state) {
    paths = 0;
    for (const Pair& pair : *pairs) {
      paths +=
          raytrace::FindReflections(*p.scene, *p.facets, pair.rx_enu, pair.azel, options).size();
    }
  }
  SetPairCounters(state, *pairs, paths, "paths_per_pair");
}
BENCHMARK(BM_TraceReflections)->ArgName("max_order")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_TraceDiffractions(benchmark::State& state) {
  const std::vector<Pair>* pairs = Pairs();
  if (pairs == nullptr) return state.SkipWithError("five-receivers.yaml could not be prepared");
  const scenarios::PreparedScenario& p = *FiveReceivers();
  std::size_t paths = 0;
  for (auto _ : state) {
    paths = 0;
    for (const Pair& pair : *pairs) {
      paths += raytrace::FindDiffractions(
                   *p.scene, *p.edges, pair.rx_enu, pair.azel, p.options.diffraction)
                   .size();
    }
  }
  SetPairCounters(state, *pairs, paths, "paths_per_pair");
}
BENCHMARK(BM_TraceDiffractions)->Unit(benchmark::kMillisecond);

// The complex amplitudes of the traced paths: polarimetric Fresnel reflection and UTD
// diffraction, each through the M8T antenna.
void BM_RayAmplitudes(benchmark::State& state) {
  const std::vector<Pair>* pairs = Pairs();
  if (pairs == nullptr) return state.SkipWithError("five-receivers.yaml could not be prepared");
  const scenarios::PreparedScenario& p = *FiveReceivers();
  const sim::AntennaModel& antenna = p.receivers.front().model.antenna;
  const bool diffraction = state.range(0) != 0;
  state.SetLabel(diffraction ? "utd-diffraction" : "fresnel-reflection");
  std::size_t rays = 0;
  for (auto _ : state) {
    rays = 0;
    for (const Pair& pair : *pairs) {
      if (diffraction) {
        for (const auto& path : pair.diffractions) {
          benchmark::DoNotOptimize(sim::DiffractionRay(path,
                                                       pair.signal.carrier_hz,
                                                       pair.azel.elevation_rad,
                                                       antenna,
                                                       p.options.propagation));
          ++rays;
        }
      } else {
        for (const auto& path : pair.reflections) {
          benchmark::DoNotOptimize(sim::ReflectionRay(path,
                                                      pair.signal.carrier_hz,
                                                      pair.azel.elevation_rad,
                                                      antenna,
                                                      p.options.propagation));
          ++rays;
        }
      }
    }
  }
  state.counters["rays_per_s"] =
      benchmark::Counter(static_cast<double>(rays) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
  state.counters["rays"] = static_cast<double>(rays);
}
BENCHMARK(BM_RayAmplitudes)->ArgName("diffraction")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The correlator model (CombineRays) over every pair's rays, with the M8T's own combination
// (the two shortest rays, coherently) and with every ray.
void BM_CombineRays(benchmark::State& state) {
  const std::vector<Pair>* pairs = Pairs();
  if (pairs == nullptr) return state.SkipWithError("five-receivers.yaml could not be prepared");
  sim::CorrelatorOptions correlator = FiveReceivers()->receivers.front().model.correlator;
  correlator.combination = static_cast<sim::RayCombination>(state.range(0));
  state.SetLabel(std::string(sim::ToString(correlator.combination)));
  std::size_t rays = 0;
  for (auto _ : state) {
    rays = 0;
    for (const Pair& pair : *pairs) {
      if (pair.rays.empty()) continue;
      benchmark::DoNotOptimize(sim::CombineRays(pair.rays, pair.signal, correlator));
      rays += pair.rays.size();
    }
  }
  SetPairCounters(state, *pairs, rays, "rays_per_pair");
}
BENCHMARK(BM_CombineRays)
    ->ArgName("combination")
    ->Arg(static_cast<int>(sim::RayCombination::kCoherentShortest))
    ->Arg(static_cast<int>(sim::RayCombination::kCoherentAll))
    ->Arg(static_cast<int>(sim::RayCombination::kPowerSum))
    ->Unit(benchmark::kMillisecond);

// ---------------------------------------------------------------------------------------------
// (c) Around the simulation: what PrepareScenario does, piece by piece, and the output files.

void BM_PrepareScenario(benchmark::State& state) {
  auto scenario = scenarios::LoadScenarioFile(ScenarioPath("five-receivers.yaml"));
  if (!scenario.ok()) return state.SkipWithError("five-receivers.yaml does not load");
  for (auto _ : state) {
    auto p = scenarios::PrepareScenario(scenario.value);
    benchmark::DoNotOptimize(p);
  }
}
BENCHMARK(BM_PrepareScenario)->Unit(benchmark::kMillisecond);

void BM_LoadScenarioFile(benchmark::State& state) {
  const std::string path = ScenarioPath("five-receivers.yaml");
  for (auto _ : state) {
    auto scenario = scenarios::LoadScenarioFile(path);
    benchmark::DoNotOptimize(scenario);
  }
}
BENCHMARK(BM_LoadScenarioFile)->Unit(benchmark::kMicrosecond);

// The generator options of the scenario's city (as scenarios/src/runner.cc builds them).
citymodels::GeneratorOptions ScenarioCityOptions(const scenarios::Scenario& s) {
  citymodels::GeneratorOptions g =
      citymodels::GeneratorPreset(*citymodels::CityPresetFromString(s.city.preset));
  g.origin = *s.city.origin;
  g.seed = s.city.seed;
  if (s.city.size_m) g.size_m = *s.city.size_m;
  return g;
}

void BM_GenerateCity(benchmark::State& state) {
  const scenarios::PreparedScenario* p = FiveReceivers();
  if (p == nullptr) return state.SkipWithError("five-receivers.yaml could not be prepared");
  const citymodels::GeneratorOptions g = ScenarioCityOptions(p->scenario);
  std::size_t triangles = 0;
  for (auto _ : state) {
    citymodels::CityMesh mesh = citymodels::GenerateCity(g);
    triangles = mesh.triangles.size();
    benchmark::DoNotOptimize(mesh);
  }
  state.counters["triangles"] = static_cast<double>(triangles);
}
BENCHMARK(BM_GenerateCity)->Unit(benchmark::kMillisecond);

void BM_BuildScene(benchmark::State& state) {
  const scenarios::PreparedScenario* p = FiveReceivers();
  if (p == nullptr) return state.SkipWithError("five-receivers.yaml could not be prepared");
  for (auto _ : state) {
    std::string error;
    auto scene = raytrace::Scene::Build(*p->mesh, &error);
    benchmark::DoNotOptimize(scene);
  }
}
BENCHMARK(BM_BuildScene)->Unit(benchmark::kMillisecond);

void BM_BuildFacets(benchmark::State& state) {
  const scenarios::PreparedScenario* p = FiveReceivers();
  if (p == nullptr) return state.SkipWithError("five-receivers.yaml could not be prepared");
  std::size_t facets = 0;
  for (auto _ : state) {
    raytrace::FacetSet set = raytrace::FacetSet::Build(*p->mesh);
    facets = set.facets().size();
    benchmark::DoNotOptimize(set);
  }
  state.counters["facets"] = static_cast<double>(facets);
}
BENCHMARK(BM_BuildFacets)->Unit(benchmark::kMillisecond);

void BM_BuildEdges(benchmark::State& state) {
  const scenarios::PreparedScenario* p = FiveReceivers();
  if (p == nullptr) return state.SkipWithError("five-receivers.yaml could not be prepared");
  std::size_t edges = 0;
  for (auto _ : state) {
    raytrace::EdgeSet set = raytrace::EdgeSet::Build(*p->scene);
    edges = set.edges.size();
    benchmark::DoNotOptimize(set);
  }
  state.counters["edges"] = static_cast<double>(edges);
}
BENCHMARK(BM_BuildEdges)->Unit(benchmark::kMillisecond);

void BM_SynthesizeNav(benchmark::State& state) {
  const scenarios::PreparedScenario* p = FiveReceivers();
  if (p == nullptr) return state.SkipWithError("five-receivers.yaml could not be prepared");
  sim::SyntheticNavOptions o;
  o.toe = p->options.start;
  o.end = p->options.start + p->options.duration_s;
  o.seed = p->scenario.seed;
  for (auto _ : state) {
    gnss::NavData nav = sim::SynthesizeNavData(p->options.systems, o);
    benchmark::DoNotOptimize(nav);
  }
}
BENCHMARK(BM_SynthesizeNav)->Unit(benchmark::kMicrosecond);

// All output files of the full five-receiver run (simulated once, outside the timing), into a
// temporary folder removed afterwards.
void BM_WriteOutputs(benchmark::State& state) {
  const scenarios::PreparedScenario* p = FiveReceivers();
  if (p == nullptr) return state.SkipWithError("five-receivers.yaml could not be prepared");
  sim::SimulationOptions options = p->options;
  options.threads = 2;
  const sim::SimulationResult result = sim::Simulate(p->receivers, p->nav, p->city(), options);
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("canyon-sim-bench-" + std::to_string(getpid()));
  sim::OutputOptions out;
  out.building_names = p->mesh->building_names;
  std::uintmax_t bytes = 0;
  for (auto _ : state) {
    sim::OutputFiles files;
    if (const std::string err =
            sim::WriteSimulationOutputs(result, p->nav, options.start, dir.string(), out, &files);
        !err.empty()) {
      state.SkipWithError(err.c_str());
      break;
    }
    state.PauseTiming();
    bytes = 0;
    for (const auto& f : files.observation_paths) bytes += fs::file_size(f);
    for (const auto& f : {files.navigation_path, files.truth_path, files.labels_path}) {
      bytes += fs::file_size(f);
    }
    state.ResumeTiming();
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes) * state.iterations());
  state.counters["files_MB"] = static_cast<double>(bytes) / 1e6;
}
BENCHMARK(BM_WriteOutputs)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
