// agent/recording.h: a recording's observation epochs become raw-epoch messages in order (event
// records skipped, sequence numbers 0, 1, ...), from which the server takes exactly what
// `canyon run` takes from the RINEX epochs; the navigation data goes whole, or windowed when it
// does not fit; bad input comes back located.
#include "canyon/agent/recording.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../dds/dds_test_support.h"
#include "canyon/dds/convert.h"
#include "canyon/gnss/measurement.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/rinex_obs.h"
#include "test_paths.h"

namespace canyon::agent {
namespace {

using canyon::testing::TestDataPath;

ReceiverRecording Recording(const std::string& obs, const std::string& nav) {
  auto o = gnss::ReadRinexObsFile(TestDataPath(obs));
  auto n = gnss::ReadRinexNavFile(TestDataPath(nav));
  EXPECT_TRUE(o.ok() && n.ok());
  ReceiverRecording r;
  r.name = obs;
  r.receiver_model = "test receiver";
  r.obs = std::move(o.value);
  r.nav = std::move(n.value);
  return r;
}

void ExpectSameMeasurements(const std::vector<gnss::CodeMeasurement>& a,
                            const std::vector<gnss::CodeMeasurement>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].sat, b[i].sat);
    EXPECT_EQ(a[i].code, b[i].code);
    EXPECT_EQ(a[i].pseudorange_m, b[i].pseudorange_m);  // bit for bit
    EXPECT_EQ(a[i].cn0_dbhz.has_value(), b[i].cn0_dbhz.has_value());
    if (a[i].cn0_dbhz && b[i].cn0_dbhz) {
      EXPECT_EQ(*a[i].cn0_dbhz, *b[i].cn0_dbhz);
    }
    EXPECT_EQ(a[i].lli, b[i].lli);
  }
}

TEST(BuildAgentMessagesTest, ObservationEpochsInOrderWithWhatRunWouldTake) {
  // Epoch flags 0-6: the event records (2-5) carry no measurements.
  const ReceiverRecording r = Recording("rinex/v304_mixed_events.rnx", "rinex/nav/mixed_v304.rnx");
  const auto m = BuildAgentMessages("RX7", r);
  ASSERT_TRUE(m.ok()) << m.errors.front().ToString();
  std::vector<const gnss::ObsEpoch*> observed;
  for (const gnss::ObsEpoch& e : r.obs.epochs) {
    if (e.has_time && e.IsObservation()) observed.push_back(&e);
  }
  ASSERT_GE(observed.size(), 2u);
  ASSERT_EQ(m.value.epochs.size(), observed.size());
  EXPECT_EQ(m.value.skipped_events, r.obs.epochs.size() - observed.size());
  EXPECT_GT(m.value.skipped_events, 0u);
  const gnss::SignalPreferences prefs = gnss::SignalPreferences::SingleFrequencyDefaults();
  for (std::size_t k = 0; k < observed.size(); ++k) {
    const msg::RawEpoch& e = m.value.epochs[k];
    EXPECT_EQ(e.agent_id(), "RX7");
    EXPECT_EQ(e.sequence_number(), k);
    EXPECT_EQ(e.receiver_model(), "test receiver");
    EXPECT_EQ(dds::FromMessage(e.rx_time()), observed[k]->time);
    EXPECT_EQ(m.value.times[k], observed[k]->time);
    ExpectSameMeasurements(dds::CodeMeasurementsFromMessage(e, prefs),
                           gnss::ExtractCodeMeasurements(r.obs.header, *observed[k], prefs));
  }
  EXPECT_EQ(m.value.nav_note, "whole");
  EXPECT_EQ(m.value.nav_ephemerides, r.nav.NumEphemerides());
  EXPECT_EQ(m.value.nav.source_id(), "RX7");
  EXPECT_EQ(dds::NavDataFromMessage(m.value.nav).NumEphemerides(), r.nav.NumEphemerides());
}

