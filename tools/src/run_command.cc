// canyon run SCENARIO --out DIR: the scenario's receivers simulated (or read from their
// recordings), the predicted error map, every method of the collaborative solver epoch by
// epoch, and the errors against the truth (run_command.h; docs/cli.md, "canyon run").
#include "run_command.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "canyon/aiding/errormap_io.h"
#include "canyon/collab/collaborative.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/measurement.h"
#include "canyon/scenarios/runner.h"
#include "collab_setup.h"
#include "commands.h"
#include "errormap_files.h"
#include "report.h"
#include "run_errormap.h"
#include "run_figures.h"

namespace canyon::tools {
namespace {

namespace fs = std::filesystem;

// Epochs of different receivers whose time tags differ by at most this are the same epoch
// (collab::CollabOptions::dd.max_epoch_offset_s by default).
constexpr double kSameEpoch_s = 0.05;

struct RunCliArgs {
  bool strict = false;  // --strict (AddInputOptions)
  std::string scenario_path;
  std::string methods;  // "": RunArgs::methods' default
  std::string layer_one = "auto";
  RunArgs run;
};

std::string MethodList() {
  std::string s;
  for (const RunMethod m : kAllRunMethods) s += (s.empty() ? "" : ", ") + std::string(ToString(m));
  return s;
}

// "ls,sdm" -> the methods in the given order, each once; "" or the usage message in *usage.
std::vector<RunMethod> ParseMethods(const std::string& list, std::string* usage) {
  std::vector<RunMethod> out;
  std::istringstream in(list);
  for (std::string name; std::getline(in, name, ',');) {
    const auto m = RunMethodFromString(name);
    if (!m) {
      *usage = "--methods: unknown method '" + name + "' (expected a comma-separated list of " +
               MethodList() + ")";
      return {};
    }
    if (std::find(out.begin(), out.end(), *m) == out.end()) out.push_back(*m);
  }
  if (out.empty()) *usage = "--methods: expected at least one of " + MethodList();
  return out;
}

// One receiver's epoch in the run: which receiver, which epoch of its observations.
struct EpochRef {
  gnss::GpsTime time;
  std::size_t receiver = 0;
  std::size_t epoch = 0;
};

// The receivers' observation epochs grouped by time: sorted by time tag, a group takes the
// epochs within kSameEpoch_s of its first, one per receiver.
std::vector<std::vector<EpochRef>> GroupEpochs(const std::vector<const gnss::ObsData*>& obs) {
  std::vector<EpochRef> all;
  for (std::size_t r = 0; r < obs.size(); ++r) {
    for (std::size_t e = 0; e < obs[r]->epochs.size(); ++e) {
      const gnss::ObsEpoch& epoch = obs[r]->epochs[e];
      if (epoch.has_time && epoch.IsObservation()) all.push_back({epoch.time, r, e});
    }
  }
  std::stable_sort(all.begin(), all.end(), [](const EpochRef& a, const EpochRef& b) {
    return a.time < b.time || (a.time == b.time && a.receiver < b.receiver);
  });
  std::vector<std::vector<EpochRef>> groups;
  for (const EpochRef& ref : all) {
    const bool joins = !groups.empty() && ref.time - groups.back().front().time <= kSameEpoch_s &&
                       std::none_of(groups.back().begin(),
                                    groups.back().end(),
                                    [&](const EpochRef& g) { return g.receiver == ref.receiver; });
    if (!joins) groups.emplace_back();
    groups.back().push_back(ref);
  }
  // Within a group, the scenario's receiver order (the solver's results follow its inputs).
  for (auto& g : groups) {
    std::sort(g.begin(), g.end(), [](const EpochRef& a, const EpochRef& b) {
      return a.receiver < b.receiver;
    });
  }
  return groups;
}

// The epoch's wls-fde solution carrying another method's position (as aiding::AidedEpoch does
// for sdm): its clocks, satellites and covariance are the wls-fde fix's.
gnss::SppSolution WithPosition(const gnss::SppSolution& wls_fde,
                               const Eigen::Vector3d& pos_ecef,
                               const gnss::GpsTime& time) {
  gnss::SppSolution s = wls_fde;
  s.rx_pos_ecef = pos_ecef;
  s.time = time;
  if (!gnss::HasPosition(s.status)) s.status = gnss::SppStatus::kConverged;
  return s;
}

void Record(const collab::ReceiverEpochResult& r, ReceiverOutcome& out) {
  auto& sol = out.solutions;
  if (gnss::HasPosition(r.ls.status)) sol[Index(RunMethod::kLs)].push_back(r.ls);
  const gnss::SppSolution& wls_fde = r.aided.initial;
  if (gnss::HasPosition(wls_fde.status)) sol[Index(RunMethod::kWlsFde)].push_back(wls_fde);
  if (r.sdm_pos_ecef) {
    sol[Index(RunMethod::kSdm)].push_back(WithPosition(wls_fde, *r.sdm_pos_ecef, r.rx_time));
  }
  if (gnss::HasPosition(r.aided.solution.status)) {
    sol[Index(RunMethod::kSdmNeWls)].push_back(r.aided.solution);
  }
  if (const gnss::SppSolution* fgo = r.fgo()) sol[Index(RunMethod::kFgo)].push_back(*fgo);
  if (const gnss::SppSolution* sdm_fgo = r.sdm_fgo()) {
    sol[Index(RunMethod::kSdmFgo)].push_back(*sdm_fgo);
  }
  if (r.cp_dd2cc.status != collab::CollabStatus::kNoFix) {
    sol[Index(RunMethod::kCpDd2cc)].push_back(
        WithPosition(wls_fde, r.cp_dd2cc.pos_ecef, r.rx_time));
  }
  if (r.cp_3dma.status != collab::CollabStatus::kNoFix) {
    sol[Index(RunMethod::kCp3dma)].push_back(WithPosition(wls_fde, r.cp_3dma.pos_ecef, r.rx_time));
  }
  EpochClass& c = out.epoch_classes.emplace_back();
  c.time = r.rx_time;
  c.layer_one = r.layer_one;
  c.predicted_class = r.predicted_class;
  c.predicted_error_m = r.predicted_error_m;
  c.cp_3dma = r.cp_3dma.status;
  if (gnss::HasPosition(r.ls.status)) c.ls_ecef = r.ls.rx_pos_ecef;
  c.layer_one_ecef = r.layer_one_pos_ecef;
  if (r.cp_3dma.status != collab::CollabStatus::kNoFix) c.cp_3dma_ecef = r.cp_3dma.pos_ecef;
  ++out.predicted_class_epochs[static_cast<std::size_t>(r.predicted_class)];
  if (std::isfinite(r.predicted_error_m)) out.predicted_errors_m.push_back(r.predicted_error_m);
  if (r.cp_3dma.status == collab::CollabStatus::kCorrected) ++out.corrected_epochs;
  if (r.cp_3dma.status == collab::CollabStatus::kNoHelper) {
    ++out.no_helper_epochs;
    if (r.cp_3dma.helpers.empty())
      ++out.helper_refusals["no candidate (no receiver predicted good)"];
  }
  for (const collab::HelperContribution& h : r.cp_3dma.helpers) {
    if (h.used) {
      ++out.helper_epochs[h.helper_id];
    } else if (!h.note.empty()) {
      // The reason without its numbers and details, so that epochs add up.
      std::string reason = h.note.substr(0, h.note.find(" ("));
      if (reason.rfind("disagrees", 0) == 0) reason = "disagrees with the other candidates";
      ++out.helper_refusals[reason];
    }
  }
}

std::string SystemNames(const std::array<bool, gnss::kNumConstellations>& systems) {
  static const char* kNames[] = {"GPS", "GLONASS", "Galileo", "BeiDou", "QZSS", "SBAS", "NavIC"};
  std::string s;
  for (std::size_t i = 0; i < systems.size(); ++i) {
    if (systems[i]) s += (s.empty() ? "" : " + ") + std::string(kNames[i]);
  }
  return s;
}

std::string CityText(const scenarios::Scenario& s) {
  char buf[300];
  switch (s.city.source) {
    case scenarios::CitySpec::Source::kNone:
      return "none: open sky (the 3D-aided methods use an empty scene: every satellite visible "
             "everywhere)";
    case scenarios::CitySpec::Source::kFile:
      return "model file `" + s.city.path + "`";
    case scenarios::CitySpec::Source::kGenerated:
      std::snprintf(
          buf,
          sizeof buf,
          "generated %s city (seed %llu%s)",
          s.city.preset.c_str(),
          static_cast<unsigned long long>(s.city.seed),
          s.city.size_m
              ? (", " + std::to_string(static_cast<long long>(*s.city.size_m)) + " m").c_str()
              : "");
      return buf;
  }
  return "";
}

int WriteFailed(std::string_view command, const std::string& what) {
  std::cerr << "error: " << what << ": cannot write\n" << command << ": outputs not written\n";
  return kExitCantCreate;
}

// Every receiver's observations (its recording, or its simulation in `sim`, whose receivers
// are the prepared scenario's simulated ones in order) and truth.
std::vector<ReceiverOutcome> Outcomes(const scenarios::PreparedScenario& p,
                                      const sim::SimulationResult& sim,
                                      std::vector<const gnss::ObsData*>& obs) {
  const std::size_t n = p.scenario.receivers.size();
  std::vector<ReceiverOutcome> outcomes(n);
  obs.assign(n, nullptr);
  for (std::size_t i = 0, k = 0; i < n; ++i) {
    const scenarios::ReceiverSpec& spec = p.scenario.receivers[i];
    const sim::ReceiverMotion& motion = p.receivers[i].motion;
    ReceiverOutcome& out = outcomes[i];
    out.id = spec.id;
    out.description = spec.description;
    out.recorded = spec.recorded();
    std::map<std::int64_t, Eigen::Vector3d> truth_by_ms;
    if (!p.recorded[i]) {
      const sim::ReceiverRun& r = sim.receivers[k++];
      obs[i] = &r.obs;
      for (const sim::ReceiverTruth& t : r.truth) {
        truth_by_ms.emplace(MillisecondKey(t.time), t.pos_ecef);
      }
      out.truth = Truth::PerEpoch(std::move(truth_by_ms));
    } else {
      obs[i] = &*p.recorded[i];
      if (motion.is_static()) {
        out.truth = Truth::Static(motion.StateAt(0.0).pos_ecef);
      } else {  // a recording along a trajectory: its point at each epoch
        for (const gnss::ObsEpoch& e : obs[i]->epochs) {
          truth_by_ms.emplace(MillisecondKey(e.time),
                              motion.StateAt(e.time - p.options.start).pos_ecef);
        }
        out.truth = Truth::PerEpoch(std::move(truth_by_ms));
      }
    }
    out.epochs = static_cast<std::size_t>(
        std::count_if(obs[i]->epochs.begin(), obs[i]->epochs.end(), [](const gnss::ObsEpoch& e) {
          return e.has_time && e.IsObservation();
        }));
  }
  return outcomes;
}

// Every epoch group through the solver, each result recorded in its receiver's outcome.
void SolveAll(collab::CollaborativeSolver& solver,
              const std::vector<std::vector<EpochRef>>& groups,
              const std::vector<const gnss::ObsData*>& obs,
              const gnss::NavData& nav,
              Progress& progress,
              std::vector<ReceiverOutcome>& outcomes) {
  const gnss::SignalPreferences prefs = gnss::SignalPreferences::SingleFrequencyDefaults();
  std::vector<collab::ReceiverEpochInput> inputs;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    inputs.clear();
    for (const EpochRef& ref : groups[g]) {
      const gnss::ObsData& o = *obs[ref.receiver];
      const gnss::ObsEpoch& e = o.epochs[ref.epoch];
      inputs.push_back(
          {outcomes[ref.receiver].id, e.time, gnss::ExtractCodeMeasurements(o.header, e, prefs)});
    }
    const std::vector<collab::ReceiverEpochResult> results = solver.SolveEpoch(inputs, nav);
    for (std::size_t j = 0; j < results.size(); ++j) {
      Record(results[j], outcomes[groups[g][j].receiver]);
    }
    progress.Update(g + 1, groups.size());
  }
  progress.Finish();
}

// What report.md says about the run besides the tables.
RunDescription Describe(const scenarios::PreparedScenario& p,
                        const std::string& name,
                        std::size_t groups,
                        std::size_t simulated,
                        const std::string& map_text,
                        const collab::CollabOptions& co) {
  RunDescription d;
  d.scenario_name = p.scenario.name;
  d.scenario_description = p.scenario.description;
  d.scenario_path = name;
  char span[160];
  std::snprintf(span,
                sizeof span,
                "%s GPST + %g s, every %g s (%zu epoch groups)",
                gnss::FormatCivil(gnss::CivilFromGpsTime(p.options.start), 0).c_str(),
                p.options.duration_s,
                p.options.interval_s,
                groups);
  d.span = span;
  if (p.scenario.time.from_observations) d.span += "; the span of the recordings";
  d.systems = SystemNames(p.options.systems);
  d.city = CityText(p.scenario);
  const std::size_t n = p.scenario.receivers.size();
  d.receivers = std::to_string(n) + " (" + std::to_string(simulated) + " simulated, " +
                std::to_string(n - simulated) + " recorded)";
  d.map = map_text;
  std::vector<std::string> ids;
  for (const scenarios::ReceiverSpec& r : p.scenario.receivers) ids.push_back(r.id);
  d.layer_one = LayerOneText(co, ids);
  d.has_sim_folder = simulated > 0;
  if (!p.mesh) {
    d.notes.push_back(
        "open sky: shadow matching scores every candidate alike (nothing blocks a satellite), "
        "sdm-ne-wls excludes nothing");
  }
  return d;
}

// results.csv, the .pos files, the figures, the map (errormap.csv and `map_json` as
// errormap.json, the folder `canyon errormap` writes, so that `--errormap DIR` takes this run's
// map) and report.md; kExitOk or the exit code.
int WriteOutputs(const std::string& dir,
                 const scenarios::PreparedScenario& p,
                 const std::vector<ReceiverOutcome>& outcomes,
                 const std::vector<ReceiverSummary>& summaries,
                 const std::vector<RunMethod>& methods,
                 const aiding::ErrorMap& map,
                 const std::string& map_json,
                 const RunDescription& description,
                 const std::string& cmd) {
  const auto file = [&](const char* name) { return (fs::path(dir) / name).string(); };
  std::ofstream results;
  if (!OpenOutput(file("results.csv"), results)) return kExitCantCreate;
  WriteResultsCsv(results, summaries);
  results.close();
  if (!results) return WriteFailed(cmd, file("results.csv"));
  std::ofstream epochs;
  if (!OpenOutput(file("epochs.csv"), epochs)) return kExitCantCreate;
  WriteEpochsCsv(epochs, summaries, map.thresholds);
  epochs.close();
  if (!epochs) return WriteFailed(cmd, file("epochs.csv"));
  const std::vector<std::string> info = {
      std::string("program   : canyon ") + CANYON_VERSION + " run",
      "scenario  : " + description.scenario_path};
  if (const std::string failed = WritePosFiles(dir, outcomes, methods, info); !failed.empty()) {
    return WriteFailed(cmd, failed);
  }
  if (const std::string e = WriteReceiverFigures(dir, summaries); !e.empty()) {
    return WriteFailed(cmd, e);
  }
  std::ofstream csv;
  if (!OpenOutput(file("errormap.csv"), csv)) return kExitCantCreate;
  aiding::WriteErrorMapCsv(csv, map);
  csv.close();
  if (!csv) return WriteFailed(cmd, file("errormap.csv"));
  std::ofstream json;
  if (!OpenOutput(file("errormap.json"), json)) return kExitCantCreate;
  json << map_json;
  json.close();
  if (!json) return WriteFailed(cmd, file("errormap.json"));
  std::vector<MapMarker> markers;
  for (const sim::ReceiverSetup& rx : p.receivers) {
    markers.push_back({rx.id, gnss::GeodeticFromEcef(rx.motion.StateAt(0.0).pos_ecef)});
  }
  if (const std::string e = WriteMapFigures(map,
                                            p.mesh ? &*p.mesh : nullptr,
                                            markers,
                                            "predicted LS error, " + p.scenario.name,
                                            file("errormap.png"),
                                            file("errormap-receivers.png"));
      !e.empty()) {
    return WriteFailed(cmd, e);
  }
  std::ofstream report;
  if (!OpenOutput(file("report.md"), report)) return kExitCantCreate;
  WriteReportMarkdown(report, description, summaries, methods);
  report.close();
  if (!report) return WriteFailed(cmd, file("report.md"));
  return kExitOk;
}

void PrintSummary(const std::string& cmd,
                  const scenarios::PreparedScenario& p,
                  std::size_t groups,
                  const std::vector<ReceiverSummary>& summaries,
                  const std::string& dir,
                  bool has_sim_folder) {
  std::printf("%s: %s, %zu receiver(s), %zu epochs from %s GPST, %s\n",
              cmd.c_str(),
              p.scenario.name.c_str(),
              summaries.size(),
              groups,
              gnss::FormatCivil(gnss::CivilFromGpsTime(p.options.start), 0).c_str(),
              SystemNames(p.options.systems).c_str());
  PrintSummaryTable(stdout, summaries);
  for (const ReceiverSummary& s : summaries) {
    const ReceiverOutcome& rx = *s.outcome;
    if (rx.corrected_epochs == 0) continue;
    std::string helpers;
    for (const auto& [id, epochs] : rx.helper_epochs) {
      helpers += (helpers.empty() ? "" : ", ") + id + " " + std::to_string(epochs);
    }
    std::printf("%s corrected by CP-3DMA in %zu of %zu epochs (helpers: %s)\n",
                rx.id.c_str(),
                rx.corrected_epochs,
                rx.epochs,
                helpers.c_str());
  }
  std::printf(
      "files in %s: results.csv, epochs.csv, report.md, <receiver>-<method>.pos, "
      "figures%s\n",
      dir.c_str(),
      has_sim_folder ? ", sim/" : "");
  std::fflush(stdout);
}

}  // namespace

