// The live server's loop (canyon::server::LiveServer) in this process, with a stand-in solver
// that records what it is given: agents on participants of their own publish over the loopback
// transport (Fast DDS's in-process shortcut off). An agent whose participant goes away is
// reported lost, no longer waited for and forgotten (ForgetFunction) once its epochs are
// solved; epochs reach the solver in time order with their
// agents in id order; a solver that throws costs its epoch only; the options' checks; ids in
// the logs. A few seconds.
#include "canyon/server/live_server.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "../dds/dds_test_support.h"
#include "run_command.h"

namespace canyon::server {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using dds::testing::SyntheticRawEpoch;
using dds::testing::TestDomainId;
using dds::testing::TestEpochTime;

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// What the stand-in solver was given, epoch by epoch.
struct SolveLog {
  std::mutex mutex;
  std::vector<std::vector<std::string>> agents;  // ids of each call
  std::vector<gnss::GpsTime> times;              // the first input's time tag of each call
  int throw_at_call = -1;                        // this call throws

  SolveFunction Function() {
    return [this](std::span<const collab::ReceiverEpochInput> inputs, const gnss::NavData&) {
      std::lock_guard<std::mutex> lock(mutex);
      std::vector<std::string> ids;
      std::vector<collab::ReceiverEpochResult> out;
      for (const collab::ReceiverEpochInput& in : inputs) {
        ids.push_back(in.id);
        collab::ReceiverEpochResult r;
        r.id = in.id;
        r.rx_time = in.rx_time;
        out.push_back(r);
      }
      agents.push_back(ids);
      times.push_back(inputs.front().rx_time);
      if (static_cast<int>(agents.size()) - 1 == throw_at_call) {
        throw std::runtime_error("stand-in solver failure");
      }
      return out;
    };
  }
  std::size_t calls() {
    std::lock_guard<std::mutex> lock(mutex);
    return agents.size();
  }
};

// An agent: a participant of its own (its liveliness is its own) with a raw writer.
struct FakeAgent {
  std::unique_ptr<dds::Participant> participant;
  std::unique_ptr<dds::Writer<msg::RawEpoch>> writer;
  std::string id;

  FakeAgent(const std::string& agent_id, int domain) : id(agent_id) {
    dds::ParticipantOptions o;
    o.domain_id = domain;
    o.name = "fake-agent-" + agent_id;
    auto p = dds::Participant::Create(o);
    EXPECT_TRUE(p.ok()) << p.error;
    participant = std::move(p.value);
    auto w = participant->CreateWriter<msg::RawEpoch>();
    EXPECT_TRUE(w.ok()) << w.error;
    writer = std::move(w.value);
  }
  // Epoch k: TestEpochTime() + k seconds.
  std::string Publish(int k) {
    msg::RawEpoch m = SyntheticRawEpoch(id, 12, static_cast<std::uint64_t>(k));
    m.rx_time(dds::ToMessage(TestEpochTime() + static_cast<double>(k)));
    return writer->Write(m);
  }
};

fs::path TempDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("canyon-live-server-" + std::to_string(getpid()) + "-" + name);
  fs::remove_all(d);
  return d;
}

LiveServerOptions Options(const fs::path& out, int expected, double wait_s) {
  LiveServerOptions o;
  o.participant.domain_id = TestDomainId();
  o.participant.name = "canyon-server-test";
  o.out_dir = out.string();
  o.assembler.expected_agents = expected;
  o.assembler.wait_s = wait_s;
  o.quiet = true;
  return o;
}

// Runs the server on a thread until Stop().
struct RunningServer {
  std::unique_ptr<LiveServer> server;
  std::atomic<bool> stop{false};
  ServerSummary summary;
  std::thread thread;

  explicit RunningServer(std::unique_ptr<LiveServer> s) : server(std::move(s)) {
    thread = std::thread([this] { summary = server->Run(stop); });
  }
  ~RunningServer() {
    if (thread.joinable()) Stop();
  }
  void Stop() {
    stop = true;
    thread.join();
  }
};

