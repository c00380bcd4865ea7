#include "canyon/gnss/double_difference.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include "canyon/gnss/atmosphere.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/linearisation.h"
#include "canyon/gnss/statistics.h"

namespace canyon::gnss {
namespace {

// Positions handed in must lie near the Earth's surface: the masks, weights and atmosphere
// are evaluated there (the same band as SPP's).
bool NearEarthSurface(const Eigen::Vector3d& pos_ecef) {
  const double r = pos_ecef.norm();
  return std::isfinite(r) && r > 6.0e6 && r < 1.0e7;
}

std::string FormatEcef(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.3f, %.3f, %.3f)", p.x(), p.y(), p.z());
  return buf;
}

// A receiver position with its local frame, computed once per position.
struct Site {
  Eigen::Vector3d pos_ecef = Eigen::Vector3d::Zero();
  Geodetic geodetic;
  Eigen::Matrix3d enu_from_ecef = Eigen::Matrix3d::Identity();

  static Site At(const Eigen::Vector3d& pos_ecef) {
    Site s;
    s.pos_ecef = pos_ecef;
    s.geodetic = GeodeticFromEcef(pos_ecef);
    s.enu_from_ecef = EnuFromEcefRotation(s.geodetic.lat_rad, s.geodetic.lon_rad);
    return s;
  }
};

// One satellite as one receiver sees it, with everything of its pseudorange model except the
// receiver clock, which the double difference cancels.
struct ReceiverModel {
  Eigen::Vector3d los_ecef = Eigen::Vector3d::UnitX();  // unit vector receiver -> satellite
  AzEl azel;
  // range - c dt_sv + iono + tropo. The group delay (TGD/BGD) is left out: it is the same in
  // both receivers' pseudoranges of a satellite and cancels in the single difference.
  double modelled_m = 0.0;
  double iono_m = 0.0;
  double sat_accuracy_m = 0.0;
};

// A satellite measured by both receivers that passed the masks.
struct Candidate {
  SatId sat;
  std::size_t report = 0;  // index in DdSolution::satellites
  double rover_pseudorange_m = 0.0, base_pseudorange_m = 0.0;
  double iono_scale = 1.0;  // (f_ref / f)^2 of the Klobuchar model in use
  ReceiverModel base;       // at the fixed base position
  double sd_variance_m2 = 0.0;
  // Keys of the reference choice.
  double min_elevation_rad = 0.0;
  std::optional<double> min_cn0_dbhz;
  bool active = true;  // false once excluded by the consistency check
};

// The satellites of the current pass and the double differences formed from them.
struct Layout {
  std::vector<int> sd;                    // candidate index of each single difference
  std::vector<int> dd_sat, dd_ref;        // candidate index of each DD's satellite and reference
  std::vector<int> dd_sat_sd, dd_ref_sd;  // their positions in `sd`
  std::array<int, kNumConstellations> reference;  // candidate index, -1 when no DD
  std::array<int, kNumConstellations> active;     // active candidates per constellation
  Eigen::MatrixXd d;                              // n_DD x n_SD, block diagonal
  Eigen::MatrixXd cov;                            // D Sigma_SD D^T

  int NumDds() const { return static_cast<int>(dd_sat.size()); }
};

// Reference choice: the better key wins; ties go to the higher elevation, then the lower SatId
// (so that the choice is deterministic).
bool BetterReference(DdReferenceChoice choice, const Candidate& a, const Candidate& b) {
  if (choice == DdReferenceChoice::kBestCn0) {
    // A satellite without C/N0 at either receiver ranks below those with one.
    const double ca = a.min_cn0_dbhz.value_or(-std::numeric_limits<double>::infinity());
    const double cb = b.min_cn0_dbhz.value_or(-std::numeric_limits<double>::infinity());
    if (ca != cb) return ca > cb;
  }
  if (a.min_elevation_rad != b.min_elevation_rad) return a.min_elevation_rad > b.min_elevation_rad;
  return a.sat < b.sat;
}

// Double differences of the active candidates: one reference per constellation, because each
// system has its own time scale and receiver clock offset (and inter-system biases), which
// cancel only between satellites of one system; block-diagonal D and the covariance
// D Sigma_SD D^T.
//
// GLONASS is FDMA: its satellites transmit on different frequencies, and each receiver's code
// delay depends on the frequency (inter-frequency bias, IFB; decimetres to metres between
// receiver makes, far less between identical receivers). A code DD between two GLONASS
// channels keeps the difference of the two receivers' IFBs of those channels. For pseudorange
// positioning at the metre level it is tolerated and left to the weights; carrier-phase DDs
// would need the inter-frequency biases calibrated (Wanninger 2012, J. Geodesy 86(2)).
Layout BuildLayout(DdReferenceChoice choice, const std::vector<Candidate>& cands) {
  Layout l;
  l.reference.fill(-1);
  l.active.fill(0);
  std::array<std::vector<int>, kNumConstellations> groups;
  for (std::size_t i = 0; i < cands.size(); ++i) {
    if (cands[i].active) groups[Index(cands[i].sat.constellation)].push_back(static_cast<int>(i));
  }
  for (Constellation c : kAllConstellations) {
    const std::vector<int>& g = groups[Index(c)];
    l.active[Index(c)] = static_cast<int>(g.size());
    if (g.size() < 2) continue;
    int ref = g.front();
    for (int i : g) {
      if (BetterReference(choice, cands[i], cands[ref])) ref = i;
    }
    l.reference[Index(c)] = ref;
    const int ref_sd = static_cast<int>(l.sd.size());
    l.sd.push_back(ref);
    for (int i : g) {
      if (i == ref) continue;
      l.dd_sat.push_back(i);
      l.dd_ref.push_back(ref);
      l.dd_sat_sd.push_back(static_cast<int>(l.sd.size()));
      l.dd_ref_sd.push_back(ref_sd);
      l.sd.push_back(i);
    }
  }
  const int n_dd = l.NumDds();
  const int n_sd = static_cast<int>(l.sd.size());
  l.d.setZero(n_dd, n_sd);
  for (int k = 0; k < n_dd; ++k) {
    l.d(k, l.dd_sat_sd[k]) = 1.0;
    l.d(k, l.dd_ref_sd[k]) = -1.0;
  }
  Eigen::VectorXd sd_var(n_sd);
  for (int j = 0; j < n_sd; ++j) sd_var[j] = cands[l.sd[j]].sd_variance_m2;
  // Sigma_DD = D Sigma_SD D^T: the reference's variance appears in every DD of its
  // constellation, so the DDs are correlated (Zhang, Wen & Hsu 2018; Teunissen & Montenbruck
  // 2017, Springer Handbook of GNSS, ch. 21).
  l.cov = l.d * sd_var.asDiagonal() * l.d.transpose();
  return l;
}

// Models each satellite at one receiver, reusing the emission-time and Earth-rotation geometry
// of orbit.h (SatelliteAtReception) and the same corrections as SPP.
class Modeller {
 public:
  Modeller(const DdOptions& options, const NavData& nav) : options_(options), nav_(nav) {}

