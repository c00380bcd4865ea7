#include "canyon/gnss/spp.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include "canyon/gnss/atmosphere.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/linearisation.h"
#include "canyon/gnss/statistics.h"

namespace canyon::gnss {
namespace {

// A receiver position is used for masks and corrections only once it is near the Earth's
// surface (the iteration may start at the Earth's centre).
bool NearEarthSurface(const Eigen::Vector3d& pos_ecef) {
  const double r = pos_ecef.norm();
  return r > 6.0e6 && r < 1.0e7;
}

// One measurement with its satellite at emission, ready for the least-squares model.
struct Candidate {
  std::size_t result_index = 0;
  SatId sat;
  int clock_group = 0;  // constellation index owning the receiver clock state
  Eigen::Vector3d sat_pos_ecef_tx = Eigen::Vector3d::Zero();  // ECEF frame at emission
  double sat_clock_m = 0.0;    // c * dt_sv (relativistic term included)
  double group_delay_m = 0.0;  // c * TGD / BGD for this signal
  double sat_accuracy_m = 0.0;
  double iono_scale = 1.0;  // (f_L1 / f)^2 for the GPS Klobuchar; (f_B1I / f)^2 for BeiDou's
  double pseudorange_m = 0.0;
  std::optional<double> cn0_dbhz;
  bool active = true;  // false once excluded by FDE
};

// Model of one candidate at a receiver position.
struct Row {
  std::size_t candidate = 0;
  Eigen::Vector3d los_ecef = Eigen::Vector3d::Zero();  // unit vector receiver -> satellite
  double residual_m = 0.0;
  double sigma_m = 1.0;
  AzEl azel;
  double iono_m = 0.0, tropo_m = 0.0;
};

// Satellite position rotated into the ECEF frame at reception (Earth rotation during the
// flight time; IS-GPS-200 20.3.3.4.3.3.2), and the geometric range.
double SagnacRange(const Eigen::Vector3d& sat_pos_ecef_tx,
                   const Eigen::Vector3d& rx_pos_ecef,
                   Eigen::Vector3d* sat_pos_ecef_rx) {
  Eigen::Vector3d p = sat_pos_ecef_tx;
  for (int i = 0; i < 2; ++i) {
    const double theta = kGpsEarthRate_radps * (p - rx_pos_ecef).norm() / kSpeedOfLight_mps;
    const double c = std::cos(theta), s = std::sin(theta);
    p = Eigen::Vector3d(c * sat_pos_ecef_tx.x() + s * sat_pos_ecef_tx.y(),
                        -s * sat_pos_ecef_tx.x() + c * sat_pos_ecef_tx.y(),
                        sat_pos_ecef_tx.z());
  }
  *sat_pos_ecef_rx = p;
  return (p - rx_pos_ecef).norm();
}

// The state vector: position, then one clock per group that has rows.
struct ClockLayout {
  std::array<int, kNumConstellations> column{};  // -1 when the group has no state
  int num_states = 3;
};

ClockLayout LayoutFor(const std::vector<Row>& rows, const std::vector<Candidate>& cands) {
  ClockLayout layout;
  layout.column.fill(-1);
  for (const Row& r : rows) {
    int& col = layout.column[cands[r.candidate].clock_group];
    if (col < 0) col = layout.num_states++;
  }
  return layout;
}

}  // namespace

std::string_view ToString(SppMethod method) {
  switch (method) {
    case SppMethod::kLs:
      return "ls";
    case SppMethod::kWls:
      return "wls";
    case SppMethod::kWlsFde:
      return "wls-fde";
  }
  return "ls";
}

std::optional<SppMethod> SppMethodFromString(std::string_view name) {
  if (name == "ls") return SppMethod::kLs;
  if (name == "wls") return SppMethod::kWls;
  if (name == "wls-fde") return SppMethod::kWlsFde;
  return std::nullopt;
}

std::string_view ToString(SppStatus status) {
  switch (status) {
    case SppStatus::kConverged:
      return "converged";
    case SppStatus::kFaultNotIsolated:
      return "fault-not-isolated";
    case SppStatus::kTooFewSatellites:
      return "too-few-satellites";
    case SppStatus::kSingularGeometry:
      return "singular-geometry";
    case SppStatus::kDiverged:
      return "diverged";
  }
  return "?";
}

std::string_view ToString(MeasurementUse use) {
  switch (use) {
    case MeasurementUse::kUsed:
      return "used";
    case MeasurementUse::kSystemDisabled:
      return "system-disabled";
    case MeasurementUse::kNoEphemeris:
      return "no-ephemeris";
    case MeasurementUse::kElevationMask:
      return "elevation-mask";
    case MeasurementUse::kSnrMask:
      return "snr-mask";
    case MeasurementUse::kExcludedByFde:
      return "excluded-fde";
  }
  return "?";
}

std::string SppOptions::Validate() const {
  if (!(elevation_mask_rad >= 0.0 && elevation_mask_rad < kPi / 2)) {
    return "SppOptions::elevation_mask_rad = " + std::to_string(elevation_mask_rad) +
           ", must be in [0, pi/2)";
  }
  if (!(snr_mask_dbhz >= 0.0 && snr_mask_dbhz < 100.0)) {
    return "SppOptions::snr_mask_dbhz = " + std::to_string(snr_mask_dbhz) + ", must be in [0, 100)";
  }
  if (std::none_of(systems.begin(), systems.end(), [](bool b) { return b; })) {
    return "SppOptions::systems: no constellation enabled";
  }
  if (!(max_iterations >= 1 && convergence_m > 0.0)) {
    return "SppOptions::max_iterations must be >= 1 and convergence_m > 0";
  }
  if (!(fde_false_alarm_probability > 0.0 && fde_false_alarm_probability < 0.5)) {
    return "SppOptions::fde_false_alarm_probability = " +
           std::to_string(fde_false_alarm_probability) + ", must be in (0, 0.5)";
  }
  if (!(fde_max_exclusions >= 0 && fde_min_redundancy >= 1 && fde_max_pdop > 0.0)) {
    return "SppOptions::fde_max_exclusions >= 0, fde_min_redundancy >= 1, fde_max_pdop > 0";
  }
  if (const std::string e = ephemeris.Validate(); !e.empty()) return e;
  if (const std::string e = velocity.Validate(); !e.empty()) return e;
  return weighting.Validate();
}

Eigen::Matrix3d SppSolution::PosCovEnu() const {
  const Geodetic g = GeodeticFromEcef(rx_pos_ecef);
  const Eigen::Matrix3d r = EnuFromEcefRotation(g.lat_rad, g.lon_rad);
  return r * pos_cov_ecef * r.transpose();
}

std::string_view ToString(Integrity integrity) {
  switch (integrity) {
    case Integrity::kNotChecked:
      return "not-checked";
    case Integrity::kPassed:
      return "passed";
    case Integrity::kFellBack:
      return "fell-back";
  }
  return "?";
}

double HorizontalProtectionLevel_m(const SppSolution& solution, double k_h, double min_m) {
  const Eigen::Matrix2d c = solution.PosCovEnu().topLeftCorner<2, 2>();
  // The larger eigenvalue of a symmetric 2x2 matrix.
  const double mean = 0.5 * (c(0, 0) + c(1, 1));
  const double diff = 0.5 * (c(0, 0) - c(1, 1));
  const double major = mean + std::sqrt(diff * diff + c(0, 1) * c(0, 1));
  double factor = 1.0;
  if (solution.redundancy > 0 && solution.chi2_statistic > solution.redundancy) {
    factor = std::sqrt(solution.chi2_statistic / solution.redundancy);
  }
  const double pl = k_h * std::sqrt(std::max(major, 0.0)) * factor;
  return std::isfinite(pl) ? std::max(pl, min_m) : min_m;
}

Eigen::Matrix3d SppSolution::VelCovEnu() const {
  const Geodetic g = GeodeticFromEcef(rx_pos_ecef);
  const Eigen::Matrix3d r = EnuFromEcefRotation(g.lat_rad, g.lon_rad);
  return r * velocity.vel_cov_ecef * r.transpose();
}

namespace {

// The shape of the pseudorange weighting model without its model-error terms, 1 at the zenith
// (and, for elevation-snr, at the C/N0 threshold): the Doppler's sigma scales with it.
double RelativeSigma(const WeightingOptions& w, const SatelliteResult& s) {
  const double sin_el = std::max(std::sin(s.azel.elevation_rad), 0.05);
  switch (w.model) {
    case WeightingModel::kNone:
      return 1.0;
    case WeightingModel::kElevation: {
      const double a2 = w.elevation.a_m * w.elevation.a_m, b2 = w.elevation.b_m * w.elevation.b_m;
      return std::sqrt((a2 + b2 / sin_el) / (a2 + b2));
    }
    case WeightingModel::kElevationSnr:
      return std::sqrt(ElevationSnrVarianceFactor(w.snr, s.azel.elevation_rad, s.cn0_dbhz));
  }
  return 1.0;
}

}  // namespace

double DopplerSigma_mps(const SatelliteResult& satellite, const SppOptions& options) {
  return options.velocity.doppler_sigma_mps * RelativeSigma(options.weighting, satellite);
}

namespace {

// A satellite's Doppler as velocity.h takes it; nullopt when it has none or is not one of the
// position's (kUsed, kExcludedByFde).
std::optional<DopplerObservation> DopplerObservationOf(const SatelliteResult& s,
                                                       const SppOptions& options) {
  if (!(s.use == MeasurementUse::kUsed || s.use == MeasurementUse::kExcludedByFde)) {
    return std::nullopt;
  }
  if (!s.doppler_hz || !(s.wavelength_m > 0.0)) return std::nullopt;
  DopplerObservation o;
  o.sat = s.sat;
  o.sat_pos_ecef = s.sat_pos_ecef;
  o.sat_vel_ecef = s.sat_vel_ecef;
  o.sat_clock_drift_mps = s.sat_clock_drift_mps;
  o.range_rate_mps = -s.wavelength_m * *s.doppler_hz;
  o.sigma_mps = DopplerSigma_mps(s, options);
  return o;
}

}  // namespace

std::vector<DopplerObservation> DopplerObservationsOf(std::span<const SatelliteResult> satellites,
                                                      const SppOptions& options) {
  std::vector<DopplerObservation> out;
  for (const SatelliteResult& s : satellites) {
    if (auto o = DopplerObservationOf(s, options)) out.push_back(*o);
  }
  return out;
}

SppSolver::SppSolver(const SppOptions& options) : options_(options) {
  assert(options_.Validate().empty());
  if (options_.method == SppMethod::kLs) options_.weighting.model = WeightingModel::kNone;
  constexpr int kMaxTabulatedDof = 128;
  chi2_thresholds_.resize(kMaxTabulatedDof + 1, 0.0);
  for (int dof = 1; dof <= kMaxTabulatedDof; ++dof) {
    chi2_thresholds_[dof] = ChiSquareQuantile(1.0 - options_.fde_false_alarm_probability, dof);
  }
}

double SppSolver::Chi2Threshold(int dof) const {
  if (dof <= 0) return 0.0;
  if (dof < static_cast<int>(chi2_thresholds_.size())) return chi2_thresholds_[dof];
  return ChiSquareQuantile(1.0 - options_.fde_false_alarm_probability, dof);
}

namespace {

// Everything one least-squares pass over the active candidates needs and produces.
struct Pass {
  Eigen::Vector3d pos_ecef = Eigen::Vector3d::Zero();
  std::array<double, kNumConstellations> clock_m{};
  std::vector<Row> rows;
  ClockLayout layout;
  Eigen::MatrixXd h;           // n x m design matrix (ECEF position, clocks)
  Eigen::MatrixXd normal_inv;  // (H^T W H)^-1
  int iterations = 0;
  SppStatus status = SppStatus::kTooFewSatellites;
};

// Iterations allowed to the coarse (model-free) stage of a pass.
constexpr int kMaxCoarseIterations = 10;

class PassRunner {
 public:
  PassRunner(const SppOptions& o,
             const NavData& nav,
             const GpsTime& t,
             std::vector<Candidate>& c,
             std::vector<SatelliteResult>& r)
      : options_(o), nav_(nav), time_(t), cands_(c), results_(r) {}

