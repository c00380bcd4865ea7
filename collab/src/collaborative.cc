// Collaborative positioning at one epoch: layer one per receiver, CP-3DMA and CP-DD2CC
// (collaborative.h; docs/collab.md).
#include "canyon/collab/collaborative.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <set>

#include <Eigen/LU>

#include "canyon/gnss/frames.h"
#include "canyon/gnss/statistics.h"

namespace canyon::collab {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The satellites a receiver kept in layer one: those its final solution used.
std::set<gnss::SatId> UsedSatellites(const gnss::SppSolution& s) {
  return {s.used.begin(), s.used.end()};
}

std::vector<gnss::CodeMeasurement> Keep(std::span<const gnss::CodeMeasurement> all,
                                        const std::set<gnss::SatId>& kept) {
  std::vector<gnss::CodeMeasurement> out;
  out.reserve(kept.size());
  for (const gnss::CodeMeasurement& m : all) {
    if (kept.count(m.sat)) out.push_back(m);
  }
  return out;
}

// Horizontal variance (m^2) of a solution's ENU covariance.
double HorizontalVariance_m2(const gnss::SppSolution& s) {
  const Eigen::Matrix3d c = s.PosCovEnu();
  return c(0, 0) + c(1, 1);
}

double HorizontalDistance_m(const Eigen::Vector3d& a_ecef, const Eigen::Vector3d& b_ecef) {
  const gnss::LocalEnuFrame frame(gnss::GeodeticFromEcef(b_ecef));
  return frame.EnuFromEcef(a_ecef).head<2>().norm();
}

std::string Fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// The DD baseline from a helper (base) to a receiver (rover) over the satellites both kept in
// layer one; the candidate is the rover position the baseline gives.
HelperContribution Baseline(const gnss::DoubleDifferenceSolver& dd,
                            const ReceiverEpochInput& rover_in,
                            const std::set<gnss::SatId>& rover_kept,
                            const Eigen::Vector3d& rover_apriori_ecef,
                            const ReceiverEpochInput& helper_in,
                            const std::set<gnss::SatId>& helper_kept,
                            const Eigen::Vector3d& helper_pos_ecef,
                            const gnss::NavData& nav,
                            gnss::DdSolution* solution_out = nullptr) {
  HelperContribution c;
  c.helper_id = helper_in.id;
  c.helper_pos_ecef = helper_pos_ecef;
  const std::vector<gnss::CodeMeasurement> rover_m = Keep(rover_in.measurements, rover_kept);
  const std::vector<gnss::CodeMeasurement> helper_m = Keep(helper_in.measurements, helper_kept);
  const gnss::DdSolution s = dd.Solve({rover_in.rx_time, rover_m, rover_apriori_ecef},
                                      {helper_in.rx_time, helper_m, helper_pos_ecef},
                                      nav);
  c.dd_status = s.status;
  c.num_dds = static_cast<int>(s.dds.size());
  for (const gnss::DdExclusion& x : s.excluded) c.dd_excluded.push_back(x.sat);
  if (gnss::HasBaseline(s.status)) {
    c.candidate_pos_ecef = s.rover_pos_ecef;
    if (s.status == gnss::DdStatus::kFaultNotIsolated) {
      c.note = "no baseline: the DD consistency check could not isolate the fault";
    }
  } else {
    c.note = "no baseline: " + std::string(gnss::ToString(s.status));
    if (!s.error.empty()) c.note += " (" + s.error + ")";
  }
  if (solution_out != nullptr) *solution_out = s;
  return c;
}

// Weighted mean of the used candidates; nullopt when none is used.
std::optional<Eigen::Vector3d> WeightedMean(const std::vector<HelperContribution>& helpers) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double weights = 0.0;
  for (const HelperContribution& h : helpers) {
    if (!h.used) continue;
    sum += h.weight * h.candidate_pos_ecef;
    weights += h.weight;
  }
  if (!(weights > 0)) return std::nullopt;
  return Eigen::Vector3d(sum / weights);
}

