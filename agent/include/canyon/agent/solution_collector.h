// The agent's side of rt/canyon/solution: of every solution the server sends, the agent keeps
// its own (by agent id), checks it (dds::ValidateSolution) and writes it to
// DIR/<agent>-<method>.pos, one RTKLIB .pos file per method of `canyon run` (gnss::PosWriter,
// the columns `canyon run` writes), flushed after every solution so that a killed agent leaves
// what it had. docs/live.md, "Agents".
#pragma once

#include <array>
#include <cstddef>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "canyon/dds/convert.h"
#include "canyon/gnss/solution_io.h"
#include "canyon/gnss/time.h"
#include "canyon/methods/method.h"
#include "canyon/msg/Solution.h"

namespace canyon::agent {

inline constexpr std::size_t kNumMethods = methods::kNumMethods;

// What became of the solutions received. A sample (one epoch, every method) is of another
// agent, invalid or accepted; each method solution of an accepted sample is a duplicate,
// without a position or written.
struct SolutionCounts {
  std::size_t received = 0;          // samples taken from the reader
  std::size_t other_agents = 0;      // samples of another agent: not ours, ignored
  std::size_t invalid = 0;           // samples of ours that dds::ValidateSolution rejected
  std::size_t accepted = 0;          // samples of ours, valid
  std::size_t duplicates = 0;        // method solutions of a method and time already received
  std::size_t without_position = 0;  // method solutions without a position (no fix): not written
  std::size_t written = 0;           // method solutions written to their method's .pos
  std::array<std::size_t, kNumMethods> written_by_method{};
  std::string last_invalid;  // the last rejection's reason
};

class SolutionCollector {
 public:
  // Opens DIR/<agent_id>-<method>.pos for every method (created or truncated) and writes their
  // headers: `info_lines` then "receiver : <id>" and "method : <name>" as comments. nullptr and
  // the reason in *error when a file cannot be opened.
  static std::unique_ptr<SolutionCollector> Open(const std::string& dir,
                                                 const std::string& agent_id,
                                                 const std::vector<std::string>& info_lines,
                                                 std::string* error);

  // One sample from the reader.
  void Add(const msg::Solution& sample);

  // True once a solution of every method has arrived for the epoch tagged `time` (with or
  // without a position).
  bool Complete(const gnss::GpsTime& time) const;

  const SolutionCounts& counts() const { return counts_; }
  const std::string& path(std::size_t method) const { return files_[method].path; }

  // Flushes and closes the files; "" or the first file that could not be written.
  std::string Close();

 private:
  SolutionCollector() = default;
  struct File {
    std::string path;
    std::ofstream out;
    std::unique_ptr<gnss::PosWriter> writer;
  };
  std::string agent_id_;
  std::array<File, kNumMethods> files_;
  // The time tags (ns) received per method, for duplicates and Complete().
  std::array<std::set<std::int64_t>, kNumMethods> seen_;
  SolutionCounts counts_;
  std::string write_error_;
};

// The index of a method in methods::kMethodTable, or nullopt.
std::optional<std::size_t> MethodIndex(std::string_view method);

}  // namespace canyon::agent
