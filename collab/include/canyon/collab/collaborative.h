// Collaborative positioning of several receivers at one epoch (Zhang, Wen & Hsu, "Collaborative
// GNSS positioning with the aids of 3D city models"; docs/collab.md):
//
//  1. Every receiver on its own ("layer one" of the double-layer consistency check, Zhang, Wen
//     & Hsu, PLANS 2018): LS, WLS with FDE, shadow matching around the WLS-FDE fix, the
//     satellites the skymask at the SDM position predicts NLOS excluded and WLS-FDE on the rest
//     (sdm-ne-wls). Its class good / medium / bad is the predicted error map's at the SDM
//     position (the map of aiding/errormap.h).
//  2. CP-3DMA, the paper's method: every bad receiver b is corrected from the good ones h
//     (those whose fix is also near the city's ground). By default (dd_shadow_matching) by
//     shadow matching on its single differences against the helpers, checked against each
//     other and made into one virtual reference (dd_shadow_matching.h); otherwise as in the
//     paper,
//         r_b = r_SDM,h + Δr_DD,h→b,
//     Δr the code double-difference baseline (gnss/double_difference.h) over the satellites both
//     kept in layer one, with the DD consistency check ("layer two"); several helpers are
//     averaged with weights 1 / (predicted error of the helper)^2, after the candidates that
//     disagree with the others are dropped. Good and medium receivers keep their SDM position
//     (options let medium receivers help, or be helped).
//  3. CP-DD2CC, the paper's baseline without the 3D map: no classes; every receiver's position
//     is the weighted mean of its own WLS-FDE fix and r_wls,h + Δr_DD,h→b for every other
//     receiver h, each weighted by the inverse of its horizontal variance (the fix's, or the
//     helper fix's plus the baseline's), with the same two layers but no skymask.
//
// Layer one is the snapshot above for every receiver by default. A receiver named in
// CollabOptions::fgo_receivers (or every one, fgo_all_receivers) is solved by a factor graph of
// its own instead (fusion/sdm_graph.h: sdm-fgo in window mode with the plain fgo window beside
// it), which the solver keeps between epochs: its class is the map's at the sdm-fgo position
// (worst with the fgo fix), it helps from its fgo fix, and CP-3DMA searches around its sdm-fgo
// position when it is to be corrected: what holds on a moving vehicle, where one epoch on its
// own is the weak point.
//
// The same solver serves the offline runner (`canyon run`) and the live server, so both give
// the same solutions. Frames and units: ECEF metres unless named otherwise.
#pragma once

#include <array>
#include <cstddef>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "canyon/aiding/aided_solver.h"
#include "canyon/aiding/candidate_grid.h"
#include "canyon/aiding/errormap.h"
#include "canyon/collab/dd_shadow_matching.h"
#include "canyon/fusion/sdm_graph.h"
#include "canyon/gnss/double_difference.h"
#include "canyon/gnss/ephemeris.h"
#include "canyon/gnss/measurement.h"
#include "canyon/gnss/spp.h"
#include "canyon/gnss/time.h"
#include "canyon/raytrace/scene.h"

namespace canyon::collab {

// One receiver's pseudoranges of the epoch (gnss::ExtractCodeMeasurements of its RINEX epoch,
// or the live agent's raw measurements).
struct ReceiverEpochInput {
  std::string id;
  gnss::GpsTime rx_time;  // the receiver's time tag
  std::vector<gnss::CodeMeasurement> measurements;
};

// Which layer one solved a receiver's epoch.
enum class LayerOne {
  kSnapshot,     // the epoch on its own: WLS-FDE, SDM, sdm-ne-wls (the paper's layer one)
  kFactorGraph,  // the receiver's factor graph over its last epochs: fgo and sdm-fgo
};
std::string_view ToString(LayerOne layer);  // "snapshot", "fgo"
std::optional<LayerOne> LayerOneFromString(std::string_view name);

struct CollabOptions {
  // Layer one: the WLS-FDE fix, shadow matching and the skymask NLOS exclusion (method
  // sdm-ne-wls; aided.spp is the WLS-FDE of the fix and of the final solve).
  aiding::AidedOptions aided;
  // The plain least squares reported beside the others (the paper's LS).
  gnss::SppOptions ls = [] {
    gnss::SppOptions o;
    o.method = gnss::SppMethod::kLs;
    o.weighting.model = gnss::WeightingModel::kNone;
    return o;
  }();
  // Layer two: the inter-receiver double differences and their consistency check.
  gnss::DdOptions dd;

