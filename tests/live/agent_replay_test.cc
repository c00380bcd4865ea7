// `canyon agent --obs FILE --nav FILE...` replays a RINEX recording on DDS (a real agent process,
// a stand-in server in this test process, the loopback transport, the test's domain): it
// publishes its navigation data and every observation epoch once, in order, numbered, each
// exactly the message dds::ToRawEpochMessage makes of the RINEX epoch; and it refuses bad
// input with canyon's exit codes and located messages.
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/dds/convert.h"
#include "canyon/gnss/measurement.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/rinex_obs.h"
#include "canyon/methods/method.h"
#include "live_test_support.h"
#include "run_command.h"
#include "test_paths.h"

namespace canyon::testing {
namespace {

namespace fs = std::filesystem;

// The replay of `obs` equals the messages made here from the file, epoch by epoch.
void ExpectExactReplay(const CapturedReplay& r,
                       const std::string& agent_id,
                       const std::string& obs,
                       const std::vector<std::string>& navs) {
  const auto file = gnss::ReadRinexObsFile(obs);
  const auto nav = gnss::ReadRinexNavFiles(navs);
  ASSERT_TRUE(file.ok() && nav.ok());
  std::vector<const gnss::ObsEpoch*> epochs;
  for (const gnss::ObsEpoch& e : file.value.epochs) {
    if (e.has_time && e.IsObservation()) epochs.push_back(&e);
  }
  std::string received;  // the sequence numbers that came, for the failure message
  for (const msg::RawEpoch& m : r.raw) received += " " + std::to_string(m.sequence_number());
  ASSERT_EQ(r.raw.size(), epochs.size()) << "received:" << received << "\n" << r.output;
  dds::RawEpochHeader h;
  h.agent_id = agent_id;
  h.receiver_model = file.value.header.receiver_type;
  const gnss::SignalPreferences prefs = gnss::SignalPreferences::SingleFrequencyDefaults();
  std::size_t measurements = 0;
  for (std::size_t k = 0; k < epochs.size(); ++k) {
    h.sequence_number = k;
    const auto expected = dds::ToRawEpochMessage(h, file.value.header, *epochs[k]);
    ASSERT_TRUE(expected.ok()) << expected.error;
    EXPECT_TRUE(r.raw[k] == expected.value) << "epoch " << k << " differs";
    EXPECT_EQ(r.raw[k].sequence_number(), k);
    // What the server solves with is what canyon run takes from the file, bit for bit.
    const auto got = dds::CodeMeasurementsFromMessage(r.raw[k], prefs);
    const auto want = gnss::ExtractCodeMeasurements(file.value.header, *epochs[k], prefs);
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t i = 0; i < want.size(); ++i) {
      EXPECT_EQ(got[i].sat, want[i].sat);
      EXPECT_EQ(got[i].pseudorange_m, want[i].pseudorange_m);
    }
    measurements += r.raw[k].measurements().size();
  }
  ASSERT_EQ(r.nav.size(), 1u);
  EXPECT_EQ(r.nav[0].source_id(), agent_id);
  EXPECT_EQ(dds::NavDataFromMessage(r.nav[0]).NumEphemerides(), nav.value.NumEphemerides());
  std::printf("%s: %zu epochs, %zu measurements, equal to the file's; %zu ephemerides\n",
              obs.c_str(),
              epochs.size(),
              measurements,
              nav.value.NumEphemerides());
}

TEST(AgentReplayTest, PublishesEveryObservationEpochOnceInOrderExactly) {
  const fs::path dir = LiveTempDir("replay");
  const std::string obs = TestDataPath("rinex/v304_mixed_events.rnx");
  const std::string nav = TestDataPath("rinex/nav/mixed_v304.rnx");
  const CapturedReplay r = CaptureAgent({"--id",
                                         "REPLAY1",
                                         "--obs",
                                         obs,
                                         "--nav",
                                         nav,
                                         "--speed",
                                         "50",
                                         "--linger-s",
                                         "0",
                                         "--out",
                                         dir.string()},
                                        dir / "agent.log",
                                        30.0);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ExpectExactReplay(r, "REPLAY1", obs, {nav});
  EXPECT_NE(r.output.find("published"), std::string::npos) << r.output;
  for (const std::string_view m : methods::kMethodNames) {
    EXPECT_TRUE(fs::exists(dir / ("REPLAY1-" + std::string(m) + ".pos"))) << m;
  }
  fs::remove_all(dir);
}

TEST(AgentReplayTest, BadInputIsRefusedWithTheExitCodesOfCanyon) {
  const std::string obs = Quoted(TestDataPath("rinex/v304_mixed_events.rnx"));
  const std::string nav = Quoted(TestDataPath("rinex/nav/mixed_v304.rnx"));
  const fs::path dir = LiveTempDir("replay-bad");
  const std::string out = " --out " + Quoted(dir.string());
  struct Case {
    std::string args;
    int exit_code;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"--id RX1 --obs " + obs, 64, "canyon agent: --obs: the broadcast ephemerides too"},
      {"--id ../x --obs " + obs + " --nav " + nav, 64, "canyon agent: --id: "},
      {"--id RX1", 64, "give the observations as exactly one of"},
      {"--id RX1 --obs " + obs + " --nav " + nav + " --speed 0", 64, "--speed: must be > 0"},
      {"--id RX1 --obs " + obs + " --nav " + nav + " --domain 300", 64, "--domain: must be in"},
      {"--id RX1 --obs " + obs + " --nav " + nav + " --transport udp", 64, "--transport"},
      {"--id RX1 --obs /nonexistent/x.obs --nav " + nav, 66, "/nonexistent/x.obs"},
      {"--id RX1 --obs " + Quoted(TestDataPath("rinex/bad/bad_number.obs")) + " --nav " + nav,
       65,
       "bad_number.obs:8: C1C of G07: expected a number, got '2.1O54E+07'"},
      {"--id RX1 --scenario " + Quoted(ScenarioFile("five-receivers.yaml")) + " --receiver RX9",
       65,
       "receivers: no receiver 'RX9' (the scenario has RX1, RX2, RX3, RX4, RX5)"},
  };
  for (const Case& c : cases) {
    const CommandResult r = RunCommand(Canyon("agent " + c.args + out));
    EXPECT_EQ(r.exit_code, c.exit_code) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace canyon::testing
