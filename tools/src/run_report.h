// What `canyon run` keeps of every epoch and what it makes of it: per receiver and method the
// solutions (as SppSolution, for the .pos writer) and their horizontal errors against the
// truth; results.csv, report.md (the collaborative-positioning paper's Tables 2 and 3), the
// summary table on stdout, the .pos files and the per-epoch classes (epochs.csv). docs/cli.md,
// "canyon run".
#pragma once

#include <array>
#include <cstddef>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "canyon/aiding/errormap.h"
#include "canyon/collab/collaborative.h"
#include "canyon/gnss/spp.h"
#include "solution_errors.h"

namespace canyon::tools {

// The positioning methods a run reports (collab/collaborative.h computes them all; fgo and
// sdm-fgo for the receivers with a factor graph, CollabOptions::SolvesFactorGraph).
enum class RunMethod { kLs, kWlsFde, kSdm, kSdmNeWls, kFgo, kSdmFgo, kCpDd2cc, kCp3dma };
inline constexpr std::size_t kNumRunMethods = 8;
inline constexpr std::array<RunMethod, kNumRunMethods> kAllRunMethods = {RunMethod::kLs,
                                                                         RunMethod::kWlsFde,
                                                                         RunMethod::kSdm,
                                                                         RunMethod::kSdmNeWls,
                                                                         RunMethod::kFgo,
                                                                         RunMethod::kSdmFgo,
                                                                         RunMethod::kCpDd2cc,
                                                                         RunMethod::kCp3dma};
// The snapshot methods: `canyon run`'s default list when no receiver has a factor graph.
inline constexpr std::array<RunMethod, 6> kSnapshotRunMethods = {RunMethod::kLs,
                                                                 RunMethod::kWlsFde,
                                                                 RunMethod::kSdm,
                                                                 RunMethod::kSdmNeWls,
                                                                 RunMethod::kCpDd2cc,
                                                                 RunMethod::kCp3dma};
inline bool IsFactorGraphMethod(RunMethod m) {
  return m == RunMethod::kFgo || m == RunMethod::kSdmFgo;
}
std::string_view ToString(RunMethod m);  // "ls", "wls-fde", "sdm", "sdm-ne-wls", ...
std::optional<RunMethod> RunMethodFromString(std::string_view name);
inline std::size_t Index(RunMethod m) { return static_cast<std::size_t>(m); }

// One epoch of one receiver as layer one classified it.
struct EpochClass {
  gnss::GpsTime time;
  collab::LayerOne layer_one = collab::LayerOne::kSnapshot;
  aiding::ErrorClass predicted_class = aiding::ErrorClass::kBad;
  double predicted_error_m = 0.0;  // NaN without one
  collab::CollabStatus cp_3dma = collab::CollabStatus::kNoFix;
  // The LS fix, layer one's position (SDM or sdm-fgo) and CP-3DMA's, when the epoch had them.
  std::optional<Eigen::Vector3d> ls_ecef, layer_one_ecef, cp_3dma_ecef;
};

// One receiver over the run.
struct ReceiverOutcome {
  std::string id;
  std::string description;  // the scenario's `description` of it ("" if none)
  bool recorded = false;    // read from its RINEX file (else simulated)
  // Its layer one (CollabOptions::UsesFactorGraph), and whether it had a factor graph at all.
  collab::LayerOne layer_one = collab::LayerOne::kSnapshot;
  bool factor_graph = false;
  std::vector<EpochClass> epoch_classes;  // every epoch solved, in time order
  Truth truth;
  std::size_t epochs = 0;  // its observation epochs in the run's span
  // Per method, the epochs with a solution in time order. Methods that give a position without
  // an SppSolution of their own (sdm, cp-dd2cc, cp-3dma) carry the epoch's wls-fde solution with
  // that position (status kConverged if wls-fde had none), as aiding::AidedEpoch::solution does
  // for sdm.
  std::array<std::vector<gnss::SppSolution>, kNumRunMethods> solutions;
  // The per-epoch predicted class (collab::ReceiverEpochResult::predicted_class), counted.
  std::array<std::size_t, 3> predicted_class_epochs{};
  std::vector<double> predicted_errors_m;  // of the epochs with a predicted error
  // CP-3DMA: epochs corrected, epochs it should have been but no helper gave a baseline, and
  // per helper the epochs it entered the average.
  std::size_t corrected_epochs = 0;
  std::size_t no_helper_epochs = 0;
  std::map<std::string, std::size_t> helper_epochs;
  // Why helpers did not enter the average in those epochs (HelperContribution::note without
  // its numbers: "no baseline: too-few-double-differences", "disagrees"), and the epochs
  // without a candidate helper at all, counted.
  std::map<std::string, std::size_t> helper_refusals;
};

// Statistics of one receiver and method.
struct MethodStats {
  RunMethod method = RunMethod::kLs;
  std::size_t epochs = 0;     // with a solution (and a truth at its time)
  double availability = 0.0;  // epochs / the receiver's epochs
  double mean_m = 0.0, std_m = 0.0, median_m = 0.0, p95_m = 0.0;  // NaN without epochs
  std::vector<EpochError> errors;                                 // per epoch, time order
};

struct ReceiverSummary {
  const ReceiverOutcome* outcome = nullptr;
  std::vector<MethodStats> methods;  // in the run's method order
  // The most frequent per-epoch predicted class (ties: the worse), and the median of the
  // per-epoch predicted errors (robust to the epochs whose SDM position strays onto a point
  // predicted far off; NaN when no epoch had one).
  aiding::ErrorClass predicted_class = aiding::ErrorClass::kBad;
  double predicted_error_m = 0.0;
  // The class of its LS mean horizontal error (the map's thresholds); nullopt without LS.
  std::optional<double> ls_mean_m;
  std::optional<aiding::ErrorClass> actual_class;
  // Per epoch: the predicted class against the class of the epoch's actual error, counted
  // ([predicted][actual], ErrorClass order), over the epochs with that error: of the LS fix
  // (what the map predicts), and of layer one's position (SDM or sdm-fgo).
  using Confusion = std::array<std::array<std::size_t, 3>, 3>;
  Confusion classes_vs_ls{}, classes_vs_layer_one{};
  // CP-3DMA over the epochs it corrected the receiver, and layer one's position over the same
  // epochs (NaN without any): median and p95 of the horizontal error.
  std::size_t corrected_with_truth = 0;
  double cp_3dma_corrected_median_m = 0.0, cp_3dma_corrected_p95_m = 0.0;
  double layer_one_corrected_median_m = 0.0, layer_one_corrected_p95_m = 0.0;
};

// Epochs on the diagonal of a confusion matrix, and in all of it.
std::size_t Agreeing(const ReceiverSummary::Confusion& c);
std::size_t Total(const ReceiverSummary::Confusion& c);

// Horizontal errors against the truth, mean, std (sample, n - 1), median (mean of the middle
// two for an even count), nearest-rank p95, availability; classes as above. Summaries in the
// receivers' order.
std::vector<ReceiverSummary> Summarize(const std::vector<ReceiverOutcome>& receivers,
                                       const std::vector<RunMethod>& methods,
                                       const aiding::ErrorClassThresholds& thresholds);

// The order of Table 3: bad receivers first, then medium, then good (predicted classes),
// the scenario's order within a class.
std::vector<const ReceiverSummary*> WorstFirst(const std::vector<ReceiverSummary>& summaries);

// results.csv: the header
//   receiver,method,epochs,availability,mean_m,std_m,median_m,p95_m,class
// then one row per receiver (scenario order) and method (run order); errors and availability
// with 3 decimals, empty errors without an epoch; class the predicted one.
void WriteResultsCsv(std::ostream& out, const std::vector<ReceiverSummary>& summaries);
std::string_view ResultsCsvHeader();

// epochs.csv: the header
//   receiver,week,tow_s,layer_one,predicted_class,predicted_error_m,ls_class,layer_one_class,
//   cp_3dma_status,<method>_error_m for every method of the run
// then one row per receiver epoch solved (scenario order, then time): the classes of the LS
// error and of layer one's position error (empty without a fix or a truth), errors in metres
// with 3 decimals (empty without a solution).
void WriteEpochsCsv(std::ostream& out,
                    const std::vector<ReceiverSummary>& summaries,
                    const aiding::ErrorClassThresholds& thresholds);

// What report.md says about the run besides the tables.
struct RunDescription {
  std::string scenario_name, scenario_description, scenario_path;
  std::string span;       // "2020-06-03 03:00:00 GPST + 600 s, every 1 s"
  std::string systems;    // "GPS + GLONASS"
  std::string city;       // "generated hongkong city (seed 1735, 600 m)", "none (open sky)"
  std::string receivers;  // "5 simulated (their files in sim/)"
  std::string map;        // how the error map was made
  std::string layer_one;  // which receivers use which layer one
  std::vector<std::string> notes;
  bool has_sim_folder = false;
};

// report.md: the run, Table 2 (classification), Table 3 (errors per method, bad receivers
// first and in bold), the CP-3DMA corrections, the figures and files.
void WriteReportMarkdown(std::ostream& out,
                         const RunDescription& run,
                         const std::vector<ReceiverSummary>& summaries,
                         const std::vector<RunMethod>& methods);

// The Table-3-like summary for stdout (fixed-width columns).
void PrintSummaryTable(std::FILE* out, const std::vector<ReceiverSummary>& summaries);

// DIR/<receiver>-<method>.pos for every receiver and method; "" or the file that failed.
std::string WritePosFiles(const std::string& dir,
                          const std::vector<ReceiverOutcome>& receivers,
                          const std::vector<RunMethod>& methods,
                          const std::vector<std::string>& info_lines);

}  // namespace canyon::tools