  // Rows of the active candidates at the pass's current position. Masks, atmosphere and
  // weights apply only with `with_models` and a position near the Earth's surface.
  void BuildRows(Pass& pass, bool with_models = true) const {
    pass.rows.clear();
    const bool near_surface = with_models && NearEarthSurface(pass.pos_ecef);
    Geodetic rx{};
    Eigen::Matrix3d enu_from_ecef = Eigen::Matrix3d::Identity();
    if (near_surface) {
      rx = GeodeticFromEcef(pass.pos_ecef);
      enu_from_ecef = EnuFromEcefRotation(rx.lat_rad, rx.lon_rad);
    }
    for (std::size_t i = 0; i < cands_.size(); ++i) {
      const Candidate& c = cands_[i];
      if (!c.active) continue;
      SatelliteResult& res = results_[c.result_index];
      Eigen::Vector3d sat_rx;
      const double range_m = SagnacRange(c.sat_pos_ecef_tx, pass.pos_ecef, &sat_rx);
      Row row;
      row.candidate = i;
      row.los_ecef = (sat_rx - pass.pos_ecef) / range_m;
      res.use = MeasurementUse::kUsed;
      if (near_surface) {
        row.azel = AzElFromEnu(enu_from_ecef * row.los_ecef);
        res.azel = row.azel;
        if (row.azel.elevation_rad < options_.elevation_mask_rad) {
          res.use = MeasurementUse::kElevationMask;
          continue;
        }
        if (options_.ionosphere_correction) {
          if (c.sat.constellation == Constellation::kBeidou && nav_.bds_klobuchar.valid) {
            row.iono_m =
                c.iono_scale * BeidouKlobucharB1IDelay_m(nav_.bds_klobuchar, time_, rx, row.azel);
          } else {
            row.iono_m = c.iono_scale * KlobucharL1Delay_m(nav_.gps_klobuchar, time_, rx, row.azel);
          }
        }
        if (options_.troposphere_correction) {
          row.tropo_m = SaastamoinenDelay_m(rx, row.azel.elevation_rad);
        }
        MeasurementQuality q;
        q.constellation = c.sat.constellation;
        q.elevation_rad = row.azel.elevation_rad;
        q.cn0_dbhz = c.cn0_dbhz;
        q.sat_accuracy_m = c.sat_accuracy_m;
        q.iono_correction_m = row.iono_m;
        row.sigma_m = PseudorangeSigma_m(options_.weighting, q);
      }
      const double clock_m = pass.clock_m[c.clock_group];
      const double modelled_m =
          range_m + clock_m - c.sat_clock_m + c.group_delay_m + row.iono_m + row.tropo_m;
      row.residual_m = c.pseudorange_m - modelled_m;
      res.residual_m = row.residual_m;
      res.sigma_m = row.sigma_m;
      res.iono_m = row.iono_m;
      res.tropo_m = row.tropo_m;
      pass.rows.push_back(row);
    }
    pass.layout = LayoutFor(pass.rows, cands_);
  }

