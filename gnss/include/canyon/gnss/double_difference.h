// Inter-receiver double-differenced pseudoranges: the relative position (baseline) of a rover
// from a base receiver of known position, by weighted least squares on code double differences
// with the full (correlated) DD covariance, and the DD consistency check that excludes
// inconsistent double differences (Zhang, Wen & Hsu, PLANS 2018) with the chi-square test and
// iterative exclusion of Hsu et al. (IEEE Sensors J. 2017). The building block of the
// collaborative positioning in collab/ (CP-DD2CC, CP-3DMA). Equations: docs/collab.md.
//
// Frames and units: positions and the baseline in WGS-84 ECEF metres; the baseline also in the
// East-North-Up frame at the base; residuals and standard deviations in metres, variances in m^2.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/ephemeris.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/measurement.h"
#include "canyon/gnss/observation.h"
#include "canyon/gnss/orbit.h"
#include "canyon/gnss/sat_id.h"
#include "canyon/gnss/spp.h"
#include "canyon/gnss/time.h"
#include "canyon/gnss/weighting.h"

namespace canyon::gnss {

// How each constellation's reference satellite is chosen, epoch by epoch.
enum class DdReferenceChoice {
  kHighestElevation,  // the highest min(elevation at the rover, elevation at the base)
  kBestCn0,           // the highest min(C/N0 at the rover, C/N0 at the base)
};
std::string_view ToString(DdReferenceChoice choice);  // "highest-elevation", "best-cn0"
std::optional<DdReferenceChoice> DdReferenceChoiceFromString(std::string_view name);

// The single-receiver error model used for double differences by default: the RTKLIB-style
// elevation model without its broadcast-model terms (satellite orbit and clock, code bias,
// ionosphere, troposphere), which the between-receiver difference cancels.
WeightingOptions DefaultDdWeighting();

struct DdOptions {
  DdReferenceChoice reference = DdReferenceChoice::kHighestElevation;
  // Each receiver's pseudorange standard deviation (elevation and/or C/N0 at that receiver);
  // a single difference has the sum of the two variances.
  WeightingOptions weighting = DefaultDdWeighting();
  // Masks applied at both receivers (a satellite below the mask at either one is not used).
  // A measurement without C/N0 passes the C/N0 mask.
  double elevation_mask_rad = 15.0 * kDegToRad;
  double snr_mask_dbhz = 0.0;  // 0: off
  // Constellations used; SBAS and NavIC off by default.
  std::array<bool, kNumConstellations> systems = {true, true, true, true, true, false, false};
  // Models applied at each receiver before differencing. Over short baselines they nearly
  // cancel; the troposphere term matters when the receivers' heights differ.
  bool ionosphere_correction = true;   // Klobuchar (BeiDou's for BeiDou when broadcast)
  bool troposphere_correction = true;  // Saastamoinen, standard atmosphere
  EphemerisSelectionOptions ephemeris;
  // Largest difference of the two receivers' time tags accepted as "the same epoch".
  double max_epoch_offset_s = 0.05;

  // Gauss-Newton iteration on the rover position.
  int max_iterations = 10;
  double convergence_m = 1e-4;

  // Consistency check (Zhang, Wen & Hsu 2018; Hsu et al. 2017): while the global test
  // v^T Sigma_DD^-1 v exceeds the chi-square quantile at 1 - false_alarm_probability with
  // n_DD - 3 degrees of freedom, the satellite whose single difference has the largest
  // normalised residual (w-test, Baarda 1968, generalised to the correlated DDs) is excluded
  // and the baseline recomputed, as long as the exclusion leaves at least min_dds double
  // differences and a redundancy of at least min_redundancy, max_exclusions is not reached and
  // the geometry after exclusion keeps its PDOP <= max_pdop.
  bool consistency_check = true;
  double false_alarm_probability = 1e-3;
  int max_exclusions = 12;
  int min_dds = 4;
  int min_redundancy = 1;
  double max_pdop = 10.0;

