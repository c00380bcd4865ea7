// Runs a program from a test and captures its exit code, stdout and stderr.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "test_paths.h"

namespace canyon::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};

inline std::string ReadWholeFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// `command` is passed to /bin/sh; quote paths yourself.
inline CommandResult RunCommand(const std::string& command) {
  static int counter = 0;
  const auto base = std::filesystem::temp_directory_path() /
                    ("canyon-cmd-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  const std::string out = base.string() + ".out", err = base.string() + ".err";
  const int status = std::system((command + " >'" + out + "' 2>'" + err + "'").c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadWholeFile(out);
  r.err = ReadWholeFile(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

inline std::string Quoted(const std::string& s) { return "'" + s + "'"; }

// The canyon command of this build with its arguments, for RunCommand.
inline std::string Canyon(const std::string& args) { return Quoted(CanyonBinary()) + " " + args; }

}  // namespace canyon::testing