  void BuildDesign(Pass& pass) const {
    const int n = static_cast<int>(pass.rows.size());
    pass.h.setZero(n, pass.layout.num_states);
    for (int k = 0; k < n; ++k) {
      const Row& r = pass.rows[k];
      pass.h.block<1, 3>(k, 0) = -r.los_ecef.transpose();
      pass.h(k, pass.layout.column[cands_[r.candidate].clock_group]) = 1.0;
    }
  }

  // Gauss-Newton from the pass's starting point: first on the bare geometry (no masks, no
  // corrections, unit weights) until the step is below kCoarseStep_m, so that the result does
  // not depend on where the iteration starts; then with the models until convergence.
  void Run(Pass& pass) const {
    constexpr double kCoarseStep_m = 10.0;
    bool coarse = true;
    pass.iterations = 0;
    for (int iter = 0; iter < options_.max_iterations + kMaxCoarseIterations; ++iter) {
      BuildRows(pass, !coarse);
      const int n = static_cast<int>(pass.rows.size());
      const int m = pass.layout.num_states;
      if (n < m) {
        pass.status = SppStatus::kTooFewSatellites;
        return;
      }
      BuildDesign(pass);
      Eigen::VectorXd w(n), v(n);
      for (int k = 0; k < n; ++k) {
        w[k] = 1.0 / (pass.rows[k].sigma_m * pass.rows[k].sigma_m);
        v[k] = pass.rows[k].residual_m;
      }
      const Eigen::MatrixXd hw = pass.h.transpose() * w.asDiagonal();
      const Eigen::MatrixXd normal = hw * pass.h;
      const Eigen::LDLT<Eigen::MatrixXd> ldlt(normal);
      if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-14)) {
        pass.status = SppStatus::kSingularGeometry;
        return;
      }
      const Eigen::VectorXd dx = ldlt.solve(hw * v);
      pass.pos_ecef += dx.head<3>();
      for (Constellation c : kAllConstellations) {
        const int col = pass.layout.column[Index(c)];
        if (col >= 0) pass.clock_m[Index(c)] += dx[col];
      }
      pass.iterations = iter + 1;
      const bool surface = NearEarthSurface(pass.pos_ecef);
      if (coarse) {
        if (dx.norm() < kCoarseStep_m && surface) coarse = false;
        if (!coarse || iter + 1 < kMaxCoarseIterations) continue;
        pass.status = SppStatus::kDiverged;
        return;
      }
      if (dx.norm() < options_.convergence_m && surface) {
        BuildRows(pass);  // residuals, masks and sigmas at the converged point
        if (static_cast<int>(pass.rows.size()) < pass.layout.num_states) {
          pass.status = SppStatus::kTooFewSatellites;
          return;
        }
        BuildDesign(pass);
        Eigen::VectorXd wf(pass.rows.size());
        for (std::size_t k = 0; k < pass.rows.size(); ++k) {
          wf[k] = 1.0 / (pass.rows[k].sigma_m * pass.rows[k].sigma_m);
        }
        const Eigen::MatrixXd nf = pass.h.transpose() * wf.asDiagonal() * pass.h;
        pass.normal_inv = nf.ldlt().solve(Eigen::MatrixXd::Identity(nf.rows(), nf.cols()));
        pass.status = SppStatus::kConverged;
        return;
      }
    }
    pass.status = SppStatus::kDiverged;
  }

