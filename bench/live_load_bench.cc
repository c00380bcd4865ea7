// The live server under load (docs/live.md, "Load"): one server process and P publisher
// processes that multiplex N agents, copies of the five receivers of five-receivers.yaml (agent
// i replays receiver RX(i mod 5 + 1)'s simulated epochs under its own id "S<site>-RX<k>"), at
// 1 Hz in step; the publishers read their agents' solutions back, and per agent epoch the
// end-to-end latency is the arrival of its solution message (all six methods) minus the moment
// the epoch was due to be published. A program, not a test (bench/README.md).
//
//   live_load_bench [--agents 100,200,400] [--search] [--work spp|none|sites|collab]
//                   [--publishers 2] [--threads 2] [--seconds 20] [--run-dir DIR]
//                   [--domain 180]
//
// --work says what the server does per agent epoch:
//   none    nothing: the server's own cost (DDS in and out, validation, assembly, one
//           solution message per agent epoch, the log);
//   spp     plus the WLS-FDE fix (gnss::SppSolver with canyon run's options) reported as ls,
//           wls-fde, sdm and sdm-ne-wls;
//   sites   the full pipeline of canyon run (LS, WLS-FDE, SDM, sdm-ne-wls, classes, CP-DD2CC,
//           CP-3DMA) per site of five agents, each site its own CollaborativeSolver;
//   collab  the full pipeline over all N agents at once (CP-DD2CC pairs every two agents).
// --search doubles N from the first of --agents until p99 > 100 ms or the server falls behind,
// then bisects to within 10 %.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "canyon/collab/collaborative.h"
#include "canyon/dds/convert.h"
#include "canyon/dds/participant.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/rinex_obs.h"
#include "canyon/pipeline/run.h"
#include "canyon/scenarios/runner.h"
#include "canyon/scenarios/scenario.h"
#include "canyon/server/live_server.h"

namespace canyon::bench {
namespace {

namespace fs = std::filesystem;

double NowUnix_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

void SleepUntilUnix(double t_s) {
  const double wait_s = t_s - NowUnix_s();
  if (wait_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wait_s));
}

struct Args {
  std::string role = "bench";  // bench | server | publisher
  std::vector<int> agents = {100, 200, 400};
  bool search = false;
  std::string work = "spp";
  int publishers = 2;
  int threads = 2;  // the server's solve_threads
  // Who reads the solutions back: the publishers, each its own agents' (filtered), or this
  // process all of them (--reader bench, as a single subscriber of everything would).
  std::string reader = "publishers";
  bool read_back = false;  // publisher role: read its agents' solutions
  int seconds = 20;
  std::string run_dir;
  int domain = 180;
  // Roles.
  int index = 0;
  double start_at = 0.0;
  std::string out_dir;
};

std::vector<int> IntList(const std::string& s) {
  std::vector<int> out;
  std::istringstream in(s);
  for (std::string x; std::getline(in, x, ',');) out.push_back(std::stoi(x));
  return out;
}

Args Parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "live_load_bench: %s needs a value\n", k.c_str());
        std::exit(64);
      }
      return argv[++i];
    };
    if (k == "--role") {
      a.role = value();
    } else if (k == "--agents") {
      a.agents = IntList(value());
    } else if (k == "--search") {
      a.search = true;
    } else if (k == "--work") {
      a.work = value();
    } else if (k == "--publishers") {
      a.publishers = std::stoi(value());
    } else if (k == "--reader") {
      a.reader = value();
    } else if (k == "--read-back") {
      a.read_back = true;
    } else if (k == "--threads") {
      a.threads = std::stoi(value());
    } else if (k == "--seconds") {
      a.seconds = std::stoi(value());
    } else if (k == "--run-dir") {
      a.run_dir = value();
    } else if (k == "--domain") {
      a.domain = std::stoi(value());
    } else if (k == "--index") {
      a.index = std::stoi(value());
    } else if (k == "--start-at") {
      a.start_at = std::stod(value());
    } else if (k == "--out") {
      a.out_dir = value();
    } else {
      std::fprintf(
          stderr, "live_load_bench: unknown option %s (see the header of the source)\n", k.c_str());
      std::exit(64);
    }
  }
  if (a.reader != "publishers" && a.reader != "bench") {
    std::fprintf(stderr, "live_load_bench: --reader: publishers or bench\n");
    std::exit(64);
  }
  if (a.threads < 1 || a.threads > 64) {
    std::fprintf(stderr, "live_load_bench: --threads: 1..64\n");
    std::exit(64);
  }
  if (a.work != "none" && a.work != "spp" && a.work != "sites" && a.work != "collab") {
    std::fprintf(stderr, "live_load_bench: --work: none, spp, sites or collab\n");
    std::exit(64);
  }
  return a;
}