  // "" or a message naming the first invalid member.
  std::string Validate() const;
};

// One receiver's pseudoranges of the epoch.
struct DdReceiverEpoch {
  GpsTime rx_time;                                // the receiver's time tag
  std::span<const CodeMeasurement> measurements;  // one per satellite (ExtractCodeMeasurements)
  // Base: its known position (or its own solution), held fixed. Rover: the a-priori position
  // (e.g. its SPP) where the iteration starts and where the masks and weights are evaluated.
  Eigen::Vector3d rx_pos_ecef = Eigen::Vector3d::Zero();
};

enum class DdStatus {
  kConverged,                // solved; with consistency_check the global test passed
  kFaultNotIsolated,         // solved, but the test still fails after the allowed exclusions
  kTooFewDoubleDifferences,  // fewer than 3 double differences
  kSingularGeometry,         // the normal matrix could not be inverted
  kDiverged,                 // no convergence within max_iterations
  kInvalidInput,             // see DdSolution::error
  kNoBaseEpoch,              // SolveDoubleDifferenceObservations: no base epoch at this time
};
std::string_view ToString(DdStatus status);
// True when the solution carries a baseline (kConverged or kFaultNotIsolated).
inline bool HasBaseline(DdStatus s) {
  return s == DdStatus::kConverged || s == DdStatus::kFaultNotIsolated;
}

// Why a satellite does or does not enter the double differences.
enum class DdSatelliteUse {
  kUsed,                        // in a DD against its constellation's reference
  kReference,                   // the reference of its constellation
  kSystemDisabled,              // DdOptions::systems
  kNotCommon,                   // measured by one receiver only
  kInvalidMeasurement,          // a pseudorange that is not a finite positive number
  kNoEphemeris,                 // no valid broadcast ephemeris
  kElevationMask,               // below the mask at the rover or the base
  kSnrMask,                     // below the C/N0 mask at the rover or the base
  kAloneInConstellation,        // the only usable common satellite of its constellation
  kExcludedByConsistencyCheck,  // excluded by the consistency check
};
std::string_view ToString(DdSatelliteUse use);

struct DdSatelliteReport {
  SatId sat;
  DdSatelliteUse use = DdSatelliteUse::kNotCommon;
  bool at_rover = false, at_base = false;
  std::optional<double> rover_cn0_dbhz, base_cn0_dbhz;
  AzEl rover_azel, base_azel;  // set once the satellite's position is known
  // Standard deviation of the single difference P_rover - P_base (set for satellites that
  // passed the masks): sqrt(sigma_rover^2 + sigma_base^2).
  double sd_sigma_m = 0.0;
};

enum class DdConstellationUse {
  kUsed,                // contributes double differences
  kNoCommonSatellite,   // observed, but no satellite usable at both receivers
  kOneCommonSatellite,  // one usable common satellite: nothing to difference against
  kExcludedToOne,       // the consistency check left fewer than two satellites
};
std::string_view ToString(DdConstellationUse use);

// One entry per enabled constellation measured by either receiver.
struct DdConstellationReport {
  Constellation constellation = Constellation::kGps;
  DdConstellationUse use = DdConstellationUse::kNoCommonSatellite;
  int common_satellites = 0;       // usable at both receivers (masks passed), before exclusions
  std::optional<SatId> reference;  // in the final solution
  int num_dds = 0;                 // in the final solution
};

// One double difference of the final solution:
//   dd_m = (P_rover^sat - P_base^sat) - (P_rover^ref - P_base^ref).
struct DoubleDifference {
  Constellation constellation = Constellation::kGps;
  SatId reference, sat;
  double dd_m = 0.0;
  double residual_m = 0.0;  // observed - modelled at the final baseline
  double sigma_m = 0.0;     // sqrt of its diagonal entry of the DD covariance
  // Baarda's w-test of this DD (its residual over its standard deviation under the correlated
  // covariance, see docs/collab.md); ~N(0, 1) without a fault.
  double normalized_residual = 0.0;
  double elevation_rad = 0.0;            // of sat, at the rover solution
  double reference_elevation_rad = 0.0;  // of the reference, at the rover solution
};

// A satellite removed by the consistency check, with the test that removed it.
struct DdExclusion {
  SatId sat;
  SatId reference;  // its constellation's reference then (== sat: it was the reference)
  double normalized_residual = 0.0;  // |w| of its single difference, the largest of the epoch
  // Least-squares estimate of the fault in its single difference (rover - base, m): about -b
  // for a bias b on the base's pseudorange.
  double estimated_bias_m = 0.0;
  double chi2_statistic = 0.0, chi2_threshold = 0.0;  // the failed global test
  // Its DD against the final reference at the final baseline, when its constellation still has
  // one (shows the fault, as SppSolution's residuals of excluded satellites do).
  std::optional<double> final_residual_m;
};

struct DdSolution {
  DdStatus status = DdStatus::kTooFewDoubleDifferences;
  std::string error;  // kInvalidInput: what was wrong with the input
  GpsTime time;       // the rover's time tag
  Eigen::Vector3d base_pos_ecef = Eigen::Vector3d::Zero();
  Eigen::Vector3d rover_pos_ecef = Eigen::Vector3d::Zero();
  Eigen::Vector3d baseline_ecef = Eigen::Vector3d::Zero();      // rover - base
  Eigen::Vector3d baseline_enu = Eigen::Vector3d::Zero();       // in the ENU frame at the base
  Eigen::Matrix3d baseline_cov_ecef = Eigen::Matrix3d::Zero();  // (H^T Sigma_DD^-1 H)^-1, m^2
  Eigen::Matrix3d baseline_cov_enu = Eigen::Matrix3d::Zero();
  // Baseline DOPs per unit single-difference variance, (H^T (D D^T)^-1 H)^-1 in ENU. No clock
  // state is estimated, so gdop equals pdop.
  Dops dops;
  std::vector<DoubleDifference> dds;  // used, grouped by constellation
  // Covariance of `dds` in the same order: D Sigma_SD D^T, full (each constellation's block
  // carries its reference's variance off the diagonal), zero between constellations.
  Eigen::MatrixXd dd_cov_m2;
  std::vector<DdExclusion> excluded;  // in the order of exclusion
  std::vector<DdConstellationReport> constellations;
  std::vector<DdSatelliteReport> satellites;  // every satellite measured by either receiver
  int iterations = 0;
  // Global test of the final solution: v^T Sigma_DD^-1 v against its chi-square quantile.
  double chi2_statistic = 0.0;
  double chi2_threshold = 0.0;
  int redundancy = 0;  // n_DD - 3
};

// The between-receiver double-difference operator of one constellation: (n-1) x n, taking the
// n single differences to the n-1 DDs against the satellite at reference_index (-1 in its
// column, +1 at each other satellite's). n >= 2, 0 <= reference_index < n (assert).
Eigen::MatrixXd DoubleDifferenceOperator(int num_satellites, int reference_index);

// Solves epoch after epoch with the same options; keeps no state between epochs (every epoch
// picks its own references).
class DoubleDifferenceSolver {
 public:
  // options must be valid (assert); check DdOptions::Validate() on user input first.
  explicit DoubleDifferenceSolver(const DdOptions& options);

