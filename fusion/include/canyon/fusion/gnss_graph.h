// `fgo`: GNSS positioning by factor-graph optimisation over time with Ceres: pseudorange and
// Doppler factors at every epoch, constant-velocity motion and two-state clock factors between
// epochs (gnss_factors.h), robust losses so that NLOS pseudoranges are down-weighted instead of
// pulling the fix (Wen & Hsu, "Towards robust GNSS positioning and real-time kinematic using
// factor graph optimization", ICRA 2021 — GraphGNSSLib; Suzuki, "Precise position estimation
// using smartphone raw GNSS data based on two-step optimization", Sensors 23(3), 2023).
//
// Two modes:
//  - kWindow: a sliding window of the last window_s seconds, solved again at every new epoch;
//    the newest epoch's state is the output, so the estimate is causal (real time, as the live
//    server needs it). The window is not marginalised: what leaves it is forgotten, apart from
//    a weak prior on the window's first state from its last estimate.
//  - kBatch: every epoch of a file in one graph (a smoother: each epoch uses the whole drive).
//
// Every epoch's measurements are modelled by the single-point solver (gnss::SppSolver::ModelAt:
// satellite orbit, clock, group delay, Klobuchar and Saastamoinen, masks and sigmas at the
// initial position), and its wls-fde fix is the initial value. One clock offset per
// constellation (QZSS with GPS), one common clock drift.
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/ephemeris.h"
#include "canyon/gnss/measurement.h"
#include "canyon/gnss/observation.h"
#include "canyon/gnss/spp.h"
#include "canyon/gnss/time.h"

namespace canyon::fusion {

enum class FgoMode { kWindow, kBatch };
std::string_view ToString(FgoMode mode);  // "window", "batch"
std::optional<FgoMode> FgoModeFromString(std::string_view name);

enum class RobustLoss { kNone, kHuber, kCauchy };
std::string_view ToString(RobustLoss loss);  // "none", "huber", "cauchy"
std::optional<RobustLoss> RobustLossFromString(std::string_view name);

struct FgoOptions {
  // Masks, weighting, corrections, constellations; its method gives the initial fixes (wls-fde
  // by default) and its velocity options the Doppler sigma (velocity.doppler_sigma_mps, scaled
  // by elevation and C/N0 as the pseudoranges).
  gnss::SppOptions spp;
  // The satellites the graph takes: those above this elevation (rad), the single-point
  // default. Lower masks trade: on the Berlin drive 5 deg takes the batch's p95 from 25.1 to
  // 17.5 m, on the static HK TST file it takes fgo's median from 1.46 to 1.56 m, worse than
  // wls-fde's 1.53 m (docs/fusion.md).
  double elevation_mask_rad = 15.0 * gnss::kDegToRad;
  FgoMode mode = FgoMode::kWindow;
  double window_s = 30.0;  // kWindow: the epochs within this span of the newest
  // Robust losses on the whitened residuals, with their scale in standard deviations: a
  // residual of k sigma gets weight 1/(1 + (k/scale)^2) under Cauchy.
  RobustLoss pseudorange_loss = RobustLoss::kCauchy;
  double pseudorange_loss_scale = 1.0;
  RobustLoss doppler_loss = RobustLoss::kCauchy;
  double doppler_loss_scale = 1.0;
  // The pseudorange sigmas of spp.weighting, times this (1 = as single-point positioning).
  double pseudorange_sigma_scale = 1.0;
  // White-noise acceleration of the vehicle, east/north and up (m^2/s^3): ~1 for a car in town
  // (a 1 m/s^2 change of acceleration within a second is one sigma).
  double acceleration_psd_horizontal = 1.0;
  double acceleration_psd_vertical = 0.1;
  // Receiver clock: white frequency noise of the offset (m^2/s) and random walk of the drift
  // (m^2/s^3), for a TCXO (~1e-9 s/s per second: 0.3 m/s).
  double clock_bias_psd_m2ps = 1.0;
  double clock_drift_psd_m2ps3 = 0.1;
  // A clock step between single-point fixes larger than this (m) is a receiver clock jump
  // (u-blox steers its clock in 1 ms steps): the clock factors are left out across it.
  double clock_jump_m = 1.0e4;
  // Gaps longer than this (s) cut the graph: the motion and clock factors are left out.
  double max_gap_s = 5.0;
  // Graduated robustness: solve with Huber losses first (convex in the residual), then with
  // the chosen ones from there. The window does it only when it starts anew.
  bool huber_first = true;
  int max_iterations = 50;
  // Ceres' relative decrease of the cost that ends a solve (Solver::Options).
  double function_tolerance = 1e-6;
  // Marginal covariance of the output positions (ceres::Covariance): the .pos standard
  // deviations. Off: the wls-fde fix's covariance is kept.
  bool covariance = true;
  // An epoch's measurements are modelled again (elevations, corrections, Sagnac rotation)
  // once its estimate is further than this (m) from where they were modelled.
  double remodel_distance_m = 30.0;
  // The robust loss of the position measurements (FgoEpochData::position), in their
  // standard deviations: a shadow-matching mode in the wrong street is a gross error.
  RobustLoss position_loss = RobustLoss::kCauchy;
  double position_loss_scale = 1.0;
  // The sigma factor of the measurements of FgoEpochData::predicted_nlos: NLOS down-weighted
  // rather than excluded, so that a wrong prediction (a model error, a position a street off)
  // costs weight, not the satellite.
  double nlos_sigma_scale = 10.0;