std::string AgentId(int i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "S%04d-RX%d", i / 5, i % 5 + 1);
  return buf;
}

// The DDS instances a reader keeps: the agents, with room.
int MaxAgents(int n) { return std::max(256, n + 16); }

dds::ParticipantOptions Participant(int domain, int n_agents, const std::string& name) {
  dds::ParticipantOptions o;
  o.domain_id = domain;
  o.name = name;
  o.qos.max_agents = MaxAgents(n_agents);
  return o;
}

// The five receivers' epochs and the navigation data from canyon run's RINEX files.
struct Recordings {
  std::vector<gnss::ObsData> obs;  // RX1..RX5
  gnss::NavData nav;
};

std::optional<Recordings> ReadRecordings(const std::string& run_dir) {
  Recordings r;
  for (int k = 1; k <= 5; ++k) {
    auto o = gnss::ReadRinexObsFile(
        (fs::path(run_dir) / "sim" / ("RX" + std::to_string(k) + ".obs")).string());
    if (!o.ok()) return std::nullopt;
    r.obs.push_back(std::move(o.value));
  }
  auto nav = gnss::ReadRinexNavFile((fs::path(run_dir) / "sim" / "nav.rnx").string());
  if (!nav.ok()) return std::nullopt;
  r.nav = std::move(nav.value);
  return r;
}

// ---- Publisher -------------------------------------------------------------------------------

// Publisher `index` of `publishers` multiplexes a contiguous block of the agents, so that their
// ids ("S0000-RX1" ... in index order) are one range for its solution reader's filter.
std::pair<int, int> BlockOf(int index, int publishers, int n_agents) {
  const auto edge = [&](int k) {
    return static_cast<int>(static_cast<long long>(n_agents) * k / publishers);
  };
  return {edge(index), edge(index + 1)};  // [first, end)
}

// Per agent epoch: how many of its methods' solutions arrived and when the last one did.
struct Seen {
  int count = 0;
  double last_s = 0.0;
};
using SeenMap = std::map<std::pair<std::string, std::int64_t>, Seen>;

void Record(SeenMap& seen, dds::Taken<msg::Solution>& taken, std::size_t& received) {
  const double now_s = NowUnix_s();
  for (auto& s : taken.samples) {
    Seen& x = seen[{s.data.agent_id().to_string(), dds::FromMessage(s.data.rx_time()).ns()}];
    x.count += static_cast<int>(s.data.methods().size());
    x.last_s = std::max(x.last_s, s.reception_time_s > 0 ? s.reception_time_s : now_s);
    ++received;
  }
}