  std::optional<ReceiverModel> At(const SatId& sat,
                                  double pseudorange_m,
                                  double iono_scale,
                                  const GpsTime& rx_time,
                                  const Site& site) const {
    const std::optional<SatAtReception> s =
        SatelliteAtReception(nav_, sat, rx_time, pseudorange_m, site.pos_ecef, options_.ephemeris);
    if (!s || !(s->geometric_range_m > 0.0)) return std::nullopt;
    ReceiverModel m;
    m.los_ecef = (s->sat.pos_ecef - site.pos_ecef) / s->geometric_range_m;
    m.azel = AzElFromEnu(site.enu_from_ecef * m.los_ecef);
    m.sat_accuracy_m = s->sat.accuracy_m;
    double tropo_m = 0.0;
    if (options_.ionosphere_correction) {
      m.iono_m =
          iono_scale *
          (sat.constellation == Constellation::kBeidou && nav_.bds_klobuchar.valid
               ? BeidouKlobucharB1IDelay_m(nav_.bds_klobuchar, rx_time, site.geodetic, m.azel)
               : KlobucharL1Delay_m(nav_.gps_klobuchar, rx_time, site.geodetic, m.azel));
    }
    if (options_.troposphere_correction) {
      tropo_m = SaastamoinenDelay_m(site.geodetic, m.azel.elevation_rad);
    }
    m.modelled_m =
        s->geometric_range_m - kSpeedOfLight_mps * s->sat.clock_bias_s + m.iono_m + tropo_m;
    return m;
  }

 private:
  const DdOptions& options_;
  const NavData& nav_;
};

// (f_ref / f)^2: the broadcast Klobuchar delay is for GPS L1 (BeiDou's for B1I).
double IonoScale(const NavData& nav, const SatId& sat, const ObsCode& code) {
  const std::optional<int> k = sat.constellation == Constellation::kGlonass
                                   ? GlonassFrequencyNumber(nav, sat)
                                   : std::nullopt;
  const std::optional<double> f = CarrierFrequency_hz(sat, code, k);
  const bool bds_model = sat.constellation == Constellation::kBeidou && nav.bds_klobuchar.valid;
  const double f_ref = bds_model ? kBeidouB1I_hz : kGpsL1_hz;
  return f ? (f_ref / *f) * (f_ref / *f) : 1.0;
}

// One least-squares solution over the active candidates.
struct Fit {
  DdStatus status = DdStatus::kTooFewDoubleDifferences;
  Layout layout;
  Eigen::Vector3d rover_pos_ecef = Eigen::Vector3d::Zero();
  std::map<int, ReceiverModel> rover;                    // by candidate index, at rover_pos_ecef
  Eigen::VectorXd v;                                     // DD residuals, observed - modelled (m)
  Eigen::MatrixXd h;                                     // n_DD x 3, d(DD)/d(rover position ECEF)
  Eigen::MatrixXd cov_inv;                               // Sigma_DD^-1
  Eigen::Matrix3d normal_inv = Eigen::Matrix3d::Zero();  // (H^T Sigma_DD^-1 H)^-1
  double chi2 = 0.0;                                     // v^T Sigma_DD^-1 v
  int iterations = 0;
};

class FitRunner {
 public:
  FitRunner(const DdOptions& o,
            const Modeller& modeller,
            const GpsTime& rover_time,
            const std::vector<Candidate>& cands)
      : options_(o), modeller_(modeller), rover_time_(rover_time), cands_(cands) {}

