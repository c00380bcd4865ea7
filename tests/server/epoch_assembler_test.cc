// The epoch assembly of the live server, on closed cases with a fake clock: agents at the same
// time tag are one epoch, released as soon as all alive agents delivered; a straggler after the
// deadline is late; a duplicate is one; a lost agent is no longer waited for; canyon run's
// 0.05 s grouping; release in time order; the bound on open groups.
#include "canyon/server/epoch_assembler.h"

#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace canyon::server {
namespace {

// GPST 2020-06-03 03:00:00 (week 2108), the five-receivers scenario's start.
const gnss::GpsTime kT0 =
    gnss::GpsTime::FromWeekTowNs(2108, (3 * 86400LL + 3 * 3600LL) * gnss::kNsPerSecond);

Arrival Sample(const std::string& agent, double dt_s, double arrival_s) {
  Arrival a;
  a.input.id = agent;
  a.input.rx_time = kT0 + dt_s;
  a.arrival_s = arrival_s;
  return a;
}

AssemblerOptions Options(int expected = 0, double wait_s = 0.2) {
  AssemblerOptions o;
  o.expected_agents = expected;
  o.wait_s = wait_s;
  return o;
}

std::vector<std::string> Ids(const AssembledEpoch& e) {
  std::vector<std::string> ids;
  for (const Arrival& a : e.arrivals) ids.push_back(a.input.id);
  return ids;
}

TEST(EpochAssemblerTest, OptionsValidate) {
  EXPECT_EQ(AssemblerOptions{}.Validate(), "");
  AssemblerOptions o;
  o.wait_s = -1;
  EXPECT_EQ(o.Validate(), "AssemblerOptions::wait_s = -1, must be in [0, 60] s");
  o = {};
  o.same_epoch_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(o.Validate().find("same_epoch_s = nan"), std::string::npos);
  o = {};
  o.expected_agents = -2;
  EXPECT_EQ(o.Validate(), "AssemblerOptions::expected_agents = -2, must be >= 0");
}

TEST(EpochAssemblerTest, TwoAgentsAtTheSameTimeAreOneEpochReleasedWhenBothDelivered) {
  EpochAssembler as(Options(/*expected=*/2));
  EXPECT_TRUE(as.Add(Sample("RX2", 0.0, 10.000), 10.000).joined);
  EXPECT_TRUE(as.Poll(10.001).empty());  // RX1 is expected and not seen yet
  const AdmitResult r = as.Add(Sample("RX1", 0.0, 10.002), 10.002);
  EXPECT_EQ(r.admission, Admission::kAccepted);
  EXPECT_TRUE(r.joined);
  const std::vector<AssembledEpoch> ready = as.Poll(10.002);  // long before the deadline
  ASSERT_EQ(ready.size(), 1u);
  EXPECT_EQ(ready[0].release, Release::kComplete);
  EXPECT_EQ(ready[0].time, kT0);
  EXPECT_EQ(Ids(ready[0]), (std::vector<std::string>{"RX1", "RX2"}));  // agent-id order
  EXPECT_TRUE(ready[0].missing.empty());
  EXPECT_EQ(as.pending_epochs(), 0u);

  // The next second: the two known agents, complete again as soon as both are in.
  as.Add(Sample("RX1", 1.0, 11.0), 11.0);
  EXPECT_TRUE(as.Poll(11.0).empty());
  as.Add(Sample("RX2", 1.0, 11.001), 11.001);
  const auto next = as.Poll(11.001);
  ASSERT_EQ(next.size(), 1u);
  EXPECT_EQ(next[0].release, Release::kComplete);
  EXPECT_EQ(next[0].time, kT0 + 1.0);
}

TEST(EpochAssemblerTest, WithoutExpectedAgentsTheFirstEpochWaitsForItsDeadline) {
  // Agents not announced: an epoch in which one is seen first waits (others may be joining),
  // then the agents seen are the ones waited for.
  EpochAssembler as(Options(/*expected=*/0, /*wait_s=*/0.2));
  as.Add(Sample("A", 0.0, 1.00), 1.00);
  EXPECT_TRUE(as.Poll(1.01).empty());
  as.Add(Sample("B", 0.0, 1.05), 1.05);
  EXPECT_TRUE(as.Poll(1.19).empty());
  const auto first = as.Poll(1.20);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0].release, Release::kDeadline);
  EXPECT_EQ(Ids(first[0]), (std::vector<std::string>{"A", "B"}));
  as.Add(Sample("A", 1.0, 2.00), 2.00);
  EXPECT_TRUE(as.Poll(2.00).empty());
  as.Add(Sample("B", 1.0, 2.01), 2.01);
  const auto second = as.Poll(2.01);
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(second[0].release, Release::kComplete);
}

