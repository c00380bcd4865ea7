// The live server's epoch assembly: raw epochs of many agents, arriving one by one over DDS,
// grouped into the epochs the collaborative solver takes (docs/live.md, "Epoch assembly").
//
// The grouping is `canyon run`'s, the one rule of collab/epoch_groups.h: epochs of different
// agents whose GNSS time tags are within `same_epoch_s` (0.05 s) of the group's earliest are
// one epoch, one sample per agent. Live, the group must also be closed at some point: it is
// released when every agent it waits for has delivered, or `wait_s` after its first sample
// arrived, whichever comes first, and groups are released in time order (the solver keeps
// per-receiver state from epoch to epoch). A sample for a group already released is late; the
// same agent and time tag twice is a duplicate. Both are returned as such, for the caller to
// drop and count.
//
// Pure logic: no clock, no DDS. Every call takes the caller's time `now_s` (any monotonic
// clock in seconds; the server passes its steady clock, tests a fake one).
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "canyon/collab/collaborative.h"
#include "canyon/collab/epoch_groups.h"
#include "canyon/gnss/time.h"

namespace canyon::server {

struct AssemblerOptions {
  // Time tags within this of a group's earliest belong to it (s): `canyon run`'s,
  // collab::kSameEpoch_s (collab::CollabOptions::dd.max_epoch_offset_s by default).
  double same_epoch_s = collab::kSameEpoch_s;
  // A group waits at most this long after its first sample arrived (s): `canyon server
  // --wait-ms`.
  double wait_s = 0.2;
  // Agents to wait for before the first epochs may be released early (`--expect-agents`):
  // until this many distinct agents have been seen, every group waits for its deadline. 0: the
  // agents are not known in advance; a group in which an agent is seen for the first time
  // waits for its deadline (others may be joining too), later ones wait for the alive agents.
  int expected_agents = 0;
  // Groups open at once: beyond this the oldest is released whatever it waits for (a flood
  // of distinct time tags cannot make the server hold unbounded state).
  std::size_t max_pending_epochs = 64;
  // Time tags remembered per agent, for duplicates of epochs already released.
  std::size_t remembered_times_per_agent = 16;

  // "" or the first invalid member, e.g. "AssemblerOptions::wait_s = -1, must be >= 0".
  std::string Validate() const;
};

// One accepted raw epoch of one agent, with when it arrived.
struct Arrival {
  collab::ReceiverEpochInput input;  // id = the agent id, rx_time = its time tag
  double arrival_s = 0.0;            // the caller's clock (now_s) when it was taken
  // UTC seconds (since 1970) of the DDS sample: written by the agent, received by the server,
  // for latency figures. Not used by the assembly.
  double source_time_s = 0.0;
  double reception_time_s = 0.0;
  std::uint64_t sequence_number = 0;
  // The caller's, carried with the sample into its epoch (the live server's per-agent solve
  // started on arrival). Not used by the assembly.
  std::shared_ptr<void> attachment;
};

enum class Admission {
  kAccepted,   // joined an open group or opened one
  kLate,       // its group was released already (or it is older than the newest released)
  kDuplicate,  // the agent delivered this time tag before
};
std::string_view ToString(Admission a);  // "accepted", "late", "duplicate"

struct AdmitResult {
  Admission admission = Admission::kAccepted;
  bool joined = false;  // the agent's first sample, or its first since it was lost
  std::string detail;   // for late and duplicate: what it collided with, for the events log
};

// Why a group was released.
enum class Release {
  kComplete,    // every agent it waited for delivered
  kDeadline,    // wait_s passed since its first sample
  kNewerReady,  // a later group was ready: its agents are past this one
  kOverflow,    // more than max_pending_epochs groups open
  kFlush,       // the server is stopping
};
std::string_view ToString(Release r);  // "complete", "deadline", "newer-ready", ...

// One epoch ready for the solver.
struct AssembledEpoch {
  gnss::GpsTime time;             // the earliest time tag of the group
  std::vector<Arrival> arrivals;  // one per agent, sorted by agent id
  Release release = Release::kComplete;
  double first_arrival_s = 0.0;
  // The alive agents that had not delivered when it was released (sorted).
  std::vector<std::string> missing;
};

class EpochAssembler {
 public:
  // options must be valid (asserted).
  explicit EpochAssembler(const AssemblerOptions& options);

  // Files one sample (its id must be a valid agent id: the caller validated it). The sample
  // is kept only when accepted; then the agent is alive.
  AdmitResult Add(Arrival arrival, double now_s);

  // The agent's writer lost its liveliness or left: groups stop waiting for it. True when it
  // was alive (false for an id never seen or already lost).
  bool MarkLost(const std::string& agent_id);

  // The groups that are ready at now_s, oldest first. Call it after Add / MarkLost and
  // whenever time passes (NextDeadline_s says when).
  std::vector<AssembledEpoch> Poll(double now_s);
  // Every open group, oldest first (Release::kFlush): the server is stopping.
  std::vector<AssembledEpoch> Flush();

  // Whether an open group (or one released but not yet returned by Poll) holds a sample of
  // the agent: the live server forgets a lost agent's state only once none does.
  bool Holds(const std::string& agent_id) const;

  // The earliest deadline of the open groups; nullopt when none is open.
  std::optional<double> NextDeadline_s() const;

  std::size_t pending_epochs() const { return pending_.open().size(); }
  std::size_t agents_seen() const { return seen_.size(); }
  const std::set<std::string>& alive_agents() const { return alive_; }
  // The earliest time tag of the newest group released; nullopt before the first release.
  std::optional<gnss::GpsTime> newest_released() const { return newest_released_; }

  const AssemblerOptions& options() const { return options_; }

 private:
  // A group's state besides its samples.
  struct Pending {
    double first_arrival_s = 0.0;
    bool has_newcomer = false;  // an agent was seen for the first time in this group
  };
  using Groups = collab::EpochGroups<Arrival, Pending>;
  using Group = Groups::Group;

  bool Ready(const Group& g, double now_s) const;
  bool Complete(const Group& g) const;
  AssembledEpoch Take(Group g, Release why);
  void Remember(const std::string& agent, const gnss::GpsTime& t);

  AssemblerOptions options_;
  Groups pending_;                          // the open groups, in time order
  std::vector<AssembledEpoch> overflowed_;  // released by Add, returned by the next Poll
  std::set<std::string> seen_;
  std::set<std::string> alive_;
  std::optional<gnss::GpsTime> newest_released_;
  // Per agent, the last time tags it delivered (accepted), oldest first.
  std::map<std::string, std::deque<gnss::GpsTime>> recent_times_;
};

}  // namespace canyon::server