  // Gauss-Newton on the rover position from `start`. The DD covariance does not depend on the
  // position (weights come from the a-priori elevations), so it is factored once.
  Fit Run(const Eigen::Vector3d& start) const {
    Fit fit;
    fit.layout = BuildLayout(options_.reference, cands_);
    fit.rover_pos_ecef = start;
    const int n = fit.layout.NumDds();
    if (n < 3) {
      fit.status = DdStatus::kTooFewDoubleDifferences;
      return fit;
    }
    const Eigen::LLT<Eigen::MatrixXd> llt(fit.layout.cov);
    if (llt.info() != Eigen::Success) {
      fit.status = DdStatus::kSingularGeometry;
      return fit;
    }
    fit.cov_inv = llt.solve(Eigen::MatrixXd::Identity(n, n));
    for (int iter = 0; iter < options_.max_iterations; ++iter) {
      if (!BuildRows(fit)) {
        fit.status = DdStatus::kDiverged;  // the rover wandered off the Earth
        return fit;
      }
      const Eigen::MatrixXd ht_w = fit.h.transpose() * fit.cov_inv;
      const Eigen::Matrix3d normal = ht_w * fit.h;
      const Eigen::LDLT<Eigen::Matrix3d> ldlt(normal);
      if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-14)) {
        fit.status = DdStatus::kSingularGeometry;
        return fit;
      }
      const Eigen::Vector3d dx = ldlt.solve(ht_w * fit.v);
      fit.rover_pos_ecef += dx;
      fit.iterations = iter + 1;
      if (dx.norm() < options_.convergence_m) {
        if (!BuildRows(fit)) {
          fit.status = DdStatus::kDiverged;
          return fit;
        }
        const Eigen::Matrix3d nf = fit.h.transpose() * fit.cov_inv * fit.h;
        fit.normal_inv = nf.ldlt().solve(Eigen::Matrix3d::Identity());
        fit.chi2 = fit.v.dot(fit.cov_inv * fit.v);
        fit.status = DdStatus::kConverged;
        return fit;
      }
    }
    fit.status = DdStatus::kDiverged;
    return fit;
  }

  // The layout of the active candidates and the rows at `rover_pos_ecef`, without iterating
  // (LineariseDoubleDifferences); status kDiverged when the rows cannot be formed there.
  Fit At(const Eigen::Vector3d& rover_pos_ecef) const {
    Fit fit;
    fit.layout = BuildLayout(options_.reference, cands_);
    fit.rover_pos_ecef = rover_pos_ecef;
    fit.status = BuildRows(fit) ? DdStatus::kConverged : DdStatus::kDiverged;
    return fit;
  }

  // Single-difference residual of candidate i with the rover at `rover`:
  // (P_r - P_b) - (model_r - model_b).
  double SdResidual(int i, const ReceiverModel& rover) const {
    const Candidate& c = cands_[i];
    return (c.rover_pseudorange_m - c.base_pseudorange_m) - (rover.modelled_m - c.base.modelled_m);
  }

  std::optional<ReceiverModel> RoverModel(int i, const Site& site) const {
    const Candidate& c = cands_[i];
    return modeller_.At(c.sat, c.rover_pseudorange_m, c.iono_scale, rover_time_, site);
  }

 private:
  // Residuals and design matrix at fit.rover_pos_ecef. The DD of satellite s against reference
  // r is (rho_r^s - rho_b^s) - (rho_r^ref - rho_b^ref) + ..., so its gradient with respect to
  // the rover position is -(e^s - e^ref)^T with e the rover's unit line-of-sight vectors.
  bool BuildRows(Fit& fit) const {
    if (!NearEarthSurface(fit.rover_pos_ecef)) return false;
    const Site site = Site::At(fit.rover_pos_ecef);
    fit.rover.clear();
    std::map<int, double> sd_residual;
    for (int i : fit.layout.sd) {
      const std::optional<ReceiverModel> m = RoverModel(i, site);
      if (!m) return false;
      sd_residual[i] = SdResidual(i, *m);
      fit.rover[i] = *m;
    }
    const int n = fit.layout.NumDds();
    fit.v.resize(n);
    fit.h.resize(n, 3);
    for (int k = 0; k < n; ++k) {
      const int s = fit.layout.dd_sat[k], r = fit.layout.dd_ref[k];
      fit.v[k] = sd_residual[s] - sd_residual[r];
      fit.h.row(k) = -(fit.rover[s].los_ecef - fit.rover[r].los_ecef).transpose();
    }
    return true;
  }

  const DdOptions& options_;
  const Modeller& modeller_;
  const GpsTime& rover_time_;
  const std::vector<Candidate>& cands_;
};

// Baseline DOPs per unit single-difference variance: (H^T (D D^T)^-1 H)^-1, rotated to ENU.
// With one receiver clock per constellation eliminated this equals the single-differenced
// position DOP, so the numbers read like SPP's PDOP/HDOP/VDOP.
std::optional<Dops> DopsOf(const Fit& fit, const Eigen::Matrix3d& enu_from_ecef) {
  const Eigen::MatrixXd ddt = fit.layout.d * fit.layout.d.transpose();
  const Eigen::MatrixXd ddt_inv =
      ddt.llt().solve(Eigen::MatrixXd::Identity(ddt.rows(), ddt.cols()));
  const Eigen::Matrix3d n = fit.h.transpose() * ddt_inv * fit.h;
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(n);
  if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-14)) return std::nullopt;
  const Eigen::Matrix3d q =
      enu_from_ecef * ldlt.solve(Eigen::Matrix3d::Identity()) * enu_from_ecef.transpose();
  Dops d;
  d.pdop = std::sqrt(q.trace());
  d.gdop = d.pdop;
  d.hdop = std::sqrt(q(0, 0) + q(1, 1));
  d.vdop = std::sqrt(q(2, 2));
  return d;
}

