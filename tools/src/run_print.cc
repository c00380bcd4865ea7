// What the run commands print (run_print.h).
#include "run_print.h"

#include <iostream>

#include "commands.h"

namespace canyon::tools {
namespace {

const char* StageName(pipeline::Stage stage) {
  switch (stage) {
    case pipeline::Stage::kSimulate:
      return "simulating";
    case pipeline::Stage::kErrorMap:
      return "error map";
    case pipeline::Stage::kSolve:
      return "solving";
  }
  return "";
}

}  // namespace

void PrintingObserver::Prepared(const std::vector<gnss::Diagnostic>& repaired,
                                const std::vector<std::string>& notes) {
  PrintWarnings(repaired);
  if (!repaired.empty()) std::cerr << cmd_ << ": " << WarningCount(repaired.size()) << '\n';
  for (const std::string& w : notes) std::cerr << cmd_ << ": warning: " << w << '\n';
}

void PrintingObserver::Progress(pipeline::Stage stage, std::size_t done, std::size_t total) {
  if (!progress_) {
    progress_ = std::make_unique<tools::Progress>(
        cmd_ + ": " + StageName(stage),
        quiet_,
        stage == pipeline::Stage::kErrorMap ? "points" : "epochs");
  }
  progress_->Update(done, total);
}

void PrintingObserver::StageDone(pipeline::Stage) {
  if (progress_) progress_->Finish();
  progress_.reset();
}

void PrintingObserver::Simulated(std::size_t receivers,
                                 const scenarios::RunResult& run,
                                 const std::string& dir) {
  if (quiet_) return;
  std::fprintf(stderr,
               "%s: simulated %zu receiver(s), %zu receiver-epochs in %.1f s; files in %s\n",
               cmd_.c_str(),
               receivers,
               run.simulation.receiver_epochs,
               run.simulate_s + run.write_s,
               dir.c_str());
}

void PrintingObserver::MapComputed(const pipeline::RunMap& m) {
  if (quiet_ || !m.stats) return;
  const aiding::ErrorMapStats& s = *m.stats;
  std::fprintf(stderr,
               "%s: error map of %zu points (%d x %d at %g m), %zu epoch(s), in %.1f s: good "
               "%zu, medium %zu, bad %zu, no fix %zu, inside %zu\n",
               cmd_.c_str(),
               s.points,
               m.map.grid.NumCols(),
               m.map.grid.NumRows(),
               m.map.grid.spacing_m,
               m.epochs,
               s.seconds,
               s.by_class[0],
               s.by_class[1],
               s.by_class[2],
               s.no_fix,
               s.inside_building);
}

int PrintStatus(const pipeline::Status& status, const std::string& command, const char* tail) {
  PrintErrors(status.errors);
  if (!status.summary.empty()) {
    std::cerr << command << ": " << status.summary;
    if (status.nothing_done) std::cerr << "; " << tail;
    std::cerr << '\n';
  }
  switch (status.failure) {
    case pipeline::Failure::kNone:
      return kExitOk;
    case pipeline::Failure::kDataError:
      return kExitDataError;
    case pipeline::Failure::kCantCreate:
      return kExitCantCreate;
    case pipeline::Failure::kSoftware:
      return kExitSoftware;
  }
  return kExitSoftware;
}

void PrintSummaryTable(std::FILE* out, const std::vector<pipeline::ReceiverSummary>& summaries) {
  std::size_t w = 8;
  for (const pipeline::ReceiverSummary& s : summaries) w = std::max(w, s.outcome->id.size());
  std::fprintf(out,
               "%-*s %-6s %-10s %7s %6s %9s %9s %9s %9s\n",
               static_cast<int>(w),
               "receiver",
               "class",
               "method",
               "epochs",
               "avail",
               "mean_m",
               "std_m",
               "median_m",
               "p95_m");
  for (const pipeline::ReceiverSummary* s : pipeline::WorstFirst(summaries)) {
    for (const pipeline::MethodStats& m : s->methods) {
      std::fprintf(out,
                   "%-*s %-6s %-10s %7zu %6.3f %9s %9s %9s %9s\n",
                   static_cast<int>(w),
                   s->outcome->id.c_str(),
                   std::string(aiding::ToString(s->predicted_class)).c_str(),
                   std::string(methods::ToString(m.method)).c_str(),
                   m.epochs,
                   m.availability,
                   pipeline::Fixed(m.mean_m, 3).c_str(),
                   pipeline::Fixed(m.std_m, 3).c_str(),
                   pipeline::Fixed(m.median_m, 3).c_str(),
                   pipeline::Fixed(m.p95_m, 3).c_str());
    }
  }
  std::fflush(out);
}

void PrintRunSummary(const std::string& cmd,
                     const pipeline::RunResult& run,
                     const std::string& dir) {
  std::printf("%s: %s, %zu receiver(s), %zu epochs from %s GPST, %s\n",
              cmd.c_str(),
              run.scenario_name.c_str(),
              run.summaries.size(),
              run.groups,
              gnss::FormatCivil(gnss::CivilFromGpsTime(run.start), 0).c_str(),
              pipeline::SystemNames(run.systems).c_str());
  PrintSummaryTable(stdout, run.summaries);
  for (const pipeline::ReceiverSummary& s : run.summaries) {
    const pipeline::ReceiverOutcome& rx = *s.outcome;
    if (rx.corrected_epochs == 0 && rx.rejected_epochs == 0) continue;
    std::string helpers;
    for (const auto& [id, epochs] : rx.helper_epochs) {
      helpers += (helpers.empty() ? "" : ", ") + id + " " + std::to_string(epochs);
    }
    std::printf("%s corrected by CP-3DMA in %zu of %zu epochs (helpers: %s)",
                rx.id.c_str(),
                rx.corrected_epochs,
                rx.epochs,
                helpers.c_str());
    if (rx.rejected_epochs > 0) {
      std::printf("; %zu correction(s) rejected by the guard", rx.rejected_epochs);
    }
    std::printf("\n");
  }
  std::printf(
      "files in %s: results.csv, epochs.csv, report.md, <receiver>-<method>.pos, "
      "figures%s\n",
      dir.c_str(),
      run.simulated > 0 ? ", sim/" : "");
  std::fflush(stdout);
}

}  // namespace canyon::tools