bool WaitFor(double timeout_s, const std::function<bool()>& done) {
  const Clock::time_point t0 = Clock::now();
  while (!done()) {
    if (SecondsSince(t0) > timeout_s) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

class LiveServerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { dds::SetIntraprocessDelivery(false); }
};

TEST_F(LiveServerTest, ALostAgentIsLoggedNoLongerWaitedForAndForgotten) {
  const fs::path out = TempDir("lost");
  SolveLog log;
  // Who was forgotten, and how many epochs had been solved by then (the forget runs on the
  // worker, between epochs).
  std::vector<std::pair<std::string, std::size_t>> forgotten;
  ForgetFunction forget = [&](const std::string& agent) {
    forgotten.emplace_back(agent, log.calls());
  };
  // A long wait: epochs must be released because they are complete, not at their deadline.
  auto created = LiveServer::Create(Options(out, 2, 10.0), {}, log.Function(), forget);
  ASSERT_TRUE(created.ok()) << created.error;
  RunningServer running(std::move(created.value));

  FakeAgent a("AGENT-A", TestDomainId());
  auto b = std::make_unique<FakeAgent>("AGENT-B", TestDomainId());
  ASSERT_TRUE(a.writer->WaitForReaders(1, 10.0));
  ASSERT_TRUE(b->writer->WaitForReaders(1, 10.0));
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(b->Publish(k), "");  // B first: the solver still gets them in id order
    ASSERT_EQ(a.Publish(k), "");
    ASSERT_TRUE(WaitFor(5.0, [&] { return log.calls() == static_cast<std::size_t>(k + 1); }))
        << "epoch " << k;
  }
  b.reset();  // B's participant leaves: its writer's liveliness is lost
  const Clock::time_point lost0 = Clock::now();
  ASSERT_EQ(a.Publish(3), "");
  ASSERT_TRUE(WaitFor(5.0, [&] { return log.calls() == 4; }));
  const double released_after_s = SecondsSince(lost0);
  EXPECT_LT(released_after_s, 2.5);  // the liveliness lease at most, far below the 10 s wait
  ASSERT_EQ(a.Publish(4), "");
  ASSERT_TRUE(WaitFor(5.0, [&] { return log.calls() == 5; }));
  running.Stop();

  {
    std::lock_guard<std::mutex> lock(log.mutex);
    const std::vector<std::string> both = {"AGENT-A", "AGENT-B"}, one = {"AGENT-A"};
    for (int k = 0; k < 5; ++k) {
      EXPECT_EQ(log.agents[k], k < 3 ? both : one) << k;
      EXPECT_EQ(log.times[k], TestEpochTime() + static_cast<double>(k)) << k;
    }
  }
  const ServerStats& s = running.summary.stats;
  EXPECT_EQ(s.agents_lost, 1u);
  EXPECT_EQ(s.agents_joined, 2u);
  EXPECT_EQ(s.epochs_processed, 5u);
  EXPECT_EQ(s.raw_accepted, 8u);
  EXPECT_EQ(s.solutions_published, 8u);  // one message per agent epoch
  EXPECT_EQ(s.solution_write_failures, 0u);
  EXPECT_EQ(running.summary.agents_seen, 2u);
  const std::string events = testing::ReadWholeFile(out / "server-events.log");
  EXPECT_NE(events.find(" lost AGENT-B alive=1"), std::string::npos) << events;
  EXPECT_EQ(events.find("release=deadline"), std::string::npos) << events;
  // B forgotten once, after the three epochs that held its samples were solved, before A's
  // next one; A, still there at the stop, never.
  ASSERT_EQ(forgotten.size(), 1u);
  EXPECT_EQ(forgotten[0].first, "AGENT-B");
  EXPECT_GE(forgotten[0].second, 3u);
  EXPECT_LE(forgotten[0].second, 4u);
  EXPECT_NE(events.find(" forgot AGENT-B\n"), std::string::npos) << events;
  EXPECT_LT(events.find(" lost AGENT-B"), events.find(" forgot AGENT-B"));
  std::printf("lost agent: the next epoch released %.3f s after its participant left\n",
              released_after_s);
  fs::remove_all(out);
}

TEST_F(LiveServerTest, ASolverThatThrowsCostsItsEpochOnly) {
  const fs::path out = TempDir("throw");
  SolveLog log;
  log.throw_at_call = 1;
  auto created = LiveServer::Create(Options(out, 1, 0.2), {}, log.Function());
  ASSERT_TRUE(created.ok()) << created.error;
  RunningServer running(std::move(created.value));
  FakeAgent a("RX1", TestDomainId());
  ASSERT_TRUE(a.writer->WaitForReaders(1, 10.0));
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(a.Publish(k), "");
    ASSERT_TRUE(WaitFor(5.0, [&] { return log.calls() == static_cast<std::size_t>(k + 1); }));
  }
  running.Stop();
  const ServerStats& s = running.summary.stats;
  EXPECT_EQ(s.solve_failures, 1u);
  EXPECT_EQ(s.epochs_processed, 2u);
  EXPECT_EQ(s.solutions_published, 2u);
  const std::string events = testing::ReadWholeFile(out / "server-events.log");
  EXPECT_NE(events.find("epoch 2108:270001.000 solve failed: stand-in solver failure"),
            std::string::npos)
      << events;
  // Solved without navigation data: said once.
  EXPECT_NE(events.find("solved without navigation data"), std::string::npos);
  const auto rows = testing::CsvRows(out / "server-log.csv");
  EXPECT_EQ(rows.size(), 1u + 2u * methods::kNumMethods);
  fs::remove_all(out);
}

