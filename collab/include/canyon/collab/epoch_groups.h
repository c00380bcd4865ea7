// Receivers' epochs grouped into the epochs the collaborative solver takes: one rule, in one
// place, for the offline runner (pipeline/run.h: every recording's epochs at once) and the live
// server (server/epoch_assembler.h: agents' samples one by one, in any order).
//
// The rule: an epoch of a receiver at time tag t joins the first open group, in time order,
// that holds no epoch of that receiver yet and whose time tags, with t, stay within
// same_epoch_s of each other (the group's earliest to its latest); otherwise it opens a group
// of its own. A group is one epoch of every receiver it holds, solved together (the double
// differences pair receivers within gnss::DdOptions::max_epoch_offset_s, 0.05 s too).
//
// Which groups are open is the caller's: the live server releases a group when its agents
// have delivered or its deadline passed; the runner, whose epochs come in time order, closes a
// group as soon as the next epoch is more than same_epoch_s after its earliest (no later one
// can join it).
#pragma once

#include <algorithm>
#include <cstddef>
#include <deque>
#include <map>
#include <string>
#include <utility>

#include "canyon/gnss/time.h"

namespace canyon::collab {

// Time tags within this of a group's earliest are one epoch (s): `canyon run`'s grouping and
// `canyon server`'s (server::AssemblerOptions::same_epoch_s by default).
inline constexpr double kSameEpoch_s = 0.05;

// Open groups of members, one per receiver id; `Extra` is the caller's per-group state (the
// live server's arrival times). Groups are kept in time order of their earliest tag.
template <typename Member, typename Extra = std::nullptr_t>
class EpochGroups {
 public:
  struct Group {
    gnss::GpsTime time;                         // the earliest time tag in it
    gnss::GpsTime latest;                       // the latest
    std::map<std::string, Member> by_receiver;  // one member per receiver, in id order
    Extra extra{};
  };
  struct Placed {
    Group* group = nullptr;
    bool opened = false;  // the member opened the group
  };

  explicit EpochGroups(double same_epoch_s = kSameEpoch_s) : same_epoch_s_(same_epoch_s) {}

  // Files the member of receiver `id` at time tag `t` by the rule above.
  Placed Add(const std::string& id, const gnss::GpsTime& t, Member member) {
    for (Group& g : open_) {
      if (g.by_receiver.count(id)) continue;
      const gnss::GpsTime lo = std::min(g.time, t), hi = std::max(g.latest, t);
      if (hi - lo <= same_epoch_s_) {
        g.time = lo;
        g.latest = hi;
        g.by_receiver.emplace(id, std::move(member));
        return {&g, false};
      }
    }
    const auto at =
        std::upper_bound(open_.begin(), open_.end(), t, [](const gnss::GpsTime& v, const Group& x) {
          return v < x.time;
        });
    Group& g = *open_.insert(at, Group{t, t, {}, Extra{}});
    g.by_receiver.emplace(id, std::move(member));
    return {&g, true};
  }

  // The oldest open groups that an epoch at `t` or later can no longer join (their earliest
  // more than same_epoch_s before it), taken out in time order: what a caller whose epochs
  // come in time order closes before adding the one at `t`.
  std::deque<Group> TakePassed(const gnss::GpsTime& t) {
    std::deque<Group> out;
    while (!open_.empty() && t - open_.front().time > same_epoch_s_) {
      out.push_back(std::move(open_.front()));
      open_.pop_front();
    }
    return out;
  }

  // The first n open groups (n <= open().size()), taken out in time order.
  std::deque<Group> TakeFront(std::size_t n) {
    std::deque<Group> out(std::make_move_iterator(open_.begin()),
                          std::make_move_iterator(open_.begin() + static_cast<std::ptrdiff_t>(n)));
    open_.erase(open_.begin(), open_.begin() + static_cast<std::ptrdiff_t>(n));
    return out;
  }
  std::deque<Group> TakeAll() { return TakeFront(open_.size()); }

  const std::deque<Group>& open() const { return open_; }
  std::deque<Group>& open() { return open_; }
  double same_epoch_s() const { return same_epoch_s_; }

 private:
  double same_epoch_s_;
  std::deque<Group> open_;
};

}  // namespace canyon::collab
