// `canyon agent` replaying a real recording: the Hong Kong TST u-blox F9P file (986 epochs of
// GPS, GLONASS, Galileo, BeiDou and QZSS at 1 Hz, ../shared/data/hk-tst-f9p-static-2020) with
// its HKSC broadcast files, at 200 times real time to a stand-in server in this process: every
// observation epoch once, in order, exactly the message made of the RINEX epoch.
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/dds/convert.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/rinex_obs.h"
#include "live_test_support.h"
#include "shared_datasets.h"
#include "test_paths.h"

namespace canyon::testing {
namespace {

namespace fs = std::filesystem;

TEST(AgentReplayRealdataTest, TheHongKongF9pRecordingGoesOutWholeAndExact) {
  CANYON_REQUIRE_SHARED_DATA(kHkTstObs);
  const fs::path dir = LiveTempDir("replay-hk");
  const std::string obs = SharedDataPath(kHkTstObs);
  std::vector<std::string> args = {"--id", "TST", "--obs", obs, "--nav"};
  std::vector<std::string> navs;
  for (const std::string& n : kHkTstNavs) navs.push_back(SharedDataPath(n));
  args.insert(args.end(), navs.begin(), navs.end());
  args.insert(args.end(), {"--speed", "200", "--linger-s", "0", "--out", dir.string()});
  const double t0_s = WallNow_s();
  const CapturedReplay r = CaptureAgent(args, dir / "agent.log", 50.0);
  const double took_s = WallNow_s() - t0_s;
  ASSERT_EQ(r.exit_code, 0) << r.output;

  const auto file = gnss::ReadRinexObsFile(obs);
  ASSERT_TRUE(file.ok());
  std::vector<const gnss::ObsEpoch*> epochs;
  for (const gnss::ObsEpoch& e : file.value.epochs) {
    if (e.has_time && e.IsObservation()) epochs.push_back(&e);
  }
  EXPECT_EQ(epochs.size(), 986u);
  ASSERT_EQ(r.raw.size(), epochs.size()) << r.output;
  dds::RawEpochHeader h;
  h.agent_id = "TST";
  h.receiver_model = file.value.header.receiver_type;
  std::size_t differ = 0, measurements = 0;
  for (std::size_t k = 0; k < epochs.size(); ++k) {
    h.sequence_number = k;
    const auto expected = dds::ToRawEpochMessage(h, file.value.header, *epochs[k]);
    ASSERT_TRUE(expected.ok()) << expected.error;
    if (!(r.raw[k] == expected.value)) ++differ;
    measurements += r.raw[k].measurements().size();
  }
  EXPECT_EQ(differ, 0u);
  ASSERT_EQ(r.nav.size(), 1u);
  const auto nav = gnss::ReadRinexNavFiles(navs);
  EXPECT_EQ(dds::NavDataFromMessage(r.nav[0]).NumEphemerides(), nav.value.NumEphemerides());
  std::printf(
      "TST F9P: %zu epochs (%zu measurements) received in %.1f s, %zu differ; %zu "
      "ephemerides\n",
      r.raw.size(),
      measurements,
      took_s,
      differ,
      nav.value.NumEphemerides());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace canyon::testing