  // CP-3DMA: medium receivers help the bad ones too (default: good ones only), and are
  // corrected themselves (default: they keep their own solution).
  bool medium_helps = false;
  bool medium_helped = false;
  // At most this many helpers per corrected receiver: the ones with the lowest predicted error.
  int max_helpers = 4;
  // Weights use max(predicted error, this) so that a point predicted at 0 m does not take all.
  double min_helper_error_m = 0.5;
  // Helpers whose corrected positions disagree: with three or more candidates, those farther
  // than this (horizontally) from the candidates' component-wise median are dropped; with two
  // that disagree by more, the one of the helper with the lower predicted error is kept.
  double helper_agreement_m = 10.0;
  // Where the corrected receiver is, from the city and the helpers together: its skymask NLOS
  // exclusion at the SDM position is only as good as that position, which for a bad receiver
  // is tens of metres off, and a DD baseline over a wrongly chosen set carries its NLOS errors.
  // On (default): shadow matching on the single differences against the helpers
  // (dd_shadow_matching.h) over the SDM lattice within dd_match_radius_m of its SDM position;
  // off: the DD baseline from each helper over the satellites both kept in layer one, averaged
  // (the paper's r_b = r_SDM,h + dr_DD,h->b).
  bool dd_shadow_matching = true;
  // The search must reach the truth from the SDM position, which for a bad receiver is often
  // 50-90 m away (RX5 of five-receivers.yaml: p95 94 m; mean errors 29.8 / 19.2 / 14.8 m with
  // 40 / 60 / 100 m; 14.8 m with 150 m at twice the time).
  double dd_match_radius_m = 100.0;
  // Where a helper is: its WLS-FDE fix (default) or its SDM position (the paper's r_SDM,h).
  // Where every satellite is in line of sight, shadow matching has little to tell candidates
  // apart and its position is the weaker one (RX1 of five-receivers.yaml, 120 s: SDM 7.57 m,
  // WLS-FDE 1.97 m); a helper is good because the map says its fix is.
  bool helper_at_sdm = false;
  // A receiver helps from a fix within this of the candidates' height above the city's ground
  // (aiding::ShadowMatcher::CandidateUp), in metres: its WLS-FDE fix, or, when that is off the
  // ground (its FDE excluded good satellites and followed faulty ones), the WLS fix without the
  // fewest satellites (1 .. helper_repair_max_exclusions, 0: no repair) that passes the global
  // chi-square test on the ground, the smallest statistic first.
  double helper_max_height_error_m = 30.0;
  int helper_repair_max_exclusions = 2;
  DdMatchOptions dd_match;
  // Receivers known to stand still (ids): their CP-3DMA costs are averaged over time per
  // lattice point (StaticCostMemory, RTKLIB's static mode for the match), with this time
  // constant (s); their search area stays around the mean of their SDM positions so far; and
  // as helpers they stand at the mean of their helper fixes so far (the same exponential
  // memory), so that one epoch's fix, a few metres off after its FDE, does not move the
  // receivers they help.
  std::set<std::string> static_receivers;
  double static_memory_s = 120.0;

  // The class is the map's at the SDM position (the paper), or the worse of the map's at the
  // SDM position and at the WLS-FDE fix (default): a bad receiver's SDM position can land on a
  // good spot tens of metres away; only a receiver both places call good is trusted as a
  // helper.
  bool class_at_worst_of_sdm_and_fix = true;