// Baarda's w-test for a fault in the single difference of each satellite (Baarda 1968;
// Teunissen 2006, Testing Theory, ch. 4): the fault direction in DD space is c = D e_s, the
// column of D of that satellite (for a non-reference satellite the unit vector of its DD, for
// a reference minus the ones of all DDs of its constellation), and
//   w_s = c^T Sigma^-1 v / sqrt(c^T Sigma^-1 Q_v Sigma^-1 c),  Q_v = Sigma - H N^-1 H^T,
//   b_s = c^T Sigma^-1 v / (c^T Sigma^-1 Q_v Sigma^-1 c)  (the estimated fault).
// Testing single differences rather than DDs makes the test independent of the choice of the
// reference and lets a faulty reference be found.
struct WTest {
  int candidate = -1;
  double w = 0.0;
  double bias_m = 0.0;
};

Eigen::MatrixXd ResidualPrecision(const Fit& fit) {
  // Sigma^-1 Q_v Sigma^-1 = Sigma^-1 - Sigma^-1 H N^-1 H^T Sigma^-1.
  const Eigen::MatrixXd sih = fit.cov_inv * fit.h;
  return fit.cov_inv - sih * fit.normal_inv * sih.transpose();
}

std::vector<WTest> SatelliteWTests(const Fit& fit) {
  const Eigen::MatrixXd m = ResidualPrecision(fit);
  const Eigen::VectorXd u = fit.cov_inv * fit.v;
  std::vector<WTest> out;
  for (int j = 0; j < static_cast<int>(fit.layout.sd.size()); ++j) {
    const Eigen::VectorXd c = fit.layout.d.col(j);
    const double den = c.dot(m * c);
    // A satellite whose fault the baseline absorbs entirely is untestable.
    if (!(den > 1e-9 * c.dot(fit.cov_inv * c))) continue;
    const double num = c.dot(u);
    out.push_back({fit.layout.sd[j], num / std::sqrt(den), num / den});
  }
  return out;
}

}  // namespace

std::string_view ToString(DdReferenceChoice choice) {
  switch (choice) {
    case DdReferenceChoice::kHighestElevation:
      return "highest-elevation";
    case DdReferenceChoice::kBestCn0:
      return "best-cn0";
  }
  return "highest-elevation";
}

std::optional<DdReferenceChoice> DdReferenceChoiceFromString(std::string_view name) {
  if (name == "highest-elevation") return DdReferenceChoice::kHighestElevation;
  if (name == "best-cn0") return DdReferenceChoice::kBestCn0;
  return std::nullopt;
}

std::string_view ToString(DdStatus status) {
  switch (status) {
    case DdStatus::kConverged:
      return "converged";
    case DdStatus::kFaultNotIsolated:
      return "fault-not-isolated";
    case DdStatus::kTooFewDoubleDifferences:
      return "too-few-double-differences";
    case DdStatus::kSingularGeometry:
      return "singular-geometry";
    case DdStatus::kDiverged:
      return "diverged";
    case DdStatus::kInvalidInput:
      return "invalid-input";
    case DdStatus::kNoBaseEpoch:
      return "no-base-epoch";
  }
  return "?";
}

std::string_view ToString(DdSatelliteUse use) {
  switch (use) {
    case DdSatelliteUse::kUsed:
      return "used";
    case DdSatelliteUse::kReference:
      return "reference";
    case DdSatelliteUse::kSystemDisabled:
      return "system-disabled";
    case DdSatelliteUse::kNotCommon:
      return "not-common";
    case DdSatelliteUse::kInvalidMeasurement:
      return "invalid-measurement";
    case DdSatelliteUse::kNoEphemeris:
      return "no-ephemeris";
    case DdSatelliteUse::kElevationMask:
      return "elevation-mask";
    case DdSatelliteUse::kSnrMask:
      return "snr-mask";
    case DdSatelliteUse::kAloneInConstellation:
      return "alone-in-constellation";
    case DdSatelliteUse::kExcludedByConsistencyCheck:
      return "excluded-consistency-check";
  }
  return "?";
}

std::string_view ToString(DdConstellationUse use) {
  switch (use) {
    case DdConstellationUse::kUsed:
      return "used";
    case DdConstellationUse::kNoCommonSatellite:
      return "no-common-satellite";
    case DdConstellationUse::kOneCommonSatellite:
      return "one-common-satellite";
    case DdConstellationUse::kExcludedToOne:
      return "excluded-to-one";
  }
  return "?";
}

WeightingOptions DefaultDdWeighting() {
  WeightingOptions w;
  w.model = WeightingModel::kElevation;
  w.elevation.add_model_errors = false;
  return w;
}

std::string DdOptions::Validate() const {
  if (!(elevation_mask_rad >= 0.0 && elevation_mask_rad < kPi / 2)) {
    return "DdOptions::elevation_mask_rad = " + std::to_string(elevation_mask_rad) +
           ", must be in [0, pi/2)";
  }
  if (!(snr_mask_dbhz >= 0.0 && snr_mask_dbhz < 100.0)) {
    return "DdOptions::snr_mask_dbhz = " + std::to_string(snr_mask_dbhz) + ", must be in [0, 100)";
  }
  if (std::none_of(systems.begin(), systems.end(), [](bool b) { return b; })) {
    return "DdOptions::systems: no constellation enabled";
  }
  if (!(max_epoch_offset_s >= 0.0 && max_epoch_offset_s < 60.0)) {
    return "DdOptions::max_epoch_offset_s = " + std::to_string(max_epoch_offset_s) +
           ", must be in [0, 60)";
  }
  if (!(max_iterations >= 1 && convergence_m > 0.0)) {
    return "DdOptions::max_iterations must be >= 1 and convergence_m > 0";
  }
  if (!(false_alarm_probability > 0.0 && false_alarm_probability < 0.5)) {
    return "DdOptions::false_alarm_probability = " + std::to_string(false_alarm_probability) +
           ", must be in (0, 0.5)";
  }
  if (!(max_exclusions >= 0 && min_dds >= 4 && min_redundancy >= 1 && max_pdop > 0.0)) {
    return "DdOptions: need max_exclusions >= 0, min_dds >= 4, min_redundancy >= 1, "
           "max_pdop > 0";
  }
  if (const std::string e = ephemeris.Validate(); !e.empty()) return e;
  return weighting.Validate();
}

