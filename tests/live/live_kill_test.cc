// An agent that dies mid-run: `canyon live` of five-receivers.yaml (100 epochs at ten times
// real time, so 10 s of publishing), and RX3's agent process killed (SIGKILL: no goodbye, no
// flush beyond what it already wrote) 2 s after the common start. The four others keep getting
// solutions of every epoch to their end; the server notices the lost agent, says so in its
// events log, and keeps running; live says which child failed and exits non-zero. Measured: a
// killed agent is reported lost some 6 s after its death, the participant lease
// (dds::ParticipantOptions::lease_duration_s), not the writers' 2 s liveliness lease; hence the
// 8 s of run after the kill.
#include <signal.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/dds/convert.h"
#include "live_test_support.h"
#include "run_command.h"
#include "test_paths.h"

namespace canyon::testing {
namespace {

namespace fs = std::filesystem;

// The pid live prints for an agent ("canyon live: agent RX3 pid 1234, log ..."), and the start
// ("... start at UNIX 1797145062.095"); 0 until they are in the log.
pid_t AgentPid(const std::string& log, const std::string& id) {
  const std::string key = "canyon live: agent " + id + " pid ";
  const std::size_t at = log.find(key);
  return at == std::string::npos ? 0 : std::atoi(log.c_str() + at + key.size());
}
double StartTime(const std::string& log) {
  const std::string key = "start at UNIX ";
  const std::size_t at = log.find(key);
  return at == std::string::npos ? 0.0 : std::atof(log.c_str() + at + key.size());
}

// live's summary line of a child ("  agent RX3 ... solutions: ...", "  server ..."), or "".
std::string SummaryLine(const std::string& log, const std::string& child) {
  std::istringstream lines(log);
  std::string found;
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::string first, second;
    words >> first >> second;
    if ((first == "agent" && second == child && line.find("solutions:") != std::string::npos) ||
        (child == "server" && first == "server" && line.rfind("  server", 0) == 0)) {
      found = line;
    }
  }
  return found;
}

TEST(LiveKillTest, TheOthersKeepGettingSolutionsAndTheServerReportsTheLostAgent) {
  const fs::path dir = LiveTempDir("kill");
  const std::string scenario = ScenarioFile("five-receivers.yaml");
  const std::string map = (dir / "map").string(), out = (dir / "live").string();
  // The map of a 5-second run: the server needs one of the scenario's city, not this one's span.
  const CommandResult run =
      RunCommand(Canyon("run " + Quoted(scenario) +
                        " --duration-s 5 --threads 2 -q --methods ls --out " + Quoted(map)));
  ASSERT_EQ(run.exit_code, 0) << run.err;

  constexpr int kEpochs = 100;
  Background live = Background::Start({"live",
                                       scenario,
                                       "--speed",
                                       "10",
                                       "--epochs",
                                       std::to_string(kEpochs),
                                       // Up to 20 s for the last solutions: with the default
                                       // 3 s a loaded machine left an agent 4 short.
                                       "--linger-s",
                                       "20",
                                       "--threads",
                                       "2",
                                       "--errormap",
                                       map,
                                       "--out",
                                       out,
                                       "--domain",
                                       std::to_string(dds::testing::TestDomainId())},
                                      (dir / "live.log").string());
  pid_t victim = 0;
  double start_s = 0.0;
  const double give_up_s = WallNow_s() + 40.0;
  while ((victim == 0 || start_s == 0.0) && !live.Poll() && WallNow_s() < give_up_s) {
    const std::string log = live.Output();
    victim = AgentPid(log, "RX3");
    start_s = StartTime(log);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_GT(victim, 0) << live.Output();
  ASSERT_GT(start_s, 0.0) << live.Output();
  // 2 s into the run, and once RX3 has a solution on disk (a server on loaded cores may lag
  // seconds behind): what it wrote before it died must still be there after.
  const fs::path agents = fs::path(out) / "agents";
  std::this_thread::sleep_for(std::chrono::duration<double>(start_s + 2.0 - WallNow_s()));
  std::size_t rx3_before = 0;
  while (rx3_before == 0 && WallNow_s() < start_s + 8.0) {
    rx3_before = gnss::ReadPosFile((agents / "RX3-ls.pos").string()).value.records.size();
    if (rx3_before == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const double killed_s = WallNow_s();
  ASSERT_EQ(kill(victim, SIGKILL), 0);
  const int rc = live.Wait(40.0);
  const std::string log = live.Output();
  EXPECT_NE(rc, 0) << log;
  EXPECT_NE(SummaryLine(log, "RX3").find("killed by signal"), std::string::npos) << log;

  // The four others: a solution of every epoch, every method with a fix (ls always has one).
  // On a shortfall the server's events (rejections, releases) and the agent's log say why.
  const std::string server_events =
      ReadWholeFile(fs::path(out) / "server" / "server-events.log");
  for (const std::string rx : {"RX1", "RX2", "RX4", "RX5"}) {
    EXPECT_EQ(PosByTime(agents / (rx + "-ls.pos")).size(), static_cast<std::size_t>(kEpochs))
        << rx << "\n"
        << log << "\nagent log:\n"
        << ReadWholeFile(agents / (rx + ".log")) << "\nserver events:\n"
        << server_events;
    EXPECT_NE(SummaryLine(log, rx).find(" exit 0 "), std::string::npos) << log;
  }
  // RX3 published its epochs up to the kill (one every 0.1 s from the start) before it died:
  // the server solved them (its log has a row per agent, epoch and method); RX3's .pos holds
  // those whose solutions came back before the kill, each flushed as it came.
  std::set<std::string> rx3_solved;
  for (const auto& row : CsvRows(fs::path(out) / "server" / "server-log.csv")) {
    if (row.size() > 3 && row[0] == "RX3" && row[3] == "ls")
      rx3_solved.insert(row[1] + " " + row[2]);
  }
  const double published = std::floor((killed_s - start_s) * 10.0) + 1.0;
  EXPECT_NEAR(static_cast<double>(rx3_solved.size()), published, 3.0);
  EXPECT_LT(rx3_solved.size(), static_cast<std::size_t>(kEpochs));
  const std::size_t rx3 = PosByTime(agents / "RX3-ls.pos").size();
  EXPECT_GE(rx3, rx3_before);
  EXPECT_LE(rx3, rx3_solved.size());
  // The server saw it go and went on.
  const std::string& events = server_events;
  bool lost_line = false;
  std::istringstream lines(events);
  for (std::string line; std::getline(lines, line);) {
    lost_line = lost_line ||
                (line.find("RX3") != std::string::npos && line.find("lost") != std::string::npos);
  }
  EXPECT_TRUE(lost_line) << events;
  // How long after the kill (the events' times are the server's seconds; RX3 joined with its
  // first epoch, at the start).
  double joined_s = 0.0, lost_s = 0.0;
  std::istringstream again(events);
  for (std::string line; std::getline(again, line);) {
    if (line.find(" joined RX3 ") != std::string::npos) joined_s = std::atof(line.c_str());
    if (line.find(" lost RX3 ") != std::string::npos) lost_s = std::atof(line.c_str());
  }
  // Within the writers' liveliness lease (2 s), not the participant's (6 s): raw writers are
  // MANUAL_BY_TOPIC (dds/qos.h); 2.5 s of slack for a loaded machine.
  const double lost_after_s = lost_s - joined_s - (killed_s - start_s);
  std::printf("RX3 reported lost %.1f s after the kill\n", lost_after_s);
  EXPECT_LT(lost_after_s, dds::QosOptions{}.liveliness_lease_s + 2.5) << events;
  EXPECT_NE(SummaryLine(log, "server").find(" exit 0"), std::string::npos) << log;
  std::printf(
      "RX3 killed %.1f s in: the server solved %zu of its epochs, its ls.pos has %zu (%zu "
      "before the kill); the others all %d\n",
      killed_s - start_s,
      rx3_solved.size(),
      rx3,
      rx3_before,
      kEpochs);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace canyon::testing
