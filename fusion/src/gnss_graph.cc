#include "canyon/fusion/gnss_graph.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <memory>

#include <ceres/ceres.h>

#include "canyon/fusion/gnss_factors.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "graph_solve.h"

namespace canyon::fusion {

std::string_view ToString(FgoMode mode) { return mode == FgoMode::kBatch ? "batch" : "window"; }

std::optional<FgoMode> FgoModeFromString(std::string_view name) {
  if (name == "window") return FgoMode::kWindow;
  if (name == "batch") return FgoMode::kBatch;
  return std::nullopt;
}

std::string_view ToString(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kNone:
      return "none";
    case RobustLoss::kHuber:
      return "huber";
    case RobustLoss::kCauchy:
      return "cauchy";
  }
  return "?";
}

std::optional<RobustLoss> RobustLossFromString(std::string_view name) {
  if (name == "none") return RobustLoss::kNone;
  if (name == "huber") return RobustLoss::kHuber;
  if (name == "cauchy") return RobustLoss::kCauchy;
  return std::nullopt;
}

std::string_view ToString(FgoStatus status) {
  switch (status) {
    case FgoStatus::kSolved:
      return "solved";
    case FgoStatus::kPredicted:
      return "predicted";
    case FgoStatus::kNoSolution:
      return "no-solution";
  }
  return "?";
}

std::string FgoOptions::Validate() const {
  if (const std::string e = spp.Validate(); !e.empty()) return e;
  const auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  if (!(elevation_mask_rad >= 0.0 && elevation_mask_rad < 1.5707963267948966)) {
    return "FgoOptions::elevation_mask_rad = " + std::to_string(elevation_mask_rad) +
           ", must be in [0, pi/2)";
  }
  if (!positive(window_s)) {
    return "FgoOptions::window_s = " + std::to_string(window_s) + ", must be > 0";
  }
  if (!positive(pseudorange_loss_scale) || !positive(doppler_loss_scale)) {
    return "FgoOptions::pseudorange_loss_scale and doppler_loss_scale must be > 0";
  }
  if (!positive(pseudorange_sigma_scale)) {
    return "FgoOptions::pseudorange_sigma_scale = " + std::to_string(pseudorange_sigma_scale) +
           ", must be > 0";
  }
  if (!positive(acceleration_psd_horizontal) || !positive(acceleration_psd_vertical)) {
    return "FgoOptions::acceleration_psd_horizontal and _vertical must be > 0 (m^2/s^3)";
  }
  if (!positive(clock_bias_psd_m2ps) || !positive(clock_drift_psd_m2ps3)) {
    return "FgoOptions::clock_bias_psd_m2ps and clock_drift_psd_m2ps3 must be > 0";
  }
  if (!positive(clock_jump_m) || !positive(max_gap_s)) {
    return "FgoOptions::clock_jump_m and max_gap_s must be > 0";
  }
  if (!(max_iterations >= 1)) return "FgoOptions::max_iterations must be >= 1";
  if (!(function_tolerance > 0.0 && function_tolerance < 1.0)) {
    return "FgoOptions::function_tolerance = " + std::to_string(function_tolerance) +
           ", must be in (0, 1)";
  }
  if (!positive(remodel_distance_m)) return "FgoOptions::remodel_distance_m must be > 0";
  if (!(nlos_sigma_scale >= 1.0 && std::isfinite(nlos_sigma_scale))) {
    return "FgoOptions::nlos_sigma_scale must be >= 1";
  }
  return "";
}

