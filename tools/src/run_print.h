// What `canyon run`, `canyon demo` and `canyon server` print of a run (pipeline/run.h): the
// progress lines and stage summaries on stderr, a stage's errors, and the Table-3-like summary
// on stdout. docs/cli.md, "canyon run".
#pragma once

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "canyon/pipeline/run.h"
#include "report.h"

namespace canyon::tools {

// The run's progress and the lines of each stage on stderr; `quiet`: none of it but the
// readers' warnings.
class PrintingObserver : public pipeline::RunObserver {
 public:
  PrintingObserver(std::string command, bool quiet) : cmd_(std::move(command)), quiet_(quiet) {}

  void Prepared(const std::vector<gnss::Diagnostic>& repaired,
                const std::vector<std::string>& notes) override;
  void Progress(pipeline::Stage stage, std::size_t done, std::size_t total) override;
  void StageDone(pipeline::Stage stage) override;
  void Simulated(std::size_t receivers,
                 const scenarios::RunResult& run,
                 const std::string& dir) override;
  void MapComputed(const pipeline::RunMap& map) override;

 private:
  std::string cmd_;
  bool quiet_;
  std::unique_ptr<tools::Progress> progress_;
};

// A stage's errors and summary on stderr ("error: ...", then "CMD: SUMMARY; TAIL" when nothing
// was done); the exit code of its failure (commands.h).
int PrintStatus(const pipeline::Status& status, const std::string& command, const char* tail);

// The Table-3-like summary (fixed-width columns, bad receivers first).
void PrintSummaryTable(std::FILE* out, const std::vector<pipeline::ReceiverSummary>& summaries);

// The run's summary on stdout: what was run, the table, the corrections, where the files are.
void PrintRunSummary(const std::string& command,
                     const pipeline::RunResult& run,
                     const std::string& dir);

}  // namespace canyon::tools
