// agent/agent.h over real DDS (loopback transport, a domain of this test process, Fast DDS's
// in-process shortcut off so that samples go through shared memory / UDP): a stand-in for the
// server in this process receives the navigation data and the raw epochs and answers every
// epoch with six solutions; the agent publishes nav first, then the epochs paced by --speed,
// writes its solutions and ends as soon as the last epoch's are in.
#include "canyon/agent/agent.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "../dds/dds_test_support.h"
#include "canyon/dds/participant.h"
#include "canyon/gnss/solution_io.h"
#include "canyon/methods/method.h"

namespace canyon::agent {
namespace {

namespace fs = std::filesystem;

const bool kNoShortcut = [] {
  dds::SetIntraprocessDelivery(false);
  return true;
}();

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("canyon-agent-dds-test-" + std::to_string(getpid()) + "-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

dds::ParticipantOptions TestParticipant(const std::string& name) {
  dds::ParticipantOptions o;
  o.domain_id = dds::testing::TestDomainId();
  o.name = name;
  return o;
}

// `count` epochs of `agent` one second apart from TestEpochTime, and 40 GPS ephemerides.
AgentMessages Messages(const std::string& agent, int count) {
  AgentMessages m;
  for (int k = 0; k < count; ++k) {
    msg::RawEpoch e = dds::testing::SyntheticRawEpoch(agent, 12, static_cast<std::uint64_t>(k));
    const gnss::GpsTime t = dds::testing::TestEpochTime() + static_cast<double>(k);
    e.rx_time(dds::ToMessage(t));
    m.epochs.push_back(e);
    m.times.push_back(t);
  }
  const gnss::NavData nav = dds::testing::SyntheticNav(40);
  m.nav = dds::ToNavMessage(agent, nav).value;
  m.nav_ephemerides = nav.NumEphemerides();
  m.nav_note = "whole";
  return m;
}

// The server's part: takes navigation data and raw epochs, answers every epoch with one
// solution per method for its agent (and one for an agent that is not there).
class StandInServer {
 public:
  StandInServer() {
    auto p = dds::Participant::Create(TestParticipant("stand-in-server"));
    EXPECT_TRUE(p.ok()) << p.error;
    participant_ = std::move(p.value);
    raw_ = std::move(participant_->CreateReader<msg::RawEpoch>().value);
    nav_ = std::move(participant_->CreateReader<msg::NavData>().value);
    solutions_ = std::move(participant_->CreateWriter<msg::Solution>().value);
    thread_ = std::thread([this] { Loop(); });
  }
  ~StandInServer() {
    stop_ = true;
    thread_.join();
  }

  struct Received {
    msg::RawEpoch epoch;
    double reception_s;
  };
  std::vector<Received> raw() {
    std::lock_guard<std::mutex> lock(mutex_);
    return raw_received_;
  }
  std::vector<dds::Sample<msg::NavData>> nav() {
    std::lock_guard<std::mutex> lock(mutex_);
    return nav_received_;
  }

 private:
  void Loop() {
    while (!stop_) {
      raw_->WaitForData(0.02);
      auto navs = nav_->Take();
      auto taken = raw_->Take();
      std::lock_guard<std::mutex> lock(mutex_);
      for (auto& n : navs.samples) nav_received_.push_back(n);
      for (auto& s : taken.samples) {
        raw_received_.push_back({s.data, NowUnix_s()});
        solutions_->Write(Solution(s.data.agent_id().to_string(), s.data.rx_time()));
        solutions_->Write(Solution("NOT-THERE", s.data.rx_time()));
      }
    }
  }
  // Every method's solution of one epoch.
  static msg::Solution Solution(const std::string& agent, const msg::GnssTime& t) {
    msg::Solution s;
    s.agent_id(agent);
    s.rx_time(t);
    for (const std::string_view method : methods::kMethodNames) {
      msg::MethodSolution m;
      m.method(std::string(method));
      m.spp_status("converged");
      m.has_position(true);
      m.pos_ecef_m({-2418078.0, 5386070.0, 2405174.0});
      m.pos_cov_ecef_m2({4.0, 0.0, 0.0, 0.0, 4.0, 0.0, 0.0, 0.0, 9.0});
      s.methods().push_back(m);
    }
    return s;
  }

  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::Reader<msg::RawEpoch>> raw_;
  std::unique_ptr<dds::Reader<msg::NavData>> nav_;
  std::unique_ptr<dds::Writer<msg::Solution>> solutions_;
  std::mutex mutex_;
  std::vector<Received> raw_received_;
  std::vector<dds::Sample<msg::NavData>> nav_received_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

TEST(AgentPacingTest, EpochKGoesOutAtStartPlusItsOffsetOverTheSpeed) {
  const gnss::GpsTime t0 = dds::testing::TestEpochTime();
  EXPECT_DOUBLE_EQ(DueUnix_s(1000.0, t0, t0, 10.0), 1000.0);
  EXPECT_DOUBLE_EQ(DueUnix_s(1000.0, t0, t0 + 10.0, 10.0), 1001.0);
  EXPECT_DOUBLE_EQ(DueUnix_s(1000.0, t0, t0 + 0.5, 1.0), 1000.5);
  AgentOptions o;
  o.speed = 0.0;
  EXPECT_EQ(o.Validate(), "AgentOptions::speed = 0.000000, must be > 0");
  o.speed = 2.0;
  o.linger_s = -1.0;
  EXPECT_NE(o.Validate().find("linger_s"), std::string::npos);
}

TEST(AgentTest, PublishesNavThenPacedEpochsAndWritesItsSolutions) {
  StandInServer server;
  const fs::path dir = TempDir("paced");
  std::string error;
  auto collector = SolutionCollector::Open(dir.string(), "RX1", {}, &error);
  ASSERT_NE(collector, nullptr) << error;
  AgentOptions o;
  o.agent_id = "RX1";
  o.participant = TestParticipant("agent-RX1");
  o.speed = 20.0;  // 1 s epochs every 50 ms
  o.linger_s = 10.0;
  constexpr int kEpochs = 12;
  auto agent = Agent::Create(o, Messages("RX1", kEpochs), std::move(collector), &error);
  ASSERT_NE(agent, nullptr) << error;
  EXPECT_EQ(agent->PublishNav(), "");
  std::atomic<bool> stop{false};
  ASSERT_TRUE(agent->WaitForServer(10.0, stop));

  const double start_s = NowUnix_s() + 0.3;
  const PublishReport r = agent->Run(start_s, stop);
  const double end_s = NowUnix_s();
  EXPECT_EQ(r.epochs, static_cast<std::size_t>(kEpochs));
  EXPECT_EQ(r.published, static_cast<std::size_t>(kEpochs));
  EXPECT_EQ(r.write_failures, 0u);
  EXPECT_FALSE(r.stopped);
  EXPECT_TRUE(r.last_epoch_complete);
  // Done when the last epoch's solutions came, not after linger_s.
  EXPECT_LT(r.linger_s, 2.0);
  EXPECT_LT(end_s - start_s, (kEpochs - 1) / o.speed + 2.0);
  std::printf("published %d epochs, the latest %.1f ms late; lingered %.3f s\n",
              kEpochs,
              r.max_late_s * 1e3,
              r.linger_s);

  // The server got the navigation data first, then every epoch once, in order, on time.
  const std::vector<StandInServer::Received> raw = server.raw();
  const auto nav = server.nav();
  ASSERT_EQ(nav.size(), 1u);
  EXPECT_EQ(nav[0].data.source_id(), "RX1");
  EXPECT_EQ(nav[0].data.kepler().size(), 40u);
  ASSERT_EQ(raw.size(), static_cast<std::size_t>(kEpochs));
  EXPECT_LE(nav[0].reception_time_s, raw.front().reception_s);
  for (int k = 0; k < kEpochs; ++k) {
    EXPECT_EQ(raw[k].epoch.sequence_number(), static_cast<std::uint64_t>(k));
    EXPECT_EQ(dds::FromMessage(raw[k].epoch.rx_time()),
              dds::testing::TestEpochTime() + static_cast<double>(k));
    const double due_s = start_s + k / o.speed;
    EXPECT_GE(raw[k].reception_s, due_s - 0.005) << "epoch " << k << " early";
    EXPECT_LT(raw[k].reception_s, due_s + 0.25) << "epoch " << k << " late";
  }

  // Its own solutions, every method, every epoch; the other agent's never reach it (its
  // reader's content filter, applied by the server's writer).
  const SolutionCounts c = agent->solution_counts();
  EXPECT_EQ(c.written, static_cast<std::size_t>(kEpochs) * kNumMethods);
  EXPECT_EQ(c.other_agents, 0u);
  EXPECT_EQ(agent->CloseFiles(), "");
  for (const std::string_view m : methods::kMethodNames) {
    const auto pos = gnss::ReadPosFile((dir / ("RX1-" + std::string(m) + ".pos")).string());
    ASSERT_TRUE(pos.ok());
    EXPECT_EQ(pos.value.records.size(), static_cast<std::size_t>(kEpochs)) << m;
  }
  fs::remove_all(dir);
}

TEST(AgentTest, AStopRequestEndsTheRunAtOnce) {
  StandInServer server;
  AgentOptions o;
  o.agent_id = "RX2";
  o.participant = TestParticipant("agent-RX2");
  o.speed = 1.0;  // 20 epochs: 19 s
  std::string error;
  auto agent = Agent::Create(o, Messages("RX2", 20), nullptr, &error);
  ASSERT_NE(agent, nullptr) << error;
  std::atomic<bool> stop{false};
  ASSERT_TRUE(agent->WaitForServer(10.0, stop));
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1300));
    stop = true;
  });
  const double t0_s = NowUnix_s();
  const PublishReport r = agent->Run(t0_s, stop);
  const double took_s = NowUnix_s() - t0_s;
  stopper.join();
  EXPECT_TRUE(r.stopped);
  EXPECT_EQ(r.published, 2u);  // at 0 s and 1 s
  EXPECT_LT(took_s, 1.6);
}

TEST(AgentTest, WithoutAServerTheWaitEnds) {
  AgentOptions o;
  o.agent_id = "RX3";
  o.participant = TestParticipant("agent-RX3");
  std::string error;
  auto agent = Agent::Create(o, Messages("RX3", 2), nullptr, &error);
  ASSERT_NE(agent, nullptr) << error;
  std::atomic<bool> stop{false};
  const double t0_s = NowUnix_s();
  EXPECT_FALSE(agent->WaitForServer(0.3, stop));
  EXPECT_NEAR(NowUnix_s() - t0_s, 0.3, 0.2);
  EXPECT_FALSE(agent->ServerMatched());

  o.participant.domain_id = 500;
  EXPECT_EQ(Agent::Create(o, Messages("RX3", 2), nullptr, &error), nullptr);
  EXPECT_NE(error.find("domain_id"), std::string::npos) << error;
}

}  // namespace
}  // namespace canyon::agent