 private:
  const SppOptions& options_;
  const NavData& nav_;
  const GpsTime& time_;
  std::vector<Candidate>& cands_;
  std::vector<SatelliteResult>& results_;
};

double WeightedSquareSum(const Pass& pass) {
  double sum = 0.0;
  for (const Row& r : pass.rows) sum += (r.residual_m / r.sigma_m) * (r.residual_m / r.sigma_m);
  return sum;
}

Dops DopsOf(const Pass& pass) {
  // Unweighted geometry in ENU with every clock state.
  const Geodetic g = GeodeticFromEcef(pass.pos_ecef);
  const Eigen::Matrix3d enu_from_ecef = EnuFromEcefRotation(g.lat_rad, g.lon_rad);
  Eigen::MatrixXd h = pass.h;
  for (int k = 0; k < h.rows(); ++k) {
    h.block<1, 3>(k, 0) = (enu_from_ecef * h.block<1, 3>(k, 0).transpose()).transpose();
  }
  const Eigen::MatrixXd n = h.transpose() * h;
  const Eigen::MatrixXd q = n.ldlt().solve(Eigen::MatrixXd::Identity(n.rows(), n.cols()));
  Dops d;
  d.gdop = std::sqrt(q.trace());
  d.pdop = std::sqrt(q(0, 0) + q(1, 1) + q(2, 2));
  d.hdop = std::sqrt(q(0, 0) + q(1, 1));
  d.vdop = std::sqrt(q(2, 2));
  return d;
}

