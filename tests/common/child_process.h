// Starting the canyon command of this build as a child process of a test, for the tests that
// need real processes (a server, agents, a DDS peer).
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <string>
#include <vector>

#include "test_paths.h"

namespace canyon::testing {

// `canyon ARGS...` in the background, its stdout and stderr into the file log_path; the pid
// (-1 if fork failed). The child keeps none of the test's descriptors: Fast DDS opens its
// sockets without close-on-exec, and a child holding the test's would hear its traffic.
inline pid_t SpawnCanyon(const std::vector<std::string>& args, const std::string& log_path) {
  std::vector<std::string> all = {CanyonBinary()};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
    }
    for (int i = 3; i < 1024; ++i) close(i);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

}  // namespace canyon::testing
