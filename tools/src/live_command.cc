// canyon live SCENARIO: the live system on one host. One `canyon server` process and one
// `canyon agent` process per scenario receiver (this executable run again, /proc/self/exe),
// started together on one DDS domain; once every agent is prepared (its receiver simulated, its
// navigation data out, the server matched) and the server reports its status, they all get
// the same start time, so that their epochs go out in step. docs/cli.md, "canyon live";
// docs/live.md, "Agents and canyon live".
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "canyon/agent/agent.h"
#include "canyon/dds/participant.h"
#include "canyon/gnss/solution_io.h"
#include "canyon/methods/method.h"
#include "canyon/pipeline/setup.h"
#include "canyon/scenarios/scenario.h"
#include "commands.h"
#include "report.h"

namespace canyon::tools {
namespace {

namespace fs = std::filesystem;
constexpr const char* kCmd = "canyon live";

// Between the last agent ready and the first epoch: the start message reaching every agent.
constexpr double kStartLead_s = 1.0;
// After the agents: how long the server has to finish and flush after SIGTERM.
constexpr double kServerStopTimeout_s = 30.0;

struct LiveArgs {
  bool strict = false;  // --strict (AddInputOptions), passed on to the server and agents
  std::string scenario_path;
  double speed = 1.0;
  int epochs = 0;
  std::string out_dir = ".";
  int domain = 0;
  std::string errormap_dir;
  int threads = 0;
  double prepare_timeout_s = 600.0;
  double linger_s = 3.0;
  std::string layer_one = "auto";  // passed to the server (canyon run's --layer-one)
};

std::atomic<bool> g_stop{false};

void InstallStopHandlers() {
  struct sigaction sa {};
  sa.sa_handler = [](int) { g_stop.store(true); };
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

double Now_s() { return agent::NowUnix_s(); }

// The number as the children's command lines take it (shortest round trip).
std::string Arg(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// One child process: its command line, log and state.
struct Child {
  std::string name;  // "server", "RX1", ...
  std::vector<std::string> args;
  std::string log_path;
  pid_t pid = -1;
  int control_fd = -1;  // agents: the parent's end of the start handshake
  bool ready = false;
  std::string pending;  // handshake bytes read so far
  bool exited = false;
  int status = 0;  // waitpid's

  bool Succeeded() const { return exited && WIFEXITED(status) && WEXITSTATUS(status) == 0; }
  std::string Outcome() const {
    if (!exited) return "running";
    if (WIFEXITED(status)) return "exit " + std::to_string(WEXITSTATUS(status));
    if (WIFSIGNALED(status)) return std::string("killed by signal ") + strsignal(WTERMSIG(status));
    return "ended";
  }
};

// Starts `c`: stdout and stderr to its log, the handshake socket (if any) as descriptor 3,
// every other descriptor closed. "" or why it could not start.
std::string Spawn(const std::string& exe, Child& c, int child_control_fd) {
  const int log = open(c.log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log < 0) return c.log_path + ": cannot write: " + std::strerror(errno);
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(exe.c_str()));
  for (std::string& a : c.args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    close(log);
    return std::string("fork: ") + std::strerror(errno);
  }
  if (pid == 0) {  // the child: only async-signal-safe calls until exec
    dup2(log, STDOUT_FILENO);
    dup2(log, STDERR_FILENO);
    if (child_control_fd == 3) {
      fcntl(3, F_SETFD, 0);  // dup2 onto itself would keep close-on-exec
    } else if (child_control_fd >= 0) {
      dup2(child_control_fd, 3);
    }
    // Nothing else of this process (its DDS sockets and shared memory) goes to the child.
    const unsigned first_closed = child_control_fd >= 0 ? 4 : 3;
    if (close_range(first_closed, ~0U, 0) != 0) {
      for (int fd = static_cast<int>(first_closed); fd < 4096; ++fd) close(fd);
    }
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  close(log);
  c.pid = pid;
  return "";
}

// Reads what an agent wrote on its handshake socket; true once it said "ready".
void ReadHandshake(Child& c) {
  char buf[64];
  const ssize_t n = read(c.control_fd, buf, sizeof buf);
  if (n <= 0) return;
  c.pending.append(buf, static_cast<std::size_t>(n));
  if (c.pending.find("ready\n") != std::string::npos) c.ready = true;
}

// Collects the children that ended; true when `c` has.
bool Reap(Child& c) {
  if (c.exited || c.pid < 0) return c.exited;
  int status = 0;
  const pid_t r = waitpid(c.pid, &status, WNOHANG);
  if (r == c.pid) {
    c.exited = true;
    c.status = status;
  }
  return c.exited;
}

void SignalAll(std::vector<Child>& children, int sig) {
  for (Child& c : children) {
    if (c.pid > 0 && !Reap(c)) kill(c.pid, sig);
  }
}

// Waits for `c` at most timeout_s; false when it is still running.
bool WaitFor(Child& c, double timeout_s) {
  const double end_s = Now_s() + timeout_s;
  while (!Reap(c)) {
    if (Now_s() > end_s) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

// The last lines of a log, for a child that failed.
std::string Tail(const std::string& path, std::size_t lines) {
  std::ifstream in(path);
  std::vector<std::string> all;
  for (std::string l; std::getline(in, l);) all.push_back(l);
  std::string out;
  for (std::size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i) {
    out += "    " + all[i] + "\n";
  }
  return out;
}

std::string CheckUsage(const LiveArgs& a) {
  if (!(a.speed > 0.0 && std::isfinite(a.speed))) return "--speed: must be > 0";
  if (a.epochs < 0) return "--epochs: must be >= 0 (0 = all)";
  if (a.domain < 0 || a.domain > dds::kMaxDomainId) {
    return "--domain: must be in [0, " + std::to_string(dds::kMaxDomainId) + "]";
  }
  if (a.threads < 0) return "--threads: must be >= 0 (0 = all hardware threads)";
  if (!(a.prepare_timeout_s > 0.0)) return "--prepare-timeout-s: must be > 0 (s)";
  if (!(a.linger_s >= 0.0)) return "--linger-s: must be >= 0 (s)";
  if (!pipeline::LayerOneChoiceFromString(a.layer_one)) {
    return "--layer-one: expected auto, snapshot or fgo, got '" + a.layer_one + "'";
  }
  return "";
}

// The path of this executable (canyon-city), which the children run.
std::string SelfExe() {
  char self[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) return "";
  self[n] = '\0';
  return self;
}

// Solutions per method in an agent's .pos files ("-" for a file that is not there).
std::string PosCounts(const std::string& dir, const std::string& id, std::size_t* total) {
  std::string s;
  for (const std::string_view m : methods::kMethodNames) {
    const std::string path = (fs::path(dir) / (id + "-" + std::string(m) + ".pos")).string();
    std::string n = "-";
    if (fs::exists(path)) {
      const auto pos = gnss::ReadPosFile(path);
      n = std::to_string(pos.value.records.size());
      *total += pos.value.records.size();
    }
    s += (s.empty() ? "" : ", ") + std::string(m) + " " + n;
  }
  return s;
}

int RunLive(const LiveArgs& a) {
  if (const std::string usage = CheckUsage(a); !usage.empty()) {
    std::cerr << kCmd << ": " << usage << '\n';
    return kExitUsage;
  }
  std::vector<std::string> inputs = {a.scenario_path};
  if (!a.errormap_dir.empty()) {
    inputs.push_back((fs::path(a.errormap_dir) / "errormap.json").string());
    inputs.push_back((fs::path(a.errormap_dir) / "errormap.csv").string());
  }
  if (const int missing = CheckInputsExist(inputs); missing != kExitOk) return missing;
  const auto scenario = scenarios::LoadScenarioFile(a.scenario_path);
  if (!scenario.ok()) {
    PrintErrors(scenario.errors);
    std::cerr << kCmd << ": " << scenario.errors.size() << " error(s) in " << a.scenario_path
              << "; nothing started\n";
    return kExitDataError;
  }
  const std::string server_dir = (fs::path(a.out_dir) / "server").string();
  const std::string agents_dir = (fs::path(a.out_dir) / "agents").string();
  for (const std::string& d : {server_dir, agents_dir}) {
    std::error_code ec;
    fs::create_directories(d, ec);
    if (ec) {
      std::cerr << "error: " << d << ": cannot create the folder: " << ec.message() << '\n';
      return kExitCantCreate;
    }
  }
  const std::string exe = SelfExe();
  if (exe.empty()) {
    std::cerr << kCmd << ": cannot find the running executable: " << std::strerror(errno) << '\n';
    return kExitSoftware;
  }

  // The server's status tells that it is up (rt/canyon/status, transient local).
  dds::ParticipantOptions po;
  po.domain_id = a.domain;
  po.name = "canyon-live";
  auto participant = dds::Participant::Create(po);
  if (!participant.ok()) {
    std::cerr << kCmd << ": DDS participant: " << participant.error << '\n';
    return kExitSoftware;
  }
  auto status_reader = participant.value->CreateReader<msg::ServerStatus>();
  if (!status_reader.ok()) {
    std::cerr << kCmd << ": " << status_reader.error << '\n';
    return kExitSoftware;
  }
  std::optional<dds::ServerStatus> last_status;
  const auto take_status = [&] {
    for (auto& s : status_reader.value->Take().samples) {
      last_status = dds::StatusFromMessage(s.data);
    }
  };

  // The processes.
  const std::string domain = std::to_string(a.domain);
  const std::string threads = std::to_string(a.threads);
  const std::size_t n_agents = scenario.value.receivers.size();
  std::vector<Child> children(1 + n_agents);
  Child& server = children[0];
  server.name = "server";
  server.log_path = (fs::path(server_dir) / "server.log").string();
  server.args = {"server",
                 "--scenario",
                 a.scenario_path,
                 "--domain",
                 domain,
                 "--out",
                 server_dir,
                 "--expect-agents",
                 std::to_string(n_agents),
                 "--threads",
                 threads,
                 "--layer-one",
                 a.layer_one};
  if (!a.errormap_dir.empty()) {
    server.args.insert(server.args.end(), {"--errormap", a.errormap_dir});
  }
  if (a.strict) server.args.push_back("--strict");
  InstallStopHandlers();
  const auto fail = [&](const std::string& why) {
    std::cerr << kCmd << ": " << why << '\n';
    SignalAll(children, SIGTERM);
    for (Child& c : children) {
      if (c.pid > 0 && !WaitFor(c, 10.0)) {
        kill(c.pid, SIGKILL);
        WaitFor(c, 5.0);
      }
    }
    return kExitSoftware;
  };
  if (const std::string e = Spawn(exe, server, -1); !e.empty()) return fail("server: " + e);
  std::printf("%s: server pid %d, log %s\n", kCmd, server.pid, server.log_path.c_str());
  for (std::size_t i = 0; i < n_agents; ++i) {
    Child& c = children[1 + i];
    c.name = scenario.value.receivers[i].id;
    c.log_path = (fs::path(agents_dir) / (c.name + ".log")).string();
    c.args = {"agent",
              "--id",
              c.name,
              "--scenario",
              a.scenario_path,
              "--speed",
              Arg(a.speed),
              "--epochs",
              std::to_string(a.epochs),
              "--domain",
              domain,
              "--out",
              agents_dir,
              "--threads",
              threads,
              "--wait-s",
              Arg(a.prepare_timeout_s),
              "--linger-s",
              Arg(a.linger_s),
              "--start-fd",
              "3"};
    if (a.strict) c.args.push_back("--strict");
    int sv[2];
    if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) {
      return fail(std::string("socketpair: ") + std::strerror(errno));
    }
    const std::string e = Spawn(exe, c, sv[1]);
    close(sv[1]);
    c.control_fd = sv[0];
    if (!e.empty()) return fail(c.name + ": " + e);
    std::printf("%s: agent %s pid %d, log %s\n", kCmd, c.name.c_str(), c.pid, c.log_path.c_str());
  }
  std::fflush(stdout);

  // Every agent prepared and the server up, then one start for all.
  const double t0_s = Now_s();
  for (;;) {
    take_status();
    std::size_t ready = 0;
    for (std::size_t i = 1; i < children.size(); ++i) {
      Child& c = children[i];
      if (!c.ready) {
        pollfd p{c.control_fd, POLLIN, 0};
        if (poll(&p, 1, 0) > 0) ReadHandshake(c);
      }
      ready += c.ready ? 1 : 0;
    }
    for (Child& c : children) {
      if (Reap(c)) {
        return fail(c.name + " ended before the start (" + c.Outcome() + "); its log:\n" +
                    Tail(c.log_path, 15));
      }
    }
    if (g_stop.load()) return fail("stopped before the start");
    if (ready == n_agents && last_status) break;
    if (Now_s() - t0_s > a.prepare_timeout_s) {
      return fail("not ready after " + Arg(a.prepare_timeout_s) + " s: " + std::to_string(ready) +
                  " of " + std::to_string(n_agents) + " agents, server " +
                  (last_status ? "up" : "without status"));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const double start_s = Now_s() + kStartLead_s;
  char line[64];
  std::snprintf(line, sizeof line, "start %.6f\n", start_s);
  for (std::size_t i = 1; i < children.size(); ++i) {
    Child& c = children[i];
    const ssize_t n = write(c.control_fd, line, std::strlen(line));
    if (n != static_cast<ssize_t>(std::strlen(line))) {
      return fail(c.name + ": cannot send the start: " + std::strerror(errno));
    }
    close(c.control_fd);
    c.control_fd = -1;
  }
  std::printf("%s: %zu agents and the server ready after %.1f s; start at UNIX %.3f\n",
              kCmd,
              n_agents,
              Now_s() - t0_s,
              start_s);
  std::fflush(stdout);

  // The agents' run; a stop request is passed on.
  bool forwarded = false;
  for (;;) {
    take_status();
    std::size_t running = 0;
    for (std::size_t i = 1; i < children.size(); ++i) running += Reap(children[i]) ? 0 : 1;
    if (running == 0) break;
    if (Reap(server) && !forwarded) {
      std::cerr << kCmd << ": the server ended (" << server.Outcome() << ") with " << running
                << " agent(s) running\n";
      forwarded = true;
      SignalAll(children, SIGTERM);
    }
    if (g_stop.load() && !forwarded) {
      std::cerr << kCmd << ": stopping: SIGTERM to every process\n";
      forwarded = true;
      SignalAll(children, SIGTERM);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!Reap(server)) kill(server.pid, SIGTERM);
  if (!WaitFor(server, kServerStopTimeout_s)) {
    std::cerr << kCmd << ": the server did not end within " << kServerStopTimeout_s
              << " s of SIGTERM: killed\n";
    kill(server.pid, SIGKILL);
    WaitFor(server, 5.0);
  }
  take_status();

  // The summary.
  bool all_ok = true;
  std::printf("%s: %s, %zu agents at speed %g%s, domain %d; files in %s (server/, agents/)\n",
              kCmd,
              scenario.value.name.c_str(),
              n_agents,
              a.speed,
              a.epochs > 0 ? (", " + std::to_string(a.epochs) + " epochs").c_str() : "",
              a.domain,
              a.out_dir.c_str());
  for (std::size_t i = 1; i < children.size(); ++i) {
    const Child& c = children[i];
    std::size_t total = 0;
    const std::string counts = PosCounts(agents_dir, c.name, &total);
    std::printf(
        "  agent %-8s %-22s solutions: %s\n", c.name.c_str(), c.Outcome().c_str(), counts.c_str());
    all_ok = all_ok && c.Succeeded();
  }
  std::printf("  server   %-22s", server.Outcome().c_str());
  if (last_status) {
    std::printf(
        " epochs %llu, samples %llu received, %llu rejected%s%s, agents %u seen, %u alive",
        static_cast<unsigned long long>(last_status->epochs_processed),
        static_cast<unsigned long long>(last_status->samples_received),
        static_cast<unsigned long long>(last_status->samples_rejected),
        last_status->last_rejection.empty() ? "" : " (last: ",
        last_status->last_rejection.empty() ? "" : (last_status->last_rejection + ")").c_str(),
        last_status->agents_seen,
        last_status->agents_alive);
  }
  std::printf("\n");
  all_ok = all_ok && server.Succeeded();
  std::fflush(stdout);
  if (!all_ok) {
    for (const Child& c : children) {
      if (!c.Succeeded()) {
        std::cerr << kCmd << ": " << c.name << " failed (" << c.Outcome() << "); the end of "
                  << c.log_path << ":\n"
                  << Tail(c.log_path, 10);
      }
    }
    return kExitSoftware;
  }
  return kExitOk;
}

}  // namespace

void RegisterLive(CLI::App& app, CommandRegistry& registry) {
  auto args = std::make_shared<LiveArgs>();
  CLI::App* sub = app.add_subcommand(
      "live",
      "A scenario live on this host: one canyon server and one canyon agent per receiver, on "
      "DDS, started in step; the agents' .pos files and the server's logs");
  sub->add_option("scenario", args->scenario_path, "scenario file (YAML, docs/scenario.md)")
      ->required();
  sub->add_option("--speed", args->speed, "replay speed: 10 = ten times real time")
      ->capture_default_str();
  sub->add_option("--epochs", args->epochs, "only the first N epochs (0 = all)")
      ->capture_default_str();
  sub->add_option("--out", args->out_dir, "folder of server/ and agents/ (created if needed)")
      ->capture_default_str();
  sub->add_option("--domain", args->domain, "DDS domain id (0-232)")->capture_default_str();
  sub->add_option("--errormap",
                  args->errormap_dir,
                  "the server's error map: a folder of canyon errormap or canyon run "
                  "(errormap.json, errormap.csv); default: computed as canyon run does");
  sub->add_option("--threads", args->threads, "threads of each process, 0 = all hardware threads")
      ->capture_default_str();
  sub->add_option("--prepare-timeout-s",
                  args->prepare_timeout_s,
                  "give up when the agents and the server are not ready after this")
      ->capture_default_str();
  sub->add_option("--linger-s",
                  args->linger_s,
                  "the agents' wait for their last solutions after their last epoch")
      ->capture_default_str();
  sub->add_option("--layer-one",
                  args->layer_one,
                  "the server's layer one, as canyon run's --layer-one: auto, snapshot or fgo")
      ->capture_default_str();
  sub->final_callback([&registry, args] {
    args->strict = registry.input().strict;
    registry.Set([args] { return RunLive(*args); });
  });
}

}  // namespace canyon::tools