// PDOP of the pass's geometry with row k removed (its clock column dropped if it was alone).
double PdopWithout(const Pass& pass, int k) {
  Eigen::MatrixXd h(pass.h.rows() - 1, pass.h.cols());
  for (int i = 0, j = 0; i < pass.h.rows(); ++i) {
    if (i != k) h.row(j++) = pass.h.row(i);
  }
  // Drop empty clock columns.
  std::vector<int> keep = {0, 1, 2};
  for (int col = 3; col < h.cols(); ++col) {
    if (h.col(col).cwiseAbs().sum() > 0.0) keep.push_back(col);
  }
  Eigen::MatrixXd hk(h.rows(), static_cast<int>(keep.size()));
  for (std::size_t c = 0; c < keep.size(); ++c) hk.col(static_cast<int>(c)) = h.col(keep[c]);
  if (hk.rows() < hk.cols()) return std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd n = hk.transpose() * hk;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(n);
  if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-14)) {
    return std::numeric_limits<double>::infinity();
  }
  const Eigen::MatrixXd q = ldlt.solve(Eigen::MatrixXd::Identity(n.rows(), n.cols()));
  return std::sqrt(q(0, 0) + q(1, 1) + q(2, 2));  // rotation-invariant: ECEF = ENU trace
}

}  // namespace

