// The one grouping of receivers' epochs (collab/epoch_groups.h) that `canyon run` and
// `canyon server` share: closed cases, and the same groups whatever the order the epochs come
// in, as the live server's agents deliver them.
#include "canyon/collab/epoch_groups.h"

#include <algorithm>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace canyon::collab {
namespace {

const gnss::GpsTime kT0 = gnss::GpsTime::FromWeekTow(2108, 259200.0);

using Groups = EpochGroups<int>;

// Each group as "<its earliest time tag after kT0, in `unit_s`>: <receivers>".
std::vector<std::string> Describe(const std::deque<Groups::Group>& groups, double unit_s = 1e-3) {
  std::vector<std::string> out;
  for (const auto& g : groups) {
    std::ostringstream s;
    s << std::llround(std::floor((g.time - kT0) / unit_s + 1e-6)) << ':';
    for (const auto& [id, member] : g.by_receiver) s << ' ' << id;
    out.push_back(s.str());
  }
  return out;
}

TEST(EpochGroups, TagsWithinTheWindowOfTheEarliestAreOneEpochOnePerReceiver) {
  Groups groups;
  EXPECT_TRUE(groups.Add("RX1", kT0, 1).opened);
  EXPECT_FALSE(groups.Add("RX2", kT0 + 0.03, 2).opened);
  EXPECT_FALSE(groups.Add("RX3", kT0 + 0.05, 3).opened);  // 0.05 s: still the same epoch
  EXPECT_TRUE(groups.Add("RX4", kT0 + 0.051, 4).opened);  // beyond: an epoch of its own
  // RX1 is in the first group already; the second spans 0.041 s with it, and starts earlier.
  EXPECT_FALSE(groups.Add("RX1", kT0 + 0.01, 5).opened);
  EXPECT_EQ(Describe(groups.open()), (std::vector<std::string>{"0: RX1 RX2 RX3", "10: RX1 RX4"}));
  // The first group that takes it, in time order.
  EXPECT_FALSE(groups.Add("RX4", kT0 + 0.02, 6).opened);
  EXPECT_EQ(Describe(groups.open()),
            (std::vector<std::string>{"0: RX1 RX2 RX3 RX4", "10: RX1 RX4"}));
  // A receiver in every group whose span it would stretch beyond the window: a group of its own.
  EXPECT_TRUE(groups.Add("RX1", kT0 + 0.07, 7).opened);
  EXPECT_EQ(Describe(groups.open()),
            (std::vector<std::string>{"0: RX1 RX2 RX3 RX4", "10: RX1 RX4", "70: RX1"}));
}

TEST(EpochGroups, TakePassedClosesWhatALaterEpochCannotJoin) {
  Groups groups;
  groups.Add("RX1", kT0, 1);
  groups.Add("RX2", kT0 + 0.04, 2);
  groups.Add("RX1", kT0 + 1.0, 3);
  EXPECT_TRUE(groups.TakePassed(kT0 + 0.05).empty());
  const auto passed = groups.TakePassed(kT0 + 0.0501);
  EXPECT_EQ(Describe(passed), (std::vector<std::string>{"0: RX1 RX2"}));
  EXPECT_EQ(Describe(groups.open()), (std::vector<std::string>{"1000: RX1"}));
  EXPECT_EQ(Describe(groups.TakeAll()), (std::vector<std::string>{"1000: RX1"}));
  EXPECT_TRUE(groups.open().empty());
}

// Receivers at 1 Hz, each with its own clock offset within the window, some epochs missing:
// the groups are one per second with the receivers that have that second, whether the epochs
// come in time order (the runner) or shuffled (agents over DDS), and every group holds one
// epoch per receiver within the window.
TEST(EpochGroups, TheSameGroupsInAnyOrderOfArrival) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> offset_s(0.0, kSameEpoch_s);
  std::bernoulli_distribution dropped(0.1);
  struct Epoch {
    std::string id;
    gnss::GpsTime t;
  };
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Epoch> epochs;
    std::vector<std::string> expected;
    const int receivers = 2 + trial % 5;
    std::vector<double> offsets;
    for (int r = 0; r < receivers; ++r) offsets.push_back(offset_s(rng));
    for (int k = 0; k < 30; ++k) {
      std::set<std::string> present;
      for (int r = 0; r < receivers; ++r) {
        if (dropped(rng)) continue;
        std::string id = "R";
        id += std::to_string(r);  // appended: GCC 12 warns on "literal" + string (-Wrestrict)
        epochs.push_back({id, kT0 + (k + offsets[static_cast<std::size_t>(r)])});
        present.insert(id);
      }
      if (present.empty()) continue;
      std::ostringstream s;
      s << k << ':';
      for (const std::string& id : present) s << ' ' << id;
      expected.push_back(s.str());
    }
    for (int order = 0; order < 3; ++order) {
      if (order == 0) {
        std::stable_sort(
            epochs.begin(), epochs.end(), [](const Epoch& a, const Epoch& b) { return a.t < b.t; });
      } else {
        std::shuffle(epochs.begin(), epochs.end(), rng);
      }
      Groups groups;
      for (const Epoch& e : epochs) groups.Add(e.id, e.t, 0);
      for (const auto& g : groups.open()) EXPECT_LE(g.latest - g.time, kSameEpoch_s);
      EXPECT_EQ(Describe(groups.open(), 1.0), expected) << "trial " << trial << ", order " << order;
    }
  }
}

}  // namespace
}  // namespace canyon::collab