int RunPublisher(const Args& a, int n_agents) {
  const auto rec = ReadRecordings(a.run_dir);
  if (!rec) return 66;
  const auto [first, end] = BlockOf(a.index, a.publishers, n_agents);
  std::vector<int> mine;
  for (int i = first; i < end; ++i) mine.push_back(i);
  // Every message first, so that publishing is only writing.
  std::vector<std::vector<msg::RawEpoch>> messages(static_cast<std::size_t>(a.seconds));
  for (int t = 0; t < a.seconds; ++t) {
    for (const int i : mine) {
      const gnss::ObsData& o = rec->obs[static_cast<std::size_t>(i % 5)];
      const auto m = dds::ToRawEpochMessage(
          {AgentId(i), static_cast<std::uint64_t>(t), "u-blox M8T"}, o.header, o.epochs[t]);
      if (!m.ok()) return 65;
      messages[static_cast<std::size_t>(t)].push_back(m.value);
    }
  }
  auto p = dds::Participant::Create(
      Participant(a.domain, n_agents, "load-publisher-" + std::to_string(a.index)));
  if (!p.ok()) return 70;
  auto raw = p.value->CreateWriter<msg::RawEpoch>();
  auto nav = p.value->CreateWriter<msg::NavData>();
  if (!raw.ok() || !nav.ok()) return 70;
  // Its own agents' solutions back, filtered by the server's writer (the bench process then
  // reads none: no one process takes all N solutions a second).
  std::unique_ptr<dds::Reader<msg::Solution>> solutions;
  if (a.read_back && !mine.empty()) {
    auto r = p.value->CreateSolutionReader({AgentId(first), AgentId(end - 1)});
    if (!r.ok()) {
      std::fprintf(stderr, "publisher %d: %s\n", a.index, r.error.c_str());
      return 70;
    }
    solutions = std::move(r.value);
  }
  const auto nav_msg = dds::ToNavMessage("load-publisher-" + std::to_string(a.index), rec->nav);
  if (!nav_msg.ok() || !nav.value->WaitForReaders(1, 30.0) || !raw.value->WaitForReaders(1, 30.0))
    return 70;
  if (!nav.value->Write(nav_msg.value).empty()) return 70;
  SeenMap seen;
  std::size_t received = 0;
  // Takes solutions until t_s (or only sleeps, without a reader).
  const auto read_until = [&](double t_s) {
    for (double now_s = NowUnix_s(); now_s < t_s; now_s = NowUnix_s()) {
      if (!solutions) {
        SleepUntilUnix(t_s);
        return;
      }
      solutions->WaitForData(std::min(0.05, t_s - now_s));
      dds::Taken<msg::Solution> taken = solutions->Take();
      Record(seen, taken, received);
    }
  };
  int failures = 0;
  for (int t = 0; t < a.seconds; ++t) {
    read_until(a.start_at + t);
    for (const msg::RawEpoch& m : messages[static_cast<std::size_t>(t)]) {
      failures += !raw.value->Write(m).empty();
    }
  }
  // Alive while the last ones are solved; with a reader, until all came back or 8 s.
  const std::size_t expected = mine.size() * static_cast<std::size_t>(a.seconds);
  const double end_s = a.start_at + a.seconds + (solutions ? 8.0 : 3.0);
  while (NowUnix_s() < end_s && (!solutions || received < expected)) {
    read_until(std::min(end_s, NowUnix_s() + 0.1));
  }
  if (solutions) {
    std::ofstream out(fs::path(a.out_dir) / ("seen-" + std::to_string(a.index) + ".txt"));
    out.precision(17);
    for (const auto& [key, x] : seen) {
      out << key.first << ' ' << key.second << ' ' << x.count << ' ' << x.last_s << '\n';
    }
    if (!out) return 73;
  }
  if (failures > 0) std::fprintf(stderr, "publisher %d: %d writes failed\n", a.index, failures);
  return failures > 0 ? 1 : 0;
}

// The process's peak resident memory (MB).
double MaxRss_mb() {
  struct rusage u {};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // kB on Linux
}

// ---- Server ----------------------------------------------------------------------------------
std::atomic<bool> g_stop{false};

// The per-agent work of --work.
struct Work {
  std::optional<pipeline::RunSetup> setup;  // the scenario, its scene and the run's map
  aiding::ErrorMap map;
  collab::CollabOptions options;
  std::map<std::string, std::unique_ptr<collab::CollaborativeSolver>> sites;  // sites, collab
  std::unique_ptr<gnss::SppSolver> spp;
};