// A stand-in for a per-agent solver: a position that depends on the agent, the epoch and its
// measurements, different for ls and wls-fde, none for the collaborative methods.
collab::ReceiverEpochResult StandInAgentSolve(const collab::ReceiverEpochInput& in) {
  collab::ReceiverEpochResult r;
  r.id = in.id;
  r.rx_time = in.rx_time;
  double h = 0.0;
  for (const char c : in.id) h = std::fmod(h * 31.0 + static_cast<double>(c), 997.0);
  r.ls.status = gnss::SppStatus::kConverged;
  r.ls.rx_pos_ecef = Eigen::Vector3d(-2418000.0 + h,
                                     5385000.0 + static_cast<double>(in.measurements.size()),
                                     2405000.0 + in.rx_time.Tow_s() * 1e-3);
  r.aided.initial = r.ls;
  r.aided.initial.rx_pos_ecef.x() += 1.25;
  r.aided.solution = r.aided.initial;
  r.sdm_pos_ecef = r.ls.rx_pos_ecef;
  return r;
}

// The log's rows without their last column (the latency, which varies from run to run).
std::vector<std::string> RowsWithoutLatency(const fs::path& log) {
  std::vector<std::string> out;
  std::istringstream in(testing::ReadWholeFile(log));
  for (std::string line; std::getline(in, line);) out.push_back(line.substr(0, line.rfind(',')));
  return out;
}

// Eight agents, four epochs: the per-agent solver on three threads (each sample solved as it
// is accepted) writes the log the serial epoch solver writes, row for row: agents in id order
// within an epoch, epochs in order.
TEST_F(LiveServerTest, ParallelPerAgentSolveWritesTheSerialLog) {
  constexpr int kAgents = 8, kEpochs = 4;
  const auto run = [&](const std::string& name, bool parallel) {
    const fs::path out = TempDir(name);
    LiveServerOptions o = Options(out, kAgents, 5.0);
    o.solve_threads = parallel ? 3 : 1;
    auto created =
        parallel ? LiveServer::CreatePerAgent(
                       o, {}, [](const collab::ReceiverEpochInput& in, const gnss::NavData&) {
                         return StandInAgentSolve(in);
                       })
                 : LiveServer::Create(o,
                                      {},
                                      [](std::span<const collab::ReceiverEpochInput> inputs,
                                         const gnss::NavData&) {
                                        std::vector<collab::ReceiverEpochResult> results;
                                        for (const auto& in : inputs) {
                                          results.push_back(StandInAgentSolve(in));
                                        }
                                        return results;
                                      });
    EXPECT_TRUE(created.ok()) << created.error;
    if (!created.ok()) return std::vector<std::string>{};
    RunningServer running(std::move(created.value));
    std::vector<std::unique_ptr<FakeAgent>> agents;
    for (int i = kAgents - 1; i >= 0; --i) {  // joined and published in reverse id order
      agents.push_back(std::make_unique<FakeAgent>("RX" + std::to_string(i), TestDomainId()));
    }
    for (auto& a : agents) EXPECT_TRUE(a->writer->WaitForReaders(1, 10.0));
    for (int k = 0; k < kEpochs; ++k) {
      for (auto& a : agents) EXPECT_EQ(a->Publish(k), "");
    }
    const std::size_t rows = 1 + kAgents * kEpochs * methods::kNumMethods;
    EXPECT_TRUE(
        WaitFor(10.0, [&] { return testing::CsvRows(out / "server-log.csv").size() == rows; }));
    running.Stop();
    EXPECT_EQ(running.summary.stats.epochs_processed, static_cast<std::uint64_t>(kEpochs));
    EXPECT_EQ(running.summary.stats.solutions_published,
              static_cast<std::uint64_t>(kAgents * kEpochs));
    std::vector<std::string> log = RowsWithoutLatency(out / "server-log.csv");
    fs::remove_all(out);
    return log;
  };
  const std::vector<std::string> serial = run("serial", false);
  const std::vector<std::string> parallel = run("parallel", true);
  ASSERT_EQ(serial.size(), 1u + kAgents * kEpochs * methods::kNumMethods);
  EXPECT_EQ(parallel, serial);
  EXPECT_EQ(serial[1].substr(0, serial[1].find(',')), "RX0");
  EXPECT_NE(serial[1].find(",ls,1,"), std::string::npos) << serial[1];
}

