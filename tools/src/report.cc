#include "report.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "commands.h"

namespace canyon::tools {

void PrintErrors(const std::vector<gnss::Diagnostic>& errors) {
  for (const gnss::Diagnostic& d : errors) std::cerr << "error: " << d.ToString() << '\n';
}

void AddInputOptions(CLI::App& app, CommandRegistry& registry) {
  static constexpr const char* kReading[][2] = {{"solve", ""},
                                                {"model", "info"},
                                                {"skymask", ""},
                                                {"errormap", ""},
                                                {"simulate", ""},
                                                {"run", ""},
                                                {"agent", ""},
                                                {"server", ""},
                                                {"live", ""},
                                                {"convert", ""}};
  for (const auto& path : kReading) {
    CLI::App* sub = nullptr;
    try {
      sub = app.get_subcommand(path[0]);
      if (path[1][0] != '\0') sub = sub->get_subcommand(path[1]);
    } catch (const CLI::OptionNotFound&) {
      continue;  // not a subcommand of this program
    }
    sub->add_flag("--strict",
                  registry.mutable_input().strict,
                  "refuse input files with deviations from their format that the readers would "
                  "repair with a warning (docs/rinex.md, docs/citymodels.md, docs/formats.md: "
                  "Deviations)");
  }
}

void PrintWarnings(const std::vector<gnss::Diagnostic>& warnings) {
  for (const gnss::Diagnostic& d : warnings) std::cerr << "warning: " << d.ToString() << '\n';
}

std::string WarningCount(std::size_t n) {
  return n == 0 ? "" : std::to_string(n) + " input warning(s) (--strict refuses them)";
}

int CheckInputsExist(const std::vector<std::string>& paths) {
  for (const std::string& p : paths) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(p, ec)) {
      std::cerr << "error: " << p << ": no such file\n";
      return kExitNoInput;
    }
  }
  return kExitOk;
}

bool OpenOutput(const std::string& path, std::ofstream& out) {
  out.open(path, std::ios::binary);
  if (!out) {
    std::cerr << "error: " << path << ": cannot create the file\n";
    return false;
  }
  return true;
}

Progress::Progress(std::string what, bool quiet, std::string unit)
    : what_(std::move(what)),
      unit_(std::move(unit)),
      enabled_(!quiet && isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

void Progress::Update(std::size_t done, std::size_t total) {
  if (!enabled_ || total == 0) return;
  const auto now = std::chrono::steady_clock::now();
  // Only for work that lasts: first line after 0.5 s, then at most 5 per second.
  if (now - start_ < std::chrono::milliseconds(500) ||
      now - last_ < std::chrono::milliseconds(200)) {
    return;
  }
  last_ = now;
  shown_ = true;
  std::fprintf(
      stderr, "\r%s: %3zu%% (%zu/%zu %s)", what_.c_str(), done * 100 / total, done, total,
      unit_.c_str());
  std::fflush(stderr);
}

void Progress::Finish() {
  if (shown_) std::fprintf(stderr, "\r%*s\r", 60, "");
}

void SolveSummary::Add(const gnss::SppSolution& s) {
  ++epochs;
  if (gnss::HasPosition(s.status)) ++solved;
  if (s.status == gnss::SppStatus::kFaultNotIsolated) ++inconsistent;
}

std::string SolveSummary::ToString() const {
  return "solved " + std::to_string(solved) + " of " + std::to_string(epochs) + " epochs (" +
         std::to_string(inconsistent) + " with a fault FDE could not isolate)";
}

}  // namespace canyon::tools
