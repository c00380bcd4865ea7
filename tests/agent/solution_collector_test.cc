// agent/solution_collector.h: of the solutions on the topic, the agent writes its own, valid,
// first-seen ones with a position to its method's .pos (readable at once: flushed per
// solution), and counts every other kind.
#include "canyon/agent/solution_collector.h"

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/solution_io.h"

namespace canyon::agent {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("canyon-agent-test-" + std::to_string(getpid()) + "-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// GPST 2020-06-03 03:00:00 + k s.
gnss::GpsTime T(int k) {
  return gnss::GpsTime::FromWeekTowNs(2108, (3 * 86400LL + 3 * 3600LL + k) * gnss::kNsPerSecond);
}

// A point of the TST area, k mm east-ish so that every solution differs.
Eigen::Vector3d Pos(int k) {
  return gnss::EcefFromGeodetic(gnss::Geodetic{22.2983 * gnss::kDegToRad, 114.1791 * gnss::kDegToRad, 5.0}) +
         Eigen::Vector3d(0.001 * k, -0.002 * k, 0.0005 * k);
}

msg::MethodSolution Method(const std::string& method, int k, bool has_position = true) {
  msg::MethodSolution s;
  s.method(method);
  s.spp_status(has_position ? "converged" : "too-few-satellites");
  s.has_position(has_position);
  const Eigen::Vector3d p = has_position ? Pos(k) : Eigen::Vector3d::Zero();
  s.pos_ecef_m({p.x(), p.y(), p.z()});
  s.pos_cov_ecef_m2({4.0, 0.1, 0.0, 0.1, 4.0, 0.0, 0.0, 0.0, 9.0});
  for (int prn : {3, 7, 11, 19, 24})
    s.used().push_back(dds::ToMessage(gnss::SatId{gnss::Constellation::kGps, prn}));
  return s;
}

// Agent `agent`'s solution message of epoch k with `methods` (every method by default).
msg::Solution Solution(const std::string& agent,
                       int k,
                       std::vector<msg::MethodSolution> methods = {}) {
  if (methods.empty()) {
    for (const std::string_view m : methods::kMethodNames)
      methods.push_back(Method(std::string(m), k));
  }
  msg::Solution s;
  s.agent_id(agent);
  s.rx_time(dds::ToMessage(T(k)));
  s.predicted_class(0);
  s.methods(std::move(methods));
  return s;
}

TEST(SolutionCollectorTest, WritesItsOwnValidSolutionsPerMethodAndCountsTheRest) {
  const fs::path dir = TempDir("collect");
  std::string error;
  auto c = SolutionCollector::Open(dir.string(), "RX2", {"program   : test"}, &error);
  ASSERT_NE(c, nullptr) << error;
  for (int k = 0; k < 3; ++k) c->Add(Solution("RX2", k));
  EXPECT_TRUE(c->Complete(T(0)));
  EXPECT_TRUE(c->Complete(T(2)));
  EXPECT_FALSE(c->Complete(T(3)));
  c->Add(Solution("RX1", 3, {Method("ls", 3)}));          // another agent's
  c->Add(Solution("RX2", 1, {Method("ls", 1)}));          // a duplicate
  c->Add(Solution("RX2", 3, {Method("sdm", 3, false)}));  // no fix
  EXPECT_FALSE(c->Complete(T(3)));                         // sdm alone
  msg::Solution nan = Solution("RX2", 4, {Method("cp-3dma", 4)});
  nan.methods()[0].pos_ecef_m()[1] = std::numeric_limits<double>::quiet_NaN();
  c->Add(nan);                                     // invalid
  c->Add(Solution("RX2", 4, {Method("rtk", 4)}));  // invalid: unknown method

  const SolutionCounts& n = c->counts();
  EXPECT_EQ(n.received, 3u + 5u);
  EXPECT_EQ(n.other_agents, 1u);
  EXPECT_EQ(n.invalid, 2u);
  EXPECT_EQ(n.accepted, 3u + 2u);
  EXPECT_EQ(n.written, 3u * kNumMethods);  // every method of the three epochs
  EXPECT_EQ(n.duplicates, 1u);
  EXPECT_EQ(n.without_position, 1u);
  EXPECT_NE(n.last_invalid.find("method 'rtk'"), std::string::npos) << n.last_invalid;
  for (std::size_t m = 0; m < kNumMethods; ++m) EXPECT_EQ(n.written_by_method[m], 3u);

  // Flushed: the files read back before Close, positions to the .pos writer's precision.
  for (std::size_t m = 0; m < kNumMethods; ++m) {
    const std::string path = c->path(m);
    EXPECT_EQ(fs::path(path).filename().string(),
              "RX2-" + std::string(methods::kMethodNames[m]) + ".pos");
    const auto pos = gnss::ReadPosFile(path);
    ASSERT_TRUE(pos.ok()) << pos.errors.front().ToString();
    ASSERT_EQ(pos.value.records.size(), 3u) << path;
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(pos.value.records[k].time, T(k));
      EXPECT_LT((pos.value.records[k].rx_pos_ecef - Pos(k)).norm(), 1e-3);
      EXPECT_EQ(pos.value.records[k].num_satellites, 5);
    }
    bool has_method_line = false;
    for (const std::string& line : pos.value.comments) {
      has_method_line =
          has_method_line || line == "method    : " + std::string(methods::kMethodNames[m]);
    }
    EXPECT_TRUE(has_method_line);
  }
  // No fix at 3 is still a solution received for Complete, but not a row.
  EXPECT_EQ(c->Close(), "");
  fs::remove_all(dir);
}

TEST(SolutionCollectorTest, AFolderThatCannotBeWrittenIsSaid) {
  std::string error;
  auto c = SolutionCollector::Open("/nonexistent-canyon-dir/x", "RX1", {}, &error);
  EXPECT_EQ(c, nullptr);
  EXPECT_NE(error.find("/nonexistent-canyon-dir/x/RX1-ls.pos: cannot write"), std::string::npos)
      << error;
}

}  // namespace
}  // namespace canyon::agent
