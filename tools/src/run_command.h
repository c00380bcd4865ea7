// canyon run: a scenario end to end. Its receivers are simulated (or read from the RINEX files
// they name), the predicted error map is computed over them (or read), every epoch of every
// receiver is positioned with every method of collab::CollaborativeSolver (LS, WLS-FDE, SDM,
// SDM-NE-WLS, FGO and SDM-FGO for the receivers with a factor graph, CP-DD2CC, CP-3DMA), and
// the errors against the truth are written as results.csv, epochs.csv, report.md (the
// collaborative-positioning paper's Tables 2 and 3), .pos files and figures.
// `canyon demo` is this on the compiled-in five-receivers.yaml. docs/cli.md, "canyon run".
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "canyon/scenarios/scenario.h"
#include "collab_setup.h"
#include "run_report.h"

namespace canyon::tools {

struct RunArgs {
  bool strict = false;        // --strict: the readers' warnings are errors
  std::string out_dir;
  // Empty: the snapshot methods (kSnapshotRunMethods), with fgo and sdm-fgo before cp-dd2cc
  // when a receiver moves (has a trajectory) or has the factor graph as its layer one.
  // Listing fgo or sdm-fgo gives every receiver a factor graph (CollabOptions::
  // fgo_report_all).
  std::vector<RunMethod> methods;
  // Which receivers' layer one is the factor graph (collab_setup.h): auto, the moving ones.
  LayerOneChoice layer_one = LayerOneChoice::kAuto;
  int threads = 0;           // 0: the hardware's; the outputs do not depend on it
  double duration_s = 0.0;   // 0: the scenario's span
  std::string errormap_dir;  // "": compute the map
  // The receivers with a static position in the scenario are solved as standing still
  // (collab::CollabOptions::static_receivers: CP-3DMA's costs averaged over time).
  bool static_mode = false;
  double static_memory_s = 120.0;  // its time constant (CollabOptions::static_memory_s)
  bool quiet = false;
};

// Runs a loaded, valid scenario; `command` names the program in messages ("canyon run",
// "canyon demo"). Prints the summary table on stdout; returns the exit code (commands.h).
int RunLoadedScenario(const scenarios::Scenario& scenario,
                      const RunArgs& args,
                      std::string_view command);

}  // namespace canyon::tools
