// canyon run: a scenario end to end, the offline run of pipeline/run.h (its receivers simulated
// or read, the predicted error map, every method of the collaborative solver epoch by epoch,
// the errors against the truth as results.csv, epochs.csv, report.md, .pos files and figures),
// with its progress and summary printed. `canyon demo` is this on the compiled-in
// five-receivers.yaml. docs/cli.md, "canyon run".
#pragma once

#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

#include "canyon/collab/collaborative.h"
#include "canyon/pipeline/run.h"
#include "canyon/scenarios/scenario.h"

namespace canyon::tools {

struct RunArgs {
  pipeline::RunOptions run;
  bool quiet = false;  // no progress and no summary on stderr
};

// `--cp-3dma-path sd-shadow-matching|dd-baseline` and `--cp-3dma-guard on|off` as given (canyon
// run, demo and server; pipeline::Cp3dmaChoice).
struct Cp3dmaArgs {
  std::string path{collab::ToString(pipeline::Cp3dmaChoice{}.path)};
  std::string guard = pipeline::Cp3dmaChoice{}.guard ? "on" : "off";
};
void AddCp3dmaOptions(CLI::App& sub, Cp3dmaArgs& args);
// "" or the usage message ("--cp-3dma-guard: expected on or off, got 'yes'"); sets `choice`.
std::string ParseCp3dma(const Cp3dmaArgs& args, pipeline::Cp3dmaChoice& choice);

// Runs a loaded, valid scenario; `command` names the program in messages ("canyon run",
// "canyon demo"). Prints the summary table on stdout; returns the exit code (commands.h).
int RunLoadedScenario(const scenarios::Scenario& scenario,
                      const RunArgs& args,
                      std::string_view command);

}  // namespace canyon::tools
