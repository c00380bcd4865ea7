#include "canyon/fusion/sdm_graph.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include <Eigen/LU>

#include "canyon/aiding/candidate_grid.h"
#include "canyon/aiding/nlos_exclusion.h"
#include "canyon/gnss/frames.h"
#include "canyon/raytrace/los.h"
#include "canyon/raytrace/skymask.h"

namespace canyon::fusion {
namespace {

// The tracker's satellites follow the graph's constellations.
SdmFgoOptions WithSharedSystems(SdmFgoOptions o) {
  o.satellites.systems = o.fgo.spp.systems;
  return o;
}

// The east-north covariance of a solution in the local frame, or a default when it has none.
Eigen::Matrix2d HorizontalCov(const gnss::SppSolution& s, double default_sigma_m) {
  const Eigen::Matrix2d c = s.PosCovEnu().topLeftCorner<2, 2>();
  if (c.allFinite() && c.determinant() > 1e-12) return c;
  return Eigen::Matrix2d::Identity() * default_sigma_m * default_sigma_m;
}

// The position factor of a tracked mode, dt_s after the previous epoch, for a receiver moving
// at speed_mps: its spread plus the floor, inflated by the number of epochs over which
// consecutive modes share their evidence. That span is the time the receiver takes to cross
// one lattice spacing (new shadows), at least the tracker's memory (the belief carries it)
// and at most max_correlation_s (the satellites move on): as independent factors the modes of
// a standing receiver would otherwise count the same shadows hundreds of times.
std::optional<PositionPrior> FactorOf(const aiding::SdmTrackResult& t,
                                      const SdmFgoOptions& options,
                                      double dt_s,
                                      double speed_mps) {
  if (t.match.status != aiding::ShadowMatchingStatus::kMatched) return std::nullopt;
  PositionPrior p;
  p.pos_ecef = t.match.pos_ecef;
  const double floor = options.min_position_sigma_m;
  p.cov_en = t.match.spread_en + Eigen::Matrix2d::Identity() * floor * floor;
  if (t.carried && dt_s > 0.0) {
    const double crossing_s = options.tracker.sdm.grid.spacing_m / std::max(speed_mps, 1e-3);
    const double correlation_s =
        std::clamp(crossing_s, options.tracker.memory_s, options.max_correlation_s);
    p.cov_en *= std::max(1.0, correlation_s / dt_s);
  }
  return p;
}

// The velocity of a state in the tracker's (mesh ENU) frame.
Eigen::Vector2d VelocityEn(const gnss::LocalEnuFrame& frame, const Eigen::Vector3d& vel_ecef) {
  return (frame.enu_from_ecef() * vel_ecef).head<2>();
}

// The skymask at a fix (at the tracker's candidate height) for the C/N0 calibration; false
// when the fix is inside a building or under a roof.
bool SkymaskAtFix(const raytrace::Scene& scene,
                  const aiding::SdmTrackerOptions& tracker,
                  const gnss::LocalEnuFrame& frame,
                  const Eigen::Vector3d& fix_ecef,
                  double candidate_up_m,
                  raytrace::Skymask* skymask) {
  Eigen::Vector3d at = frame.EnuFromEcef(fix_ecef);
  at.z() = candidate_up_m;
  return aiding::ClassifyPoint(scene, at, tracker.sdm.grid, skymask) ==
         aiding::CandidateState::kOutdoors;
}

// The integrity check of an sdm-fgo epoch against the fgo fix without position factors.
void CheckIntegrity(const aiding::IntegrityOptions& o, SdmFgoEpoch& e) {
  if (!o.enabled || e.fgo.status != FgoStatus::kSolved || !e.has_position_factor) return;
  const gnss::LocalEnuFrame at(gnss::GeodeticFromEcef(e.fgo.solution.rx_pos_ecef));
  const double d = at.EnuFromEcef(e.result.solution.rx_pos_ecef).head<2>().norm();
  const double pl = gnss::HorizontalProtectionLevel_m(e.fgo.solution, o.k_h, o.min_protection_m);
  if (d > pl || e.result.status != FgoStatus::kSolved) {
    e.result = e.fgo;
    e.result.solution.integrity = gnss::Integrity::kFellBack;
  } else {
    e.result.solution.integrity = gnss::Integrity::kPassed;
  }
}

// The satellites the skymask at the chosen mode predicts blocked (NLOS exclusion's rule,
// aiding/nlos_exclusion.h), or none without a match.
std::vector<gnss::SatId> PredictedNlos(const raytrace::Scene& scene,
                                       const SdmFgoOptions& options,
                                       const aiding::SdmTrackResult& t,
                                       const gnss::NavData& nav,
                                       const gnss::GpsTime& rx_time,
                                       std::span<const gnss::CodeMeasurement> measurements) {
  if (!options.nlos_weighting || t.match.status != aiding::ShadowMatchingStatus::kMatched) {
    return {};
  }
  Eigen::Vector3d at = t.match.pos_enu;
  if (raytrace::InsideBuilding(scene, at)) at = t.match.nearest_best_enu;
  const raytrace::Skymask mask = raytrace::ComputeSkymask(scene, at, options.nlos.skymask);
  return aiding::PredictNlos(mask, nav, rx_time, measurements, t.match.pos_ecef, options.nlos);
}

}  // namespace

std::string SdmFgoOptions::Validate() const {
  if (std::string e = fgo.Validate(); !e.empty()) return e;
  if (std::string e = tracker.Validate(); !e.empty()) return e;
  if (std::string e = los_probability.Validate(); !e.empty()) return e;
  if (std::string e = satellites.Validate(); !e.empty()) return e;
  if (std::string e = calibration.Validate(); !e.empty()) return e;
  if (std::string e = nlos.Validate(); !e.empty()) return e;
  if (std::string e = integrity.Validate(); !e.empty()) return e;
  if (!(min_position_sigma_m > 0.0 && std::isfinite(min_position_sigma_m))) {
    return "SdmFgoOptions::min_position_sigma_m = " + std::to_string(min_position_sigma_m) +
           ", must be > 0";
  }
  return "";
}

SdmFgoRun SolveObservationsSdmFgo(const raytrace::Scene& scene,
                                  const SdmFgoOptions& given,
                                  const gnss::ObsData& obs,
                                  const gnss::NavData& nav,
                                  const gnss::SignalPreferences& preferences,
                                  const std::function<void(std::size_t, std::size_t)>& progress) {
  const SdmFgoOptions options = WithSharedSystems(given);
  assert(options.Validate().empty());
  SdmFgoRun run;
  run.levels = options.los_probability;
  run.calibrator = aiding::Cn0Calibrator(options.calibration);

  if (options.fgo.mode == FgoMode::kWindow) {
    SdmFgoSolver solver(scene, options);
    for (std::size_t i = 0; i < obs.epochs.size(); ++i) {
      const gnss::ObsEpoch& e = obs.epochs[i];
      if (e.IsObservation() && e.has_time) {
        const std::vector<gnss::CodeMeasurement> meas =
            gnss::ExtractCodeMeasurements(obs.header, e, preferences);
        run.epochs.push_back(solver.AddEpoch(e.time, meas, nav));
      }
      if (progress) progress(i + 1, obs.epochs.size());
    }
    run.levels = solver.levels();
    run.calibrated = solver.calibrated();
    return run;
  }

  // Batch: fgo first.
  FgoBatch batch = PrepareBatch(options.fgo, obs, nav, preferences);
  const std::vector<FgoEpochResult> fgo = SolveBatch(options.fgo, nav, batch);
  aiding::SdmTracker tracker(scene, options.tracker);
  const gnss::LocalEnuFrame& frame = tracker.frame();

  // The receiver's own C/N0 levels at the fgo fixes.
  if (options.calibrate_cn0) {
    for (std::size_t k = 0; k < fgo.size(); ++k) {
      if (fgo[k].status != FgoStatus::kSolved) continue;
      const gnss::SppSolution& s = fgo[k].solution;
      const double up = tracker.CandidateUp(frame.EnuFromEcef(s.rx_pos_ecef).z());
      raytrace::Skymask mask;
      if (!SkymaskAtFix(scene, options.tracker, frame, s.rx_pos_ecef, up, &mask)) continue;
      const std::vector<aiding::ObservedSatellite> sats =
          aiding::EpochSatellites(nav, s.time, batch.epochs[k].measurements, s.rx_pos_ecef,
                                  options.los_probability, options.satellites);
      run.calibrator.AddEpoch(mask, sats);
    }
    if (const auto levels = run.calibrator.Calibrated(options.los_probability)) {
      run.levels = *levels;
      run.calibrated = true;
    }
  }

  // The tracker along the fgo trajectory; its modes become the epochs' position factors.
  run.epochs.resize(fgo.size());
  for (std::size_t k = 0; k < fgo.size(); ++k) {
    SdmFgoEpoch& out = run.epochs[k];
    out.fgo = fgo[k];
    if (fgo[k].status == FgoStatus::kNoSolution) continue;
    const gnss::SppSolution& s = fgo[k].solution;
    const std::vector<aiding::ObservedSatellite> sats = aiding::EpochSatellites(
        nav, s.time, batch.epochs[k].measurements, s.rx_pos_ecef, run.levels, options.satellites);
    out.sdm = tracker.Update(s.time,
                             s.rx_pos_ecef,
                             HorizontalCov(s, options.tracker.sdm.prior_sigma_m),
                             VelocityEn(frame, s.velocity.rx_vel_ecef),
                             sats);
    const double dt = k > 0 ? batch.epochs[k].time - batch.epochs[k - 1].time : 0.0;
    batch.epochs[k].position =
        FactorOf(out.sdm, options, dt, s.velocity.rx_vel_ecef.norm());
    batch.epochs[k].predicted_nlos =
        PredictedNlos(scene, options, out.sdm, nav, s.time, batch.epochs[k].measurements);
    out.has_position_factor = batch.epochs[k].position.has_value();
    if (progress) progress(k + 1, fgo.size() + 1);
  }
  const std::vector<FgoEpochResult> with_sdm = SolveBatch(options.fgo, nav, batch, false);
  for (std::size_t k = 0; k < with_sdm.size(); ++k) {
    run.epochs[k].result = with_sdm[k];
    CheckIntegrity(options.integrity, run.epochs[k]);
  }
  if (progress) progress(fgo.size() + 1, fgo.size() + 1);
  return run;
}

SdmFgoSolver::SdmFgoSolver(const raytrace::Scene& scene, const SdmFgoOptions& options)
    : scene_(scene),
      options_(WithSharedSystems(options)),
      fgo_(options_.fgo),
      plain_fgo_(options_.fgo),
      tracker_(scene, options_.tracker),
      calibrator_(options_.calibration),
      levels_(options_.los_probability) {
  assert(options_.Validate().empty());
}

SdmFgoEpoch SdmFgoSolver::AddEpoch(const gnss::GpsTime& rx_time,
                                   std::span<const gnss::CodeMeasurement> measurements,
                                   const gnss::NavData& nav) {
  SdmFgoEpoch out;
  const gnss::LocalEnuFrame& frame = tracker_.frame();
  const AidingSource source = [&](const gnss::GpsTime& t,
                                  const FgoState& predicted,
                                  const gnss::SppSolution& fix) -> EpochAiding {
    const std::vector<aiding::ObservedSatellite> sats = aiding::EpochSatellites(
        nav, t, measurements, predicted.pos_ecef, levels_, options_.satellites);
    const Eigen::Matrix2d cov =
        last_cov_en_.value_or(HorizontalCov(fix, options_.tracker.sdm.prior_sigma_m));
    out.sdm = tracker_.Update(t, predicted.pos_ecef, cov, VelocityEn(frame, predicted.vel_ecef),
                              sats);
    const double dt = last_time_ ? t - *last_time_ : 0.0;
    return EpochAiding{FactorOf(out.sdm, options_, dt, predicted.vel_ecef.norm()),
                       PredictedNlos(scene_, options_, out.sdm, nav, t, measurements)};
  };
  out.result = fgo_.AddEpoch(rx_time, measurements, nav, source);
  last_time_ = rx_time;
  out.has_position_factor =
      out.sdm.match.status == aiding::ShadowMatchingStatus::kMatched;
  if (options_.integrity.enabled) {
    out.fgo = plain_fgo_.AddEpoch(rx_time, measurements, nav);
    CheckIntegrity(options_.integrity, out);
  }
  if (out.result.status == FgoStatus::kSolved) {
    last_cov_en_ = HorizontalCov(out.result.solution, options_.tracker.sdm.prior_sigma_m);
    if (options_.calibrate_cn0 && !calibrated_) {
      const gnss::SppSolution& s = out.result.solution;
      const double up = tracker_.CandidateUp(frame.EnuFromEcef(s.rx_pos_ecef).z());
      raytrace::Skymask mask;
      if (SkymaskAtFix(scene_, options_.tracker, frame, s.rx_pos_ecef, up, &mask)) {
        calibrator_.AddEpoch(mask,
                             aiding::EpochSatellites(nav, rx_time, measurements, s.rx_pos_ecef,
                                                     options_.los_probability,
                                                     options_.satellites));
        if (const auto levels = calibrator_.Calibrated(options_.los_probability)) {
          levels_ = *levels;
          calibrated_ = true;
        }
      }
    }
  } else {
    last_cov_en_.reset();
  }
  return out;
}

}  // namespace canyon::fusion