// Drops the candidates that disagree with the others (CollabOptions::helper_agreement_m).
void DropDisagreeing(std::vector<HelperContribution>& helpers,
                     const std::vector<double>& predicted_error_m,
                     double agreement_m) {
  std::vector<std::size_t> usable;
  for (std::size_t i = 0; i < helpers.size(); ++i) {
    if (helpers[i].used) usable.push_back(i);
  }
  if (usable.size() < 2) return;
  if (usable.size() == 2) {
    const std::size_t a = usable[0], b = usable[1];
    const double d_m = HorizontalDistance_m(helpers[a].candidate_pos_ecef,
                                            helpers[b].candidate_pos_ecef);
    if (d_m <= agreement_m) return;
    const std::size_t worse = predicted_error_m[a] <= predicted_error_m[b] ? b : a;
    const std::size_t better = worse == a ? b : a;
    helpers[worse].used = false;
    helpers[worse].note = "disagrees: " + Fixed(d_m, 1) + " m from " +
                          helpers[better].helper_id +
                          "'s candidate, whose helper has the lower predicted error";
    return;
  }
  // Three or more: component-wise median (ECEF) as the centre.
  Eigen::Vector3d centre;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> v;
    for (const std::size_t i : usable) v.push_back(helpers[i].candidate_pos_ecef[k]);
    centre[k] = gnss::Median(std::move(v));
  }
  for (const std::size_t i : usable) {
    const double d_m = HorizontalDistance_m(helpers[i].candidate_pos_ecef, centre);
    if (d_m > agreement_m) {
      helpers[i].used = false;
      helpers[i].note = "disagrees: " + Fixed(d_m, 1) + " m from the helpers' median";
    }
  }
}

// The fgo fix's satellites for the single differences: those in the graph whose residual
// there is within max_sigma of their sigma (the robust loss down-weights the others; a helper's
// satellites should be the ones its position agrees with). Their count in *dropped.
std::vector<gnss::SatId> AgreeingSatellites(const gnss::SppSolution& fgo,
                                            double max_sigma,
                                            int& dropped) {
  std::vector<gnss::SatId> out;
  dropped = 0;
  for (const gnss::SatId& sat : fgo.used) {
    const auto it = std::find_if(fgo.satellites.begin(),
                                 fgo.satellites.end(),
                                 [&](const gnss::SatelliteResult& s) { return s.sat == sat; });
    const bool agrees = it != fgo.satellites.end() && it->sigma_m > 0.0 &&
                        std::abs(it->residual_m) <= max_sigma * it->sigma_m;
    if (agrees) {
      out.push_back(sat);
    } else {
      ++dropped;
    }
  }
  return out;
}

// The position of a factor-graph epoch, when it has one.
const gnss::SppSolution* WithPositionOrNull(const fusion::FgoEpochResult& e) {
  if (e.status == fusion::FgoStatus::kNoSolution || !gnss::HasPosition(e.solution.status)) {
    return nullptr;
  }
  return &e.solution;
}

}  // namespace

const gnss::SppSolution* ReceiverEpochResult::fgo() const {
  return factor_graph ? WithPositionOrNull(factor_graph->fgo) : nullptr;
}

const gnss::SppSolution* ReceiverEpochResult::sdm_fgo() const {
  return factor_graph ? WithPositionOrNull(factor_graph->result) : nullptr;
}

std::string_view ToString(LayerOne layer) {
  return layer == LayerOne::kFactorGraph ? "fgo" : "snapshot";
}

std::optional<LayerOne> LayerOneFromString(std::string_view name) {
  if (name == "snapshot") return LayerOne::kSnapshot;
  if (name == "fgo") return LayerOne::kFactorGraph;
  return std::nullopt;
}

std::string_view ToString(CollabStatus status) {
  switch (status) {
    case CollabStatus::kOwn:
      return "own";
    case CollabStatus::kCorrected:
      return "corrected";
    case CollabStatus::kNoHelper:
      return "no-helper";
    case CollabStatus::kNoFix:
      return "no-fix";
  }
  return "?";
}

