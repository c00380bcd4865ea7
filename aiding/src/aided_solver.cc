#include "canyon/aiding/aided_solver.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "canyon/aiding/candidate_grid.h"
#include "canyon/gnss/frames.h"

namespace canyon::aiding {
namespace {

AidedOptions WithSharedSystems(AidedOptions o) {
  o.satellites.systems = o.spp.systems;
  return o;
}

// The SDM position with the initial solution's clock, bookkeeping and vertical variance, and
// the spread of the best candidates as horizontal covariance (ENU -> ECEF at the position).
gnss::SppSolution SdmSolution(const gnss::SppSolution& initial, const ShadowMatchingResult& sdm) {
  gnss::SppSolution s = initial;
  s.rx_pos_ecef = sdm.pos_ecef;
  Eigen::Matrix3d cov_enu = Eigen::Matrix3d::Zero();
  cov_enu.topLeftCorner<2, 2>() = sdm.spread_en;
  cov_enu(2, 2) = initial.PosCovEnu()(2, 2);
  const gnss::Geodetic g = gnss::GeodeticFromEcef(sdm.pos_ecef);
  const Eigen::Matrix3d enu_from_ecef = gnss::EnuFromEcefRotation(g.lat_rad, g.lon_rad);
  s.pos_cov_ecef = enu_from_ecef.transpose() * cov_enu * enu_from_ecef;
  return s;
}

}  // namespace

std::string_view ToString(AidedMethod method) {
  switch (method) {
    case AidedMethod::kSdm:
      return "sdm";
    case AidedMethod::kSdmNeWls:
      return "sdm-ne-wls";
  }
  return "?";
}

std::optional<AidedMethod> AidedMethodFromString(std::string_view name) {
  if (name == "sdm") return AidedMethod::kSdm;
  if (name == "sdm-ne-wls") return AidedMethod::kSdmNeWls;
  return std::nullopt;
}

std::string AidedOptions::Validate() const {
  if (std::string e = spp.Validate(); !e.empty()) return e;
  if (std::string e = sdm.Validate(); !e.empty()) return e;
  if (std::string e = los_probability.Validate(); !e.empty()) return e;
  if (std::string e = satellites.Validate(); !e.empty()) return e;
  if (std::string e = nlos.Validate(); !e.empty()) return e;
  if (!(sdm_memory_s >= 0.0 && std::isfinite(sdm_memory_s))) {
    return "AidedOptions::sdm_memory_s = " + std::to_string(sdm_memory_s) + ", must be >= 0";
  }
  return integrity.Validate();
}

std::string IntegrityOptions::Validate() const {
  if (!(k_h > 0.0 && std::isfinite(k_h))) {
    return "IntegrityOptions::k_h = " + std::to_string(k_h) + ", must be > 0";
  }
  if (!(min_protection_m >= 0.0 && std::isfinite(min_protection_m))) {
    return "IntegrityOptions::min_protection_m = " + std::to_string(min_protection_m) +
           ", must be >= 0";
  }
  return "";
}

AidedSolver::AidedSolver(const raytrace::Scene& scene, const AidedOptions& options)
    : scene_(scene),
      options_(WithSharedSystems(options)),
      spp_(options.spp),
      matcher_(scene, options.sdm) {
  assert(options_.Validate().empty());
  if (options_.sdm_memory_s > 0.0) {
    SdmTrackerOptions t;
    t.sdm = options_.sdm;
    t.memory_s = options_.sdm_memory_s;
    t.prior_weighted_mean = options_.sdm.estimate == SdmEstimate::kPriorWeightedMean;
    tracker_.emplace(scene, t);
  }
}

ShadowMatchingResult AidedSolver::Match(const gnss::GpsTime& rx_time, AidedEpoch& e) {
  const Eigen::Matrix2d cov = e.initial.PosCovEnu().topLeftCorner<2, 2>();
  if (!tracker_) return matcher_.Match(e.initial.rx_pos_ecef, e.satellites, cov);
  // The search follows the last match carried by the fix's Doppler velocity, as long as that
  // stays within the search radius of the fix (else it starts again at the fix).
  const gnss::LocalEnuFrame& frame = tracker_->frame();
  const bool moving = gnss::HasVelocity(e.initial.velocity.status);
  const Eigen::Vector3d vel_ecef = moving ? e.initial.velocity.rx_vel_ecef : Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> center;
  if (last_match_ecef_ && last_match_time_) {
    const Eigen::Vector3d predicted = *last_match_ecef_ + vel_ecef * (rx_time - *last_match_time_);
    const double d = (frame.EnuFromEcef(predicted) - frame.EnuFromEcef(e.initial.rx_pos_ecef))
                         .head<2>()
                         .norm();
    if (d <= options_.sdm.grid.radius_m) center = predicted;
  }
  const SdmTrackResult t =
      tracker_->Update(rx_time,
                       e.initial.rx_pos_ecef,
                       cov,
                       moving ? std::optional<Eigen::Vector2d>(
                                    (frame.enu_from_ecef() * vel_ecef).head<2>())
                              : std::nullopt,
                       e.satellites,
                       center);
  e.modes = t.modes;
  if (t.match.status == ShadowMatchingStatus::kMatched) {
    last_match_ecef_ = t.match.pos_ecef;
    last_match_time_ = rx_time;
  } else {
    last_match_ecef_.reset();
  }
  return t.match;
}

void AidedSolver::CheckIntegrity(AidedEpoch& e) const {
  if (!options_.integrity.enabled) return;
  const gnss::LocalEnuFrame frame(gnss::GeodeticFromEcef(e.initial.rx_pos_ecef));
  e.integrity_distance_m = frame.EnuFromEcef(e.solution.rx_pos_ecef).head<2>().norm();
  e.protection_level_m = gnss::HorizontalProtectionLevel_m(
      e.initial, options_.integrity.k_h, options_.integrity.min_protection_m);
  const bool own_test_failed = options_.method == AidedMethod::kSdmNeWls &&
                               e.solution.status == gnss::SppStatus::kFaultNotIsolated &&
                               e.initial.status == gnss::SppStatus::kConverged;
  if (e.integrity_distance_m > e.protection_level_m || own_test_failed ||
      !gnss::HasPosition(e.solution.status)) {
    e.solution = e.initial;
    e.integrity = gnss::Integrity::kFellBack;
  } else {
    e.integrity = gnss::Integrity::kPassed;
  }
  e.solution.integrity = e.integrity;
}

AidedEpoch AidedSolver::Solve(const gnss::GpsTime& rx_time,
                              std::span<const gnss::CodeMeasurement> measurements,
                              const gnss::NavData& nav,
                              const std::optional<Eigen::Vector3d>& start_ecef) {
  AidedEpoch e;
  e.initial = spp_.Solve(rx_time, measurements, nav, start_ecef);
  e.solution = e.initial;
  if (!gnss::HasPosition(e.initial.status)) return e;

  e.satellites = EpochSatellites(nav,
                                 rx_time,
                                 measurements,
                                 e.initial.rx_pos_ecef,
                                 options_.los_probability,
                                 options_.satellites);
  e.sdm = Match(rx_time, e);
  if (options_.method == AidedMethod::kSdm) {
    if (e.matched()) {
      e.solution = SdmSolution(e.initial, e.sdm);
      CheckIntegrity(e);
    }
    return e;
  }

  // sdm-ne-wls: the skymask at the shadow-matching position, or at the best candidate nearest
  // it when the mean of the best candidates falls inside a building (two separate best regions
  // on either side of a block); without a match, at the initial solution.
  Eigen::Vector3d at_enu = e.sdm.pos_enu;
  if (e.matched()) {
    if (raytrace::InsideBuilding(scene_, at_enu)) at_enu = e.sdm.nearest_best_enu;
  } else {
    at_enu.z() = matcher_.CandidateUp(at_enu.z());
  }
  NlosExclusionResult ne = SolveWithNlosExclusion(
      spp_, scene_, at_enu, rx_time, measurements, nav, options_.nlos, e.initial.rx_pos_ecef);
  e.solution = std::move(ne.solution);
  e.excluded_nlos = std::move(ne.excluded_nlos);
  e.nlos_fell_back = ne.fell_back;
  e.nlos_fallback_reason = std::move(ne.fallback_reason);
  CheckIntegrity(e);
  return e;
}

void AidedSolver::SetTrackableSatellites(std::vector<gnss::SatId> satellites) {
  std::sort(satellites.begin(), satellites.end());
  satellites.erase(std::unique(satellites.begin(), satellites.end()), satellites.end());
  options_.satellites.trackable = std::move(satellites);
}

std::vector<AidedEpoch> SolveObservationsAided(
    AidedSolver& solver,
    const gnss::ObsData& obs,
    const gnss::NavData& nav,
    const gnss::SignalPreferences& preferences,
    const std::function<void(std::size_t, std::size_t)>& progress,
    int stride) {
  assert(stride >= 1);
  if (solver.options().satellites.include_untracked) {
    std::vector<gnss::SatId> tracked;
    for (const gnss::ObsEpoch& epoch : obs.epochs) {
      if (!epoch.IsObservation()) continue;
      for (const gnss::SatObservation& sat : epoch.sats) tracked.push_back(sat.sat);
    }
    solver.SetTrackableSatellites(std::move(tracked));
  }
  std::vector<AidedEpoch> out;
  std::optional<Eigen::Vector3d> start = obs.header.approx_pos_ecef;
  // As gnss::SolveObservations: a header position is only a start when it is near the surface.
  if (start && !(start->norm() > 6.0e6 && start->norm() < 1.0e7)) start.reset();
  std::size_t observation_index = 0;
  for (std::size_t i = 0; i < obs.epochs.size(); ++i) {
    const gnss::ObsEpoch& epoch = obs.epochs[i];
    if (epoch.IsObservation() && epoch.has_time) {
      if (observation_index++ % static_cast<std::size_t>(stride) == 0) {
        const std::vector<gnss::CodeMeasurement> meas =
            gnss::ExtractCodeMeasurements(obs.header, epoch, preferences);
        AidedEpoch e = solver.Solve(epoch.time, meas, nav, start);
        if (gnss::HasPosition(e.initial.status)) start = e.initial.rx_pos_ecef;
        out.push_back(std::move(e));
      }
    }
    if (progress) progress(i + 1, obs.epochs.size());
  }
  return out;
}

}  // namespace canyon::aiding