  // Layer one from a factor graph of the receiver's own (fusion::SdmFgoSolver, window mode:
  // causal, as the live server needs it) for the receivers in fgo_receivers (ids), or for every
  // receiver with fgo_all_receivers. For them, in every epoch whose sdm-fgo has a position:
  //  - the class is the map's at the sdm-fgo position, the worse of that and the map's at the
  //    fgo fix with class_at_worst_of_sdm_and_fix (as the snapshot's SDM and WLS-FDE);
  //  - the helper fix is the fgo fix with the satellites whose graph residual is within
  //    fgo_helper_max_residual_sigma of their sigma, when it is on the ground
  //    (helper_max_height_error_m); otherwise the snapshot's (the WLS-FDE fix or its repair);
  //  - CP-3DMA keeps the sdm-fgo position when it does not correct the receiver, and searches
  //    around it when it does.
  // An epoch without an sdm-fgo position (the first fix not yet there) is the snapshot's. The
  // other receivers' layer one is the snapshot's exactly, whatever the factor graphs do.
  // sdm_fgo.fgo.mode must be kWindow and sdm_fgo.integrity.enabled on (the fgo window runs
  // beside sdm-fgo for it).
  fusion::SdmFgoOptions sdm_fgo = [] {
    fusion::SdmFgoOptions o;
    o.fgo.mode = fusion::FgoMode::kWindow;
    // Skymasks kept per receiver's tracker (the cache only saves tracing: the results do not
    // depend on it); 5000 lattice points are ~15 MB, four times a 40 m search area.
    o.tracker.sdm.grid.max_cached_points = 5000;
    return o;
  }();
  std::set<std::string> fgo_receivers;
  bool fgo_all_receivers = false;
  // The factor graph also for the receivers whose layer one is the snapshot, so that their fgo
  // and sdm-fgo are reported (ReceiverEpochResult::factor_graph); it changes nothing else.
  bool fgo_report_all = false;
  double fgo_helper_max_residual_sigma = 3.0;
  // CP-3DMA of a factor-graph receiver: the lattice within fgo_dd_match_radius_m of its
  // sdm-fgo position (sdm-fgo's p95 is 10-25 m where the snapshot SDM's reaches 50-90 m), and,
  // with fgo_prior, that position as a prior on the candidates: each one's cost plus
  // min(d^T C^-1 d / 2, fgo_prior_truncation), d its horizontal offset from the sdm-fgo
  // position, C sdm-fgo's east-north covariance times fgo_prior_scale^2 with sigmas of at least
  // fgo_prior_min_sigma_m: the receiver's own track and the helpers' single differences
  // together, the prior truncated like a satellite's term so that an sdm-fgo in the wrong
  // street costs a bounded amount. Measured on urban-drive.yaml (docs/collab.md): without the
  // prior the corrected epochs' CP-3DMA is worse than sdm-fgo there (median 7.1 against 2.5 m).
  double fgo_dd_match_radius_m = 40.0;
  bool fgo_prior = true;
  double fgo_prior_scale = 1.0;
  double fgo_prior_min_sigma_m = 1.0;
  double fgo_prior_truncation = 8.0;

  // "" or the first invalid member, e.g. "CollabOptions::max_helpers = 0, must be >= 1".
  std::string Validate() const;

  // Whether the receiver's layer one is the factor graph, and whether it has one at all.
  bool UsesFactorGraph(const std::string& id) const {
    return fgo_all_receivers || fgo_receivers.count(id) > 0;
  }
  bool SolvesFactorGraph(const std::string& id) const {
    return fgo_report_all || UsesFactorGraph(id);
  }

