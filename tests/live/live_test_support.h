// What the live tests share: a DDS domain of their own (tests/dds/dds_test_support.h), canyon
// processes started in the background and waited for, temporary folders, .pos files by time.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include "../dds/dds_test_support.h"
#include "canyon/dds/participant.h"
#include "canyon/gnss/solution_io.h"
#include "child_process.h"
#include "run_command.h"
#include "test_paths.h"

namespace canyon::testing {

inline std::filesystem::path LiveTempDir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() /
                 ("canyon-live-test-" + std::to_string(getpid()) + "-" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline double WallNow_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// A canyon process running in the background, its stdout and stderr in `log`.
struct Background {
  pid_t pid = -1;
  std::string log;
  int status = -1;  // waitpid's, once it ended
  bool ended = false;

  // Starts the canyon command of this build with `args`.
  static Background Start(const std::vector<std::string>& args, const std::string& log_path) {
    Background b;
    b.log = log_path;
    b.pid = SpawnCanyon(args, log_path);
    return b;
  }
  bool Poll() {
    if (!ended && pid > 0 && waitpid(pid, &status, WNOHANG) == pid) ended = true;
    return ended;
  }
  // The exit code (-1 when killed by a signal); kills it after timeout_s.
  int Wait(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (!Poll()) {
      if (std::chrono::steady_clock::now() > end) {
        ADD_FAILURE() << "pid " << pid << " still running after " << timeout_s << " s: killed; "
                      << ReadWholeFile(log);
        kill(pid, SIGKILL);
        waitpid(pid, &status, 0);
        ended = true;
        return -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string Output() const { return ReadWholeFile(log); }
};

// The positions of a .pos file by time tag (ns since the GPS epoch); empty when it does not read.
inline std::map<std::int64_t, Eigen::Vector3d> PosByTime(const std::filesystem::path& path) {
  std::map<std::int64_t, Eigen::Vector3d> out;
  const auto pos = gnss::ReadPosFile(path.string());
  EXPECT_TRUE(pos.ok()) << path << ": "
                        << (pos.errors.empty() ? "" : pos.errors.front().ToString());
  for (const gnss::PosRecord& r : pos.value.records) out[r.time.ns()] = r.rx_pos_ecef;
  return out;
}

// What an agent process published, as a stand-in for the server in this process received it:
// readers of raw epochs and navigation data and a writer of solutions (so that the agent sees a
// server and starts at once), on the test's domain.
struct CapturedReplay {
  std::vector<msg::RawEpoch> raw;  // in arrival order
  std::vector<msg::NavData> nav;
  int exit_code = -1;
  std::string output;  // the agent's stdout and stderr
};

// Runs `canyon agent --domain <test domain> args...` and takes its samples until it ends.
inline CapturedReplay CaptureAgent(const std::vector<std::string>& args,
                                   const std::filesystem::path& log,
                                   double timeout_s) {
  CapturedReplay out;
  dds::SetIntraprocessDelivery(false);
  dds::ParticipantOptions o;
  o.domain_id = dds::testing::TestDomainId();
  o.name = "stand-in-server";
  o.qos.raw_history_depth = 100;  // slack for this thread; the agent's writer keeps 10
  auto p = dds::Participant::Create(o);
  EXPECT_TRUE(p.ok()) << p.error;
  if (!p.ok()) return out;
  auto raw = p.value->CreateReader<msg::RawEpoch>();
  auto nav = p.value->CreateReader<msg::NavData>();
  auto solutions = p.value->CreateWriter<msg::Solution>();
  EXPECT_TRUE(raw.ok() && nav.ok() && solutions.ok());
  if (!raw.ok() || !nav.ok() || !solutions.ok()) return out;
  std::vector<std::string> all = {"agent", "--domain", std::to_string(o.domain_id)};
  all.insert(all.end(), args.begin(), args.end());
  Background agent = Background::Start(all, log.string());
  const auto take = [&] {
    for (auto& s : raw.value->Take().samples) out.raw.push_back(std::move(s.data));
    for (auto& s : nav.value->Take().samples) out.nav.push_back(std::move(s.data));
  };
  const double end_s = WallNow_s() + timeout_s;
  while (!agent.Poll() && WallNow_s() < end_s) {
    raw.value->WaitForData(0.002);
    take();
  }
  out.exit_code = agent.Wait(1.0);
  take();
  out.output = agent.Output();
  return out;
}

}  // namespace canyon::testing