int RunLoadedScenario(const scenarios::Scenario& scenario,
                      const RunArgs& a,
                      std::string_view command) {
  const std::string cmd(command);
  std::error_code ec;
  fs::create_directories(a.out_dir, ec);
  if (ec) {
    std::cerr << "error: " << a.out_dir << ": cannot create the folder: " << ec.message() << '\n';
    return kExitCantCreate;
  }
  const std::string name = scenario.source_path.empty() ? scenario.name : scenario.source_path;

  // 1. The scenario: city, ephemerides, receivers, recordings.
  scenarios::RunOptions run_options;
  run_options.threads = a.threads;
  if (a.duration_s > 0.0) run_options.duration_s = a.duration_s;
  run_options.strict = a.strict;
  auto prepared = scenarios::PrepareScenario(scenario, run_options);
  PrintWarnings(prepared.warnings);
  if (!prepared.warnings.empty()) std::cerr << "canyon run: " << WarningCount(prepared.warnings.size()) << '\n';
  if (!prepared.ok()) {
    PrintErrors(prepared.errors);
    std::cerr << cmd << ": " << prepared.errors.size() << " error(s) preparing " << name
              << "; nothing run\n";
    return kExitDataError;
  }
  const scenarios::PreparedScenario& p = prepared.value;
  for (const std::string& w : p.warnings) std::cerr << cmd << ": warning: " << w << '\n';

  // 2. A map given is read before anything is computed: its errors stop the run early. Then
  // the scene of the 3D-aided methods.
  std::optional<aiding::ErrorMap> map;
  if (!a.errormap_dir.empty()) {
    auto m = ReadErrorMapFolder(a.errormap_dir);
    if (!m.ok()) {
      PrintErrors(m.errors);
      std::cerr << cmd << ": " << m.errors.size() << " error(s) in the map of " << a.errormap_dir
                << "; nothing run\n";
      return kExitDataError;
    }
    map = std::move(m.value);
  }
  SceneChoice scene;
  if (const int rc = ChooseScene(p, map, a.errormap_dir, cmd, scene); rc != kExitOk) return rc;

  // 3. The simulated receivers, written under DIR/sim as `canyon simulate` writes them.
  const std::size_t simulated = p.SimulatedReceivers().size();
  const std::string sim_dir = (fs::path(a.out_dir) / "sim").string();
  scenarios::RunResult sim_run;
  if (simulated > 0) {
    Progress progress(cmd + ": simulating", a.quiet);
    run_options.progress = [&](std::size_t done, std::size_t total) {
      progress.Update(done / simulated, total / simulated);
    };
    auto run = scenarios::SimulatePrepared(p, sim_dir, run_options);
    progress.Finish();
    if (!run.ok()) {
      PrintErrors(run.errors);
      std::cerr << cmd << ": outputs not written\n";
      return kExitCantCreate;
    }
    sim_run = std::move(run.value);
    if (!a.quiet) {
      std::fprintf(stderr,
                   "%s: simulated %zu receiver(s), %zu receiver-epochs in %.1f s; files in %s\n",
                   cmd.c_str(),
                   simulated,
                   sim_run.simulation.receiver_epochs,
                   sim_run.simulate_s + sim_run.write_s,
                   sim_dir.c_str());
    }
  }
  std::vector<const gnss::ObsData*> obs;
  std::vector<ReceiverOutcome> outcomes = Outcomes(p, sim_run.simulation, obs);

  // 4. The predicted error map.
  // Its metadata: a map read keeps the one it came with (copied as it is).
  std::string map_text, map_json;
  if (map) {
    map_text = "read from `" + a.errormap_dir + "` (" + MapText(*map, 0, 0.0) + ")";
    std::ifstream given(fs::path(a.errormap_dir) / "errormap.json", std::ios::binary);
    map_json.assign(std::istreambuf_iterator<char>(given), std::istreambuf_iterator<char>());
  } else {
    aiding::ErrorMapOptions map_options;
    map = ComputeRunMap(p, scene.origin, a.threads, a.quiet, cmd, name, map_text, map_options);
    if (!map) return kExitDataError;
    ErrorMapSources sources = ScenarioMapSources(p.scenario);
    sources.scenario_path = name;
    sources.canyon_version = CANYON_VERSION;
    map_json = ErrorMapMetadata(map_options, *map, sources).Block();
  }

  // 5. Every epoch of every receiver, all methods at once.
  // The options canyon server solves with too (collab_setup.h).
  collab::CollabOptions co = collab::CollabOptions::ForSystems(p.options.systems, a.threads);
  ApplyLayerOne(a.layer_one, &p.scenario.receivers, co);
  std::vector<RunMethod> methods = a.methods;
  if (methods.empty()) {
    // fgo and sdm-fgo where some receiver moves or has the factor graph as its layer one.
    const bool graphs =
        std::any_of(p.scenario.receivers.begin(), p.scenario.receivers.end(), [&](const auto& r) {
          return !r.position || co.UsesFactorGraph(r.id);
        });
    for (const RunMethod m : kAllRunMethods) {
      if (!IsFactorGraphMethod(m) || graphs) methods.push_back(m);
    }
  }
  co.fgo_report_all = std::any_of(methods.begin(), methods.end(), IsFactorGraphMethod);
  if (a.static_mode) {
    for (const scenarios::ReceiverSpec& r : p.scenario.receivers) {
      if (r.position) co.static_receivers.insert(r.id);
    }
  }
  co.static_memory_s = a.static_memory_s;
  for (ReceiverOutcome& out : outcomes) {
    out.layer_one =
        co.UsesFactorGraph(out.id) ? collab::LayerOne::kFactorGraph : collab::LayerOne::kSnapshot;
    out.factor_graph = co.SolvesFactorGraph(out.id);
  }
  if (const std::string invalid = co.Validate(); !invalid.empty()) {
    std::cerr << cmd << ": " << invalid << '\n';
    return kExitSoftware;
  }
  collab::CollaborativeSolver solver(*scene.scene, *map, co);
  const std::vector<std::vector<EpochRef>> groups = GroupEpochs(obs);
  Progress progress(cmd + ": solving", a.quiet);
  SolveAll(solver, groups, obs, p.nav, progress, outcomes);

  // 6. Statistics, files, the summary.
  const std::vector<ReceiverSummary> summaries = Summarize(outcomes, methods, map->thresholds);
  const RunDescription description = Describe(p, name, groups.size(), simulated, map_text, co);
  if (const int rc = WriteOutputs(
          a.out_dir, p, outcomes, summaries, methods, *map, map_json, description, cmd);
      rc != kExitOk) {
    return rc;
  }
  PrintSummary(cmd, p, groups.size(), summaries, a.out_dir, simulated > 0);
  return kExitOk;
}