  std::string Validate() const;  // "" or "FgoOptions::window_s = 0, must be > 0"
  // spp with the graph's elevation mask: how the graph models its measurements.
  gnss::SppOptions GraphModelOptions() const;
};

enum class FgoStatus {
  kSolved,     // the epoch has measurements and the optimisation converged (or ran out of
               // iterations at a usable point)
  kPredicted,  // the epoch has no usable measurement: its state is the motion model's
  kNoSolution,  // nothing to start from (no fix yet)
};
std::string_view ToString(FgoStatus status);  // "solved", "predicted", "no-solution"

struct FgoEpochResult {
  FgoStatus status = FgoStatus::kNoSolution;
  // The epoch in the writers' form: position, clocks, velocity and drift from the graph; the
  // satellites as modelled, `used` those in the graph and `excluded` those whose pseudorange
  // the robust loss weights below 0.5 (residual beyond the loss scale); pos_cov_ecef the
  // marginal covariance (FgoOptions::covariance); status kConverged, or the wls-fde status
  // when the epoch was only predicted.
  gnss::SppSolution solution;
  gnss::SppSolution initial;  // the epoch's wls-fde fix
  int num_pseudoranges = 0, num_dopplers = 0;
  int num_downweighted = 0;  // pseudoranges with robust weight < 0.5
  int iterations = 0;        // of the solve that produced this epoch
};

// A horizontal position measurement of an epoch from outside the GNSS ranges (sdm-fgo: the
// shadow-matching mode), with its east-north covariance in the local frame at pos_ecef.
struct PositionPrior {
  Eigen::Vector3d pos_ecef = Eigen::Vector3d::Zero();
  Eigen::Matrix2d cov_en = Eigen::Matrix2d::Identity();
};

// One epoch as the graph holds it.
struct FgoEpochData {
  gnss::GpsTime time;
  gnss::SppSolution initial;  // wls-fde, with its velocity
  std::vector<gnss::CodeMeasurement> measurements;
  // The measurements modelled (gnss::SppSolver::ModelAt) at modelled_at_ecef; modelled again
  // when the estimate moves more than FgoOptions' remodel distance from there.
  std::vector<gnss::SatelliteResult> modelled;
  std::optional<Eigen::Vector3d> modelled_at_ecef;
  std::optional<PositionPrior> position;  // a HorizontalPositionFactor when set
  // Satellites a city model predicts blocked at the epoch (sdm-fgo): their pseudorange and
  // Doppler sigmas are multiplied by FgoOptions::nlos_sigma_scale.
  std::vector<gnss::SatId> predicted_nlos;
};

// One epoch's state: position, velocity, clock drift and the clock of each clock group.
struct FgoState {
  bool valid = false;
  Eigen::Vector3d pos_ecef = Eigen::Vector3d::Zero();
  Eigen::Vector3d vel_ecef = Eigen::Vector3d::Zero();
  double drift_mps = 0.0;
  std::array<double, gnss::kNumConstellations> clock_m{};
  std::array<bool, gnss::kNumConstellations> has_clock{};
};

// What a city model adds to an epoch (sdm-fgo): a position measurement, and the satellites it
// predicts blocked.
struct EpochAiding {
  std::optional<PositionPrior> position;
  std::vector<gnss::SatId> predicted_nlos;
};
// Gives an epoch's aiding from its predicted state (the window's estimate carried forward, or
// the fix when the window starts) and its wls-fde fix.
using AidingSource = std::function<EpochAiding(
    const gnss::GpsTime& rx_time, const FgoState& predicted, const gnss::SppSolution& fix)>;

// Sliding-window (or accumulating) solver; owns the window between epochs.
class FgoSolver {
 public:
  explicit FgoSolver(const FgoOptions& options);  // options must be valid (asserted)

  // Adds an epoch and solves the window; returns the newest epoch's estimate. `aiding`, when
  // given, may add a position measurement and predicted NLOS to the epoch before the solve.
  FgoEpochResult AddEpoch(const gnss::GpsTime& rx_time,
                          std::span<const gnss::CodeMeasurement> measurements,
                          const gnss::NavData& nav,
                          const AidingSource& aiding = {});
  // Forgets the window (e.g. when the receiver was away for long).
  void Reset();
  std::size_t window_size() const { return window_.size(); }
  const FgoOptions& options() const { return options_; }

 private:
  FgoOptions options_;
  gnss::SppSolver spp_;    // the epochs' wls-fde fixes
  gnss::SppSolver model_;  // the graph's measurement model (its elevation mask)
  std::vector<FgoEpochData> window_;  // oldest first
  std::vector<FgoState> states_;      // their estimates
  std::optional<Eigen::Vector3d> last_fix_ecef_;
};

// A batch: every observation epoch of a file (flags 0 and 1) with its wls-fde fix and the
// initial states (the fixes, predicted across epochs without one). Solve it with SolveBatch;
// its states then hold the estimates, and position measurements may be set on its epochs
// before solving it again (sdm-fgo).
struct FgoBatch {
  std::vector<FgoEpochData> epochs;
  std::vector<FgoState> states;
};
FgoBatch PrepareBatch(const FgoOptions& options,
                      const gnss::ObsData& obs,
                      const gnss::NavData& nav,
                      const gnss::SignalPreferences& preferences);
// One result per epoch of the batch. huber_first: the graduated start (the first solve of a
// batch; a solve again from its own estimates can skip it).
std::vector<FgoEpochResult> SolveBatch(const FgoOptions& options,
                                       const gnss::NavData& nav,
                                       FgoBatch& batch,
                                       bool huber_first = true);

// Every observation epoch of a file (flags 0 and 1) with the options' mode: kWindow adds the
// epochs one by one (the output of each is what a real-time run would have given); kBatch
// solves them all in one graph. One result per observation epoch, in file order.
std::vector<FgoEpochResult> SolveObservationsFgo(
    const FgoOptions& options,
    const gnss::ObsData& obs,
    const gnss::NavData& nav,
    const gnss::SignalPreferences& preferences,
    const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace canyon::fusion
