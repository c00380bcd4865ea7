// Shadow matching on single differences against helpers (dd_shadow_matching.h).
#include "canyon/collab/dd_shadow_matching.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>

#include "canyon/aiding/shadow_matching.h"
#include "canyon/gnss/orbit.h"
#include "canyon/gnss/statistics.h"

namespace canyon::collab {
namespace {

// The clock group of a satellite: one for all (common clock), else its constellation.
gnss::Constellation ClockGroup(const gnss::SatId& sat, const DdMatchOptions& options) {
  return options.common_clock ? gnss::Constellation::kGps : sat.constellation;
}

bool Usable(const DdMatchReceiver& r, const gnss::SatId& sat) {
  return r.kept.empty() || r.kept.count(sat) > 0;
}

// One helper's b_k = P_h^k - |x_k' - r_h| per usable satellite: its clock, the satellite's
// clock and orbit errors and the atmosphere, which the rover shares.
using HelperTerms = std::map<gnss::SatId, double>;

HelperTerms TermsOf(const DdMatchReceiver& h, const gnss::NavData& nav,
                    const DdMatchOptions& options) {
  HelperTerms b;
  for (const gnss::CodeMeasurement& m : h.measurements) {
    if (!Usable(h, m.sat) || b.count(m.sat)) continue;
    const std::optional<gnss::SatAtReception> at = gnss::SatelliteAtReception(
        nav, m.sat, h.rx_time, m.pseudorange_m, h.pos_ecef, options.ephemeris);
    if (at) b[m.sat] = m.pseudorange_m - at->geometric_range_m;
  }
  return b;
}

// Per clock group, the median of b_k(i) - b_k(j) over the satellites both have: helper i's
// clock less helper j's.
std::map<gnss::Constellation, double> ClockDifference(const HelperTerms& i, const HelperTerms& j,
                                                      const DdMatchOptions& options,
                                                      std::size_t min_common) {
  std::map<gnss::Constellation, std::vector<double>> by_group;
  for (const auto& [sat, b] : i) {
    if (const auto it = j.find(sat); it != j.end()) {
      by_group[ClockGroup(sat, options)].push_back(b - it->second);
    }
  }
  std::map<gnss::Constellation, double> out;
  for (auto& [g, v] : by_group) {
    if (v.size() >= min_common) out[g] = gnss::Median(std::move(v));
  }
  return out;
}

// The helpers' layer two (dd_shadow_matching.h): drops whole helpers (`dropped`) and single
// satellites of helpers (erased from `terms`, listed in `excluded`).
void CheckHelpersAgainstEachOther(std::span<const DdMatchReceiver> helpers,
                                  std::vector<HelperTerms>& terms,
                                  const DdMatchOptions& options,
                                  std::vector<bool>& dropped,
                                  std::vector<std::pair<std::size_t, gnss::SatId>>& excluded) {
  // Is helper a less trusted than helper b?
  const auto less_trusted = [&](std::size_t a, std::size_t b) {
    if (helpers[a].fde_exclusions != helpers[b].fde_exclusions) {
      return helpers[a].fde_exclusions > helpers[b].fde_exclusions;
    }
    if (helpers[a].predicted_error_m != helpers[b].predicted_error_m) {
      return helpers[a].predicted_error_m > helpers[b].predicted_error_m;
    }
    return a > b;
  };
  std::vector<std::set<gnss::SatId>> faulty_of(helpers.size());
  for (std::size_t i = 0; i < helpers.size(); ++i) {
    for (std::size_t j = i + 1; j < helpers.size(); ++j) {
      if (dropped[i] || dropped[j]) continue;
      // One satellite alone in its group cannot be judged.
      const auto clock = ClockDifference(terms[i], terms[j], options, 2);
      std::vector<gnss::SatId> faulty;
      for (const auto& [sat, b] : terms[i]) {
        const auto it = terms[j].find(sat);
        const auto c = clock.find(ClockGroup(sat, options));
        if (it == terms[j].end() || c == clock.end()) continue;
        if (std::abs(b - it->second - c->second) > options.helper_consistency_m) {
          faulty.push_back(sat);
        }
      }
      if (static_cast<int>(faulty.size()) > options.max_inconsistent_per_pair) {
        dropped[less_trusted(i, j) ? i : j] = true;
        continue;
      }
      for (const gnss::SatId& sat : faulty) {
        faulty_of[i].insert(sat);
        faulty_of[j].insert(sat);
      }
    }
  }
  for (std::size_t h = 0; h < helpers.size(); ++h) {
    if (dropped[h]) continue;
    for (const gnss::SatId& sat : faulty_of[h]) {
      terms[h].erase(sat);
      excluded.emplace_back(h, sat);
    }
  }
}

}  // namespace

std::string DdMatchOptions::Validate() const {
  const auto bad = [](const char* member, double value, const char* must) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "DdMatchOptions::%s = %.3f, must be %s", member, value, must);
    return std::string(buf);
  };
  if (!(sigma_m > 0.0 && std::isfinite(sigma_m))) return bad("sigma_m", sigma_m, "> 0");
  if (!(truncation > 0.0 && std::isfinite(truncation))) {
    return bad("truncation", truncation, "> 0");
  }
  if (!(nlos_cost >= 0.0 && std::isfinite(nlos_cost))) return bad("nlos_cost", nlos_cost, ">= 0");
  if (!(tie >= 0.0 && std::isfinite(tie))) return bad("tie", tie, ">= 0");
  if (!(min_satellites >= 2)) {
    return "DdMatchOptions::min_satellites = " + std::to_string(min_satellites) +
           ", must be >= 2";
  }
  if (!(cn0_weight >= 0.0 && std::isfinite(cn0_weight))) {
    return bad("cn0_weight", cn0_weight, ">= 0");
  }
  if (!(helper_consistency_m > 0.0 && std::isfinite(helper_consistency_m))) {
    return bad("helper_consistency_m", helper_consistency_m, "> 0");
  }
  if (!(max_inconsistent_per_pair >= 0)) {
    return "DdMatchOptions::max_inconsistent_per_pair = " +
           std::to_string(max_inconsistent_per_pair) + ", must be >= 0";
  }
  return ephemeris.Validate();
}

