// Runs a program from a test and captures its exit code, stdout and stderr.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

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

// The fields of a line of a CSV (or of any `sep`-separated) output: a trailing separator gives a
// last empty field, as in the files canyon writes.
inline std::vector<std::string> SplitFields(const std::string& line, char sep = ',') {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, sep)) out.push_back(cell);
  if (!line.empty() && line.back() == sep) out.emplace_back();
  return out;
}

// Every line of a CSV file, split into fields.
inline std::vector<std::vector<std::string>> CsvRows(const std::filesystem::path& path) {
  std::istringstream in(ReadWholeFile(path));
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) rows.push_back(SplitFields(line));
  return rows;
}

// The canyon command of this build with its arguments, for RunCommand.
inline std::string Canyon(const std::string& args) { return Quoted(CanyonBinary()) + " " + args; }

}  // namespace canyon::testing