namespace {

// The measurements of an epoch as least-squares candidates: the satellite at emission
// (t_tx = t_rx - P / c - dt_sv, IS-GPS-200 20.3.3.3.3.1), its clock, group delay and the
// ionosphere's frequency scale. `results` gets one entry per measurement, with its use when it
// cannot enter (system disabled, C/N0 mask, no ephemeris) and the satellite terms when it can.
std::vector<Candidate> BuildCandidates(const SppOptions& options,
                                       const GpsTime& rx_time,
                                       std::span<const CodeMeasurement> measurements,
                                       const NavData& nav,
                                       std::vector<SatelliteResult>& results) {
  results.assign(measurements.size(), SatelliteResult{});
  std::vector<Candidate> cands;
  cands.reserve(measurements.size());
  for (std::size_t i = 0; i < measurements.size(); ++i) {
    const CodeMeasurement& m = measurements[i];
    SatelliteResult& res = results[i];
    res.sat = m.sat;
    res.code = m.code;
    res.cn0_dbhz = m.cn0_dbhz;
    res.pseudorange_m = m.pseudorange_m;
    if (!options.systems[Index(m.sat.constellation)]) {
      res.use = MeasurementUse::kSystemDisabled;
      continue;
    }
    if (options.snr_mask_dbhz > 0.0 && m.cn0_dbhz && *m.cn0_dbhz < options.snr_mask_dbhz) {
      res.use = MeasurementUse::kSnrMask;
      continue;
    }
    const GpsTime t_sv = rx_time - m.pseudorange_m / kSpeedOfLight_mps;
    std::optional<SatState> state = BroadcastSatState(nav, m.sat, t_sv, options.ephemeris);
    if (state)
      state = BroadcastSatState(nav, m.sat, t_sv - state->clock_bias_s, options.ephemeris);
    if (!state) {
      res.use = MeasurementUse::kNoEphemeris;
      continue;
    }
    res.doppler_hz = m.doppler_hz;
    Candidate c;
    c.result_index = i;
    c.sat = m.sat;
    c.clock_group = Index(m.sat.constellation);
    if (options.qzss_shares_gps_clock && m.sat.constellation == Constellation::kQzss) {
      c.clock_group = Index(Constellation::kGps);
    }
    c.sat_pos_ecef_tx = state->pos_ecef;
    c.sat_clock_m = kSpeedOfLight_mps * state->clock_bias_s;
    c.sat_accuracy_m = state->accuracy_m;
    c.pseudorange_m = m.pseudorange_m;
    c.cn0_dbhz = m.cn0_dbhz;
    if (m.sat.constellation != Constellation::kGlonass) {
      if (const KeplerEphemeris* eph = SelectKepler(nav, m.sat, t_sv, options.ephemeris)) {
        c.group_delay_m = kSpeedOfLight_mps * BroadcastGroupDelay_s(*eph, m.code);
      }
    }
    const std::optional<int> k = m.sat.constellation == Constellation::kGlonass
                                     ? GlonassFrequencyNumber(nav, m.sat)
                                     : std::nullopt;
    const std::optional<double> f = CarrierFrequency_hz(m.sat, m.code, k);
    const bool bds_model = m.sat.constellation == Constellation::kBeidou && nav.bds_klobuchar.valid;
    const double f_ref = bds_model ? kBeidouB1I_hz : kGpsL1_hz;
    c.iono_scale = f ? (f_ref / *f) * (f_ref / *f) : 1.0;
    res.sat_pos_ecef = state->pos_ecef;
    res.sat_vel_ecef = state->vel_ecef;
    res.sat_clock_m = c.sat_clock_m;
    res.sat_clock_drift_mps = kSpeedOfLight_mps * state->clock_drift_s_per_s;
    res.group_delay_m = c.group_delay_m;
    res.sat_accuracy_m = c.sat_accuracy_m;
    res.clock_group = c.clock_group;
    res.wavelength_m = f ? kSpeedOfLight_mps / *f : 0.0;
    cands.push_back(c);
  }
  return cands;
}

}  // namespace