int PrepareWork(const Args& a, Work& w) {
  auto scenario =
      scenarios::LoadScenarioFile((fs::path(CANYON_SCENARIO_DIR) / "five-receivers.yaml").string());
  if (!scenario.ok()) return 65;
  w.options = collab::CollabOptions::ForSystems(
      {true, true, false, false, false, false, false},  // the scenario's GPS + GLONASS
      2);
  if (a.work == "spp") {
    w.spp = std::make_unique<gnss::SppSolver>(w.options.aided.spp);
    return 0;
  }
  if (a.work == "none") return 0;
  // The scenario, its scene and canyon run's map, as canyon server prepares them.
  pipeline::PrepareOptions prepare;
  prepare.threads = 2;
  prepare.errormap_dir = a.run_dir;
  pipeline::RunObserver quiet;
  auto setup = pipeline::PrepareRun(scenario.value, prepare, quiet);
  if (!setup.status.ok()) return 65;
  w.setup = std::move(setup.value);
  w.options = collab::CollabOptions::ForSystems(w.setup->prepared.options.systems, 2);
  w.map = std::move(w.setup->given_map->map);
  return 0;
}

// none and spp: one agent at a time (the server solves them on --threads threads); SppSolver
// keeps no state, so it may be called from several threads at once.
server::AgentSolveFunction MakeAgentSolve(const Args& a, Work& w) {
  if (a.work == "none") {
    return [](const collab::ReceiverEpochInput& in, const gnss::NavData&) {
      collab::ReceiverEpochResult r;
      r.id = in.id;
      r.rx_time = in.rx_time;
      return r;
    };
  }
  return [&w](const collab::ReceiverEpochInput& in, const gnss::NavData& nav) {
    collab::ReceiverEpochResult r;
    r.id = in.id;
    r.rx_time = in.rx_time;
    r.aided.initial = w.spp->Solve(in.rx_time, in.measurements, nav);
    r.ls = r.aided.initial;
    r.aided.solution = r.aided.initial;
    if (gnss::HasPosition(r.aided.initial.status)) r.sdm_pos_ecef = r.aided.initial.rx_pos_ecef;
    return r;
  };
}

// sites and collab: the whole epoch at once (CP pairs the agents).
server::SolveFunction MakeSolve(const Args& a, Work& w) {
  return [&w, collab = a.work == "collab"](std::span<const collab::ReceiverEpochInput> in,
                                           const gnss::NavData& nav) {
    // Sites of five agents ("S0007-RX3" is in site S0007), or all of them as one.
    std::map<std::string, std::vector<std::size_t>> by_site;
    for (std::size_t j = 0; j < in.size(); ++j) {
      by_site[collab ? std::string("all") : in[j].id.substr(0, in[j].id.find('-'))].push_back(j);
    }
    std::vector<collab::ReceiverEpochResult> out(in.size());
    for (const auto& [site, members] : by_site) {
      auto& solver = w.sites[site];
      if (!solver) {
        solver =
            std::make_unique<collab::CollaborativeSolver>(*w.setup->scene.scene, w.map, w.options);
      }
      std::vector<collab::ReceiverEpochInput> inputs;
      for (const std::size_t j : members) inputs.push_back(in[j]);
      std::vector<collab::ReceiverEpochResult> results = solver->SolveEpoch(inputs, nav);
      for (std::size_t m = 0; m < members.size(); ++m) out[members[m]] = std::move(results[m]);
    }
    return out;
  };
}

