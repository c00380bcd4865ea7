// Running a program as a child process in a benchmark: wall time, exit status and the child's
// peak resident memory, its stdout and stderr to /dev/null.
#pragma once

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

extern char** environ;

namespace canyon::bench {

struct RunStats {
  double wall_s = 0.0;
  long max_rss_kb = 0;
  int status = -1;
};

// Spawns argv with stdout/stderr to /dev/null and waits. The peak RSS is the child's own as GNU
// time reports it (`/usr/bin/time -f %M`, the same figure as `/usr/bin/time -v`): wait4's
// ru_maxrss of a posix_spawn'ed child also counts the parent's memory it shared before exec
// (Linux keeps the old mm's high-water mark at exec), i.e. the benchmark's own.
inline RunStats Run(const std::vector<std::string>& argv) {
  std::vector<std::string> full = argv;
  const std::string rss_file = "/tmp/canyon-bench-rss-" + std::to_string(getpid());
  const bool gnu_time = access("/usr/bin/time", X_OK) == 0;
  if (gnu_time) full.insert(full.begin(), {"/usr/bin/time", "-f", "%M", "-o", rss_file});
  std::vector<char*> args;
  for (const auto& a : full) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  RunStats r;
  if (posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ) != 0) return r;
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.max_rss_kb = usage.ru_maxrss;
  if (gnu_time) {
    std::ifstream in(rss_file);
    long kb = 0;
    if (in >> kb) r.max_rss_kb = kb;
    std::remove(rss_file.c_str());
  }
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  posix_spawn_file_actions_destroy(&actions);
  return r;
}

}  // namespace canyon::bench
