// canyon server (--scenario FILE | --model FILE --origin LAT LON H) [--errormap DIR] ...: the
// live collaborative-positioning server on DDS (canyon::server::LiveServer) with the solver,
// scene and error map `canyon run` uses (pipeline/run.h, setup.h, run_map.h), so that an epoch
// every agent delivered gets the solutions `canyon run` gives it. docs/live.md, docs/cli.md.
#include <array>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "canyon/aiding/errormap_folder.h"
#include "canyon/citymodels/load.h"
#include "canyon/collab/collaborative.h"
#include "canyon/dds/participant.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/pipeline/run.h"
#include "canyon/raytrace/scene.h"
#include "canyon/scenarios/runner.h"
#include "canyon/scenarios/scenario.h"
#include "canyon/server/live_server.h"
#include "commands.h"
#include "report.h"
#include "run_command.h"
#include "run_print.h"

namespace canyon::tools {
namespace {

namespace fs = std::filesystem;
using gnss::kDegToRad;

struct ServerCliArgs {
  bool strict = false;  // --strict (AddInputOptions)
  std::string scenario_path;
  std::string model_path;
  std::vector<double> origin;  // lat_deg lon_deg height_m
  std::string up = "z";
  std::string errormap_dir;
  std::vector<std::string> nav_paths;
  int domain = 0;
  std::string transport = "loopback";
  std::string out_dir = ".";
  std::string server_id = "canyon-server";
  int expect_agents = 0;
  double wait_ms = 200.0;
  double exit_when_idle_s = 0.0;
  int threads = 0;
  int max_agents = dds::QosOptions{}.max_agents;
  std::string layer_one = "auto";
  Cp3dmaArgs cp3dma;  // --cp-3dma-path, --cp-3dma-guard (canyon run's)
  bool quiet = false;
};

// Set by SIGINT / SIGTERM; the server's loop polls it at least every 0.1 s.
std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

extern "C" void OnStopSignal(int) { g_stop.store(true); }

void InstallStopHandlers() {
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

// "" or the usage message.
std::string CheckUsage(const ServerCliArgs& a) {
  if (a.scenario_path.empty() == a.model_path.empty()) {
    return "give either --scenario FILE or --model FILE --origin LAT LON H";
  }
  if (!a.model_path.empty() && a.errormap_dir.empty()) {
    return "--model: needs --errormap DIR (the map is computed only from a --scenario)";
  }
  if (!a.origin.empty() && a.model_path.empty()) return "--origin: only with --model";
  if (!a.origin.empty()) {
    citymodels::LoadOptions load;
    load.origin = gnss::Geodetic{a.origin[0] * kDegToRad, a.origin[1] * kDegToRad, a.origin[2]};
    if (const std::string e = load.Validate(); !e.empty()) return "--origin: " + e;
  }
  if (!citymodels::UpAxisFromString(a.up)) return "--up: expected z or y, got '" + a.up + "'";
  if (a.domain < 0 || a.domain > dds::kMaxDomainId) {
    return "--domain: must be in [0, " + std::to_string(dds::kMaxDomainId) + "]";
  }
  if (!dds::TransportModeFromString(a.transport)) {
    return "--transport: expected loopback or all-interfaces, got '" + a.transport + "'";
  }
  if (const std::string e = dds::ValidateId(a.server_id, "--id"); !e.empty()) return e;
  if (a.expect_agents < 0) return "--expect-agents: must be >= 0 (0 = not known in advance)";
  if (!(a.wait_ms >= 0.0 && a.wait_ms <= 60000.0)) return "--wait-ms: must be in [0, 60000]";
  if (!(a.exit_when_idle_s >= 0.0)) return "--exit-when-idle-s: must be >= 0 (0 = never)";
  if (a.threads < 0) return "--threads: must be >= 0 (0 = all hardware threads)";
  if (a.max_agents < 1 || a.max_agents > dds::kMaxAgentsLimit) {
    return "--max-agents: must be in [1, " + std::to_string(dds::kMaxAgentsLimit) + "], got " +
           std::to_string(a.max_agents);
  }
  if (a.out_dir.empty()) return "--out: must name a folder";
  if (!pipeline::LayerOneChoiceFromString(a.layer_one)) {
    return "--layer-one: expected auto, snapshot or fgo, got '" + a.layer_one + "'";
  }
  pipeline::Cp3dmaChoice cp3dma;
  return ParseCp3dma(a.cp3dma, cp3dma);
}

// The city, its scene and the map the solver needs, whichever way they were given.
struct ServerCity {
  std::optional<pipeline::RunSetup> setup;   // --scenario: prepared as canyon run prepares it
  std::optional<citymodels::CityMesh> mesh;  // --model
  std::unique_ptr<raytrace::Scene> model_scene;
  const raytrace::Scene* scene = nullptr;
  aiding::ErrorMap map;
  std::array<bool, gnss::kNumConstellations> systems = gnss::SppOptions{}.systems;
};

int LoadScenarioCity(const ServerCliArgs& a, const char* cmd, ServerCity& city) {
  const auto scenario = scenarios::LoadScenarioFile(a.scenario_path);
  if (!scenario.ok()) {
    PrintErrors(scenario.errors);
    std::cerr << cmd << ": " << scenario.errors.size() << " error(s) in " << a.scenario_path
              << "; not started\n";
    return kExitDataError;
  }
  // As canyon run prepares it: the scenario, a given map, the scene; without a map, the one
  // canyon run computes (over the receivers, the scenario's whole span).
  pipeline::PrepareOptions prepare;
  prepare.strict = a.strict;
  prepare.threads = a.threads;
  prepare.errormap_dir = a.errormap_dir;
  PrintingObserver observer(cmd, a.quiet);
  auto setup = pipeline::PrepareRun(scenario.value, prepare, observer);
  if (!setup.status.ok()) return PrintStatus(setup.status, cmd, "not started");
  auto map = pipeline::MapForRun(setup.value, a.threads, observer);
  if (!map.status.ok()) return PrintStatus(map.status, cmd, "not started");
  city.setup = std::move(setup.value);
  city.scene = city.setup->scene.scene;
  city.map = std::move(map.value.map);
  city.systems = city.setup->prepared.options.systems;
  return kExitOk;
}

int LoadModelCity(const ServerCliArgs& a, const char* cmd, ServerCity& city) {
  auto given = aiding::ReadWholeErrorMapFolder(a.errormap_dir);
  if (!given.ok()) {
    PrintErrors(given.errors);
    std::cerr << cmd << ": " << given.errors.size() << " error(s) in the map of " << a.errormap_dir
              << "; not started\n";
    return kExitDataError;
  }
  citymodels::LoadOptions load;
  if (!a.origin.empty()) {
    load.origin = gnss::Geodetic{a.origin[0] * kDegToRad, a.origin[1] * kDegToRad, a.origin[2]};
  }
  load.up_axis = *citymodels::UpAxisFromString(a.up);
  load.strict = a.strict;
  auto model = citymodels::LoadCityModel(a.model_path, load);
  PrintWarnings(model.warnings);
  if (!model.ok()) {
    PrintErrors(model.errors);
    std::cerr << cmd << ": " << model.errors.size() << " error(s) in " << a.model_path
              << "; not started\n";
    return kExitDataError;
  }
  city.mesh = std::move(model.value);
  std::string error;
  city.model_scene = raytrace::Scene::Build(*city.mesh, &error);
  if (!city.model_scene) {
    std::cerr << "error: " << a.model_path << ":0: scene: " << error << '\n';
    return kExitDataError;
  }
  if (const std::string d = pipeline::OriginMismatch(given.value.map, city.mesh->origin);
      !d.empty()) {
    std::cerr << "error: " << given.value.json_path
              << ": origin: the map's origin is not the model's: " << d << '\n';
    return kExitDataError;
  }
  city.scene = city.model_scene.get();
  city.map = std::move(given.value.map);
  return kExitOk;
}

std::string Ms(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f ms", s * 1e3);
  return buf;
}

int RunServer(const ServerCliArgs& a) {
  const char* cmd = "canyon server";
  InstallStopHandlers();  // from the start: a stop during the setup ends it cleanly too
  if (const std::string usage = CheckUsage(a); !usage.empty()) {
    std::cerr << cmd << ": " << usage << '\n';
    return kExitUsage;
  }
  std::vector<std::string> inputs = a.nav_paths;
  inputs.push_back(a.scenario_path.empty() ? a.model_path : a.scenario_path);
  if (!a.errormap_dir.empty()) {
    inputs.push_back((fs::path(a.errormap_dir) / "errormap.json").string());
    inputs.push_back((fs::path(a.errormap_dir) / "errormap.csv").string());
  }
  if (const int missing = CheckInputsExist(inputs); missing != kExitOk) return missing;

  // Navigation files first (cheap), then the city and the map.
  gnss::NavData file_nav;
  if (!a.nav_paths.empty()) {
    gnss::RinexNavReadOptions nav_options;
    nav_options.strict = a.strict;
    auto nav = gnss::ReadRinexNavFiles(a.nav_paths, nav_options);
    PrintWarnings(nav.warnings);
    if (!nav.ok()) {
      PrintErrors(nav.errors);
      std::cerr << cmd << ": " << nav.errors.size() << " error(s) in the navigation files; not "
                << "started\n";
      return kExitDataError;
    }
    file_nav = std::move(nav.value);
  }
  ServerCity city;
  const int rc =
      a.scenario_path.empty() ? LoadModelCity(a, cmd, city) : LoadScenarioCity(a, cmd, city);
  if (rc != kExitOk) return rc;

  // As canyon run chooses it (pipeline/setup.h): with --scenario, auto is its moving receivers;
  // with --model, every agent (an agent is a vehicle).
  const pipeline::LayerOneChoice layer_one = *pipeline::LayerOneChoiceFromString(a.layer_one);
  collab::CollabOptions co = collab::CollabOptions::ForSystems(city.systems, a.threads);
  pipeline::ApplyLayerOne(
      layer_one, city.setup ? &city.setup->prepared.scenario.receivers : nullptr, co);
  pipeline::Cp3dmaChoice cp3dma;
  ParseCp3dma(a.cp3dma, cp3dma);  // checked by CheckUsage
  pipeline::ApplyCp3dma(cp3dma, co);
  if (const std::string invalid = co.Validate(); !invalid.empty()) {
    std::cerr << cmd << ": " << invalid << '\n';
    return kExitSoftware;
  }
  auto solver = std::make_shared<collab::CollaborativeSolver>(*city.scene, city.map, co);
  server::SolveFunction solve = [solver](std::span<const collab::ReceiverEpochInput> inputs,
                                         const gnss::NavData& nav) {
    return solver->SolveEpoch(inputs, nav);
  };
  // An agent that has left takes its factor graph with it (the worker's thread calls this).
  server::ForgetFunction forget = [solver](const std::string& agent) { solver->Forget(agent); };

  server::LiveServerOptions o;
  o.participant.domain_id = a.domain;
  o.participant.transport = *dds::TransportModeFromString(a.transport);
  o.participant.name = a.server_id;
  o.participant.qos.max_agents = a.max_agents;
  o.server_id = a.server_id;
  o.out_dir = a.out_dir;
  o.assembler.expected_agents = a.expect_agents;
  o.assembler.wait_s = a.wait_ms * 1e-3;
  o.exit_when_idle_s = a.exit_when_idle_s;
  o.quiet = a.quiet;
  if (const std::string invalid = o.Validate(); !invalid.empty()) {
    std::cerr << cmd << ": " << invalid << '\n';
    return kExitSoftware;
  }
  std::error_code ec;
  fs::create_directories(a.out_dir, ec);
  if (ec) {
    std::cerr << "error: " << a.out_dir << ": cannot create the folder: " << ec.message() << '\n';
    return kExitCantCreate;
  }
  auto server = server::LiveServer::Create(o, std::move(file_nav), solve, forget);
  if (!server.ok()) {
    std::cerr << cmd << ": " << server.error << '\n';
    return server.error.rfind("cannot ", 0) == 0 ? kExitCantCreate : kExitSoftware;
  }
  if (!a.quiet) {
    std::string layer_one = "the snapshot for every agent";
    if (co.fgo_all_receivers) {
      layer_one = "the factor graph for every agent";
    } else if (!co.fgo_receivers.empty()) {
      std::string ids;
      for (const std::string& id : co.fgo_receivers) ids += (ids.empty() ? "" : ", ") + id;
      layer_one = "the factor graph for " + ids + ", the snapshot for the others";
    }
    std::fprintf(stderr,
                 "%s: serving on domain %d (%s), map %s; layer one %s; CP-3DMA %s; logs in %s\n",
                 cmd,
                 a.domain,
                 a.transport.c_str(),
                 pipeline::MapText(city.map, 0, 0.0).c_str(),
                 layer_one.c_str(),
                 pipeline::Cp3dmaText(co).c_str(),
                 a.out_dir.c_str());
  }
  const server::ServerSummary s = server.value->Run(g_stop);
  if (!a.quiet) {
    const server::ServerStats& st = s.stats;
    std::fprintf(stderr,
                 "%s: stopped (%s) after %.1f s: %zu agent(s), %llu epochs, %llu solutions; "
                 "%s; latency p50 %s, p99 %s (from the agents' timestamps)\n",
                 cmd,
                 std::string(server::ToString(s.stop)).c_str(),
                 s.uptime_s,
                 s.agents_seen,
                 static_cast<unsigned long long>(st.epochs_processed),
                 static_cast<unsigned long long>(st.solutions_published),
                 st.CountsLine().c_str(),
                 Ms(st.latency_from_source.Percentile(50)).c_str(),
                 Ms(st.latency_from_source.Percentile(99)).c_str());
  }
  if (!s.log_error.empty()) return kExitCantCreate;
  return kExitOk;
}

}  // namespace

void RegisterServer(CLI::App& app, CommandRegistry& registry) {
  auto args = std::make_shared<ServerCliArgs>();
  CLI::App* sub = app.add_subcommand(
      "server",
      "The collaborative-positioning server on DDS: raw epochs of the agents in, grouped by GNSS "
      "time and solved as canyon run solves them, solutions and status out (docs/live.md)");
  sub->add_option("--scenario",
                  args->scenario_path,
                  "scenario file (YAML): its city, constellations and (without --errormap) the "
                  "error map canyon run computes");
  sub->add_option("--model", args->model_path, "city model file instead of a scenario");
  sub->add_option("--origin", args->origin, "the model's origin: LAT_DEG LON_DEG HEIGHT_M")
      ->expected(3);
  sub->add_option("--up", args->up, "which axis of a mesh file is up: z | y")
      ->capture_default_str();
  sub->add_option("--errormap",
                  args->errormap_dir,
                  "a folder with errormap.json and errormap.csv (canyon errormap or canyon run)");
  sub->add_option(
      "--nav", args->nav_paths, "RINEX navigation file(s), merged with what rt/canyon/nav brings");
  sub->add_option("--domain", args->domain, "DDS domain id, 0..232")->capture_default_str();
  sub->add_option("--transport", args->transport, "loopback | all-interfaces")
      ->capture_default_str();
  sub->add_option("--out",
                  args->out_dir,
                  "folder of server-log.csv and server-events.log (created if needed)")
      ->capture_default_str();
  sub->add_option("--id", args->server_id, "the server's id on rt/canyon/status")
      ->capture_default_str();
  sub->add_option("--expect-agents",
                  args->expect_agents,
                  "agents to wait for before epochs are solved early (0 = not known)")
      ->capture_default_str();
  sub->add_option("--wait-ms",
                  args->wait_ms,
                  "longest wait for an epoch's stragglers after its first sample (ms)")
      ->capture_default_str();
  sub->add_option("--exit-when-idle-s",
                  args->exit_when_idle_s,
                  "stop after this long without samples (s); 0 = never")
      ->capture_default_str();
  sub->add_option("--threads", args->threads, "threads, 0 = all hardware threads (same output)")
      ->capture_default_str();
  sub->add_option("--max-agents",
                  args->max_agents,
                  "agents the DDS readers keep at once (raw epochs and solutions: one instance "
                  "per agent), 1.." +
                      std::to_string(dds::kMaxAgentsLimit))
      ->capture_default_str();
  sub->add_option("--layer-one",
                  args->layer_one,
                  "layer one: fgo (every agent's own factor graph, kept between its epochs), "
                  "snapshot (each epoch on its own), auto (fgo for the scenario's receivers "
                  "with a trajectory; for every agent with --model)")
      ->capture_default_str();
  AddCp3dmaOptions(*sub, args->cp3dma);
  sub->add_flag("-q,--quiet", args->quiet, "nothing on stderr but errors");
  sub->final_callback([&registry, args] {
    args->strict = registry.input().strict;
    registry.Set([args] { return RunServer(*args); });
  });
}

}  // namespace canyon::tools
