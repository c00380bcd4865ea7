// The server's counters: every hostile kind of raw epoch that dds::ValidateRawEpoch rejects is
// classified by its reason into the kind the status and logs count; the latency window's
// nearest-rank percentiles on closed cases and over its bound.
#include "canyon/server/server_stats.h"

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "../dds/dds_test_support.h"
#include "canyon/dds/validate.h"

namespace canyon::server {
namespace {

using dds::testing::SyntheticRawEpoch;
using dds::testing::TestEpochTime;

// The kind of the reason validation gives for `m` against a reference time of TestEpochTime.
RejectKind KindOf(const msg::RawEpoch& m) {
  dds::RawEpochLimits limits;
  limits.reference_time = TestEpochTime();
  const std::string reason = dds::ValidateRawEpoch(m, limits);
  EXPECT_FALSE(reason.empty());
  return ClassifyRejection(reason);
}

TEST(ServerStatsTest, ValidationReasonsAreClassifiedByKind) {
  msg::RawEpoch good = SyntheticRawEpoch("RX1", 20);
  dds::RawEpochLimits limits;
  limits.reference_time = TestEpochTime();
  ASSERT_EQ(dds::ValidateRawEpoch(good, limits), "");

  msg::RawEpoch m = good;
  m.agent_id("");
  EXPECT_EQ(KindOf(m), RejectKind::kInvalidId);
  m.agent_id(std::string(100, 'a'));
  EXPECT_EQ(KindOf(m), RejectKind::kInvalidId);
  m.agent_id("../etc");
  EXPECT_EQ(KindOf(m), RejectKind::kInvalidId);

  m = good;
  m.rx_time(dds::ToMessage(TestEpochTime() - 86400.0));
  EXPECT_EQ(KindOf(m), RejectKind::kStale);
  m.rx_time(dds::ToMessage(TestEpochTime() + 86400.0));
  EXPECT_EQ(KindOf(m), RejectKind::kAhead);
  msg::GnssTime bad_tow = dds::ToMessage(TestEpochTime());
  bad_tow.tow_ns(-1);
  m.rx_time(bad_tow);
  EXPECT_EQ(KindOf(m), RejectKind::kInvalidTime);

  EXPECT_EQ(KindOf(SyntheticRawEpoch("RX1", 500)), RejectKind::kTooManyMeasurements);

  m = good;
  m.measurements()[3].pseudorange_m(std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(KindOf(m), RejectKind::kNonFinite);
  m = good;
  m.measurements()[3].doppler_hz(std::numeric_limits<double>::infinity());
  EXPECT_EQ(KindOf(m), RejectKind::kNonFinite);

  m = good;
  m.measurements()[3].pseudorange_m(1e9);
  EXPECT_EQ(KindOf(m), RejectKind::kInvalidMeasurement);
  m = good;
  m.measurements()[4] = m.measurements()[3];  // the same satellite and signal twice
  EXPECT_EQ(KindOf(m), RejectKind::kInvalidMeasurement);
}

TEST(ServerStatsTest, KindNamesRoundTrip) {
  for (std::size_t i = 0; i < kNumRejectKinds; ++i) {
    const auto k = static_cast<RejectKind>(i);
    EXPECT_EQ(RejectKindFromString(ToString(k)), k) << ToString(k);
  }
  EXPECT_EQ(ToString(RejectKind::kNonFinite), "non-finite");
  EXPECT_FALSE(RejectKindFromString("bogus"));
}

TEST(ServerStatsTest, CountsByKindAndTheLastReason) {
  ServerStats s;
  s.raw_received = 5;
  s.raw_accepted = 2;
  s.Reject(RejectKind::kInvalidId, "agent_id: empty");
  s.Reject(RejectKind::kDuplicate, "time tag 2108:1.000 delivered before by this agent");
  s.Reject(RejectKind::kDuplicate, "again");
  s.Reject(RejectKind::kInvalidNav, "source X: ...");  // a nav message, not a raw sample
  EXPECT_EQ(s.Rejected(RejectKind::kDuplicate), 2u);
  EXPECT_EQ(s.TotalRejected(), 3u);
  EXPECT_EQ(s.last_rejection, "invalid-nav: source X: ...");
  EXPECT_EQ(s.CountsLine(), "received 5, accepted 2, invalid-id 1, duplicate 2, invalid-nav 1");
}

TEST(ServerStatsTest, PercentilesByNearestRank) {
  LatencyWindow w(1000);
  EXPECT_EQ(w.Percentile(50), 0.0);
  EXPECT_EQ(w.Max(), 0.0);
  for (int i = 100; i >= 1; --i) w.Add(i * 0.001);  // 1..100 ms, in reverse
  EXPECT_DOUBLE_EQ(w.Percentile(50), 0.050);
  EXPECT_DOUBLE_EQ(w.Percentile(90), 0.090);
  EXPECT_DOUBLE_EQ(w.Percentile(99), 0.099);
  EXPECT_DOUBLE_EQ(w.Percentile(100), 0.100);
  EXPECT_DOUBLE_EQ(w.Percentile(0), 0.001);
  EXPECT_DOUBLE_EQ(w.Max(), 0.100);
  LatencyWindow one(10);
  one.Add(0.7);
  EXPECT_DOUBLE_EQ(one.Percentile(99), 0.7);
}

TEST(ServerStatsTest, TheWindowKeepsTheLatestValues) {
  LatencyWindow w(4);
  for (double v : {9.0, 9.0, 9.0, 9.0, 1.0, 2.0, 3.0, 4.0}) w.Add(v);
  EXPECT_EQ(w.size(), 4u);
  EXPECT_EQ(w.total(), 8u);
  EXPECT_DOUBLE_EQ(w.Max(), 4.0);
  EXPECT_DOUBLE_EQ(w.Percentile(50), 2.0);
}

}  // namespace
}  // namespace canyon::server