std::vector<SatelliteResult> SppSolver::ModelAt(const GpsTime& rx_time,
                                                std::span<const CodeMeasurement> measurements,
                                                const NavData& nav,
                                                const Eigen::Vector3d& rx_pos_ecef,
                                                const std::array<double, kNumConstellations>&
                                                    rx_clock_bias_m) const {
  std::vector<SatelliteResult> results;
  std::vector<Candidate> cands = BuildCandidates(options_, rx_time, measurements, nav, results);
  PassRunner runner(options_, nav, rx_time, cands, results);
  Pass pass;
  pass.pos_ecef = rx_pos_ecef;
  pass.clock_m = rx_clock_bias_m;
  runner.BuildRows(pass);
  return results;
}

SppLinearisation LineariseSpp(const SppSolver& solver,
                              const GpsTime& rx_time,
                              std::span<const CodeMeasurement> measurements,
                              const NavData& nav,
                              const Eigen::Vector3d& rx_pos_ecef,
                              const std::array<double, kNumConstellations>& rx_clock_bias_m) {
  std::vector<SatelliteResult> results;
  std::vector<Candidate> cands =
      BuildCandidates(solver.options(), rx_time, measurements, nav, results);
  PassRunner runner(solver.options(), nav, rx_time, cands, results);
  Pass pass;
  pass.pos_ecef = rx_pos_ecef;
  pass.clock_m = rx_clock_bias_m;
  runner.BuildRows(pass);
  runner.BuildDesign(pass);
  SppLinearisation out;
  out.clock_column = pass.layout.column;
  out.h = pass.h;
  out.residual_m.resize(static_cast<Eigen::Index>(pass.rows.size()));
  for (std::size_t k = 0; k < pass.rows.size(); ++k) {
    out.measurement.push_back(cands[pass.rows[k].candidate].result_index);
    out.residual_m[static_cast<Eigen::Index>(k)] = pass.rows[k].residual_m;
  }
  return out;
}