namespace {

// The initial state of an epoch from its wls-fde fix.
FgoState StateFromFix(const gnss::SppSolution& fix) {
  FgoState s;
  s.valid = true;
  s.pos_ecef = fix.rx_pos_ecef;
  if (gnss::HasVelocity(fix.velocity.status)) {
    s.vel_ecef = fix.velocity.rx_vel_ecef;
    s.drift_mps = fix.velocity.rx_clock_drift_mps;
  }
  for (std::size_t g = 0; g < gnss::kNumConstellations; ++g) {
    if (fix.rx_clock_bias_m[g]) {
      s.clock_m[g] = *fix.rx_clock_bias_m[g];
      s.has_clock[g] = true;
    }
  }
  return s;
}

// `from` carried dt seconds forward by its velocity and drift.
FgoState Predict(const FgoState& from, double dt_s) {
  FgoState s = from;
  s.pos_ecef += from.vel_ecef * dt_s;
  for (std::size_t g = 0; g < gnss::kNumConstellations; ++g) {
    s.clock_m[g] += from.drift_mps * dt_s;
  }
  return s;
}

// The initial state of a new epoch after `previous` (nullptr: none): the prediction, with the
// fix's clocks where the fix has them (a receiver clock jump would otherwise put every
// pseudorange out of reach of the robust loss), and the fix where nothing precedes.
std::optional<FgoState> InitialState(const FgoState* previous,
                                       double dt_s,
                                       const gnss::SppSolution& fix) {
  if (previous == nullptr || !previous->valid) {
    if (!gnss::HasPosition(fix.status)) return std::nullopt;
    return StateFromFix(fix);
  }
  FgoState s = Predict(*previous, dt_s);
  if (gnss::HasPosition(fix.status)) {
    const FgoState f = StateFromFix(fix);
    for (std::size_t g = 0; g < gnss::kNumConstellations; ++g) {
      if (f.has_clock[g]) {
        s.clock_m[g] = f.clock_m[g];
        s.has_clock[g] = true;
      }
    }
  }
  return s;
}

FgoEpochResult ResultOf(const FgoEpochData& epoch,
                        const FgoState& state,
                        const GraphEpochReport& report) {
  FgoEpochResult r;
  r.initial = epoch.initial;
  r.solution = epoch.initial;
  r.num_pseudoranges = report.num_pseudoranges;
  r.num_dopplers = report.num_dopplers;
  r.num_downweighted = report.num_downweighted;
  r.iterations = report.iterations;
  if (!state.valid) {
    r.status = FgoStatus::kNoSolution;
    return r;
  }
  r.status = report.num_pseudoranges > 0 ? FgoStatus::kSolved : FgoStatus::kPredicted;
  gnss::SppSolution& s = r.solution;
  s.time = epoch.time;
  s.status = gnss::SppStatus::kConverged;
  s.rx_pos_ecef = state.pos_ecef;
  for (std::size_t g = 0; g < gnss::kNumConstellations; ++g) {
    s.rx_clock_bias_m[g] = report.clock_used[g] ? std::optional<double>(state.clock_m[g])
                                                : std::nullopt;
  }
  if (report.pos_cov_ecef) s.pos_cov_ecef = *report.pos_cov_ecef;
  s.velocity.status = gnss::VelocityStatus::kEstimated;
  s.velocity.rx_vel_ecef = state.vel_ecef;
  s.velocity.rx_clock_drift_mps = state.drift_mps;
  s.velocity.vel_cov_ecef = report.vel_cov_ecef.value_or(Eigen::Matrix3d::Zero());
  s.velocity.used = report.doppler_sats;
  s.velocity.excluded.clear();
  s.satellites = report.satellites;
  s.used = report.used;
  s.excluded = report.downweighted;
  s.redundancy = report.redundancy;
  s.chi2_statistic = report.chi2;
  s.chi2_threshold = 0.0;  // no test: the robust loss replaces it
  if (r.status == FgoStatus::kPredicted && !gnss::HasPosition(epoch.initial.status)) {
    s.status = epoch.initial.status;  // nothing measured it: say so
  }
  return r;
}

}  // namespace

gnss::SppOptions FgoOptions::GraphModelOptions() const {
  gnss::SppOptions o = spp;
  o.elevation_mask_rad = elevation_mask_rad;
  return o;
}

FgoSolver::FgoSolver(const FgoOptions& options)
    : options_(options), spp_(options.spp), model_(options.GraphModelOptions()) {
  assert(options_.Validate().empty());
}

void FgoSolver::Reset() {
  window_.clear();
  states_.clear();
}

FgoEpochResult FgoSolver::AddEpoch(const gnss::GpsTime& rx_time,
                                   std::span<const gnss::CodeMeasurement> measurements,
                                   const gnss::NavData& nav,
                                   const AidingSource& aiding) {
  FgoEpochData epoch;
  epoch.time = rx_time;
  epoch.measurements.assign(measurements.begin(), measurements.end());
  epoch.initial = spp_.Solve(rx_time, measurements, nav, last_fix_ecef_);
  if (gnss::HasPosition(epoch.initial.status)) last_fix_ecef_ = epoch.initial.rx_pos_ecef;

  // A long gap (or time going back) starts a new window.
  if (!window_.empty()) {
    const double dt = rx_time - window_.back().time;
    if (!(dt > 0.0) || dt > options_.max_gap_s) Reset();
  }
  const FgoState* previous = states_.empty() ? nullptr : &states_.back();
  const double dt = window_.empty() ? 0.0 : rx_time - window_.back().time;
  const std::optional<FgoState> init = InitialState(previous, dt, epoch.initial);
  if (!init) {
    FgoEpochResult r;
    r.initial = epoch.initial;
    r.solution = epoch.initial;
    return r;
  }
  const bool fresh = window_.empty();
  if (aiding) {
    EpochAiding a = aiding(rx_time, *init, epoch.initial);
    epoch.position = std::move(a.position);
    epoch.predicted_nlos = std::move(a.predicted_nlos);
  }
  window_.push_back(std::move(epoch));
  states_.push_back(*init);
  std::size_t drop = 0;
  // (A microsecond of slack: the difference of two instants in seconds is rounded.)
  while (rx_time - window_[drop].time > options_.window_s + 1e-6) ++drop;
  window_.erase(window_.begin(), window_.begin() + static_cast<std::ptrdiff_t>(drop));
  states_.erase(states_.begin(), states_.begin() + static_cast<std::ptrdiff_t>(drop));

  GraphSolveRequest request;
  request.huber_first = options_.huber_first && fresh;
  if (options_.covariance) request.covariance_epochs = {window_.size() - 1};
  const std::vector<GraphEpochReport> reports =
      SolveGraph(options_, model_, nav, window_, states_, request);
  return ResultOf(window_.back(), states_.back(), reports.back());
}