std::string CollabOptions::Validate() const {
  if (std::string e = aided.Validate(); !e.empty()) return e;
  if (std::string e = ls.Validate(); !e.empty()) return e;
  if (std::string e = dd.Validate(); !e.empty()) return e;
  if (max_helpers < 1) {
    return "CollabOptions::max_helpers = " + std::to_string(max_helpers) + ", must be >= 1";
  }
  if (!(min_helper_error_m > 0 && std::isfinite(min_helper_error_m))) {
    return "CollabOptions::min_helper_error_m = " + Fixed(min_helper_error_m, 3) +
           ", must be > 0";
  }
  if (!(helper_agreement_m > 0 && std::isfinite(helper_agreement_m))) {
    return "CollabOptions::helper_agreement_m = " + Fixed(helper_agreement_m, 3) +
           ", must be > 0";
  }
  if (helper_repair_max_exclusions < 0 || helper_repair_max_exclusions > 2) {
    return "CollabOptions::helper_repair_max_exclusions = " +
           std::to_string(helper_repair_max_exclusions) + ", must be in [0, 2]";
  }
  if (!(helper_max_height_error_m > 0)) {
    return "CollabOptions::helper_max_height_error_m = " + Fixed(helper_max_height_error_m, 3) +
           ", must be > 0";
  }
  if (!(dd_match_radius_m > 0 && dd_match_radius_m <= 1000.0)) {
    return "CollabOptions::dd_match_radius_m = " + Fixed(dd_match_radius_m, 3) +
           ", must be in (0, 1000]";
  }
  if (!(static_memory_s > 0 && std::isfinite(static_memory_s))) {
    return "CollabOptions::static_memory_s = " + Fixed(static_memory_s, 3) + ", must be > 0";
  }
  if (std::string e = sdm_fgo.Validate(); !e.empty()) return e;
  if (sdm_fgo.fgo.mode != fusion::FgoMode::kWindow) {
    return "CollabOptions::sdm_fgo.fgo.mode = " + std::string(fusion::ToString(sdm_fgo.fgo.mode)) +
           ", must be window (an epoch is solved when it comes)";
  }
  if (!sdm_fgo.integrity.enabled) {
    return "CollabOptions::sdm_fgo.integrity.enabled = false, must be true (the fgo window "
           "beside sdm-fgo gives the fgo solution)";
  }
  if (!(fgo_helper_max_residual_sigma > 0 && std::isfinite(fgo_helper_max_residual_sigma))) {
    return "CollabOptions::fgo_helper_max_residual_sigma = " +
           Fixed(fgo_helper_max_residual_sigma, 3) + ", must be > 0";
  }
  if (!(fgo_dd_match_radius_m > 0 && fgo_dd_match_radius_m <= 1000.0)) {
    return "CollabOptions::fgo_dd_match_radius_m = " + Fixed(fgo_dd_match_radius_m, 3) +
           ", must be in (0, 1000]";
  }
  if (!(fgo_prior_scale > 0 && std::isfinite(fgo_prior_scale) && fgo_prior_min_sigma_m > 0 &&
        std::isfinite(fgo_prior_min_sigma_m) && fgo_prior_truncation > 0)) {
    return "CollabOptions::fgo_prior_*: need scale > 0, min_sigma_m > 0, truncation > 0";
  }
  return dd_match.Validate();
}

CollabOptions CollabOptions::ForSystems(const std::array<bool, gnss::kNumConstellations>& systems,
                                        int threads) {
  CollabOptions o;
  o.aided.spp.systems = systems;
  o.ls.systems = systems;
  o.dd.systems = systems;
  o.aided.sdm.grid.threads = threads;
  o.sdm_fgo.fgo.spp = o.aided.spp;
  o.sdm_fgo.tracker.sdm.grid.threads = threads;
  return o;
}

CollaborativeSolver::CollaborativeSolver(const raytrace::Scene& scene,
                                         const aiding::ErrorMap& map,
                                         const CollabOptions& options)
    : scene_(scene),
      map_(map),
      options_(options),
      aided_(scene,
             [&] {
               aiding::AidedOptions a = options.aided;
               a.method = aiding::AidedMethod::kSdmNeWls;
               return a;
             }()),
      dd_grid_(scene,
               [&] {
                 aiding::CandidateGridOptions g = options.aided.sdm.grid;
                 g.radius_m = options.dd_match_radius_m;
                 return g;
               }()),
      fgo_dd_grid_(scene,
                   [&] {
                     aiding::CandidateGridOptions g = options.aided.sdm.grid;
                     g.radius_m = options.fgo_dd_match_radius_m;
                     return g;
                   }()),
      ls_(options.ls),
      helper_wls_([&] {
        gnss::SppOptions o = options.aided.spp;
        o.method = gnss::SppMethod::kWls;
        return o;
      }()),
      dd_(options.dd) {
  assert(options_.Validate().empty());
  options_.aided.method = aiding::AidedMethod::kSdmNeWls;
}

