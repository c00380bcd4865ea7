// Single-point positioning from pseudoranges: least squares (LS), weighted least squares (WLS)
// and WLS with fault detection and exclusion (FDE), one receiver clock offset per
// constellation.
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/ephemeris.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/measurement.h"
#include "canyon/gnss/observation.h"
#include "canyon/gnss/orbit.h"
#include "canyon/gnss/sat_id.h"
#include "canyon/gnss/time.h"
#include "canyon/gnss/velocity.h"
#include "canyon/gnss/weighting.h"

namespace canyon::gnss {

enum class SppMethod { kLs, kWls, kWlsFde };
std::string_view ToString(SppMethod method);  // "ls", "wls", "wls-fde"
std::optional<SppMethod> SppMethodFromString(std::string_view name);

struct SppOptions {
  SppMethod method = SppMethod::kWlsFde;
  // kLs ignores it and weights every measurement alike (sigma0_m).
  WeightingOptions weighting;
  // Elevation and C/N0 masks ("ESF" in Wen et al. 2018 uses 20 deg and 45 dB-Hz).
  // A measurement without C/N0 passes the C/N0 mask.
  double elevation_mask_rad = 15.0 * kDegToRad;
  double snr_mask_dbhz = 0.0;  // 0: off
  // Constellations used (indexed by Index(Constellation)); SBAS and NavIC off by default.
  std::array<bool, kNumConstellations> systems = {true, true, true, true, true, false, false};
  // QZSS time is steered to GPST (IS-QZSS-PNT 3.2): one clock for both unless false.
  bool qzss_shares_gps_clock = true;
  bool ionosphere_correction = true;   // Klobuchar (GPS parameters; BeiDou's for BeiDou)
  bool troposphere_correction = true;  // Saastamoinen, standard atmosphere
  EphemerisSelectionOptions ephemeris;
  // Velocity and clock drift from the Doppler of the position's satellites, once the position
  // is solved (velocity.h); epochs without Doppler carry no velocity.
  VelocityOptions velocity;

  // Gauss-Newton iteration.
  int max_iterations = 15;
  double convergence_m = 1e-4;

  // FDE (kWlsFde): the global test sum((v_i / sigma_i)^2) against the chi-square quantile at
  // 1 - false_alarm_probability with n - m degrees of freedom; while it fails, the measurement
  // with the largest standardized residual (w-test, Baarda 1968) is excluded and the solution
  // recomputed (iterative multiple exclusion, Hsu et al. 2017), until the test passes, the
  // redundancy would drop below fde_min_redundancy, fde_max_exclusions is reached, or the
  // geometry after exclusion exceeds fde_max_pdop.
  double fde_false_alarm_probability = 1e-3;
  int fde_max_exclusions = 12;
  int fde_min_redundancy = 1;
  double fde_max_pdop = 10.0;

  // "" or a message naming the first invalid member.
  std::string Validate() const;
};

enum class SppStatus {
  kConverged,         // solved; for kWlsFde the global test passed
  kFaultNotIsolated,  // kWlsFde: solved, but the test still fails after the allowed exclusions
  kTooFewSatellites,  // fewer usable measurements than unknowns
  kSingularGeometry,  // the normal matrix could not be inverted
  kDiverged,          // no convergence within max_iterations
};
std::string_view ToString(SppStatus status);
// True when the solution carries a position (kConverged or kFaultNotIsolated).
inline bool HasPosition(SppStatus s) {
  return s == SppStatus::kConverged || s == SppStatus::kFaultNotIsolated;
}

// Why a measurement did not enter the final solution.
enum class MeasurementUse {
  kUsed,
  kSystemDisabled,
  kNoEphemeris,
  kElevationMask,
  kSnrMask,
  kExcludedByFde,
};
std::string_view ToString(MeasurementUse use);

struct SatelliteResult {
  SatId sat;
  ObsCode code;
  MeasurementUse use = MeasurementUse::kUsed;
  AzEl azel;
  std::optional<double> cn0_dbhz;
  double pseudorange_m = 0.0;
  double residual_m = 0.0;  // measured - modelled at the final solution
  double sigma_m = 0.0;
  double iono_m = 0.0;  // applied corrections
  double tropo_m = 0.0;
  // The satellite as the solution modelled it, once it had an ephemeris (use is not
  // kSystemDisabled, kSnrMask or kNoEphemeris): at emission, in the ECEF frame at emission.
  Eigen::Vector3d sat_pos_ecef = Eigen::Vector3d::Zero();
  Eigen::Vector3d sat_vel_ecef = Eigen::Vector3d::Zero();
  double sat_clock_m = 0.0;          // c * dt_sv, relativistic term included
  double sat_clock_drift_mps = 0.0;  // c * d(dt_sv)/dt
  double group_delay_m = 0.0;        // c * TGD / BGD of the code
  double sat_accuracy_m = 0.0;       // broadcast URA / SISA
  int clock_group = 0;               // constellation index of the receiver clock it shares
  double wavelength_m = 0.0;         // of the carrier, 0 when unknown
  std::optional<double> doppler_hz;  // as measured
  std::optional<double> range_rate_residual_mps;  // at the velocity solution, when estimated
  bool HasSatellite() const {
    return use == MeasurementUse::kUsed || use == MeasurementUse::kElevationMask ||
           use == MeasurementUse::kExcludedByFde;
  }
};

struct Dops {
  double gdop = 0.0, pdop = 0.0, hdop = 0.0, vdop = 0.0;
};

// The integrity check of an aided solution (sdm, sdm-ne-wls, sdm-fgo: aiding/aided_solver.h,
// fusion/sdm_graph.h) against the robust fix it started from.
enum class Integrity {
  kNotChecked,  // a plain solution (ls, wls, wls-fde, fgo)
  kPassed,      // within the robust fix's protection level
  kFellBack,    // outside it (or its own test failed): the solution is the robust fix
};
std::string_view ToString(Integrity integrity);  // "not-checked", "passed", "fell-back"

struct SppSolution {
  SppStatus status = SppStatus::kTooFewSatellites;
  GpsTime time;  // receiver time tag of the epoch
  Eigen::Vector3d rx_pos_ecef = Eigen::Vector3d::Zero();
  // Receiver clock offset per constellation (c * dt, m); absent for unused constellations.
  std::array<std::optional<double>, kNumConstellations> rx_clock_bias_m;
  // Position covariance (ECEF, m^2) from the weighted normal matrix.
  Eigen::Matrix3d pos_cov_ecef = Eigen::Matrix3d::Zero();
  Dops dops;
  std::vector<SatId> used;
  std::vector<SatId> excluded;              // by FDE, in the order of exclusion
  std::vector<SatelliteResult> satellites;  // every measurement offered, with its use
  int iterations = 0;
  // Global consistency test of the final solution (computed for every method).
  double chi2_statistic = 0.0;
  double chi2_threshold = 0.0;
  int redundancy = 0;  // n - m
  // Doppler velocity at the solution's position (SppOptions::velocity).
  VelocitySolution velocity;
  Integrity integrity = Integrity::kNotChecked;