namespace {

int RunRun(const RunCliArgs& cli) {
  RunArgs a = cli.run;
  a.strict = cli.strict;
  const char* cmd = "canyon run";
  std::string usage;
  if (!cli.methods.empty()) a.methods = ParseMethods(cli.methods, &usage);
  if (!usage.empty()) {
    std::cerr << cmd << ": " << usage << '\n';
    return kExitUsage;
  }
  const auto layer_one = LayerOneChoiceFromString(cli.layer_one);
  if (!layer_one) {
    std::cerr << cmd << ": --layer-one: expected auto, snapshot or fgo, got '" << cli.layer_one
              << "'\n";
    return kExitUsage;
  }
  a.layer_one = *layer_one;
  if (a.threads < 0) {
    std::cerr << cmd << ": --threads: must be >= 0 (0 = all hardware threads)\n";
    return kExitUsage;
  }
  if (!(a.duration_s >= 0.0)) {
    std::cerr << cmd << ": --duration-s: must be >= 0 (0 = the scenario's span)\n";
    return kExitUsage;
  }
  std::vector<std::string> inputs = {cli.scenario_path};
  if (!a.errormap_dir.empty()) {
    inputs.push_back((fs::path(a.errormap_dir) / "errormap.json").string());
    inputs.push_back((fs::path(a.errormap_dir) / "errormap.csv").string());
  }
  if (const int missing = CheckInputsExist(inputs); missing != kExitOk) return missing;
  const auto scenario = scenarios::LoadScenarioFile(cli.scenario_path);
  if (!scenario.ok()) {
    PrintErrors(scenario.errors);
    std::cerr << cmd << ": " << scenario.errors.size() << " error(s) in " << cli.scenario_path
              << "; nothing run\n";
    return kExitDataError;
  }
  return RunLoadedScenario(scenario.value, a, cmd);
}

}  // namespace