std::vector<FgoEpochResult> SolveObservationsFgo(
    const FgoOptions& options,
    const gnss::ObsData& obs,
    const gnss::NavData& nav,
    const gnss::SignalPreferences& preferences,
    const std::function<void(std::size_t, std::size_t)>& progress) {
  std::vector<FgoEpochResult> out;
  if (options.mode == FgoMode::kWindow) {
    FgoSolver solver(options);
    for (std::size_t i = 0; i < obs.epochs.size(); ++i) {
      const gnss::ObsEpoch& e = obs.epochs[i];
      if (e.IsObservation() && e.has_time) {
        const std::vector<gnss::CodeMeasurement> meas =
            gnss::ExtractCodeMeasurements(obs.header, e, preferences);
        out.push_back(solver.AddEpoch(e.time, meas, nav));
      }
      if (progress) progress(i + 1, obs.epochs.size());
    }
    return out;
  }

  FgoBatch batch = PrepareBatch(options, obs, nav, preferences);
  out = SolveBatch(options, nav, batch);
  if (progress) progress(obs.epochs.size(), obs.epochs.size());
  return out;
}

FgoBatch PrepareBatch(const FgoOptions& options,
                      const gnss::ObsData& obs,
                      const gnss::NavData& nav,
                      const gnss::SignalPreferences& preferences) {
  // Every epoch's fix, then the initial states forward (prediction across epochs without a
  // fix) and, before the first fix, that fix's state carried back.
  const gnss::SppSolver spp(options.spp);
  FgoBatch batch;
  std::vector<FgoEpochData>& epochs = batch.epochs;
  std::optional<Eigen::Vector3d> start = obs.header.approx_pos_ecef;
  if (start && !(start->norm() > 6.0e6)) start.reset();
  for (const gnss::ObsEpoch& e : obs.epochs) {
    if (!(e.IsObservation() && e.has_time)) continue;
    FgoEpochData d;
    d.time = e.time;
    d.measurements = gnss::ExtractCodeMeasurements(obs.header, e, preferences);
    d.initial = spp.Solve(e.time, d.measurements, nav, start);
    if (gnss::HasPosition(d.initial.status)) start = d.initial.rx_pos_ecef;
    epochs.push_back(std::move(d));
  }
  std::vector<FgoState>& states = batch.states;
  states.assign(epochs.size(), FgoState{});
  for (std::size_t k = 0; k < epochs.size(); ++k) {
    const FgoState* previous = k > 0 && states[k - 1].valid ? &states[k - 1] : nullptr;
    const double dt = k > 0 ? epochs[k].time - epochs[k - 1].time : 0.0;
    if (previous != nullptr && dt > options.max_gap_s) previous = nullptr;
    if (const auto init = InitialState(previous, dt, epochs[k].initial)) states[k] = *init;
  }
  if (const auto first = std::find_if(
          states.begin(), states.end(), [](const FgoState& s) { return s.valid; });
      first != states.end()) {
    for (auto it = std::make_reverse_iterator(first); it != states.rend(); ++it) {
      const std::size_t k = static_cast<std::size_t>(states.rend() - it - 1);
      *it = Predict(states[k + 1], epochs[k].time - epochs[k + 1].time);
    }
  }
  return batch;
}

std::vector<FgoEpochResult> SolveBatch(const FgoOptions& options,
                                       const gnss::NavData& nav,
                                       FgoBatch& batch,
                                       bool huber_first) {
  const gnss::SppSolver spp(options.GraphModelOptions());
  GraphSolveRequest request;
  request.huber_first = options.huber_first && huber_first;
  if (options.covariance) {
    for (std::size_t k = 0; k < batch.epochs.size(); ++k) request.covariance_epochs.push_back(k);
  }
  const std::vector<GraphEpochReport> reports =
      SolveGraph(options, spp, nav, batch.epochs, batch.states, request);
  std::vector<FgoEpochResult> out;
  out.reserve(batch.epochs.size());
  for (std::size_t k = 0; k < batch.epochs.size(); ++k) {
    out.push_back(ResultOf(batch.epochs[k], batch.states[k], reports[k]));
  }
  return out;
}

}  // namespace canyon::fusion
