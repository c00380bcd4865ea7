// Shadow matching on double differences: where a receiver is, among candidate positions of a
// city, judged by its pseudoranges single-differenced against helpers of known position and
// by the city's prediction of which satellites arrive in line of sight there. The
// likelihood-based 3D-mapping-aided ranging of Groves and colleagues (Adjrad & Groves,
// "Intelligent urban positioning using shadow matching and GNSS ranging aided by 3D mapping",
// ION GNSS+ 2016) with the helpers' single differences
// in place of the receiver's own pseudoranges: the difference cancels the satellite clocks and
// orbits and the atmosphere (tens of metres apart, to the centimetre), and what is left is the
// receiver clock difference and the rover's NLOS and multipath errors.
//
// Helpers are checked against each other first (the helpers' layer two): for every pair of
// helpers, both at known positions, the single differences of their common satellites,
//   d_k = (P_i^k - P_j^k) - (|x_k - r_i| - |x_k - r_j|),
// less their median (per clock group) must stay within helper_consistency_m. When at most
// max_inconsistent_per_pair satellites do not, they are dropped from both helpers of the pair
// (with two helpers there is no telling which of them carries the fault); when more do, one
// helper's position is wrong (its FDE excluded good satellites and the fix followed the faulty
// ones), and the less trusted of the two is dropped: the one whose own FDE excluded more
// satellites, then the one of the higher predicted error.
//
// The helpers left make one virtual reference receiver: per helper and satellite
//   b_k,h = P_h^k - |x_k' - r_h|     (x_k': the satellite at the helper's emission instant, in
//                                     the ECEF frame of its reception),
// its clock, the satellite clock and orbit errors and the atmosphere; each helper's b brought
// to the clock of the first (most trusted) helper by the median difference over their common
// satellites, then averaged per satellite into b_k. For a candidate c and a satellite k:
//   s_k(c) = (P_rover^k - b_k) - |x_k - c|,
//   e_k(c) = s_k(c) - dt(c),   dt(c) the median of s_k(c) over the satellites of the clock
//            group that the candidate's skymask predicts in line of sight,
// and the candidate's cost, summed over satellites (sigma the code noise):
//   predicted line of sight: min(e^2 / (2 sigma^2), truncation)  (a Gaussian, truncated so that
//                            a wrong prediction costs a bounded amount);
//   predicted NLOS:          nlos_cost when e >= -2 sigma (an NLOS delay is positive), else as
//                            if in line of sight (a negative error cannot be a reflection);
// less cn0_weight times the candidate's shadow-matching score. The estimate is the
// cost-weighted mean, exp(-(cost - best)), of the candidates within `tie` of the best. A clock
// group without a predicted line-of-sight satellite at a candidate contributes nlos_cost per
// satellite there.
//
// The clock group is one for all constellations by default (common_clock): for receivers of
// one model the inter-system hardware delays cancel in the single difference, and the system
// time offsets are in the broadcast clocks, so a GPS + GLONASS receiver with three satellites
// in line of sight keeps two constraints on its horizontal position. With receivers of
// different models, one clock per constellation (common_clock = false).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "canyon/aiding/candidate_grid.h"
#include "canyon/aiding/visibility.h"
#include "canyon/gnss/ephemeris.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/measurement.h"
#include "canyon/gnss/time.h"

namespace canyon::collab {

struct DdMatchOptions {
  double sigma_m = 3.0;      // code noise of a single difference (m)
  double truncation = 8.0;   // largest cost of one satellite predicted in line of sight
  double nlos_cost = 2.0;    // cost of a satellite predicted NLOS (a 2-sigma residual)
  double tie = 1.0;          // candidates within this of the best are averaged
  int min_satellites = 4;    // common satellites with a helper needed to use it
  // The C/N0 evidence of shadow matching added: cost - cn0_weight * S, S the candidate's
  // shadow-matching score (aiding::CandidateScore, over the rover's observed satellites).
  double cn0_weight = 1.0;
  bool common_clock = true;           // one receiver clock difference for all constellations
  double helper_consistency_m = 15.0;  // largest |d_k - median| between two helpers (m)
  int max_inconsistent_per_pair = 2;   // more: one of the two helpers is dropped
  gnss::EphemerisSelectionOptions ephemeris;

