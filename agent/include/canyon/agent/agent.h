// The live agent: one receiver on DDS (docs/live.md, "Agents"). It publishes its navigation data
// once on rt/canyon/nav (transient local: a server that joins later still gets it), then its raw
// epochs on rt/canyon/raw, epoch k at the wall-clock time
//     start + (t_k - t_0) / speed        (UNIX seconds; t_k the epoch's GPST time tag)
// so that agents given the same start replay in step, and meanwhile collects its solutions
// from rt/canyon/solution (SolutionCollector). It ends after the last epoch once every method's
// solution of that epoch arrived or linger_s passed, or early on a stop request.
#pragma once

#include <atomic>
#include <cstddef>
#include <memory>
#include <string>

#include "canyon/agent/recording.h"
#include "canyon/agent/solution_collector.h"
#include "canyon/dds/participant.h"
#include "canyon/gnss/time.h"

namespace canyon::agent {

struct AgentOptions {
  std::string agent_id;                 // the raw epochs' and the nav message's key
  dds::ParticipantOptions participant;  // domain, transport (loopback by default), name
  double speed = 1.0;                   // replay speed (> 0): 10 = ten times real time
  double linger_s = 3.0;                // after the last epoch, wait at most this for solutions
  double poll_s = 0.005;                // how often solutions are taken while waiting

  // "" or the first invalid member, e.g. "AgentOptions::speed = 0, must be > 0".
  std::string Validate() const;
};

// Seconds since 1970 (UTC) of the system clock: the time base of start times shared between
// processes.
double NowUnix_s();

// When epoch `t` goes out: start_unix_s + (t - t0) / speed.
double DueUnix_s(double start_unix_s,
                 const gnss::GpsTime& t0,
                 const gnss::GpsTime& t,
                 double speed);

// What Run did.
struct PublishReport {
  std::size_t epochs = 0;          // epochs to publish
  std::size_t published = 0;       // written without error
  std::size_t write_failures = 0;  // Writer::Write returned an error
  std::string first_write_error;
  double start_unix_s = 0.0;
  double max_late_s = 0.0;           // how long after its due time the latest epoch went out
  std::size_t late_epochs = 0;       // epochs that went out more than kLateEpoch_s late
  bool stopped = false;              // a stop request ended it early
  bool last_epoch_complete = false;  // every method's solution of the last epoch arrived
  double linger_s = 0.0;             // time spent waiting for solutions after the last epoch
  // Every raw epoch acknowledged by every matched reader before the linger (at most
  // kAcknowledgmentWait_s): an agent that exits at once still delivers its last epoch.
  bool acknowledged = false;
};
inline constexpr double kAcknowledgmentWait_s = 2.0;
inline constexpr double kLateEpoch_s = 0.05;

class Agent {
 public:
  // The participant, the writers of raw epochs and navigation data and the reader of solutions.
  // `collector` may be null (solutions are then taken and dropped). nullptr and the reason in
  // *error when DDS refuses (invalid options, a port that cannot be opened).
  static std::unique_ptr<Agent> Create(const AgentOptions& options,
                                       AgentMessages messages,
                                       std::unique_ptr<SolutionCollector> collector,
                                       std::string* error);
  ~Agent();

  // Publishes the navigation data once; "" or why it was not written.
  std::string PublishNav();

  // Waits until a server is matched (a reader of raw epochs and of navigation data, and a
  // writer of solutions), taking solutions meanwhile; false after timeout_s or a stop request.
  bool WaitForServer(double timeout_s, const std::atomic<bool>& stop);
  bool ServerMatched() const;

  // Publishes every epoch at its due time from start_unix_s (epochs already due go out at
  // once, counted late), taking solutions between them, then lingers for the last solutions.
  PublishReport Run(double start_unix_s, const std::atomic<bool>& stop);

  // The solutions so far (zeros without a collector).
  SolutionCounts solution_counts() const;
  const AgentMessages& messages() const { return messages_; }
  // Takes what the reader holds now into the collector.
  void TakeSolutions();
  // Flushes and closes the .pos files; "" or the first that could not be written.
  std::string CloseFiles();

 private:
  Agent() = default;
  // Takes solutions until `until_unix_s` (or stop, or done() true), at options_.poll_s.
  template <typename Done>
  void PollUntil(double until_unix_s, const std::atomic<bool>& stop, Done done);

  AgentOptions options_;
  AgentMessages messages_;
  std::unique_ptr<SolutionCollector> collector_;
  // Members in this order so that the readers and writers go before their participant.
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::Writer<msg::NavData>> nav_writer_;
  std::unique_ptr<dds::Writer<msg::RawEpoch>> raw_writer_;
  std::unique_ptr<dds::Reader<msg::Solution>> solution_reader_;
};

}  // namespace canyon::agent