TEST(BuildAgentMessagesTest, MaxEpochsKeepsTheFirst) {
  const ReceiverRecording r = Recording("rinex/v304_mixed_events.rnx", "rinex/nav/mixed_v304.rnx");
  const auto all = BuildAgentMessages("RX7", r);
  const auto one = BuildAgentMessages("RX7", r, 1);
  ASSERT_TRUE(all.ok() && one.ok());
  ASSERT_EQ(one.value.epochs.size(), 1u);
  EXPECT_EQ(one.value.times.front(), all.value.times.front());
}

TEST(BuildAgentMessagesTest, BadInputIsLocated) {
  ReceiverRecording r = Recording("rinex/v304_mixed_events.rnx", "rinex/nav/mixed_v304.rnx");
  const auto bad_id = BuildAgentMessages("../RX1", r);
  ASSERT_EQ(bad_id.errors.size(), 1u);
  EXPECT_EQ(bad_id.errors[0].field, "agent id");
  EXPECT_EQ(bad_id.errors[0].file, "rinex/v304_mixed_events.rnx");

  // Time tags that go back (the first two observation epochs swapped): the epoch's line.
  std::vector<std::size_t> observed;
  for (std::size_t i = 0; i < r.obs.epochs.size(); ++i) {
    if (r.obs.epochs[i].has_time && r.obs.epochs[i].IsObservation()) observed.push_back(i);
  }
  ASSERT_GE(observed.size(), 2u);
  std::swap(r.obs.epochs[observed[0]], r.obs.epochs[observed[1]]);
  const auto back = BuildAgentMessages("RX1", r);
  ASSERT_EQ(back.errors.size(), 1u);
  EXPECT_GT(back.errors[0].line, 0);
  EXPECT_EQ(back.errors[0].line, r.obs.epochs[observed[1]].source_line);
  EXPECT_EQ(back.errors[0].field, "epoch time");
  EXPECT_NE(back.errors[0].message.find("time tags must increase"), std::string::npos)
      << back.errors[0].ToString();

  ReceiverRecording empty = r;
  empty.obs.epochs.clear();
  const auto none = BuildAgentMessages("RX1", empty);
  ASSERT_EQ(none.errors.size(), 1u);
  EXPECT_EQ(none.errors[0].ToString(),
            "rinex/v304_mixed_events.rnx: epochs: no observation epoch to publish");
}

TEST(BuildAgentMessagesTest, NavigationDataTooLargeGoesAsAWindowAroundTheEpochs) {
  // 4000 GPS sets, 32 an hour: 125 hours, more than a message holds (2048).
  ReceiverRecording r = Recording("rinex/v303_gps_scale.obs", "rinex/nav/gps_v210.05n");
  r.nav = dds::testing::SyntheticNav(4000);
  for (gnss::ObsEpoch& e : r.obs.epochs) {
    e.time = dds::testing::TestEpochTime() + 50 * 3600.0 + (e.time - r.obs.epochs.front().time);
  }
  const auto m = BuildAgentMessages("RX1", r);
  ASSERT_TRUE(m.ok()) << m.errors.front().ToString();
  EXPECT_NE(m.value.nav_note.find("window of +-"), std::string::npos) << m.value.nav_note;
  const gnss::NavData sent = dds::NavDataFromMessage(m.value.nav);
  EXPECT_EQ(sent.NumEphemerides(), m.value.nav_ephemerides);
  EXPECT_LE(sent.NumEphemerides(), dds::kKeplerCapacity);
  EXPECT_GT(sent.NumEphemerides(), 32u * 8);  // at least +-4 h of sets
  for (const auto& [sat, list] : sent.kepler) {
    for (const gnss::KeplerEphemeris& e : list) {
      EXPECT_LE(std::abs(e.toe - m.value.times.front()), 4 * 3600.0 + 60.0);
    }
  }
}

}  // namespace
}  // namespace canyon::agent