bool CollaborativeSolver::OnTheGround(const gnss::SppSolution& fix) const {
  const aiding::ShadowMatcher& m = aided_.matcher();
  const double up_m = m.frame().EnuFromEcef(fix.rx_pos_ecef).z();
  return std::abs(up_m - m.CandidateUp(up_m)) <= options_.helper_max_height_error_m;
}

std::optional<gnss::SppSolution> CollaborativeSolver::HelperFix(const ReceiverEpochInput& in,
                                                                const gnss::SppSolution& fix,
                                                                const gnss::NavData& nav,
                                                                int& exclusions) const {
  exclusions = static_cast<int>(fix.excluded.size());
  if (!gnss::HasPosition(fix.status)) return std::nullopt;
  if (OnTheGround(fix)) return fix;
  // The measurements the fix used or excluded; subsets of one, then two of them left out.
  std::vector<std::size_t> offered;
  for (std::size_t i = 0; i < in.measurements.size(); ++i) {
    const gnss::SatId& sat = in.measurements[i].sat;
    const bool in_fix = std::find(fix.used.begin(), fix.used.end(), sat) != fix.used.end() ||
                        std::find(fix.excluded.begin(), fix.excluded.end(), sat) !=
                            fix.excluded.end();
    if (in_fix) offered.push_back(i);
  }
  std::vector<gnss::CodeMeasurement> subset;
  const auto solve_without = [&](std::initializer_list<std::size_t> out_idx) {
    subset.clear();
    for (std::size_t i = 0; i < in.measurements.size(); ++i) {
      if (std::find(out_idx.begin(), out_idx.end(), i) == out_idx.end()) {
        subset.push_back(in.measurements[i]);
      }
    }
    return helper_wls_.Solve(in.rx_time, subset, nav, fix.rx_pos_ecef);
  };
  std::optional<gnss::SppSolution> best;
  const auto consider = [&](gnss::SppSolution s) {
    if (s.status != gnss::SppStatus::kConverged || s.redundancy < 1 ||
        s.chi2_statistic > s.chi2_threshold || !OnTheGround(s)) {
      return;
    }
    if (!best || s.chi2_statistic < best->chi2_statistic) best = std::move(s);
  };
  for (int size = 1; size <= options_.helper_repair_max_exclusions && !best; ++size) {
    exclusions = size;
    for (std::size_t a = 0; a < offered.size(); ++a) {
      if (size == 1) {
        consider(solve_without({offered[a]}));
        continue;
      }
      for (std::size_t b = a + 1; b < offered.size(); ++b) {
        consider(solve_without({offered[a], offered[b]}));
      }
    }
  }
  return best;
}

void CollaborativeSolver::Classify(const Eigen::Vector3d& pos_ecef,
                                   const std::optional<Eigen::Vector3d>& fix_ecef,
                                   ReceiverEpochResult& r) const {
  r.predicted = map_.Lookup(gnss::GeodeticFromEcef(pos_ecef), aiding::LookupMethod::kBilinear);
  if (r.predicted && r.predicted->state == aiding::PointState::kFix) {
    r.predicted_error_m = r.predicted->error_m;
    r.predicted_class = r.predicted->error_class;
  }
  if (options_.class_at_worst_of_sdm_and_fix && fix_ecef) {
    const std::optional<aiding::ErrorLookup> at_fix =
        map_.Lookup(gnss::GeodeticFromEcef(*fix_ecef), aiding::LookupMethod::kBilinear);
    if (!at_fix || at_fix->state != aiding::PointState::kFix) {
      r.predicted_error_m = kNaN;
      r.predicted_class = aiding::ErrorClass::kBad;
    } else if (std::isfinite(r.predicted_error_m) && at_fix->error_m > r.predicted_error_m) {
      r.predicted_error_m = at_fix->error_m;
      r.predicted_class = at_fix->error_class;
    }
  }
}