std::string DdBatchOptions::Validate() const { return rover_spp.Validate(); }

Eigen::MatrixXd DoubleDifferenceOperator(int num_satellites, int reference_index) {
  assert(num_satellites >= 2 && reference_index >= 0 && reference_index < num_satellites);
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(num_satellites - 1, num_satellites);
  for (int j = 0, k = 0; j < num_satellites; ++j) {
    if (j == reference_index) continue;
    d(k, j) = 1.0;
    d(k, reference_index) = -1.0;
    ++k;
  }
  return d;
}

DoubleDifferenceSolver::DoubleDifferenceSolver(const DdOptions& options) : options_(options) {
  assert(options_.Validate().empty());
  constexpr int kMaxTabulatedDof = 64;
  chi2_thresholds_.resize(kMaxTabulatedDof + 1, 0.0);
  for (int dof = 1; dof <= kMaxTabulatedDof; ++dof) {
    chi2_thresholds_[dof] = ChiSquareQuantile(1.0 - options_.false_alarm_probability, dof);
  }
}

double DoubleDifferenceSolver::Chi2Threshold(int dof) const {
  if (dof <= 0) return 0.0;
  if (dof < static_cast<int>(chi2_thresholds_.size())) return chi2_thresholds_[dof];
  return ChiSquareQuantile(1.0 - options_.false_alarm_probability, dof);
}

namespace {

// The work of one epoch, in the order Solve runs it.
class EpochSolve {
 public:
  EpochSolve(const DdOptions& options,
             const NavData& nav,
             const DdReceiverEpoch& rover,
             const DdReceiverEpoch& base,
             const std::function<double(int)>& chi2_threshold)
      : options_(options),
        nav_(nav),
        rover_(rover),
        base_(base),
        chi2_threshold_(chi2_threshold),
        modeller_(options, nav) {}

  DdSolution Run() {
    sol_.time = rover_.rx_time;
    sol_.base_pos_ecef = base_.rx_pos_ecef;
    if (const std::string e = CheckInput(); !e.empty()) {
      sol_.status = DdStatus::kInvalidInput;
      sol_.error = e;
      return sol_;
    }
    base_site_ = Site::At(base_.rx_pos_ecef);
    SelectCandidates();
    const FitRunner runner(options_, modeller_, rover_.rx_time, cands_);
    Fit fit = runner.Run(rover_.rx_pos_ecef);
    if (options_.consistency_check) ConsistencyCheck(runner, fit);
    Report(fit);
    sol_.status = fit.status;
    sol_.iterations = fit.iterations;
    if (HasBaseline(sol_.status)) Finish(runner, fit);
    return sol_;
  }

  // Solve's model linearised at rover_pos_ecef (LineariseDoubleDifferences).
  DdLinearisation Linearise(const Eigen::Vector3d& rover_pos_ecef) {
    DdLinearisation out;
    if (std::string e = CheckInput(); !e.empty()) {
      out.error = std::move(e);
      return out;
    }
    base_site_ = Site::At(base_.rx_pos_ecef);
    SelectCandidates();
    const FitRunner runner(options_, modeller_, rover_.rx_time, cands_);
    const Fit fit = runner.At(rover_pos_ecef);
    if (fit.status != DdStatus::kConverged) return out;
    for (int k = 0; k < fit.layout.NumDds(); ++k) {
      out.dds.emplace_back(cands_[fit.layout.dd_sat[k]].sat, cands_[fit.layout.dd_ref[k]].sat);
    }
    out.h = fit.h;
    out.residual_m = fit.v;
    return out;
  }

 private:
  // "" or what is wrong with the epoch's input. Fills by_sat_.
  std::string CheckInput() {
    if (!NearEarthSurface(base_.rx_pos_ecef)) {
      return "base position " + FormatEcef(base_.rx_pos_ecef) +
             " m is not near the Earth's surface (|r| must be in 6000..10000 km)";
    }
    if (!NearEarthSurface(rover_.rx_pos_ecef)) {
      return "rover a-priori position " + FormatEcef(rover_.rx_pos_ecef) +
             " m is not near the Earth's surface (|r| must be in 6000..10000 km)";
    }
    const double epoch_offset_s = std::abs(rover_.rx_time - base_.rx_time);
    if (!(epoch_offset_s <= options_.max_epoch_offset_s)) {
      return "rover and base time tags differ by " + std::to_string(epoch_offset_s) +
             " s, more than max_epoch_offset_s = " + std::to_string(options_.max_epoch_offset_s) +
             " s";
    }
    for (const CodeMeasurement& m : rover_.measurements) {
      auto& slot = by_sat_[m.sat].first;
      if (slot) return "rover: " + m.sat.ToString() + " measured twice in one epoch";
      slot = &m;
    }
    for (const CodeMeasurement& m : base_.measurements) {
      auto& slot = by_sat_[m.sat].second;
      if (slot) return "base: " + m.sat.ToString() + " measured twice in one epoch";
      slot = &m;
    }
    return "";
  }