HelperCheck CheckHelpers(std::span<const DdMatchReceiver> helpers,
                         const gnss::NavData& nav,
                         const DdMatchOptions& options) {
  assert(options.Validate().empty());
  std::vector<HelperTerms> terms;
  for (const DdMatchReceiver& h : helpers) terms.push_back(TermsOf(h, nav, options));
  std::vector<bool> dropped(helpers.size(), false);
  HelperCheck check;
  CheckHelpersAgainstEachOther(helpers, terms, options, dropped, check.excluded);
  for (std::size_t h = 0; h < helpers.size(); ++h) {
    if (dropped[h]) check.dropped.push_back(h);
  }
  return check;
}

DdMatchResult DdShadowMatch(std::span<const aiding::Candidate> candidates,
                            const gnss::LocalEnuFrame& frame,
                            std::span<const aiding::ObservedSatellite> satellites,
                            const DdMatchReceiver& rover,
                            std::span<const DdMatchReceiver> helpers,
                            const gnss::NavData& nav,
                            const DdMatchOptions& options) {
  assert(options.Validate().empty());
  DdMatchResult result;
  result.num_candidates = static_cast<int>(candidates.size());
  // The rover's tracked satellites with a pseudorange it may use.
  std::vector<const aiding::ObservedSatellite*> sats;
  std::vector<const gnss::CodeMeasurement*> rover_m;
  for (const aiding::ObservedSatellite& o : satellites) {
    if (!o.tracked || !Usable(rover, o.sat)) continue;
    const auto it = std::find_if(rover.measurements.begin(), rover.measurements.end(),
                                 [&](const gnss::CodeMeasurement& m) { return m.sat == o.sat; });
    if (it == rover.measurements.end()) continue;
    sats.push_back(&o);
    rover_m.push_back(&*it);
  }

  // The helpers' terms, checked against each other; then those with enough satellites in
  // common with the rover.
  std::vector<HelperTerms> terms;
  for (const DdMatchReceiver& h : helpers) terms.push_back(TermsOf(h, nav, options));
  std::vector<bool> dropped(helpers.size(), false);
  CheckHelpersAgainstEachOther(helpers, terms, options, dropped, result.helper_excluded);
  for (std::size_t h = 0; h < helpers.size(); ++h) {
    if (dropped[h]) result.helpers_dropped.push_back(h);
  }
  std::vector<std::size_t> used;
  result.helper_common.assign(helpers.size(), 0);
  result.helper_used.assign(helpers.size(), false);
  for (std::size_t h = 0; h < helpers.size(); ++h) {
    if (dropped[h]) continue;
    const auto common = std::count_if(sats.begin(), sats.end(), [&](const auto* o) {
      return terms[h].count(o->sat) > 0;
    });
    result.helper_common[h] = static_cast<int>(common);
    if (common >= options.min_satellites) {
      used.push_back(h);
      result.helper_used[h] = true;
    }
  }
  result.num_helpers = static_cast<int>(used.size());
  if (used.empty() || candidates.empty()) return result;

  // One reference out of the helpers: each helper's terms brought to the clock of the first
  // (the most trusted), then averaged per satellite; a helper's group without a satellite in
  // common with the first is left out.
  std::map<gnss::SatId, std::pair<double, int>> reference;  // sum, count
  for (const std::size_t h : used) {
    const auto clock = h == used.front()
                           ? std::map<gnss::Constellation, double>{}
                           : ClockDifference(terms[h], terms[used.front()], options, 1);
    for (const auto& [sat, b] : terms[h]) {
      double offset_m = 0.0;
      if (h != used.front()) {
        const auto c = clock.find(ClockGroup(sat, options));
        if (c == clock.end()) continue;
        offset_m = c->second;
      }
      auto& [sum, n] = reference[sat];
      sum += b - offset_m;
      ++n;
    }
  }
  // The rover's single differences against the reference: s_k(c) = a_k - |x_k - c|.
  struct SdTerm {
    std::size_t sat = 0;  // index into sats
    double a_m = 0.0;     // P_rover - b_k
    Eigen::Vector3d sat_ecef = Eigen::Vector3d::Zero();  // x_k, at the rover's reception
  };
  std::vector<SdTerm> t;
  for (std::size_t k = 0; k < sats.size(); ++k) {
    const auto ref = reference.find(sats[k]->sat);
    if (ref == reference.end()) continue;
    const std::optional<gnss::SatAtReception> at = gnss::SatelliteAtReception(
        nav, sats[k]->sat, rover.rx_time, rover_m[k]->pseudorange_m, rover.pos_ecef,
        options.ephemeris);
    if (!at) continue;
    const double b_m = ref->second.first / ref->second.second;
    t.push_back({k, rover_m[k]->pseudorange_m - b_m, at->sat.pos_ecef});
  }
  result.num_satellites = static_cast<int>(t.size());
  if (t.empty()) {
    result.num_helpers = 0;
    result.helper_used.assign(helpers.size(), false);
    return result;
  }

  const double two_sigma2 = 2.0 * options.sigma_m * options.sigma_m;
  std::vector<double> cost(candidates.size(), 0.0);
  std::vector<double> e(t.size());
  std::vector<bool> los(t.size());
  std::map<gnss::Constellation, std::vector<double>> by_group;
  std::map<gnss::Constellation, double> clock;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const aiding::Candidate& c = candidates[i];
    const Eigen::Vector3d c_ecef = frame.EcefFromEnu(c.pos_enu);
    for (auto& [g, v] : by_group) v.clear();
    for (std::size_t j = 0; j < t.size(); ++j) {
      los[j] = !c.skymask->IsBlocked(sats[t[j].sat]->azel);
      e[j] = t[j].a_m - (t[j].sat_ecef - c_ecef).norm();
      if (los[j]) by_group[ClockGroup(sats[t[j].sat]->sat, options)].push_back(e[j]);
    }
    clock.clear();
    for (auto& [g, v] : by_group) {
      if (!v.empty()) clock[g] = gnss::Median(v);
    }
    double total = 0.0;
    for (std::size_t j = 0; j < t.size(); ++j) {
      const auto ck = clock.find(ClockGroup(sats[t[j].sat]->sat, options));
      if (ck == clock.end()) {
        total += options.nlos_cost;  // no line-of-sight reference in its group here
        continue;
      }
      const double r = e[j] - ck->second;
      const double gauss = std::min(r * r / two_sigma2, options.truncation);
      if (los[j]) {
        total += gauss;
      } else {
        total += r >= -2.0 * options.sigma_m ? options.nlos_cost : gauss;
      }
    }
    cost[i] = total - options.cn0_weight * aiding::CandidateScore(*c.skymask, satellites, 0.0);
  }
  const CostEstimate estimate = EstimateFromCosts(candidates, cost, options.tie);
  result.matched = true;
  result.best_cost = estimate.best_cost;
  result.num_best = estimate.num_best;
  result.pos_enu = estimate.pos_enu;
  result.pos_ecef = frame.EcefFromEnu(result.pos_enu);
  result.candidate_cost = std::move(cost);
  return result;
}

