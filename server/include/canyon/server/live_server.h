// The live server's loop (docs/live.md): raw epochs of the agents from rt/canyon/raw and their
// navigation data from rt/canyon/nav, each sample validated (dds/validate.h), grouped into
// epochs by GNSS time (epoch_assembler.h), solved by a callback, and the solutions published
// on rt/canyon/solution, one message per agent epoch with every method; the status on rt/canyon/status every
// status_period_s; DIR/server-log.csv (a row per solution) and DIR/server-events.log (agents
// joined and lost, samples rejected with their reason, epochs released incomplete).
//
// The server never stops on what it receives: an invalid, late or duplicate sample is dropped,
// counted by kind (server_stats.h) and logged. It stops when asked (a flag, e.g. set by a
// signal handler) or after exit_when_idle_s without samples, processing its open epochs and
// flushing its logs first.
//
// Threads: the caller's (Run) takes samples, validates and assembles them and publishes the
// status; a worker solves the released epochs in order and publishes their solutions, so that
// a slow solve never leaves samples waiting in DDS's bounded history (qos.h: 10 epochs per
// agent). With an AgentSolveFunction every accepted sample is solved at once on solve_threads
// threads of their own, while the rest of its epoch is still arriving, and the worker
// publishes the agents of a released epoch as each is done: an epoch's solutions still go out
// only once it is released, but little of the solving is left by then. With a SolveFunction
// (the collaborative methods need every agent of the epoch) the epoch is solved whole when
// released, then published. The log lists an epoch's agents in id order either way.
//
// The library does not know the city: tools/ hands in the solver (SolveFunction), a lambda
// around collab::CollaborativeSolver with the options `canyon run` uses, and what to do when an
// agent has left (ForgetFunction: the solver's per-agent factor graph dropped).
//
// A solver may keep state per agent between its epochs (CollaborativeSolver's factor graphs);
// the server keeps none itself beyond the assembler's bounded memory.
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "canyon/collab/collaborative.h"
#include "canyon/dds/convert.h"
#include "canyon/dds/participant.h"
#include "canyon/dds/validate.h"
#include "canyon/gnss/ephemeris.h"
#include "canyon/gnss/measurement.h"
#include "canyon/server/epoch_assembler.h"
#include "canyon/server/server_stats.h"

namespace canyon::server {

// Solves one epoch: the agents' inputs in agent-id order, the merged navigation data; the
// results in the order of the inputs (collab::CollaborativeSolver::SolveEpoch). It may throw:
// the epoch's agents then get no solution, and the server counts it and goes on.
using SolveFunction = std::function<std::vector<collab::ReceiverEpochResult>(
    std::span<const collab::ReceiverEpochInput> inputs, const gnss::NavData& nav)>;

// Solves one agent's epoch on its own, for solvers whose agents do not depend on each other
// (no collaborative method): the agents of an epoch can then be solved in parallel. Called
// from several threads at once (LiveServerOptions::solve_threads), so it must be safe to. It
// may throw: that agent then gets no solution, and the server counts it and goes on.
using AgentSolveFunction = std::function<collab::ReceiverEpochResult(
    const collab::ReceiverEpochInput& input, const gnss::NavData& nav)>;

// Drops what the solver keeps for an agent that has left (collab::CollaborativeSolver::
// Forget). Called on the worker thread, between the epochs it solves: after the last epoch that
// held a sample of the agent from before it was lost, never while an epoch is being solved
// with a SolveFunction. With an AgentSolveFunction the agent's own solves are done by then,
// but other agents' may be running on the solve threads (and the agent's next one, if it came
// back at once): it must be safe to call beside them. May throw: counted as a solver failure.
using ForgetFunction = std::function<void(const std::string& agent_id)>;

struct LiveServerOptions {
  dds::ParticipantOptions participant;      // domain id, transport (loopback by default)
  std::string server_id = "canyon-server";  // the key of its status; a valid id (validate.h)
  std::string out_dir = ".";                // server-log.csv and server-events.log go here
  AssemblerOptions assembler;
  // The pseudoranges the solver takes from each raw epoch: `canyon run`'s choice.
  gnss::SignalPreferences preferences = gnss::SignalPreferences::SingleFrequencyDefaults();
  // The checks of each raw epoch; reference_time is the server's (the newest time tag
  // accepted so far; none before the first), whatever is set here.
  dds::RawEpochLimits limits;
  double status_period_s = 1.0;
  // Stop after this long without a raw sample and with nothing left to solve (s); 0: never.
  double exit_when_idle_s = 0.0;
  // Longest wait for a sample before the loop looks at deadlines, status and the stop flag
  // (s); at most 0.1.
  double poll_s = 0.05;
  std::size_t latency_window = 4096;  // latencies the percentiles are taken over
  // Threads that solve the agents' samples with an AgentSolveFunction as they are accepted;
  // at most 64. The solutions do not depend on it.
  int solve_threads = 1;
  // Rejections logged per kind; the rest are counted only (a flood cannot fill the disk).
  std::size_t max_logged_rejections_per_kind = 1000;
  bool quiet = false;  // nothing on stderr but errors

  // "" or the first invalid member.
  std::string Validate() const;
};

enum class StopReason { kRequested, kIdle };
std::string_view ToString(StopReason r);  // "requested", "idle"

struct ServerSummary {
  ServerStats stats;
  double uptime_s = 0.0;
  StopReason stop = StopReason::kRequested;
  std::size_t agents_seen = 0;
  std::string log_error;  // "" or why a log could not be written (the run itself went on)
};

class LiveServer {
 public:
  // The participant, readers and writers on options.participant's domain, and the two log
  // files in options.out_dir (created, truncated); or why not (invalid options, DDS, a file
  // that cannot be written: "cannot write DIR/server-log.csv: ...").
  // `forget`, when given, is called for every agent lost (its writer's liveliness lapsed or it
  // left) once its last epoch is solved, unless it came back before (events log: `forgot`).
  static dds::Result<std::unique_ptr<LiveServer>> Create(const LiveServerOptions& options,
                                                         gnss::NavData file_nav,
                                                         SolveFunction solve,
                                                         ForgetFunction forget = {});
  // The same with a solver of one agent at a time (solved on solve_threads threads). A name
  // of its own: a lambda or nullptr would fit both function types.
  static dds::Result<std::unique_ptr<LiveServer>> CreatePerAgent(const LiveServerOptions& options,
                                                                 gnss::NavData file_nav,
                                                                 AgentSolveFunction solve_agent,
                                                                 ForgetFunction forget = {});
  ~LiveServer();
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;

  // Serves until `stop` becomes true or the server has been idle for exit_when_idle_s; then
  // solves the epochs still open, publishes a last status, flushes and closes the logs.
  ServerSummary Run(const std::atomic<bool>& stop);

  std::string log_path() const;     // DIR/server-log.csv
  std::string events_path() const;  // DIR/server-events.log

 private:
  struct State;
  explicit LiveServer(std::unique_ptr<State> state);
  static dds::Result<std::unique_ptr<LiveServer>> Make(const LiveServerOptions& options,
                                                       gnss::NavData file_nav,
                                                       SolveFunction solve,
                                                       AgentSolveFunction solve_agent,
                                                       ForgetFunction forget);
  std::unique_ptr<State> state_;
};

// An id as the logs print it: characters outside [A-Za-z0-9._-] as \xNN, at most 80 of them
// shown (then "...(<n> characters)"), "''" for an empty one. A hostile id cannot break a line.
std::string PrintableId(std::string_view id);

}  // namespace canyon::server
