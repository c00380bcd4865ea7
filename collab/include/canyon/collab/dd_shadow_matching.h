// Shadow matching on double differences: where a receiver is, among candidate positions of a
// city, judged by its pseudoranges single-differenced against helpers of known position and
// by the city's prediction of which satellites arrive in line of sight there. The
// likelihood-based 3D-mapping-aided ranging of Groves and colleagues (Adjrad & Groves,
// "Intelligent urban positioning using shadow matching and GNSS ranging aided by 3D mapping",
// ION GNSS+ 2016) with the helpers' single differences
// in place of the receiver's own pseudoranges: the difference cancels the satellite clocks and
// orbits and the atmosphere (tens of metres apart, to the centimetre), and what is left is the
// receiver clock difference, per constellation, and the rover's NLOS and multipath errors.
//
// For a candidate c and a satellite k, with the helper h at its (SDM) position r_h:
//   s_k(c) = (P_rover^k - P_h^k) - (|x_k - c| - |x_k' - r_h|)        (x_k, x_k': the satellite
//            at the two emission instants, in the ECEF frame of reception),
//   e_k(c) = s_k(c) - dt_g(c),   dt_g(c) the median of s_k(c) over the satellites of the
//            constellation the candidate's skymask predicts in line of sight,
// and the candidate's cost, summed over satellites and helpers (sigma the code noise):
//   predicted line of sight: min(e^2 / (2 sigma^2), truncation)  (a Gaussian, truncated so that
//                            a wrong prediction costs a bounded amount);
//   predicted NLOS:          nlos_cost when e >= -2 sigma (an NLOS delay is positive), else as
//                            if in line of sight (a negative error cannot be a reflection).
// The estimate is the cost-weighted mean, exp(-(cost - best)), of the candidates within
// `tie` of the best. A constellation without a predicted line-of-sight satellite at a candidate
// contributes nlos_cost per satellite there.
#pragma once

#include <set>
#include <span>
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
  gnss::EphemerisSelectionOptions ephemeris;
};

// One receiver's code measurements at one epoch.
struct DdMatchReceiver {
  gnss::GpsTime rx_time;
  std::span<const gnss::CodeMeasurement> measurements;
  std::set<gnss::SatId> kept;  // the satellites it may use (layer one); empty: all
  Eigen::Vector3d pos_ecef = Eigen::Vector3d::Zero();  // helper: its position; rover: approx.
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
};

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