void CollaborativeSolver::DropStaleFactorGraphs(const gnss::GpsTime& now) {
  const double window_s = options_.sdm_fgo.fgo.window_s;
  std::erase_if(factor_graphs_,
                [&](const auto& entry) { return now - entry.second.last_seen > window_s; });
}

fusion::SdmFgoSolver& CollaborativeSolver::FactorGraphOf(const std::string& id,
                                                         const gnss::GpsTime& now) {
  FactorGraph& g = factor_graphs_[id];
  if (!g.solver) g.solver = std::make_unique<fusion::SdmFgoSolver>(scene_, options_.sdm_fgo);
  g.last_seen = now;
  return *g.solver;
}

std::optional<gnss::SppSolution> CollaborativeSolver::FgoHelperFix(const gnss::SppSolution& fgo,
                                                                   int& exclusions) const {
  if (!OnTheGround(fgo)) return std::nullopt;
  gnss::SppSolution fix = fgo;
  fix.used = AgreeingSatellites(fgo, options_.fgo_helper_max_residual_sigma, exclusions);
  return fix;
}

void CollaborativeSolver::Forget(const std::string& id) {
  factor_graphs_.erase(id);
  last_fix_ecef_.erase(id);
  static_memory_.erase(id);
  static_helper_.erase(id);
}

std::vector<std::string> CollaborativeSolver::FactorGraphReceivers() const {
  std::vector<std::string> ids;
  for (const auto& [id, g] : factor_graphs_) ids.push_back(id);
  return ids;
}