int RunServerRole(const Args& a, int n_agents) {
  struct sigaction action {};
  action.sa_handler = [](int) { g_stop.store(true); };
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
  Work w;
  if (const int rc = PrepareWork(a, w); rc != 0) return rc;
  server::LiveServerOptions o;
  o.participant = Participant(a.domain, n_agents, "load-server");
  o.server_id = "load-server";
  o.out_dir = a.out_dir;
  o.assembler.expected_agents = n_agents;
  o.assembler.wait_s = 0.5;
  o.quiet = true;
  o.solve_threads = a.threads;
  auto s = a.work == "none" || a.work == "spp"
               ? server::LiveServer::CreatePerAgent(o, {}, MakeAgentSolve(a, w))
               : server::LiveServer::Create(o, {}, MakeSolve(a, w));
  if (!s.ok()) {
    std::fprintf(stderr, "server: %s\n", s.error.c_str());
    return 70;
  }
  const server::ServerSummary sum = s.value->Run(g_stop);
  const server::ServerStats& st = sum.stats;
  std::printf(
      "server epochs=%llu agent_epochs=%llu solutions=%llu write_failures=%llu "
      "rejected=%llu incomplete=%llu p50_source_s=%.6f p99_source_s=%.6f "
      "p50_reception_s=%.6f p99_reception_s=%.6f max_rss_mb=%.1f\n",
      static_cast<unsigned long long>(st.epochs_processed),
      static_cast<unsigned long long>(st.agent_epochs),
      static_cast<unsigned long long>(st.solutions_published),
      static_cast<unsigned long long>(st.solution_write_failures),
      static_cast<unsigned long long>(st.TotalRejected()),
      static_cast<unsigned long long>(st.epochs_incomplete),
      st.latency_from_source.Percentile(50),
      st.latency_from_source.Percentile(99),
      st.latency_from_reception.Percentile(50),
      st.latency_from_reception.Percentile(99),
      MaxRss_mb());
  return 0;
}

// ---- The bench -------------------------------------------------------------------------------
pid_t SpawnSelf(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> argv_s = {"/proc/self/exe"};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : argv_s) argv.push_back(s.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
    }
    for (int i = 3; i < 1024; ++i) close(i);
    execv("/proc/self/exe", argv.data());
    _exit(127);
  }
  return pid;
}

int WaitChild(pid_t pid, double timeout_s) {
  const double t0 = NowUnix_s();
  for (;;) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    if (NowUnix_s() - t0 > timeout_s) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double rank = std::ceil(p / 100.0 * static_cast<double>(v.size()));
  return v[static_cast<std::size_t>(std::max(rank, 1.0)) - 1];
}

struct Outcome {
  int n = 0;
  std::size_t expected = 0, complete = 0;  // agent epochs after the warm-up
  double p50_s = NAN, p90_s = NAN, p99_s = NAN, max_s = NAN;
  double last_p50_s = NAN;  // the last three epochs: growing when the server falls behind
  double first_epoch_p50_s = NAN;
  std::string server_line;
  bool children_ok = true;
  bool keeps_up() const { return children_ok && complete == expected && last_p50_s < 1.0; }
};

constexpr int kWarmupEpochs = 2;  // the first epochs trace skymasks and fill caches