CostEstimate EstimateFromCosts(std::span<const aiding::Candidate> candidates,
                               std::span<const double> cost,
                               double tie) {
  assert(candidates.size() == cost.size() && !cost.empty());
  CostEstimate out;
  double best = std::numeric_limits<double>::infinity();
  for (const double x : cost) best = std::min(best, x);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double weights = 0.0;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (cost[i] > best + tie) continue;
    const double w = std::exp(-(cost[i] - best));
    sum += w * candidates[i].pos_enu;
    weights += w;
    ++out.num_best;
  }
  out.best_cost = best;
  out.pos_enu = sum / weights;
  return out;
}

StaticCostMemory::StaticCostMemory(double spacing_m, double time_constant_s)
    : spacing_m_(spacing_m), time_constant_s_(time_constant_s) {
  assert(spacing_m > 0 && time_constant_s > 0);
}

Eigen::Vector2d StaticCostMemory::Centre(const Eigen::Vector2d& sdm_en) {
  centre_sum_en_ += sdm_en;
  ++centre_count_;
  return centre_sum_en_ / centre_count_;
}

std::int64_t StaticCostMemory::Key(const Eigen::Vector3d& pos_enu) const {
  // Lattice indices (CandidateGrid's points are integer multiples of the spacing).
  const auto i = static_cast<std::int64_t>(std::llround(pos_enu.x() / spacing_m_));
  const auto j = static_cast<std::int64_t>(std::llround(pos_enu.y() / spacing_m_));
  return (i << 32) ^ (j & 0xffffffff);
}

std::vector<double> StaticCostMemory::Update(std::span<const aiding::Candidate> candidates,
                                             std::span<const double> cost,
                                             const gnss::GpsTime& t,
                                             std::vector<double>* weights) {
  assert(candidates.size() == cost.size());
  std::vector<double> average(cost.size());
  if (weights != nullptr) weights->assign(cost.size(), 0.0);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    DecayingMean<double>& p = points_.try_emplace(Key(candidates[i].pos_enu), 0.0).first->second;
    average[i] = p.Add(cost[i], t, time_constant_s_);
    if (weights != nullptr) (*weights)[i] = p.weight;
  }
  ++epochs_;
  // Points left behind by the centre and forgotten: at most a search area's worth is kept
  // beyond the current one.
  if (points_.size() > 4 * candidates.size() + 1024) {
    std::erase_if(points_, [&](const auto& kv) {
      return kv.second.WeightAt(t, time_constant_s_) < 1e-3;
    });
  }
  return average;
}

}  // namespace canyon::collab