  Eigen::Matrix3d PosCovEnu() const;  // ENU covariance at the solution
  Eigen::Matrix3d VelCovEnu() const;  // ENU covariance of the velocity ((m/s)^2)
};

// A horizontal protection level of a solution (m): k_h times the major semi-axis of its
// horizontal covariance, scaled by the a-posteriori variance factor sqrt(chi2 / redundancy)
// when that exceeds 1, so that a fix whose residuals are inconsistent (NLOS) protects a wider
// area (RTCA DO-229 uses k_h = 6.18 for the horizontal in en-route non-precision approach;
// the variance factor as in Baarda's testing theory). At least min_m.
double HorizontalProtectionLevel_m(const SppSolution& solution, double k_h, double min_m);

// The Doppler observations of a solution's satellites that entered the position (kUsed) or
// were excluded from it by FDE (kExcludedByFde), with their range-rate sigmas:
// velocity.doppler_sigma_mps times the satellite's pseudorange sigma over that of a zenith
// satellite at the C/N0 threshold (the weighting model's shape, applied to the Doppler).
std::vector<DopplerObservation> DopplerObservationsOf(std::span<const SatelliteResult> satellites,
                                                      const SppOptions& options);
// The range-rate sigma DopplerObservationsOf gives one satellite (m/s).
double DopplerSigma_mps(const SatelliteResult& satellite, const SppOptions& options);

// Solves epoch after epoch with the same options. Keeps no state between epochs: the caller
// passes the previous position as a starting point if it has one.
class SppSolver {
 public:
  // options must be valid (assert); check SppOptions::Validate() on user input first.
  explicit SppSolver(const SppOptions& options);

  // rx_time: the receiver's time tag; initial_pos_ecef: a starting point (the Earth's centre
  // when absent; convergence does not depend on it for GNSS geometry).
  SppSolution Solve(const GpsTime& rx_time,
                    std::span<const CodeMeasurement> measurements,
                    const NavData& nav,
                    const std::optional<Eigen::Vector3d>& initial_pos_ecef = std::nullopt) const;

  // Every measurement modelled at a given receiver position and clocks (m, one per
  // constellation index; those of unused constellations are ignored): the satellite terms,
  // masks (use kUsed, kElevationMask, or why it cannot enter), azimuth and elevation,
  // corrections, sigma and residual, as Solve's final pass computes them. No estimation, no
  // FDE: for estimators that model the measurements themselves (fusion's factor graphs).
  std::vector<SatelliteResult> ModelAt(
      const GpsTime& rx_time,
      std::span<const CodeMeasurement> measurements,
      const NavData& nav,
      const Eigen::Vector3d& rx_pos_ecef,
      const std::array<double, kNumConstellations>& rx_clock_bias_m) const;

  const SppOptions& options() const { return options_; }

 private:
  double Chi2Threshold(int dof) const;

  SppOptions options_;
  std::vector<double> chi2_thresholds_;  // by degrees of freedom
};

// Solves every observation epoch (flags 0 and 1) of a file in order, each starting from the
// previous solution (or the header's approximate position). `progress`, when set, is called
// with (epochs done, epochs total) after each epoch.
std::vector<SppSolution> SolveObservations(
    const SppSolver& solver,
    const ObsData& obs,
    const NavData& nav,
    const SignalPreferences& preferences,
    const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace canyon::gnss