  bool BelowSnrMask(const CodeMeasurement& m) const {
    return options_.snr_mask_dbhz > 0.0 && m.cn0_dbhz && *m.cn0_dbhz < options_.snr_mask_dbhz;
  }

  // Pseudorange variance of one receiver's measurement under the weighting model.
  double Variance(const SatId& sat, const ReceiverModel& m, const CodeMeasurement& meas) const {
    MeasurementQuality q;
    q.constellation = sat.constellation;
    q.elevation_rad = m.azel.elevation_rad;
    q.cn0_dbhz = meas.cn0_dbhz;
    q.sat_accuracy_m = m.sat_accuracy_m;
    q.iono_correction_m = m.iono_m;
    const double s = PseudorangeSigma_m(options_.weighting, q);
    return s * s;
  }

  // A report per satellite either receiver measured, and a candidate per satellite usable at
  // both (common, valid, with an ephemeris, above the masks at both receivers).
  void SelectCandidates() {
    const Site rover_site = Site::At(rover_.rx_pos_ecef);
    for (const auto& [sat_key, pair] : by_sat_) {
      const SatId sat = sat_key;
      const CodeMeasurement* rm = pair.first;
      const CodeMeasurement* bm = pair.second;
      DdSatelliteReport& r = sol_.satellites.emplace_back();
      r.sat = sat;
      r.at_rover = rm != nullptr;
      r.at_base = bm != nullptr;
      if (rm) r.rover_cn0_dbhz = rm->cn0_dbhz;
      if (bm) r.base_cn0_dbhz = bm->cn0_dbhz;
      if (!options_.systems[Index(sat.constellation)]) {
        r.use = DdSatelliteUse::kSystemDisabled;
        continue;
      }
      observed_[Index(sat.constellation)] = true;
      if (!rm || !bm) {
        r.use = DdSatelliteUse::kNotCommon;
        continue;
      }
      if (!(std::isfinite(rm->pseudorange_m) && rm->pseudorange_m > 0.0 &&
            std::isfinite(bm->pseudorange_m) && bm->pseudorange_m > 0.0)) {
        r.use = DdSatelliteUse::kInvalidMeasurement;
        continue;
      }
      if (BelowSnrMask(*rm) || BelowSnrMask(*bm)) {
        r.use = DdSatelliteUse::kSnrMask;
        continue;
      }
      Candidate c;
      c.sat = sat;
      c.report = sol_.satellites.size() - 1;
      c.rover_pseudorange_m = rm->pseudorange_m;
      c.base_pseudorange_m = bm->pseudorange_m;
      c.iono_scale = IonoScale(nav_, sat, rm->code);
      const std::optional<ReceiverModel> at_base =
          modeller_.At(sat, c.base_pseudorange_m, c.iono_scale, base_.rx_time, base_site_);
      const std::optional<ReceiverModel> at_rover =
          modeller_.At(sat, c.rover_pseudorange_m, c.iono_scale, rover_.rx_time, rover_site);
      if (!at_base || !at_rover) {
        r.use = DdSatelliteUse::kNoEphemeris;
        continue;
      }
      r.base_azel = at_base->azel;
      r.rover_azel = at_rover->azel;
      c.base = *at_base;
      c.min_elevation_rad = std::min(at_base->azel.elevation_rad, at_rover->azel.elevation_rad);
      if (c.min_elevation_rad < options_.elevation_mask_rad) {
        r.use = DdSatelliteUse::kElevationMask;
        continue;
      }
      if (rm->cn0_dbhz && bm->cn0_dbhz) c.min_cn0_dbhz = std::min(*rm->cn0_dbhz, *bm->cn0_dbhz);
      // Single-difference variance: the two receivers' errors are independent.
      c.sd_variance_m2 = Variance(sat, *at_rover, *rm) + Variance(sat, *at_base, *bm);
      r.sd_sigma_m = std::sqrt(c.sd_variance_m2);
      r.use = DdSatelliteUse::kUsed;
      cands_.push_back(c);
    }
  }

  // The satellite to exclude: the largest |w|; equal statistics (a constellation of two
  // satellites, whose one DD's fault may sit on either) go to the non-reference satellite.
  std::optional<WTest> WorstSatellite(const Fit& fit) const {
    const auto is_ref = [&](int i) {
      return fit.layout.reference[Index(cands_[i].sat.constellation)] == i;
    };
    std::optional<WTest> worst;
    for (const WTest& t : SatelliteWTests(fit)) {
      if (!worst) {
        worst = t;
        continue;
      }
      const double a = std::abs(t.w), b = std::abs(worst->w);
      if (a > b * (1.0 + 1e-9) ||
          (a >= b * (1.0 - 1e-9) && is_ref(worst->candidate) && !is_ref(t.candidate))) {
        worst = t;
      }
    }
    return worst;
  }