Outcome RunOnce(const Args& a, int n, const fs::path& work_dir) {
  Outcome r;
  r.n = n;
  const fs::path dir = work_dir / ("n" + std::to_string(n));
  fs::create_directories(dir);
  const std::string domain = std::to_string(a.domain);
  const std::vector<std::string> common = {"--agents",
                                           std::to_string(n),
                                           "--domain",
                                           domain,
                                           "--run-dir",
                                           a.run_dir,
                                           "--seconds",
                                           std::to_string(a.seconds),
                                           "--work",
                                           a.work,
                                           "--publishers",
                                           std::to_string(a.publishers),
                                           "--threads",
                                           std::to_string(a.threads)};
  std::vector<std::string> sargs = {"--role", "server", "--out", (dir / "server").string()};
  sargs.insert(sargs.end(), common.begin(), common.end());
  const pid_t server = SpawnSelf(sargs, dir / "server.txt");

  auto p = dds::Participant::Create(Participant(a.domain, n, "load-probe"));
  if (!p.ok()) {
    std::fprintf(stderr, "probe: %s\n", p.error.c_str());
    std::exit(70);
  }
  const bool publishers_read = a.reader == "publishers";
  std::unique_ptr<dds::Reader<msg::Solution>> solutions;
  if (!publishers_read) {
    auto r = p.value->CreateReader<msg::Solution>();
    if (!r.ok()) std::exit(70);
    solutions = std::move(r.value);
  }
  auto status = p.value->CreateReader<msg::ServerStatus>();
  if (!status.ok()) std::exit(70);
  if (!status.value->WaitForData(60.0)) {  // the server publishes a status once it serves
    std::fprintf(stderr, "n=%d: the server did not come up\n", n);
    r.children_ok = false;
    kill(server, SIGKILL);
    WaitChild(server, 5.0);
    return r;
  }
  const double start_at = NowUnix_s() + 3.0;
  char start[32];
  std::snprintf(start, sizeof start, "%.3f", start_at);
  std::vector<pid_t> pubs;
  for (int i = 0; i < a.publishers; ++i) {
    std::vector<std::string> pargs = {"--role",
                                      "publisher",
                                      "--index",
                                      std::to_string(i),
                                      "--start-at",
                                      start,
                                      "--out",
                                      dir.string()};
    if (publishers_read) pargs.push_back("--read-back");
    pargs.insert(pargs.end(), common.begin(), common.end());
    pubs.push_back(SpawnSelf(pargs, dir / ("publisher-" + std::to_string(i) + ".txt")));
  }

  // Every solution as it comes (here, or in the publishers, which write what they saw):
  // per agent epoch, how many and the last one's arrival.
  SeenMap seen;
  std::optional<gnss::GpsTime> first_time;
  const double end_s = start_at + a.seconds + 8.0;
  std::size_t received = 0;
  while (solutions && NowUnix_s() < end_s) {
    solutions->WaitForData(0.05);
    dds::Taken<msg::Solution> taken = solutions->Take();
    Record(seen, taken, received);
    status.value->Take();
    if (received >= static_cast<std::size_t>(n) * a.seconds) break;
  }
  for (const pid_t pid : pubs) {
    r.children_ok = WaitChild(pid, a.seconds + 40.0) == 0 && r.children_ok;
  }
  if (publishers_read) {
    for (int i = 0; i < a.publishers; ++i) {
      std::ifstream in(dir / ("seen-" + std::to_string(i) + ".txt"));
      std::string agent;
      std::int64_t t_ns = 0;
      Seen x;
      while (in >> agent >> t_ns >> x.count >> x.last_s) seen[{agent, t_ns}] = x;
    }
  }
  kill(server, SIGTERM);
  r.children_ok = WaitChild(server, 60.0) == 0 && r.children_ok;
  std::ifstream in(dir / "server.txt");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("server ", 0) == 0) r.server_line = line;
  }

  // The epochs' time tags are whole seconds from the recordings' first (canyon run's start).
  for (const auto& [key, x] : seen) {
    const gnss::GpsTime t = gnss::GpsTime::FromNs(key.second);
    if (!first_time || t < *first_time) first_time = t;
  }
  std::vector<double> all, last, first;
  for (const auto& [key, x] : seen) {
    if (x.count < 6) continue;
    const int k = static_cast<int>(std::lround(gnss::GpsTime::FromNs(key.second) - *first_time));
    const double latency_s = x.last_s - (start_at + k);
    if (k == 0) first.push_back(latency_s);
    if (k < kWarmupEpochs) continue;
    ++r.complete;
    all.push_back(latency_s);
    if (k >= a.seconds - 3) last.push_back(latency_s);
  }
  r.expected = static_cast<std::size_t>(n) * static_cast<std::size_t>(a.seconds - kWarmupEpochs);
  r.p50_s = Percentile(all, 50);
  r.p90_s = Percentile(all, 90);
  r.p99_s = Percentile(all, 99);
  r.max_s = all.empty() ? NAN : *std::max_element(all.begin(), all.end());
  r.last_p50_s = Percentile(last, 50);
  r.first_epoch_p50_s = Percentile(first, 50);
  return r;
}