  // The defaults with `systems` (the constellations used) for the WLS-FDE fix, the LS, the
  // double differences and the factor graph (sdm_fgo.fgo.spp = aided.spp), and `threads` for
  // shadow matching's grids (0: the hardware's; results do not depend on it): what
  // `canyon run`, `canyon server` and the tests solve with.
  static CollabOptions ForSystems(const std::array<bool, gnss::kNumConstellations>& systems,
                                  int threads);
};

enum class CollabStatus {
  kOwn,        // keeps its own solution (CP-3DMA: good or medium, or bad without helpers)
  kCorrected,  // corrected from at least one helper
  kNoHelper,   // to be corrected, but no helper gave a baseline: its own solution, said so
  kNoFix,      // no own solution and no correction
};
std::string_view ToString(CollabStatus status);  // "own", "corrected", "no-helper", "no-fix"

// What one helper gave the corrected receiver.
struct HelperContribution {
  std::string helper_id;
  gnss::DdStatus dd_status = gnss::DdStatus::kTooFewDoubleDifferences;
  int num_dds = 0;
  std::vector<gnss::SatId> dd_excluded;  // by the DD consistency check
  Eigen::Vector3d helper_pos_ecef = Eigen::Vector3d::Zero();     // r_SDM,h (or r_wls,h)
  Eigen::Vector3d candidate_pos_ecef = Eigen::Vector3d::Zero();  // r_h + Δr_DD,h→b
  double weight = 0.0;
  bool used = false;  // entered the average
  std::string note;   // why not, when not used ("no baseline: ...", "disagrees: ...")
};

struct CollabSolution {
  CollabStatus status = CollabStatus::kNoFix;
  DdMatchResult dd_match;  // CP-3DMA's corrected receivers, with dd_shadow_matching
  Eigen::Vector3d pos_ecef = Eigen::Vector3d::Zero();  // valid unless kNoFix
  std::vector<HelperContribution> helpers;              // every helper tried, in order
};

// One receiver's outcome of the epoch.
struct ReceiverEpochResult {
  std::string id;
  gnss::GpsTime rx_time;
  gnss::SppSolution ls;
  aiding::AidedEpoch aided;  // .initial: WLS-FDE; .sdm: shadow matching; .solution: sdm-ne-wls
  // The SDM position when matched, else the WLS-FDE fix; nullopt without either.
  std::optional<Eigen::Vector3d> sdm_pos_ecef;
  // The error map at sdm_pos_ecef (bilinear); nullopt off the map or without a position.
  std::optional<aiding::ErrorLookup> predicted;
  // From `predicted`: kBad without a position, off the map, inside a building or no-fix there.
  aiding::ErrorClass predicted_class = aiding::ErrorClass::kBad;
  double predicted_error_m = 0.0;  // NaN unless predicted has a fix
  CollabSolution cp_dd2cc;
  CollabSolution cp_3dma;
  // The fix it helps CP-3DMA from (CollabOptions::helper_max_height_error_m): computed for the
  // receivers whose class lets them help; nullopt when none is on the ground. Its position and
  // used satellites are the helper's in the single differences.
  std::optional<gnss::SppSolution> helper_fix;
  int helper_fix_exclusions = 0;  // satellites its FDE or the repair left out (or, from an
                                  // fgo fix, those beyond fgo_helper_max_residual_sigma)

  // The receiver's factor graph at this epoch (CollabOptions::SolvesFactorGraph): .fgo the
  // fgo window, .result sdm-fgo after its integrity check, .sdm the tracker; nullopt without.
  std::optional<fusion::SdmFgoEpoch> factor_graph;
  // What classified this epoch, gave its helper fix and CP-3DMA's centre.
  LayerOne layer_one = LayerOne::kSnapshot;
  // Layer one's position: sdm_pos_ecef (snapshot) or sdm-fgo's (factor graph); CP-3DMA's
  // own position and the centre of its search.
  std::optional<Eigen::Vector3d> layer_one_pos_ecef;

  // fgo's and sdm-fgo's solutions when they have a position, else nullptr.
  const gnss::SppSolution* fgo() const;
  const gnss::SppSolution* sdm_fgo() const;
};

class CollaborativeSolver {
 public:
  // scene and map must outlive the solver (the map's origin is the scene's mesh origin);
  // options must be valid (asserted).
  CollaborativeSolver(const raytrace::Scene& scene,
                      const aiding::ErrorMap& map,
                      const CollabOptions& options);