TEST(EpochAssemblerTest, AStragglerAfterTheDeadlineIsLate) {
  EpochAssembler as(Options(/*expected=*/3, /*wait_s=*/0.2));
  as.Add(Sample("RX1", 0.0, 5.00), 5.00);
  as.Add(Sample("RX2", 0.0, 5.01), 5.01);
  EXPECT_TRUE(as.Poll(5.199).empty());
  const auto ready = as.Poll(5.200);
  ASSERT_EQ(ready.size(), 1u);
  EXPECT_EQ(ready[0].release, Release::kDeadline);
  EXPECT_EQ(ready[0].arrivals.size(), 2u);
  // RX3 was never seen: not alive, so not "missing" either.
  EXPECT_TRUE(ready[0].missing.empty());

  const AdmitResult late = as.Add(Sample("RX3", 0.0, 5.30), 5.30);
  EXPECT_EQ(late.admission, Admission::kLate);
  EXPECT_EQ(late.detail, "time tag 2108:270000.000, epoch 2108:270000.000 already processed");
  EXPECT_FALSE(late.joined);
  EXPECT_EQ(as.agents_seen(), 2u);  // a late sample does not make an agent
  // Within canyon run's 0.05 s of the released epoch: late too; older: late.
  EXPECT_EQ(as.Add(Sample("RX3", 0.04, 5.31), 5.31).admission, Admission::kLate);
  EXPECT_EQ(as.Add(Sample("RX3", -3.0, 5.32), 5.32).admission, Admission::kLate);
  // The next epoch is open to it.
  EXPECT_EQ(as.Add(Sample("RX3", 1.0, 6.0), 6.0).admission, Admission::kAccepted);
}

TEST(EpochAssemblerTest, TheSameAgentAndTimeTwiceIsADuplicate) {
  EpochAssembler as(Options(/*expected=*/2));
  as.Add(Sample("RX1", 0.0, 1.0), 1.0);
  // While its epoch is open ...
  const AdmitResult open = as.Add(Sample("RX1", 0.0, 1.01), 1.01);
  EXPECT_EQ(open.admission, Admission::kDuplicate);
  EXPECT_EQ(open.detail, "time tag 2108:270000.000 delivered before by this agent");
  as.Add(Sample("RX2", 0.0, 1.02), 1.02);
  const auto ready = as.Poll(1.02);
  ASSERT_EQ(ready.size(), 1u);
  EXPECT_EQ(ready[0].arrivals.size(), 2u);  // the duplicate did not replace the first
  // ... and after it was released (a duplicate is told apart from a late sample).
  EXPECT_EQ(as.Add(Sample("RX2", 0.0, 1.5), 1.5).admission, Admission::kDuplicate);
  // The same time from another agent that never sent it is late, not a duplicate.
  EXPECT_EQ(as.Add(Sample("RX3", 0.0, 1.5), 1.5).admission, Admission::kLate);
}

TEST(EpochAssemblerTest, ALostAgentIsNoLongerWaitedFor) {
  EpochAssembler as(Options(/*expected=*/3, /*wait_s=*/0.5));
  for (const char* id : {"RX1", "RX2", "RX3"}) as.Add(Sample(id, 0.0, 1.0), 1.0);
  ASSERT_EQ(as.Poll(1.0).size(), 1u);
  as.Add(Sample("RX1", 1.0, 2.0), 2.0);
  as.Add(Sample("RX2", 1.0, 2.0), 2.0);
  EXPECT_TRUE(as.Poll(2.1).empty());  // RX3 is alive: waited for
  EXPECT_TRUE(as.MarkLost("RX3"));
  EXPECT_FALSE(as.MarkLost("RX3"));  // already lost
  EXPECT_FALSE(as.MarkLost("nobody"));
  const auto ready = as.Poll(2.1);  // at once, not at the deadline of 2.5
  ASSERT_EQ(ready.size(), 1u);
  EXPECT_EQ(ready[0].release, Release::kComplete);
  EXPECT_EQ(Ids(ready[0]), (std::vector<std::string>{"RX1", "RX2"}));
  EXPECT_EQ(as.alive_agents().size(), 2u);
  // It comes back: alive again, and waited for again.
  EXPECT_TRUE(as.Add(Sample("RX3", 2.0, 3.0), 3.0).joined);
  as.Add(Sample("RX1", 2.0, 3.0), 3.0);
  EXPECT_TRUE(as.Poll(3.0).empty());
  as.Add(Sample("RX2", 2.0, 3.01), 3.01);
  EXPECT_EQ(as.Poll(3.01).size(), 1u);
}

