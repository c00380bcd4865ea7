// The integration test: the live system gives the offline runner's solutions. `canyon
// run` on the first minute of five-receivers.yaml (60 epochs), then `canyon live` of the same
// scenario at ten times real time (a canyon server and five canyon agent processes on DDS over
// the loopback transport, a domain of this test process) with run's error map: for every epoch
// that all five agents got solutions of, every method's position in their .pos files equals
// canyon run's .pos to 1 mm, and a method without a fix in one is without a fix in the other.
#include <cstdint>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/dds/convert.h"
#include "live_test_support.h"
#include "run_command.h"
#include "test_paths.h"

namespace canyon::testing {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kReceivers = {"RX1", "RX2", "RX3", "RX4", "RX5"};

TEST(LiveTest, EveryCompleteEpochHasCanyonRunsSolutionsToAMillimetre) {
  const fs::path dir = LiveTempDir("live");
  const std::string scenario = Quoted(ScenarioFile("five-receivers.yaml"));
  const std::string a = (dir / "A").string(), b = (dir / "B").string();
  const double t0_s = WallNow_s();
  const CommandResult run =
      RunCommand(Canyon("run " + scenario + " --duration-s 59 --threads 2 -q --out " + Quoted(a)));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const double t1_s = WallNow_s();
  const int domain = dds::testing::TestDomainId();
  const CommandResult live = RunCommand(Canyon("live " + scenario + " --speed 10 --epochs 60 " +
                                               "--threads 2 --errormap " + Quoted(a) + " --out " +
                                               Quoted(b) + " --domain " + std::to_string(domain)));
  const double t2_s = WallNow_s();
  ASSERT_EQ(live.exit_code, 0) << live.out << live.err;

  // Per receiver and method, canyon run's and the agent's positions by time.
  std::map<std::string, std::map<std::string, std::map<std::int64_t, Eigen::Vector3d>>> offline,
      online;
  std::map<std::string, std::set<std::int64_t>> solved;  // epochs an agent got solutions of
  std::set<std::int64_t> offline_epochs;
  for (const std::string& rx : kReceivers) {
    for (const std::string_view m : dds::kSolutionMethods) {
      const std::string file = rx + "-" + std::string(m) + ".pos";
      offline[rx][std::string(m)] = PosByTime(fs::path(a) / file);
      online[rx][std::string(m)] = PosByTime(fs::path(b) / "agents" / file);
      for (const auto& [t, p] : online[rx][std::string(m)]) solved[rx].insert(t);
      for (const auto& [t, p] : offline[rx][std::string(m)]) offline_epochs.insert(t);
    }
  }
  std::set<std::int64_t> complete;
  for (const std::int64_t t : solved["RX1"]) {
    bool all = true;
    for (const std::string& rx : kReceivers) all = all && solved[rx].contains(t);
    if (all) complete.insert(t);
  }
  std::size_t compared = 0, fixes_differ = 0;
  double worst_m = 0.0;
  for (const std::int64_t t : complete) {
    for (const std::string& rx : kReceivers) {
      for (const std::string_view m : dds::kSolutionMethods) {
        const auto& off = offline[rx][std::string(m)];
        const auto& on = online[rx][std::string(m)];
        const auto o = off.find(t), n = on.find(t);
        if ((o == off.end()) != (n == on.end())) {
          ++fixes_differ;
          ADD_FAILURE() << rx << " " << m << " at " << t << " ns: a fix in one only";
          continue;
        }
        if (o == off.end()) continue;
        const double d_m = (o->second - n->second).norm();
        worst_m = std::max(worst_m, d_m);
        EXPECT_LE(d_m, 1e-3) << rx << " " << m << " at " << t << " ns";
        ++compared;
      }
    }
  }
  std::printf(
      "canyon run %.1f s, canyon live %.1f s; %zu of %zu epochs complete (all five "
      "agents); %zu positions compared, the largest difference %.6f m; %zu fixes in "
      "one only\n",
      t1_s - t0_s,
      t2_s - t1_s,
      complete.size(),
      offline_epochs.size(),
      compared,
      worst_m,
      fixes_differ);
  EXPECT_EQ(offline_epochs.size(), 60u);
  // At ten times real time on two shared cores every epoch is expected complete; fewer than
  // 50 would mean the live system loses epochs, not a difference of results.
  EXPECT_GE(complete.size(), 50u);
  EXPECT_GE(compared, complete.size() * 5 * 5);  // at least five methods with a fix
  // The server's own log has a row per solution.
  EXPECT_TRUE(fs::exists(fs::path(b) / "server" / "server-log.csv"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace canyon::testing