  // Bad inputs (positions that are not near the Earth's surface, time tags further apart than
  // max_epoch_offset_s, a satellite twice in one receiver's list) give kInvalidInput with a
  // message; a pseudorange that is not finite marks that satellite kInvalidMeasurement.
  DdSolution Solve(const DdReceiverEpoch& rover,
                   const DdReceiverEpoch& base,
                   const NavData& nav) const;

  const DdOptions& options() const { return options_; }

 private:
  double Chi2Threshold(int dof) const;

  DdOptions options_;
  std::vector<double> chi2_thresholds_;  // by degrees of freedom
};

struct DdBatchOptions {
  SignalPreferences preferences = SignalPreferences::SingleFrequencyDefaults();
  // The rover's a-priori position of each epoch is its SPP solution; when SPP fails, the
  // previous DD solution, else the rover header's approximate position.
  SppOptions rover_spp;

  // "" or the first invalid member (rover_spp's message).
  std::string Validate() const;
};

// Pairs every rover observation epoch (flags 0 and 1) with the base epoch nearest in time
// (within DdOptions::max_epoch_offset_s) and solves it; one solution per rover epoch, kNoBaseEpoch
// for those without a partner. `batch` must be valid (assert).
std::vector<DdSolution> SolveDoubleDifferenceObservations(const DoubleDifferenceSolver& solver,
                                                          const DdBatchOptions& batch,
                                                          const ObsData& rover_obs,
                                                          const ObsData& base_obs,
                                                          const Eigen::Vector3d& base_pos_ecef,
                                                          const NavData& nav);

}  // namespace canyon::gnss
