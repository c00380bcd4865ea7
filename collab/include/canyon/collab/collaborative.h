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
// The same solver serves the offline runner (`canyon run`) and the live server, so both give
// the same solutions. Frames and units: ECEF metres unless named otherwise.
#pragma once

#include <array>
#include <cstddef>
#include <map>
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

  // "" or the first invalid member, e.g. "CollabOptions::max_helpers = 0, must be >= 1".
  std::string Validate() const;

  // The defaults with `systems` (the constellations used) for the WLS-FDE fix, the LS and the
  // double differences, and `threads` for shadow matching's grid (0: the hardware's; results
  // do not depend on it): what `canyon run`, `canyon server` and the tests solve with.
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
  int helper_fix_exclusions = 0;  // satellites its FDE or the repair left out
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
  // apart neither help nor are helped). Results in the order of `receivers`. Keeps, per
  // receiver id, its last fix as the next epoch's starting point (it changes nothing but the
  // iterations).
  std::vector<ReceiverEpochResult> SolveEpoch(std::span<const ReceiverEpochInput> receivers,
                                              const gnss::NavData& nav);

  const CollabOptions& options() const { return options_; }

 private:
  bool OnTheGround(const gnss::SppSolution& fix) const;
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
  gnss::SppSolver ls_;
  gnss::SppSolver helper_wls_;  // the repair of a helper's fix (aided.spp as plain WLS)
  gnss::DoubleDifferenceSolver dd_;
  std::map<std::string, Eigen::Vector3d> last_fix_ecef_;
  std::map<std::string, StaticCostMemory> static_memory_;  // of options_.static_receivers
  std::map<std::string, DecayingMean<Eigen::Vector3d>> static_helper_;  // mesh ENU fixes
};

}  // namespace canyon::collab
