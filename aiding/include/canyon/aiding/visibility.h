// Observed satellite visibility: what an epoch's measurements say about which satellites the
// receiver sees directly. Shadow matching (shadow_matching.h) compares it with the visibility a
// city model predicts at candidate positions.
//
// The observation of one satellite is a probability that its signal arrives by line of sight
// (LOS), from its C/N0: strong signals are almost always direct, weak ones reflected or
// diffracted (NLOS). Wang, Groves & Ziebart (J. Navigation 68(3), 2015) score
// shadow matching with such a probability instead of a tracked / not-tracked flag; the
// thresholds here default to the C/N0 a u-blox F9P recorded in Hong Kong (TST) for satellites
// the PolyU model predicts LOS (mean 42.4 dB-Hz) and NLOS (mean 26.6 dB-Hz), see docs/aiding.md.
#pragma once

#include <array>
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
#include "canyon/gnss/orbit.h"
#include "canyon/gnss/sat_id.h"
#include "canyon/gnss/time.h"

namespace canyon::aiding {

// Shape of the C/N0 -> P(LOS) curve between the NLOS and LOS levels.
enum class LosProbabilityModel {
  // P = 0 at or below nlos_cn0_dbhz, 1 at or above los_cn0_dbhz, linear in between (the
  // two-threshold scheme of Wang et al. 2013, NAVIGATION 60(3), and 2015).
  kPiecewiseLinear,
  // P = 1 / (1 + exp(-(C - mid) / s)), mid the mean of the two levels and s chosen so that
  // P = 0.9 at los_cn0_dbhz and 0.1 at nlos_cn0_dbhz: s = (los - nlos) / (2 ln 9).
  kLogistic,
};
std::string_view ToString(LosProbabilityModel model);  // "linear", "logistic"
std::optional<LosProbabilityModel> LosProbabilityModelFromString(std::string_view name);

struct LosProbabilityOptions {
  LosProbabilityModel model = LosProbabilityModel::kPiecewiseLinear;
  // Typical C/N0 of NLOS and LOS signals (dB-Hz); nlos < los. Defaults: the mean C/N0 of the
  // predicted-NLOS and predicted-LOS GPS L1 measurements of the HK TST F9P file
  // (../shared/data/hk-tst-f9p-static-2020/NOTES.md).
  double nlos_cn0_dbhz = 26.6;
  double los_cn0_dbhz = 42.4;
  // Added to both levels per constellation (indexed by gnss::Index(Constellation), dB): a
  // receiver's signals of different systems reach it at different strengths (the F9P's
  // predicted-LOS GLONASS G1 signals of the TST file average 4.2 dB above its GPS L1 ones).
  std::array<double, gnss::kNumConstellations> offset_db = {0, 0, 0, 0, 0, 0, 0};
  // P(LOS) of a satellite above the horizon that the receiver does not track: its direct
  // signal is most likely blocked (Wang et al. 2015 score untracked satellites as "not
  // observed").
  double untracked_probability = 0.0;

  std::string Validate() const;  // "" or "LosProbabilityOptions::los_cn0_dbhz = 20, must be > ..."
};

// P(LOS) of a signal of `constellation` received at cn0_dbhz (in [0, 1]). Options must be
// valid (asserted).
double LosProbability(const LosProbabilityOptions& options,
                      gnss::Constellation constellation,
                      double cn0_dbhz);

// One satellite of an epoch as shadow matching and NLOS exclusion see it.
struct ObservedSatellite {
  gnss::SatId sat;
  // Direction from the receiver's approximate position, in its local horizon (rad). Over a
  // search area of tens of metres it changes by ~1e-6 rad, so one direction serves every
  // candidate position.
  gnss::AzEl azel;
  bool tracked = true;
  std::optional<double> cn0_dbhz;  // tracked satellites; absent when the file has no C/N0
  double los_probability = 0.5;    // observed P(LOS), from cn0_dbhz (or untracked_probability)
};

struct EpochSatellitesOptions {
  // Satellites below this elevation are left out (rad). The skymask of a street point is
  // usually blocked down there anyway; 0 keeps everything above the horizon.
  double elevation_mask_rad = 5.0 * gnss::kDegToRad;
  // Constellations used (indexed by gnss::Index(Constellation)).
  std::array<bool, gnss::kNumConstellations> systems = {true, true, true, true, true, false, false};
  // Also list satellites that have a valid broadcast ephemeris and are above the mask but have
  // no measurement in the epoch, as untracked. Only for receivers that track every signal of
  // the enabled systems (a GPS-only receiver would see all of Galileo as "blocked").
  bool include_untracked = false;
  // When set, only these satellites count as untracked when they are missing: a receiver that
  // cannot track a satellite says nothing about its visibility by not tracking it (the F9P of
  // the HK TST file tracks no BeiDou GEO, whatever their elevation). SolveObservationsAided
  // sets it to the satellites the file tracks at least once.
  std::optional<std::vector<gnss::SatId>> trackable;
  gnss::EphemerisSelectionOptions ephemeris;

  std::string Validate() const;
};

// The satellites of one epoch with their directions from rx_pos_ecef and their observed
// P(LOS). Tracked satellites come first, in the order of `measurements`; a satellite without a
// valid ephemeris, and a tracked one without C/N0 (it says nothing about visibility), is left
// out. rx_time is the receiver's time tag of the epoch.
std::vector<ObservedSatellite> EpochSatellites(const gnss::NavData& nav,
                                               const gnss::GpsTime& rx_time,
                                               std::span<const gnss::CodeMeasurement> measurements,
                                               const Eigen::Vector3d& rx_pos_ecef,
                                               const LosProbabilityOptions& probability,
                                               const EpochSatellitesOptions& options = {});

}  // namespace canyon::aiding