SppSolution SppSolver::Solve(const GpsTime& rx_time,
                             std::span<const CodeMeasurement> measurements,
                             const NavData& nav,
                             const std::optional<Eigen::Vector3d>& initial_pos_ecef) const {
  SppSolution sol;
  sol.time = rx_time;
  std::vector<Candidate> cands =
      BuildCandidates(options_, rx_time, measurements, nav, sol.satellites);

  PassRunner runner(options_, nav, rx_time, cands, sol.satellites);
  Pass pass;
  if (initial_pos_ecef) pass.pos_ecef = *initial_pos_ecef;
  runner.Run(pass);

  // Fault detection and exclusion.
  while (options_.method == SppMethod::kWlsFde && pass.status == SppStatus::kConverged) {
    const int n = static_cast<int>(pass.rows.size());
    const int dof = n - pass.layout.num_states;
    if (dof < 1) break;  // no redundancy: nothing to test
    if (WeightedSquareSum(pass) <= Chi2Threshold(dof)) break;
    const bool can_exclude = static_cast<int>(sol.excluded.size()) < options_.fde_max_exclusions &&
                             dof - 1 >= options_.fde_min_redundancy;
    if (!can_exclude) {
      pass.status = SppStatus::kFaultNotIsolated;
      break;
    }
    // Standardized residuals w_k = v_k / (sigma_k sqrt(r_kk)), with r_kk the diagonal of the
    // redundancy matrix I - H (H^T W H)^-1 H^T W.
    int worst = -1;
    double worst_w = 0.0;
    for (int k = 0; k < n; ++k) {
      const Row& r = pass.rows[k];
      const double hqh = pass.h.row(k) * pass.normal_inv * pass.h.row(k).transpose();
      const double redundancy = 1.0 - hqh / (r.sigma_m * r.sigma_m);
      if (!(redundancy > 1e-9)) continue;  // the only satellite of its clock: untestable
      const double w = std::abs(r.residual_m) / (r.sigma_m * std::sqrt(redundancy));
      if (w > worst_w) {
        worst_w = w;
        worst = k;
      }
    }
    if (worst < 0 || PdopWithout(pass, worst) > options_.fde_max_pdop) {
      pass.status = SppStatus::kFaultNotIsolated;
      break;
    }
    Candidate& excluded = cands[pass.rows[worst].candidate];
    excluded.active = false;
    sol.excluded.push_back(excluded.sat);
    const Pass previous = pass;
    runner.Run(pass);
    if (pass.status != SppStatus::kConverged) {
      // Keep the last good solution rather than none.
      excluded.active = true;
      sol.excluded.pop_back();
      pass = previous;
      runner.BuildRows(pass);
      pass.status = SppStatus::kFaultNotIsolated;
      break;
    }
  }

  sol.status = pass.status;
  sol.iterations = pass.iterations;
  for (const Candidate& c : cands) {
    if (!c.active) sol.satellites[c.result_index].use = MeasurementUse::kExcludedByFde;
  }
  if (!HasPosition(sol.status)) return sol;

  sol.rx_pos_ecef = pass.pos_ecef;
  for (Constellation c : kAllConstellations) {
    if (pass.layout.column[Index(c)] >= 0) sol.rx_clock_bias_m[Index(c)] = pass.clock_m[Index(c)];
  }
  if (options_.qzss_shares_gps_clock && sol.rx_clock_bias_m[Index(Constellation::kGps)]) {
    const bool has_qzss = std::any_of(pass.rows.begin(), pass.rows.end(), [&](const Row& r) {
      return cands[r.candidate].sat.constellation == Constellation::kQzss;
    });
    if (has_qzss) {
      sol.rx_clock_bias_m[Index(Constellation::kQzss)] =
          sol.rx_clock_bias_m[Index(Constellation::kGps)];
    }
  }
  sol.pos_cov_ecef = pass.normal_inv.topLeftCorner<3, 3>();
  sol.dops = DopsOf(pass);
  for (const Row& r : pass.rows) sol.used.push_back(cands[r.candidate].sat);
  sol.redundancy = static_cast<int>(pass.rows.size()) - pass.layout.num_states;
  sol.chi2_statistic = WeightedSquareSum(pass);
  sol.chi2_threshold = Chi2Threshold(sol.redundancy);
  // Residuals of the excluded measurements at the final solution (for NLOS analysis).
  for (const Candidate& c : cands) {
    if (c.active) continue;
    Eigen::Vector3d sat_rx;
    const double range_m = SagnacRange(c.sat_pos_ecef_tx, pass.pos_ecef, &sat_rx);
    SatelliteResult& res = sol.satellites[c.result_index];
    res.azel = AzElFromEcef(pass.pos_ecef, sat_rx);
    // iono_m and tropo_m are those of the last pass that used the measurement.
    res.residual_m = c.pseudorange_m - (range_m + pass.clock_m[c.clock_group] - c.sat_clock_m +
                                        c.group_delay_m + res.iono_m + res.tropo_m);
  }
  if (options_.velocity.enabled) {
    const std::vector<DopplerObservation> doppler = DopplerObservationsOf(sol.satellites, options_);
    if (!doppler.empty()) {
      sol.velocity = SolveDopplerVelocity(options_.velocity, sol.rx_pos_ecef, doppler);
      if (HasVelocity(sol.velocity.status)) {
        for (SatelliteResult& res : sol.satellites) {
          const std::optional<DopplerObservation> o = DopplerObservationOf(res, options_);
          if (!o) continue;
          res.range_rate_residual_mps =
              o->range_rate_mps - ModelledRangeRate_mps(*o,
                                                        sol.rx_pos_ecef,
                                                        sol.velocity.rx_vel_ecef,
                                                        sol.velocity.rx_clock_drift_mps);
        }
      }
    }
  }
  return sol;
}

std::vector<SppSolution> SolveObservations(
    const SppSolver& solver,
    const ObsData& obs,
    const NavData& nav,
    const SignalPreferences& preferences,
    const std::function<void(std::size_t, std::size_t)>& progress) {
  std::vector<SppSolution> out;
  out.reserve(obs.epochs.size());
  std::optional<Eigen::Vector3d> start = obs.header.approx_pos_ecef;
  if (start && !NearEarthSurface(*start)) start.reset();
  for (std::size_t i = 0; i < obs.epochs.size(); ++i) {
    const ObsEpoch& epoch = obs.epochs[i];
    if (epoch.IsObservation() && epoch.has_time) {
      const std::vector<CodeMeasurement> meas =
          ExtractCodeMeasurements(obs.header, epoch, preferences);
      SppSolution sol = solver.Solve(epoch.time, meas, nav, start);
      if (HasPosition(sol.status)) start = sol.rx_pos_ecef;
      out.push_back(std::move(sol));
    }
    if (progress) progress(i + 1, obs.epochs.size());
  }
  return out;
}

}  // namespace canyon::gnss