void Print(const Outcome& r) {
  std::printf("%6d  %10zu/%-10zu  %8.1f  %8.1f  %8.1f  %8.1f  %10.1f  %11.1f  %-8s  %s\n",
              r.n,
              r.complete,
              r.expected,
              r.p50_s * 1e3,
              r.p90_s * 1e3,
              r.p99_s * 1e3,
              r.max_s * 1e3,
              r.last_p50_s * 1e3,
              r.first_epoch_p50_s * 1e3,
              r.keeps_up() ? "yes" : "no",
              r.server_line.c_str());
  std::fflush(stdout);
}

int RunBench(Args a) {
  const fs::path work_dir =
      fs::temp_directory_path() / ("canyon-live-load-" + std::to_string(getpid()));
  fs::create_directories(work_dir);
  if (a.run_dir.empty()) {
    a.run_dir = (work_dir / "run").string();
    const std::string cmd = std::string("'") + CANYON_BINARY + "' run '" + CANYON_SCENARIO_DIR +
                            "/five-receivers.yaml' --duration-s " + std::to_string(a.seconds) +
                            " --out '" + a.run_dir + "' --threads 2 -q > /dev/null";
    std::fprintf(stderr, "live_load_bench: %s\n", cmd.c_str());
    if (std::system(cmd.c_str()) != 0) return 70;
  }
  std::printf(
      "live_load_bench: work %s, %d publisher processes, %d epochs at 1 Hz (the first %d "
      "not counted), run %s\n",
      a.work.c_str(),
      a.publishers,
      a.seconds,
      kWarmupEpochs,
      a.run_dir.c_str());
  std::printf("%6s  %21s  %8s  %8s  %8s  %8s  %10s  %11s  %-8s  %s\n",
              "agents",
              "complete/expected",
              "p50 ms",
              "p90 ms",
              "p99 ms",
              "max ms",
              "last p50",
              "epoch 0 p50",
              "keeps up",
              "server (its own latencies from the source / reception timestamps)");
  std::vector<Outcome> outcomes;
  const auto good = [](const Outcome& r) { return r.keeps_up() && r.p99_s <= 0.100; };
  if (!a.search) {
    for (const int n : a.agents) {
      outcomes.push_back(RunOnce(a, n, work_dir));
      Print(outcomes.back());
    }
  } else {
    int lo = 0, hi = 0;
    for (int n = a.agents.front(); n <= 10000; n *= 2) {
      outcomes.push_back(RunOnce(a, n, work_dir));
      Print(outcomes.back());
      if (!good(outcomes.back())) {
        hi = n;
        break;
      }
      lo = n;
    }
    while (lo > 0 && hi > 0 && hi - lo > std::max(lo / 10, 5)) {
      const int mid = (lo + hi) / 2;
      outcomes.push_back(RunOnce(a, mid, work_dir));
      Print(outcomes.back());
      (good(outcomes.back()) ? lo : hi) = mid;
    }
  }
  int best = 0;
  for (const Outcome& r : outcomes) {
    if (good(r)) best = std::max(best, r.n);
  }
  std::printf("largest N with p99 <= 100 ms and keeping up: %s\n",
              best > 0 ? std::to_string(best).c_str() : "none of those tried");
  // The logs stay with CANYON_KEEP_BENCH_DIR=1 (server.txt, publisher-*.txt, server/ per N).
  if (std::getenv("CANYON_KEEP_BENCH_DIR") == nullptr) fs::remove_all(work_dir);
  return 0;
}

}  // namespace
}  // namespace canyon::bench

int main(int argc, char** argv) {
  using namespace canyon::bench;
  const Args a = Parse(argc, argv);
  if (a.role == "server") return RunServerRole(a, a.agents.front());
  if (a.role == "publisher") return RunPublisher(a, a.agents.front());
  return RunBench(a);
}
