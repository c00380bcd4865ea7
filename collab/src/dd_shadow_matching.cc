// Shadow matching on single differences against helpers (dd_shadow_matching.h).
#include "canyon/collab/dd_shadow_matching.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "canyon/aiding/shadow_matching.h"
#include "canyon/gnss/orbit.h"

namespace canyon::collab {
namespace {

// One rover satellite against one helper: s_k(c) = a_k - |x_k - c|.
struct SdTerm {
  std::size_t sat = 0;  // index into the rover's tracked satellites
  gnss::Constellation constellation = gnss::Constellation::kGps;
  double a_m = 0.0;     // (P_rover - P_h) + |x_k' - r_h|
  Eigen::Vector3d sat_ecef = Eigen::Vector3d::Zero();  // x_k, rotated to the rover's reception
};

double Median(std::vector<double>& v) {
  const std::size_t n = v.size();
  std::nth_element(v.begin(), v.begin() + n / 2, v.end());
  const double hi = v[n / 2];
  if (n % 2) return hi;
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + n / 2));
}

}  // namespace

DdMatchResult DdShadowMatch(std::span<const aiding::Candidate> candidates,
                            const gnss::LocalEnuFrame& frame,
                            std::span<const aiding::ObservedSatellite> satellites,
                            const DdMatchReceiver& rover,
                            std::span<const DdMatchReceiver> helpers,
                            const gnss::NavData& nav,
                            const DdMatchOptions& options) {
  DdMatchResult result;
  result.num_candidates = static_cast<int>(candidates.size());
  // The rover's tracked satellites with a pseudorange it may use.
  std::vector<const aiding::ObservedSatellite*> sats;
  std::vector<const gnss::CodeMeasurement*> rover_m;
  for (const aiding::ObservedSatellite& o : satellites) {
    if (!o.tracked || (!rover.kept.empty() && !rover.kept.count(o.sat))) continue;
    const auto it = std::find_if(rover.measurements.begin(), rover.measurements.end(),
                                 [&](const gnss::CodeMeasurement& m) { return m.sat == o.sat; });
    if (it == rover.measurements.end()) continue;
    sats.push_back(&o);
    rover_m.push_back(&*it);
  }
  // The single-difference terms of every helper.
  std::vector<std::vector<SdTerm>> terms;
  std::vector<bool> scored(sats.size(), false);
  for (const DdMatchReceiver& h : helpers) {
    std::vector<SdTerm> t;
    for (std::size_t k = 0; k < sats.size(); ++k) {
      if (!h.kept.empty() && !h.kept.count(sats[k]->sat)) continue;
      const auto it = std::find_if(h.measurements.begin(), h.measurements.end(),
                                   [&](const gnss::CodeMeasurement& m) { return m.sat == sats[k]->sat; });
      if (it == h.measurements.end()) continue;
      const std::optional<gnss::SatAtReception> at_h = gnss::SatelliteAtReception(
          nav, it->sat, h.rx_time, it->pseudorange_m, h.pos_ecef, options.ephemeris);
      const std::optional<gnss::SatAtReception> at_r = gnss::SatelliteAtReception(
          nav, it->sat, rover.rx_time, rover_m[k]->pseudorange_m, rover.pos_ecef, options.ephemeris);
      if (!at_h || !at_r) continue;
      SdTerm term;
      term.sat = k;
      term.constellation = it->sat.constellation;
      term.a_m = (rover_m[k]->pseudorange_m - it->pseudorange_m) + at_h->geometric_range_m;
      term.sat_ecef = at_r->sat.pos_ecef;
      t.push_back(term);
    }
    if (static_cast<int>(t.size()) < options.min_satellites) continue;
    for (const SdTerm& term : t) scored[term.sat] = true;
    terms.push_back(std::move(t));
  }
  result.num_helpers = static_cast<int>(terms.size());
  result.num_satellites = static_cast<int>(std::count(scored.begin(), scored.end(), true));
  if (terms.empty() || candidates.empty()) return result;

  const double two_sigma2 = 2.0 * options.sigma_m * options.sigma_m;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> cost(candidates.size(), 0.0);
  std::vector<bool> los(sats.size());
  std::vector<double> e;
  std::map<gnss::Constellation, std::vector<double>> by_system;
  std::map<gnss::Constellation, double> clock;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const aiding::Candidate& c = candidates[i];
    const Eigen::Vector3d c_ecef = frame.EcefFromEnu(c.pos_enu);
    for (std::size_t k = 0; k < sats.size(); ++k) los[k] = !c.skymask->IsBlocked(sats[k]->azel);
    double total = 0.0;
    for (const std::vector<SdTerm>& t : terms) {
      e.assign(t.size(), 0.0);
      for (auto& [sys, v] : by_system) v.clear();
      for (std::size_t j = 0; j < t.size(); ++j) {
        e[j] = t[j].a_m - (t[j].sat_ecef - c_ecef).norm();
        if (los[t[j].sat]) by_system[t[j].constellation].push_back(e[j]);
      }
      clock.clear();
      for (auto& [sys, v] : by_system) {
        if (!v.empty()) clock[sys] = Median(v);
      }
      for (std::size_t j = 0; j < t.size(); ++j) {
        const auto ck = clock.find(t[j].constellation);
        if (ck == clock.end()) {
          total += options.nlos_cost;  // no line-of-sight reference in its constellation here
          continue;
        }
        const double r = e[j] - ck->second;
        const double gauss = std::min(r * r / two_sigma2, options.truncation);
        if (los[t[j].sat]) {
          total += gauss;
        } else {
          total += r >= -2.0 * options.sigma_m ? options.nlos_cost : gauss;
        }
      }
    }
    cost[i] = total - options.cn0_weight * aiding::CandidateScore(*c.skymask, satellites, 0.0);
  }
  double best = inf;
  for (const double x : cost) best = std::min(best, x);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double weights = 0.0;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (cost[i] > best + options.tie) continue;
    const double w = std::exp(-(cost[i] - best));
    sum += w * candidates[i].pos_enu;
    weights += w;
    ++result.num_best;
  }
  result.matched = true;
  result.best_cost = best;
  result.pos_enu = sum / weights;
  result.pos_ecef = frame.EcefFromEnu(result.pos_enu);
  return result;
}

}  // namespace canyon::collab
