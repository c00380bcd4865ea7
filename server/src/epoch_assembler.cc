// Raw epochs of many agents grouped by GNSS time, released when complete or at a deadline
// (epoch_assembler.h; docs/live.md, "Epoch assembly").
#include "canyon/server/epoch_assembler.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>

namespace canyon::server {
namespace {

std::string Num(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// "2108:259200.000" (GPS week and seconds of week, to the millisecond), for messages.
std::string WeekTow(const gnss::GpsTime& t) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%d:%.3f", t.Week(), t.Tow_s());
  return buf;
}

}  // namespace

std::string AssemblerOptions::Validate() const {
  if (!(same_epoch_s >= 0.0 && same_epoch_s < 1.0)) {
    return "AssemblerOptions::same_epoch_s = " + Num(same_epoch_s) + ", must be in [0, 1) s";
  }
  if (!(wait_s >= 0.0 && wait_s <= 60.0)) {
    return "AssemblerOptions::wait_s = " + Num(wait_s) + ", must be in [0, 60] s";
  }
  if (expected_agents < 0) {
    return "AssemblerOptions::expected_agents = " + std::to_string(expected_agents) +
           ", must be >= 0";
  }
  if (max_pending_epochs < 1) return "AssemblerOptions::max_pending_epochs = 0, must be >= 1";
  if (remembered_times_per_agent < 1) {
    return "AssemblerOptions::remembered_times_per_agent = 0, must be >= 1";
  }
  return "";
}

std::string_view ToString(Admission a) {
  switch (a) {
    case Admission::kAccepted:
      return "accepted";
    case Admission::kLate:
      return "late";
    case Admission::kDuplicate:
      return "duplicate";
  }
  return "?";
}

std::string_view ToString(Release r) {
  switch (r) {
    case Release::kComplete:
      return "complete";
    case Release::kDeadline:
      return "deadline";
    case Release::kNewerReady:
      return "newer-ready";
    case Release::kOverflow:
      return "overflow";
    case Release::kFlush:
      return "flush";
  }
  return "?";
}

EpochAssembler::EpochAssembler(const AssemblerOptions& options)
    : options_(options), pending_(options.same_epoch_s) {
  assert(options_.Validate().empty());
}

void EpochAssembler::Remember(const std::string& agent, const gnss::GpsTime& t) {
  std::deque<gnss::GpsTime>& times = recent_times_[agent];
  times.push_back(t);
  while (times.size() > options_.remembered_times_per_agent) times.pop_front();
}

AdmitResult EpochAssembler::Add(Arrival arrival, double now_s) {
  (void)now_s;  // the deadline runs from the group's first arrival, arrival.arrival_s
  AdmitResult out;
  const std::string& agent = arrival.input.id;
  const gnss::GpsTime t = arrival.input.rx_time;

  // The same agent and time tag again: a resend, or a replay.
  if (const auto it = recent_times_.find(agent); it != recent_times_.end()) {
    if (std::find(it->second.begin(), it->second.end(), t) != it->second.end()) {
      out.admission = Admission::kDuplicate;
      out.detail = "time tag " + WeekTow(t) + " delivered before by this agent";
      return out;
    }
  }
  // Older than (or in) the newest epoch released: the solver is past it.
  if (newest_released_ && t - *newest_released_ <= options_.same_epoch_s) {
    out.admission = Admission::kLate;
    out.detail =
        "time tag " + WeekTow(t) + ", epoch " + WeekTow(*newest_released_) + " already processed";
    return out;
  }

  out.joined = alive_.insert(agent).second;
  const bool newcomer = seen_.insert(agent).second;
  Remember(agent, t);

  // The first open group it fits, by collab::EpochGroups' rule (whatever the order of
  // arrival), or a group of its own.
  const double arrival_s = arrival.arrival_s;
  const std::string id = agent;  // `agent` is arrival's, which moves into the group
  const Groups::Placed placed = pending_.Add(id, t, std::move(arrival));
  if (placed.opened) placed.group->extra.first_arrival_s = arrival_s;
  placed.group->extra.has_newcomer = placed.group->extra.has_newcomer || newcomer;
  if (pending_.open().size() > options_.max_pending_epochs) {
    for (Group& g : pending_.TakeFront(pending_.open().size() - options_.max_pending_epochs)) {
      overflowed_.push_back(Take(std::move(g), Release::kOverflow));
    }
  }
  return out;
}

bool EpochAssembler::MarkLost(const std::string& agent_id) { return alive_.erase(agent_id) > 0; }

bool EpochAssembler::Holds(const std::string& agent_id) const {
  for (const Group& g : pending_.open()) {
    if (g.by_receiver.count(agent_id)) return true;
  }
  for (const AssembledEpoch& e : overflowed_) {
    for (const Arrival& a : e.arrivals) {
      if (a.input.id == agent_id) return true;
    }
  }
  return false;
}

bool EpochAssembler::Ready(const Group& g, double now_s) const {
  if (now_s >= g.extra.first_arrival_s + options_.wait_s) return true;
  return Complete(g);
}

bool EpochAssembler::Complete(const Group& g) const {
  if (options_.expected_agents > 0) {
    if (seen_.size() < static_cast<std::size_t>(options_.expected_agents)) return false;
  } else if (g.extra.has_newcomer) {
    return false;
  }
  // Fewer agents than are alive: one is missing (checked first, as every Poll asks).
  if (g.by_receiver.size() < alive_.size()) return false;
  return std::all_of(alive_.begin(), alive_.end(), [&](const std::string& a) {
    return g.by_receiver.count(a) > 0;
  });
}

AssembledEpoch EpochAssembler::Take(Group g, Release why) {
  AssembledEpoch e;
  e.time = g.time;
  e.release = why;
  e.first_arrival_s = g.extra.first_arrival_s;
  e.arrivals.reserve(g.by_receiver.size());
  for (auto& [id, a] : g.by_receiver) e.arrivals.push_back(std::move(a));  // std::map: id order
  for (const std::string& a : alive_) {
    if (!g.by_receiver.count(a)) e.missing.push_back(a);
  }
  if (!newest_released_ || *newest_released_ < g.time) newest_released_ = g.time;
  return e;
}

std::vector<AssembledEpoch> EpochAssembler::Poll(double now_s) {
  std::vector<AssembledEpoch> out = std::move(overflowed_);
  overflowed_.clear();
  // The newest ready group releases every older one with it: a complete group holds every
  // alive agent, each past the older groups (DDS delivers an agent's samples in order).
  const std::deque<Group>& open = pending_.open();
  std::size_t last = open.size();
  for (std::size_t i = open.size(); i-- > 0;) {
    if (Ready(open[i], now_s)) {
      last = i;
      break;
    }
  }
  if (last == open.size()) return out;
  for (Group& g : pending_.TakeFront(last + 1)) {
    Release why = Release::kNewerReady;
    if (Complete(g)) {
      why = Release::kComplete;
    } else if (now_s >= g.extra.first_arrival_s + options_.wait_s) {
      why = Release::kDeadline;
    }
    out.push_back(Take(std::move(g), why));
  }
  return out;
}

std::vector<AssembledEpoch> EpochAssembler::Flush() {
  std::vector<AssembledEpoch> out = std::move(overflowed_);
  overflowed_.clear();
  for (Group& g : pending_.TakeAll()) out.push_back(Take(std::move(g), Release::kFlush));
  return out;
}

std::optional<double> EpochAssembler::NextDeadline_s() const {
  std::optional<double> next;
  for (const Group& g : pending_.open()) {
    const double d = g.extra.first_arrival_s + options_.wait_s;
    if (!next || d < *next) next = d;
  }
  return next;
}

}  // namespace canyon::server