  // "" or the first invalid member with its value ("DdMatchOptions::sigma_m = -1.000, must be
  // > 0").
  std::string Validate() const;
};

// One receiver's code measurements at one epoch.
struct DdMatchReceiver {
  gnss::GpsTime rx_time;
  std::span<const gnss::CodeMeasurement> measurements;
  std::set<gnss::SatId> kept;  // the satellites it may use (layer one); empty: all
  Eigen::Vector3d pos_ecef = Eigen::Vector3d::Zero();  // helper: its position; rover: approx.
  // Helpers: how far to trust them when two disagree (fewer exclusions, then lower error win).
  int fde_exclusions = 0;
  double predicted_error_m = 0.0;
};

struct DdMatchResult {
  bool matched = false;
  Eigen::Vector3d pos_enu = Eigen::Vector3d::Zero();  // mesh ENU
  Eigen::Vector3d pos_ecef = Eigen::Vector3d::Zero();
  double best_cost = 0.0;
  int num_candidates = 0;
  int num_best = 0;        // within `tie` of the best
  int num_helpers = 0;     // helpers with enough common satellites
  int num_satellites = 0;  // rover satellites scored (common with at least one helper)
  // Per helper given (the order of `helpers`): the rover's satellites it has after the check
  // between helpers (0 for a dropped one), and whether it entered the reference (not dropped,
  // at least min_satellites of them).
  std::vector<int> helper_common;
  std::vector<bool> helper_used;
  // What the check between helpers dropped: satellites (helper index, satellite), and whole
  // helpers (index into `helpers`).
  std::vector<std::pair<std::size_t, gnss::SatId>> helper_excluded;
  std::vector<std::size_t> helpers_dropped;
  // The epoch's cost of each candidate (in the order given; empty unless matched), and, for a
  // static receiver (StaticCostMemory), how many epochs its memory holds (0: none, the
  // snapshot estimate).
  std::vector<double> candidate_cost;
  int memory_epochs = 0;
};

// The estimate from candidate costs: the mean of the candidates within `tie` of the best,
// weighted by exp(-(cost - best)). pos_enu is mesh ENU.
struct CostEstimate {
  Eigen::Vector3d pos_enu = Eigen::Vector3d::Zero();
  double best_cost = 0.0;
  int num_best = 0;
};
CostEstimate EstimateFromCosts(std::span<const aiding::Candidate> candidates,
                               std::span<const double> cost,
                               double tie);

// A mean that forgets: a value added dt before the latest weighs exp(-dt / tau) against it.
// Of a static receiver's costs per lattice point (StaticCostMemory) and of its fixes
// (CollabOptions::static_receivers).
template <typename T>
struct DecayingMean {
  T sum;
  double weight = 0.0;
  gnss::GpsTime last;

  explicit DecayingMean(const T& zero) : sum(zero) {}
  // Adds v at time t (not before the last) and returns the mean.
  T Add(const T& v, const gnss::GpsTime& t, double tau_s) {
    if (weight > 0) {
      const double decay = std::exp(-std::max(0.0, t - last) / tau_s);
      sum *= decay;
      weight *= decay;
    }
    sum += v;
    weight += 1.0;
    last = t;
    return sum / weight;
  }
  // The weight it would have at t.
  double WeightAt(const gnss::GpsTime& t, double tau_s) const {
    return std::exp(-std::max(0.0, t - last) / tau_s) * weight;
  }
};

// The costs of a receiver known to stand still, averaged over time per lattice point: RTKLIB's
// static positioning mode, for shadow matching. A single epoch of a receiver in a canyon with
// three satellites in line of sight often has near-equal modes tens of metres apart, and a
// small change of information (a helper losing two satellites) switches between them; the
// wrong ones move from epoch to epoch with the satellites' geometry and multipath, the true one
// stays. Per lattice point (CandidateGrid's, keyed by its indices)
//   S <- S * exp(-dt / tau) + c_t,   W <- W * exp(-dt / tau) + 1,   average S / W,
// with dt the time since the point was last scored and tau the memory's time constant; the
// estimate is EstimateFromCosts over the averages. The search area stays around the mean of the
// receiver's SDM positions so far (`Centre`), so that successive epochs score the same points.
class StaticCostMemory {
 public:
  StaticCostMemory(double spacing_m, double time_constant_s);

  // Adds an SDM position (mesh ENU) to the centre's mean and returns the mean.
  Eigen::Vector2d Centre(const Eigen::Vector2d& sdm_en);
  // Adds the epoch's cost of each candidate at time t and returns their averages (same order);
  // with `weights`, each point's weight W too (the epochs its average holds, decayed).
  std::vector<double> Update(std::span<const aiding::Candidate> candidates,
                             std::span<const double> cost,
                             const gnss::GpsTime& t,
                             std::vector<double>* weights = nullptr);
  int epochs() const { return epochs_; }
  std::size_t points() const { return points_.size(); }

 private:
  std::int64_t Key(const Eigen::Vector3d& pos_enu) const;

  double spacing_m_;
  double time_constant_s_;
  Eigen::Vector2d centre_sum_en_ = Eigen::Vector2d::Zero();
  int centre_count_ = 0;
  int epochs_ = 0;
  std::unordered_map<std::int64_t, DecayingMean<double>> points_;
};

// The helpers' layer two alone: which helpers DdShadowMatch drops and which of their
// satellites it leaves out (helper indices into `helpers`).
struct HelperCheck {
  std::vector<std::size_t> dropped;
  std::vector<std::pair<std::size_t, gnss::SatId>> excluded;
};
HelperCheck CheckHelpers(std::span<const DdMatchReceiver> helpers,
                         const gnss::NavData& nav,
                         const DdMatchOptions& options);

// `satellites`: the rover's observed satellites with their directions (aiding::EpochSatellites;
// only the tracked ones are used); `frame`: the mesh ENU frame of the candidates.
DdMatchResult DdShadowMatch(std::span<const aiding::Candidate> candidates,
                            const gnss::LocalEnuFrame& frame,
                            std::span<const aiding::ObservedSatellite> satellites,
                            const DdMatchReceiver& rover,
                            std::span<const DdMatchReceiver> helpers,
                            const gnss::NavData& nav,
                            const DdMatchOptions& options);

}  // namespace canyon::collab