TEST(EpochAssemblerTest, AnAgentMissingAtTheDeadlineIsNamed) {
  EpochAssembler as(Options(/*expected=*/2, /*wait_s=*/0.2));
  as.Add(Sample("RX1", 0.0, 1.0), 1.0);
  as.Add(Sample("RX2", 0.0, 1.0), 1.0);
  ASSERT_EQ(as.Poll(1.0).size(), 1u);
  as.Add(Sample("RX1", 1.0, 2.0), 2.0);
  const auto ready = as.Poll(2.2);
  ASSERT_EQ(ready.size(), 1u);
  EXPECT_EQ(ready[0].release, Release::kDeadline);
  EXPECT_EQ(ready[0].missing, std::vector<std::string>{"RX2"});
}

TEST(EpochAssemblerTest, TimeTagsWithinFiftyMillisecondsOfTheEarliestAreOneEpoch) {
  // collab::EpochGroups' rule, canyon run's: a group takes the epochs within 0.05 s of its
  // earliest.
  EpochAssembler as(Options(/*expected=*/4));
  as.Add(Sample("B", 0.030, 1.0), 1.0);  // arrives first, but is not the earliest
  as.Add(Sample("A", 0.000, 1.0), 1.0);
  as.Add(Sample("C", 0.049, 1.0), 1.0);  // within 0.05 s of the earliest: in
  as.Add(Sample("D", 0.051, 1.0), 1.0);  // beyond: a group of its own
  const auto ready = as.Poll(1.3);
  ASSERT_EQ(ready.size(), 2u);
  EXPECT_EQ(ready[0].time, kT0);
  EXPECT_EQ(Ids(ready[0]), (std::vector<std::string>{"A", "B", "C"}));
  EXPECT_EQ(ready[1].time, kT0 + 0.051);
  EXPECT_EQ(Ids(ready[1]), std::vector<std::string>{"D"});
}

TEST(EpochAssemblerTest, ACompleteEpochReleasesTheOlderOnesFirst) {
  EpochAssembler as(Options(/*expected=*/2, /*wait_s=*/10.0));
  as.Add(Sample("RX1", 0.0, 1.0), 1.0);
  as.Add(Sample("RX2", 0.0, 1.0), 1.0);
  ASSERT_EQ(as.Poll(1.0).size(), 1u);
  as.Add(Sample("RX1", 1.0, 2.0), 2.0);  // RX2's epoch 1 never comes
  as.Add(Sample("RX1", 2.0, 3.0), 3.0);
  as.Add(Sample("RX2", 2.0, 3.0), 3.0);  // RX2 is past epoch 1
  const auto ready = as.Poll(3.0);
  ASSERT_EQ(ready.size(), 2u);
  EXPECT_EQ(ready[0].time, kT0 + 1.0);
  EXPECT_EQ(ready[0].release, Release::kNewerReady);
  EXPECT_EQ(ready[1].time, kT0 + 2.0);
  EXPECT_EQ(ready[1].release, Release::kComplete);
}

TEST(EpochAssemblerTest, OpenGroupsAreBounded) {
  AssemblerOptions o = Options(/*expected=*/5, /*wait_s=*/60.0);
  o.max_pending_epochs = 3;
  EpochAssembler as(o);
  for (int k = 0; k < 5; ++k) as.Add(Sample("RX1", k, 1.0), 1.0);
  EXPECT_EQ(as.pending_epochs(), 3u);
  const auto out = as.Poll(1.0);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].release, Release::kOverflow);
  EXPECT_EQ(out[0].time, kT0);
  EXPECT_EQ(out[1].time, kT0 + 1.0);
  const auto rest = as.Flush();
  ASSERT_EQ(rest.size(), 3u);
  EXPECT_EQ(rest[0].release, Release::kFlush);
  EXPECT_EQ(rest[2].time, kT0 + 4.0);
  EXPECT_EQ(as.pending_epochs(), 0u);
  EXPECT_FALSE(as.NextDeadline_s().has_value());
}

TEST(EpochAssemblerTest, NextDeadlineIsTheEarliestOpenGroupsFirstArrivalPlusTheWait) {
  EpochAssembler as(Options(/*expected=*/2, /*wait_s=*/0.25));
  EXPECT_FALSE(as.NextDeadline_s());
  as.Add(Sample("RX1", 1.0, 7.5), 7.5);
  as.Add(Sample("RX1", 0.0, 7.6), 7.6);  // an older epoch arriving later
  ASSERT_TRUE(as.NextDeadline_s());
  EXPECT_DOUBLE_EQ(*as.NextDeadline_s(), 7.75);
}

}  // namespace
}  // namespace canyon::server