  // Solves one epoch of every receiver given (ids unique; their time tags within
  // options.dd.max_epoch_offset_s of each other for the double differences: receivers further
  // apart neither help nor are helped). Results in the order of `receivers`. Epochs come in
  // time order. Keeps, per receiver id, its last fix as the next epoch's starting point (it
  // changes nothing but the iterations), and the factor graph of the receivers that have one.
  //
  // The state is bounded per receiver: a factor graph holds its last sdm_fgo.fgo.window_s
  // (30 s) of epochs and a tracker with at most sdm_fgo.tracker.sdm.grid.max_cached_points
  // skymasks, and starts anew after a gap longer than sdm_fgo.fgo.max_gap_s (5 s); it is
  // dropped when its receiver has not been seen for longer than the window (by the time tags
  // of the epochs solved) and by Forget.
  std::vector<ReceiverEpochResult> SolveEpoch(std::span<const ReceiverEpochInput> receivers,
                                              const gnss::NavData& nav);

  // Drops everything kept for the receiver `id` (its factor graph, its last fix, its static
  // memories): the live server calls it when an agent has left. A receiver seen again starts
  // anew. Not thread-safe: call it from the thread that calls SolveEpoch.
  void Forget(const std::string& id);
  // The receivers that have a factor graph now.
  std::vector<std::string> FactorGraphReceivers() const;

  const CollabOptions& options() const { return options_; }

 private:
  struct FactorGraph {
    std::unique_ptr<fusion::SdmFgoSolver> solver;
    gnss::GpsTime last_seen;  // the time tag of its last epoch
  };

  bool OnTheGround(const gnss::SppSolution& fix) const;
  // The class and predicted error of r at `pos_ecef`, the worse of that and the map's at
  // `fix_ecef` when given (class_at_worst_of_sdm_and_fix).
  void Classify(const Eigen::Vector3d& pos_ecef,
                const std::optional<Eigen::Vector3d>& fix_ecef,
                ReceiverEpochResult& r) const;
  // The factor graph of a receiver, created on first sight; drops the ones not seen for
  // longer than the window before `now`.
  fusion::SdmFgoSolver& FactorGraphOf(const std::string& id, const gnss::GpsTime& now);
  void DropStaleFactorGraphs(const gnss::GpsTime& now);
  // The helper fix of a factor-graph receiver from its fgo fix, if on the ground.
  std::optional<gnss::SppSolution> FgoHelperFix(const gnss::SppSolution& fgo,
                                                int& exclusions) const;
  // ReceiverEpochResult::helper_fix of a receiver whose WLS-FDE fix is `fix`.
  std::optional<gnss::SppSolution> HelperFix(const ReceiverEpochInput& in,
                                             const gnss::SppSolution& fix,
                                             const gnss::NavData& nav,
                                             int& exclusions) const;

  const raytrace::Scene& scene_;
  const aiding::ErrorMap& map_;
  CollabOptions options_;
  aiding::AidedSolver aided_;
  aiding::CandidateGrid dd_grid_;  // dd_shadow_matching's lattice (its own radius and cache)
  aiding::CandidateGrid fgo_dd_grid_;  // the same lattice within fgo_dd_match_radius_m
  gnss::SppSolver ls_;
  gnss::SppSolver helper_wls_;  // the repair of a helper's fix (aided.spp as plain WLS)
  gnss::DoubleDifferenceSolver dd_;
  std::map<std::string, Eigen::Vector3d> last_fix_ecef_;
  std::map<std::string, StaticCostMemory> static_memory_;  // of options_.static_receivers
  std::map<std::string, DecayingMean<Eigen::Vector3d>> static_helper_;  // mesh ENU fixes
  std::map<std::string, FactorGraph> factor_graphs_;
};

}  // namespace canyon::collab