  // Consistency check (Zhang, Wen & Hsu 2018, the second layer of their double-layer check)
  // with the iterative exclusion of Hsu et al. (2017): global chi-square test, then exclusion
  // of the satellite with the largest normalised residual, while the redundancy allows.
  void ConsistencyCheck(const FitRunner& runner, Fit& fit) {
    while (fit.status == DdStatus::kConverged) {
      const int n = fit.layout.NumDds();
      const int dof = n - 3;
      if (dof < 1) return;  // no redundancy: nothing to test
      const double threshold = chi2_threshold_(dof);
      if (fit.chi2 <= threshold) return;
      const bool can_exclude = static_cast<int>(sol_.excluded.size()) < options_.max_exclusions &&
                               n - 1 >= options_.min_dds && n - 1 - 3 >= options_.min_redundancy;
      const std::optional<WTest> worst = can_exclude ? WorstSatellite(fit) : std::nullopt;
      if (!worst) {
        fit.status = DdStatus::kFaultNotIsolated;
        return;
      }
      Candidate& bad = cands_[worst->candidate];
      DdExclusion ex;
      ex.sat = bad.sat;
      ex.reference = cands_[fit.layout.reference[Index(bad.sat.constellation)]].sat;
      ex.normalized_residual = std::abs(worst->w);
      ex.estimated_bias_m = worst->bias_m;
      ex.chi2_statistic = fit.chi2;
      ex.chi2_threshold = threshold;
      bad.active = false;
      Fit next = runner.Run(fit.rover_pos_ecef);
      const std::optional<Dops> next_dops = next.status == DdStatus::kConverged
                                                ? DopsOf(next, base_site_.enu_from_ecef)
                                                : std::nullopt;
      if (!next_dops || !(next_dops->pdop <= options_.max_pdop)) {
        bad.active = true;  // keep the last solution rather than none
        fit.status = DdStatus::kFaultNotIsolated;
        return;
      }
      sol_.excluded.push_back(ex);
      fit = std::move(next);
    }
  }

  // Satellite and constellation reports (also when there is no baseline: they say why).
  void Report(const Fit& fit) {
    const Layout& layout = fit.layout;
    for (std::size_t i = 0; i < cands_.size(); ++i) {
      const Candidate& c = cands_[i];
      DdSatelliteUse& use = sol_.satellites[c.report].use;
      if (!c.active) {
        use = DdSatelliteUse::kExcludedByConsistencyCheck;
      } else if (layout.reference[Index(c.sat.constellation)] == static_cast<int>(i)) {
        use = DdSatelliteUse::kReference;
      } else if (layout.active[Index(c.sat.constellation)] < 2) {
        use = DdSatelliteUse::kAloneInConstellation;
      } else {
        use = DdSatelliteUse::kUsed;
      }
    }
    for (Constellation c : kAllConstellations) {
      if (!observed_[Index(c)]) continue;
      DdConstellationReport rep;
      rep.constellation = c;
      rep.common_satellites =
          static_cast<int>(std::count_if(cands_.begin(), cands_.end(), [c](const Candidate& k) {
            return k.sat.constellation == c;
          }));
      if (layout.reference[Index(c)] >= 0) rep.reference = cands_[layout.reference[Index(c)]].sat;
      rep.num_dds =
          static_cast<int>(std::count_if(layout.dd_sat.begin(), layout.dd_sat.end(), [&](int i) {
            return cands_[i].sat.constellation == c;
          }));
      if (rep.common_satellites == 0) {
        rep.use = DdConstellationUse::kNoCommonSatellite;
      } else if (rep.common_satellites == 1) {
        rep.use = DdConstellationUse::kOneCommonSatellite;
      } else if (rep.num_dds == 0) {
        rep.use = DdConstellationUse::kExcludedToOne;
      } else {
        rep.use = DdConstellationUse::kUsed;
      }
      sol_.constellations.push_back(rep);
    }
  }

  // Baseline, covariances, DOPs, the DD list and the excluded satellites' final residuals.
  void Finish(const FitRunner& runner, const Fit& fit) {
    const Layout& layout = fit.layout;
    const Eigen::Matrix3d& enu_from_ecef = base_site_.enu_from_ecef;
    sol_.rover_pos_ecef = fit.rover_pos_ecef;
    sol_.baseline_ecef = fit.rover_pos_ecef - base_.rx_pos_ecef;
    sol_.baseline_enu = enu_from_ecef * sol_.baseline_ecef;
    sol_.baseline_cov_ecef = fit.normal_inv;
    sol_.baseline_cov_enu = enu_from_ecef * fit.normal_inv * enu_from_ecef.transpose();
    if (const std::optional<Dops> d = DopsOf(fit, enu_from_ecef)) sol_.dops = *d;
    sol_.dd_cov_m2 = layout.cov;
    sol_.redundancy = layout.NumDds() - 3;
    sol_.chi2_statistic = fit.chi2;
    sol_.chi2_threshold = chi2_threshold_(sol_.redundancy);

    // Normalised residuals of the DDs themselves: w_k = (Sigma^-1 v)_k / sqrt(M_kk).
    const Eigen::MatrixXd m = ResidualPrecision(fit);
    const Eigen::VectorXd u = fit.cov_inv * fit.v;
    for (int k = 0; k < layout.NumDds(); ++k) {
      const Candidate& s = cands_[layout.dd_sat[k]];
      const Candidate& r = cands_[layout.dd_ref[k]];
      DoubleDifference dd;
      dd.constellation = s.sat.constellation;
      dd.sat = s.sat;
      dd.reference = r.sat;
      dd.dd_m = (s.rover_pseudorange_m - s.base_pseudorange_m) -
                (r.rover_pseudorange_m - r.base_pseudorange_m);
      dd.residual_m = fit.v[k];
      dd.sigma_m = std::sqrt(layout.cov(k, k));
      dd.normalized_residual = m(k, k) > 0.0 ? u[k] / std::sqrt(m(k, k)) : 0.0;
      dd.elevation_rad = fit.rover.at(layout.dd_sat[k]).azel.elevation_rad;
      dd.reference_elevation_rad = fit.rover.at(layout.dd_ref[k]).azel.elevation_rad;
      sol_.dds.push_back(dd);
    }
    for (const auto& [i, model] : fit.rover)
      sol_.satellites[cands_[i].report].rover_azel = model.azel;

    // Excluded satellites against the final reference of their constellation, at the final
    // baseline: the residual shows the fault.
    const Site final_site = Site::At(fit.rover_pos_ecef);
    for (DdExclusion& ex : sol_.excluded) {
      const int ref = layout.reference[Index(ex.sat.constellation)];
      if (ref < 0) continue;
      const auto it = std::find_if(
          cands_.begin(), cands_.end(), [&](const Candidate& c) { return c.sat == ex.sat; });
      const int i = static_cast<int>(it - cands_.begin());
      const std::optional<ReceiverModel> m_sat = runner.RoverModel(i, final_site);
      if (!m_sat) continue;
      ex.final_residual_m =
          runner.SdResidual(i, *m_sat) - runner.SdResidual(ref, fit.rover.at(ref));
    }
  }