// A per-agent solver gets each sample as soon as it is accepted, before its epoch is complete;
// the epoch's solutions go out only once it is released, and an agent whose solve throws
// costs that agent only.
TEST_F(LiveServerTest, APerAgentSolverSolvesEachSampleAsItComes) {
  const fs::path out = TempDir("per-agent");
  std::mutex mutex;
  std::vector<std::string> solved;  // agent ids, in the order solved
  LiveServerOptions o = Options(out, 2, 5.0);
  o.solve_threads = 2;
  auto created = LiveServer::CreatePerAgent(
      o, {}, [&](const collab::ReceiverEpochInput& in, const gnss::NavData&) {
        {
          std::lock_guard<std::mutex> lock(mutex);
          solved.push_back(in.id);
        }
        if (in.id == "RX-B" && in.rx_time == TestEpochTime() + 1.0) {
          throw std::runtime_error("stand-in agent failure");
        }
        return StandInAgentSolve(in);
      });
  ASSERT_TRUE(created.ok()) << created.error;
  RunningServer running(std::move(created.value));
  FakeAgent a("RX-A", TestDomainId()), b("RX-B", TestDomainId());
  ASSERT_TRUE(a.writer->WaitForReaders(1, 10.0) && b.writer->WaitForReaders(1, 10.0));
  const auto solved_count = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    return solved.size();
  };
  ASSERT_EQ(a.Publish(0), "");
  ASSERT_TRUE(WaitFor(5.0, [&] { return solved_count() == 1; }));
  // Solved, not released: RX-B's sample of the epoch has not come.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(testing::CsvRows(out / "server-log.csv").size(), 1u);  // the header alone
  ASSERT_EQ(b.Publish(0), "");
  const std::size_t methods = methods::kNumMethods;
  ASSERT_TRUE(WaitFor(
      5.0, [&] { return testing::CsvRows(out / "server-log.csv").size() == 1u + 2u * methods; }));
  ASSERT_EQ(a.Publish(1), "");
  ASSERT_EQ(b.Publish(1), "");
  ASSERT_TRUE(WaitFor(
      5.0, [&] { return testing::CsvRows(out / "server-log.csv").size() == 1u + 3u * methods; }));
  running.Stop();
  const ServerStats& st = running.summary.stats;
  EXPECT_EQ(st.epochs_processed, 2u);
  EXPECT_EQ(st.agent_epochs, 3u);
  EXPECT_EQ(st.solve_failures, 1u);
  EXPECT_EQ(st.solutions_published, 3u);
  EXPECT_EQ(solved.size(), 4u);
  EXPECT_EQ(solved.front(), "RX-A");
  const std::string events = testing::ReadWholeFile(out / "server-events.log");
  EXPECT_NE(events.find("agent RX-B solve failed: stand-in agent failure"), std::string::npos)
      << events;
  fs::remove_all(out);
}

TEST_F(LiveServerTest, OptionsAreChecked) {
  EXPECT_EQ(LiveServerOptions{}.Validate(), "");
  LiveServerOptions o;
  o.poll_s = 0.5;
  EXPECT_EQ(o.Validate(), "LiveServerOptions::poll_s = 0.5, must be in (0, 0.1] s");
  o = {};
  o.server_id = "../x";
  EXPECT_NE(o.Validate().find("LiveServerOptions::server_id"), std::string::npos);
  o = {};
  o.exit_when_idle_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(o.Validate().find("exit_when_idle_s = nan"), std::string::npos);
  o = {};
  o.assembler.wait_s = -1;
  EXPECT_NE(o.Validate().find("AssemblerOptions::wait_s"), std::string::npos);
  EXPECT_FALSE(LiveServer::Create(o, {}, [](auto, const auto&) {
                 return std::vector<collab::ReceiverEpochResult>{};
               }).ok());
  EXPECT_EQ(LiveServer::Create(LiveServerOptions{}, {}, nullptr).error,
            "LiveServer: no solve function");
  EXPECT_EQ(LiveServer::CreatePerAgent(LiveServerOptions{}, {}, nullptr).error,
            "LiveServer: no solve function");
  o = {};
  o.solve_threads = 0;
  EXPECT_EQ(o.Validate(), "LiveServerOptions::solve_threads = 0, must be in [1, 64]");
}

TEST_F(LiveServerTest, IdsArePrintedHarmlessly) {
  EXPECT_EQ(PrintableId("RX1"), "RX1");
  EXPECT_EQ(PrintableId(""), "''");
  EXPECT_EQ(PrintableId("a b\nc"), "a\\x20b\\x0ac");
  EXPECT_EQ(PrintableId(std::string(81, 'x')), std::string(80, 'x') + "...(81 characters)");
}

}  // namespace
}  // namespace canyon::server