void RegisterRun(CLI::App& app, CommandRegistry& registry) {
  auto args = std::make_shared<RunCliArgs>();
  CLI::App* sub = app.add_subcommand(
      "run",
      "Run a scenario end to end: simulate (or read) its receivers, predict the error map, "
      "position every epoch with ls, wls-fde, sdm, sdm-ne-wls, fgo, sdm-fgo, cp-dd2cc and "
      "cp-3dma, and write results.csv, epochs.csv, report.md, .pos files and figures");
  sub->add_option("scenario", args->scenario_path, "scenario file (YAML, docs/scenario.md)")
      ->required();
  sub->add_option("--out", args->run.out_dir, "folder for the outputs (created if needed)")
      ->required();
  sub->add_option("--methods",
                  args->methods,
                  "methods reported, comma-separated: " + MethodList() +
                      " (default: all but fgo and sdm-fgo, which are added when a receiver "
                      "moves or has the factor graph as its layer one)");
  sub->add_option("--layer-one",
                  args->layer_one,
                  "layer one of the collaborative methods: fgo (every receiver's own factor "
                  "graph), snapshot (each epoch on its own, the paper's), auto (fgo for the "
                  "receivers with a trajectory)")
      ->capture_default_str();
  sub->add_option("--threads", args->run.threads, "threads, 0 = all hardware threads (same output)")
      ->capture_default_str();
  sub->add_option("--duration-s",
                  args->run.duration_s,
                  "only the first seconds of the scenario's span (0 = all of it)")
      ->capture_default_str();
  sub->add_option("--errormap",
                  args->run.errormap_dir,
                  "a folder written by canyon errormap (errormap.json, errormap.csv): its map "
                  "instead of computing one");
  sub->add_flag("--static",
                args->run.static_mode,
                "the receivers with a static position stand still: CP-3DMA averages their "
                "costs over time (RTKLIB's static mode)");
  sub->add_option("--static-memory-s",
                  args->run.static_memory_s,
                  "the time constant of that average (s)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_flag("-q,--quiet", args->run.quiet, "no progress and no summary on stderr");
  sub->final_callback([&registry, args] {
    args->strict = registry.input().strict;
    registry.Set([args] { return RunRun(*args); });
  });
}

}  // namespace canyon::tools