  const DdOptions& options_;
  const NavData& nav_;
  const DdReceiverEpoch& rover_;
  const DdReceiverEpoch& base_;
  const std::function<double(int)>& chi2_threshold_;
  const Modeller modeller_;
  Site base_site_;
  std::map<SatId, std::pair<const CodeMeasurement*, const CodeMeasurement*>> by_sat_;
  std::array<bool, kNumConstellations> observed_{};
  std::vector<Candidate> cands_;
  DdSolution sol_;
};

}  // namespace

DdSolution DoubleDifferenceSolver::Solve(const DdReceiverEpoch& rover,
                                         const DdReceiverEpoch& base,
                                         const NavData& nav) const {
  const std::function<double(int)> threshold = [this](int dof) { return Chi2Threshold(dof); };
  return EpochSolve(options_, nav, rover, base, threshold).Run();
}

DdLinearisation LineariseDoubleDifferences(const DoubleDifferenceSolver& solver,
                                           const DdReceiverEpoch& rover,
                                           const DdReceiverEpoch& base,
                                           const NavData& nav,
                                           const Eigen::Vector3d& rover_pos_ecef) {
  const std::function<double(int)> no_test = [](int) { return 0.0; };
  return EpochSolve(solver.options(), nav, rover, base, no_test).Linearise(rover_pos_ecef);
}

std::vector<DdSolution> SolveDoubleDifferenceObservations(const DoubleDifferenceSolver& solver,
                                                          const DdBatchOptions& batch,
                                                          const ObsData& rover_obs,
                                                          const ObsData& base_obs,
                                                          const Eigen::Vector3d& base_pos_ecef,
                                                          const NavData& nav) {
  assert(batch.Validate().empty());
  const SppSolver spp(batch.rover_spp);
  // Base epochs by time tag.
  std::vector<const ObsEpoch*> base_epochs;
  for (const ObsEpoch& e : base_obs.epochs) {
    if (e.IsObservation() && e.has_time) base_epochs.push_back(&e);
  }
  std::stable_sort(base_epochs.begin(),
                   base_epochs.end(),
                   [](const ObsEpoch* a, const ObsEpoch* b) { return a->time < b->time; });
  const auto nearest_base = [&](const GpsTime& t) -> const ObsEpoch* {
    const auto it = std::lower_bound(
        base_epochs.begin(), base_epochs.end(), t, [](const ObsEpoch* e, const GpsTime& time) {
          return e->time < time;
        });
    const ObsEpoch* best = nullptr;
    double best_dt = std::numeric_limits<double>::infinity();
    for (auto j = it == base_epochs.begin() ? it : it - 1; j != base_epochs.end() && j <= it; ++j) {
      const double dt = std::abs((*j)->time - t);
      if (dt < best_dt) {
        best_dt = dt;
        best = *j;
      }
    }
    return best_dt <= solver.options().max_epoch_offset_s ? best : nullptr;
  };

  std::vector<DdSolution> out;
  std::optional<Eigen::Vector3d> previous;
  for (const ObsEpoch& epoch : rover_obs.epochs) {
    if (!epoch.IsObservation() || !epoch.has_time) continue;
    const ObsEpoch* base_epoch = nearest_base(epoch.time);
    if (!base_epoch) {
      DdSolution none;
      none.status = DdStatus::kNoBaseEpoch;
      none.time = epoch.time;
      none.base_pos_ecef = base_pos_ecef;
      out.push_back(std::move(none));
      continue;
    }
    const std::vector<CodeMeasurement> rover_meas =
        ExtractCodeMeasurements(rover_obs.header, epoch, batch.preferences);
    const std::vector<CodeMeasurement> base_meas =
        ExtractCodeMeasurements(base_obs.header, *base_epoch, batch.preferences);
    std::optional<Eigen::Vector3d> apriori = previous;
    if (!apriori) apriori = rover_obs.header.approx_pos_ecef;
    const SppSolution s = spp.Solve(epoch.time, rover_meas, nav, apriori);
    if (HasPosition(s.status)) apriori = s.rx_pos_ecef;
    if (!apriori) {
      DdSolution none;
      none.status = DdStatus::kInvalidInput;
      none.error = "no a-priori rover position: SPP failed (" + std::string(ToString(s.status)) +
                   ") and the rover header has no approximate position";
      none.time = epoch.time;
      none.base_pos_ecef = base_pos_ecef;
      out.push_back(std::move(none));
      continue;
    }
    DdSolution sol = solver.Solve(
        {epoch.time, rover_meas, *apriori}, {base_epoch->time, base_meas, base_pos_ecef}, nav);
    if (HasBaseline(sol.status)) previous = sol.rover_pos_ecef;
    out.push_back(std::move(sol));
  }
  return out;
}

}  // namespace canyon::gnss