std::vector<ReceiverEpochResult> CollaborativeSolver::SolveEpoch(
    std::span<const ReceiverEpochInput> receivers, const gnss::NavData& nav) {
  const std::size_t n = receivers.size();
  std::vector<ReceiverEpochResult> out(n);
  if (n > 0) {
    gnss::GpsTime newest = receivers[0].rx_time;
    for (const ReceiverEpochInput& in : receivers) newest = std::max(newest, in.rx_time);
    DropStaleFactorGraphs(newest);
  }

  // Layer one, receiver by receiver.
  std::vector<std::set<gnss::SatId>> kept_3dma(n), kept_dd2cc(n);
  for (std::size_t i = 0; i < n; ++i) {
    const ReceiverEpochInput& in = receivers[i];
    ReceiverEpochResult& r = out[i];
    r.id = in.id;
    r.rx_time = in.rx_time;
    std::optional<Eigen::Vector3d> start;
    if (const auto it = last_fix_ecef_.find(in.id); it != last_fix_ecef_.end()) start = it->second;
    r.ls = ls_.Solve(in.rx_time, in.measurements, nav, start);
    r.aided = aided_.Solve(in.rx_time, in.measurements, nav, start);
    if (gnss::HasPosition(r.aided.initial.status)) {
      last_fix_ecef_[in.id] = r.aided.initial.rx_pos_ecef;
      r.sdm_pos_ecef = r.aided.matched() ? r.aided.sdm.pos_ecef : r.aided.initial.rx_pos_ecef;
      kept_dd2cc[i] = UsedSatellites(r.aided.initial);
      kept_3dma[i] = gnss::HasPosition(r.aided.solution.status)
                         ? UsedSatellites(r.aided.solution)
                         : kept_dd2cc[i];
    }
    r.predicted_error_m = kNaN;
    // The factor graph of this receiver, if it has one, fed every epoch it is seen.
    if (options_.SolvesFactorGraph(in.id)) {
      r.factor_graph = FactorGraphOf(in.id, in.rx_time).AddEpoch(in.rx_time, in.measurements, nav);
    }
    const gnss::SppSolution* sdm_fgo = r.sdm_fgo();
    if (options_.UsesFactorGraph(in.id) && sdm_fgo != nullptr) {
      r.layer_one = LayerOne::kFactorGraph;
      r.layer_one_pos_ecef = sdm_fgo->rx_pos_ecef;
      std::optional<Eigen::Vector3d> fgo_ecef;
      if (const gnss::SppSolution* fgo = r.fgo()) fgo_ecef = fgo->rx_pos_ecef;
      Classify(sdm_fgo->rx_pos_ecef, fgo_ecef, r);
    } else if (r.sdm_pos_ecef) {
      r.layer_one_pos_ecef = r.sdm_pos_ecef;
      std::optional<Eigen::Vector3d> fix_ecef;
      if (r.aided.matched()) fix_ecef = r.aided.initial.rx_pos_ecef;
      Classify(*r.sdm_pos_ecef, fix_ecef, r);
    }
  }

  // CP-3DMA: the bad (and optionally medium) receivers from the good (optionally medium) ones,
  // each helping from a fix on the city's ground (CollabOptions::helper_max_height_error_m).
  const auto may_help = [&](const ReceiverEpochResult& r) {
    return r.layer_one_pos_ecef && std::isfinite(r.predicted_error_m) &&
           (r.predicted_class == aiding::ErrorClass::kGood ||
            (options_.medium_helps && r.predicted_class == aiding::ErrorClass::kMedium));
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (!may_help(out[i])) continue;
    if (out[i].layer_one == LayerOne::kFactorGraph && out[i].fgo() != nullptr) {
      out[i].helper_fix = FgoHelperFix(*out[i].fgo(), out[i].helper_fix_exclusions);
      if (out[i].helper_fix) continue;
    }
    out[i].helper_fix =
        HelperFix(receivers[i], out[i].aided.initial, nav, out[i].helper_fix_exclusions);
  }
  // A static helper's position: the decayed mean of its helper fixes so far.
  std::vector<std::optional<Eigen::Vector3d>> static_helper_enu(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!out[i].helper_fix || !options_.static_receivers.count(out[i].id)) continue;
    DecayingMean<Eigen::Vector3d>& h =
        static_helper_.try_emplace(out[i].id, Eigen::Vector3d::Zero()).first->second;
    static_helper_enu[i] =
        h.Add(aided_.matcher().frame().EnuFromEcef(out[i].helper_fix->rx_pos_ecef), out[i].rx_time,
              options_.static_memory_s);
  }
  const auto helps = [&](const ReceiverEpochResult& r) { return r.helper_fix.has_value(); };
  const auto helped = [&](const ReceiverEpochResult& r) {
    return r.predicted_class == aiding::ErrorClass::kBad ||
           (options_.medium_helped && r.predicted_class == aiding::ErrorClass::kMedium);
  };
  for (std::size_t b = 0; b < n; ++b) {
    ReceiverEpochResult& r = out[b];
    if (r.layer_one_pos_ecef) {
      r.cp_3dma.status = CollabStatus::kOwn;
      r.cp_3dma.pos_ecef = *r.layer_one_pos_ecef;
    }
    // A static receiver's match runs in every epoch it has helpers, corrected or not, so that
    // its memory holds the epochs before the one in which it is to be corrected.
    const bool feed_only = !helped(r);
    const bool is_static = options_.dd_shadow_matching && options_.static_receivers.count(r.id);
    if (!r.layer_one_pos_ecef || (feed_only && !is_static)) continue;
    CollabSolution scratch;
    CollabSolution& s = feed_only ? scratch : r.cp_3dma;
    std::vector<std::size_t> candidates;
    for (std::size_t h = 0; h < n; ++h) {
      if (h != b && helps(out[h])) candidates.push_back(h);
    }
    std::stable_sort(candidates.begin(), candidates.end(), [&](std::size_t x, std::size_t y) {
      return out[x].predicted_error_m < out[y].predicted_error_m;
    });
    if (candidates.size() > static_cast<std::size_t>(options_.max_helpers)) {
      candidates.resize(static_cast<std::size_t>(options_.max_helpers));
    }
    const auto helper_pos_ecef = [&](std::size_t h) -> Eigen::Vector3d {
      if (options_.helper_at_sdm) return *out[h].layer_one_pos_ecef;
      // The fix, at the city's ground height (the SDM position's): a helper's height is the
      // worst of its coordinates, and it enters every single difference.
      const aiding::ShadowMatcher& m = aided_.matcher();
      Eigen::Vector3d enu = static_helper_enu[h]
                                ? *static_helper_enu[h]
                                : m.frame().EnuFromEcef(out[h].helper_fix->rx_pos_ecef);
      enu.z() = m.CandidateUp(enu.z());
      return m.frame().EcefFromEnu(enu);
    };
    if (options_.dd_shadow_matching) {
      // The helpers' single differences and the city together (dd_shadow_matching.h).
      std::vector<DdMatchReceiver> helpers;
      for (const std::size_t h : candidates) {
        const gnss::SppSolution& fix = *out[h].helper_fix;
        helpers.push_back({receivers[h].rx_time, receivers[h].measurements, UsedSatellites(fix),
                           helper_pos_ecef(h),
                           out[h].helper_fix_exclusions,
                           out[h].predicted_error_m});
        HelperContribution c;
        c.helper_id = receivers[h].id;
        c.helper_pos_ecef = helper_pos_ecef(h);
        c.note = "single differences in the DD shadow matching";
        s.helpers.push_back(std::move(c));
      }
      aiding::ShadowMatcher& matcher = aided_.matcher();
      // Around layer one's position: the SDM position, or sdm-fgo's.
      const Eigen::Vector3d sdm_enu = matcher.frame().EnuFromEcef(*r.layer_one_pos_ecef);
      StaticCostMemory* memory = nullptr;
      if (options_.static_receivers.count(r.id)) {
        memory = &static_memory_
                      .try_emplace(r.id, dd_grid_.options().spacing_m, options_.static_memory_s)
                      .first->second;
      }
      const Eigen::Vector2d centre_en =
          memory ? memory->Centre(sdm_enu.head<2>()) : Eigen::Vector2d(sdm_enu.head<2>());
      const bool fgo_rover = r.layer_one == LayerOne::kFactorGraph;
      const std::vector<aiding::Candidate> lattice =
          (fgo_rover ? fgo_dd_grid_ : dd_grid_).Around(centre_en, matcher.CandidateUp(sdm_enu.z()));
      // Layer one's FDE of the rover only (its skymask exclusion is what the search replaces).
      const std::set<gnss::SatId> fde_excluded(r.aided.initial.excluded.begin(),
                                               r.aided.initial.excluded.end());
      std::set<gnss::SatId> usable;
      for (const gnss::CodeMeasurement& m : receivers[b].measurements) {
        if (!fde_excluded.count(m.sat)) usable.insert(m.sat);
      }
      const DdMatchReceiver rover{
          receivers[b].rx_time, receivers[b].measurements, usable, *r.layer_one_pos_ecef};
      s.dd_match = DdShadowMatch(lattice, matcher.frame(), r.aided.satellites, rover, helpers,
                                 nav, options_.dd_match);
      if (fgo_rover && options_.fgo_prior && s.dd_match.matched && !memory) {
        // sdm-fgo's position as a prior on the candidates (CollabOptions::fgo_prior).
        Eigen::Matrix2d cov = r.sdm_fgo()->PosCovEnu().topLeftCorner<2, 2>();
        cov *= options_.fgo_prior_scale * options_.fgo_prior_scale;
        const double floor_m2 = options_.fgo_prior_min_sigma_m * options_.fgo_prior_min_sigma_m;
        if (!cov.allFinite() || !(cov.determinant() > 0)) cov.setZero();
        cov(0, 0) = std::max(cov(0, 0), floor_m2);
        cov(1, 1) = std::max(cov(1, 1), floor_m2);
        const Eigen::Matrix2d info = cov.inverse();
        std::vector<double> cost = s.dd_match.candidate_cost;
        for (std::size_t k = 0; k < lattice.size(); ++k) {
          const Eigen::Vector2d d = lattice[k].pos_enu.head<2>() - sdm_enu.head<2>();
          cost[k] += std::min(0.5 * d.dot(info * d), options_.fgo_prior_truncation);
        }
        const CostEstimate e = EstimateFromCosts(lattice, cost, options_.dd_match.tie);
        s.dd_match.pos_enu = e.pos_enu;
        s.dd_match.pos_ecef = matcher.frame().EcefFromEnu(e.pos_enu);
        s.dd_match.best_cost = e.best_cost;
        s.dd_match.num_best = e.num_best;
      }
      if (memory && s.dd_match.matched) {
        const std::vector<double> average =
            memory->Update(lattice, s.dd_match.candidate_cost, r.rx_time);
        const CostEstimate e = EstimateFromCosts(lattice, average, options_.dd_match.tie);
        s.dd_match.pos_enu = e.pos_enu;
        s.dd_match.pos_ecef = matcher.frame().EcefFromEnu(e.pos_enu);
        s.dd_match.best_cost = e.best_cost;
        s.dd_match.num_best = e.num_best;
        s.dd_match.memory_epochs = memory->epochs();
      }
      for (const auto& [h, sat] : s.dd_match.helper_excluded) {
        s.helpers[h].dd_excluded.push_back(sat);
      }
      if (s.dd_match.matched && s.dd_match.num_helpers > 0) {
        s.status = CollabStatus::kCorrected;
        s.pos_ecef = s.dd_match.pos_ecef;
        for (HelperContribution& c : s.helpers) c.used = true;
      } else {
        s.status = CollabStatus::kNoHelper;
      }
      for (const std::size_t h : s.dd_match.helpers_dropped) {
        s.helpers[h].used = false;
        s.helpers[h].note = "dropped: its single differences disagree with another helper's";
      }
      continue;
    }
    const Eigen::Vector3d rover_apriori_ecef = *r.layer_one_pos_ecef;
    std::vector<double> helper_error_m;
    for (const std::size_t h : candidates) {
      HelperContribution c = Baseline(dd_, receivers[b], kept_3dma[b], rover_apriori_ecef,
                                      receivers[h], UsedSatellites(*out[h].helper_fix),
                                      helper_pos_ecef(h), nav);
      c.used = c.dd_status == gnss::DdStatus::kConverged;
      const double e_m = std::max(out[h].predicted_error_m, options_.min_helper_error_m);
      c.weight = c.used ? 1.0 / (e_m * e_m) : 0.0;
      s.helpers.push_back(std::move(c));
      helper_error_m.push_back(out[h].predicted_error_m);
    }
    DropDisagreeing(s.helpers, helper_error_m, options_.helper_agreement_m);
    if (const auto mean = WeightedMean(s.helpers)) {
      s.status = CollabStatus::kCorrected;
      s.pos_ecef = *mean;
    } else {
      s.status = CollabStatus::kNoHelper;
    }
  }

  // CP-DD2CC: every receiver from every other one, with its own fix, by inverse variances.
  for (std::size_t b = 0; b < n; ++b) {
    ReceiverEpochResult& r = out[b];
    CollabSolution& s = r.cp_dd2cc;
    if (!gnss::HasPosition(r.aided.initial.status)) continue;
    const gnss::SppSolution& own = r.aided.initial;
    const double own_var_m2 = std::max(HorizontalVariance_m2(own), 1e-6);
    Eigen::Vector3d sum = own.rx_pos_ecef / own_var_m2;
    double weights = 1.0 / own_var_m2;
    for (std::size_t h = 0; h < n; ++h) {
      if (h == b || !gnss::HasPosition(out[h].aided.initial.status)) continue;
      const gnss::SppSolution& helper = out[h].aided.initial;
      gnss::DdSolution dd;
      HelperContribution c = Baseline(dd_, receivers[b], kept_dd2cc[b], own.rx_pos_ecef,
                                      receivers[h], kept_dd2cc[h], helper.rx_pos_ecef, nav, &dd);
      c.used = c.dd_status == gnss::DdStatus::kConverged;
      if (c.used) {
        const double var_m2 = std::max(
            HorizontalVariance_m2(helper) + dd.baseline_cov_enu(0, 0) + dd.baseline_cov_enu(1, 1),
            1e-6);
        c.weight = 1.0 / var_m2;
        sum += c.weight * c.candidate_pos_ecef;
        weights += c.weight;
      }
      s.helpers.push_back(std::move(c));
    }
    const bool any = std::any_of(s.helpers.begin(), s.helpers.end(),
                                 [](const HelperContribution& c) { return c.used; });
    s.status = any ? CollabStatus::kCorrected : CollabStatus::kNoHelper;
    s.pos_ecef = sum / weights;
  }
  return out;
}

}  // namespace canyon::collab
