// The C/N0 -> P(LOS) levels of visibility.h calibrated for the receiver at hand from its own
// data: at each epoch's fix, the skymask of the city model predicts which satellites are in
// line of sight; the mean C/N0 of the predicted-LOS and of the predicted-NLOS signals are the
// two levels (the way the defaults were measured on the HK TST F9P file, docs/aiding.md), and
// each constellation's offset is its predicted-LOS mean against all of them. Satellites within
// margin_rad of the skymask's edge are left out: a fix a few metres off moves the edge.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>

#include <Eigen/Core>

#include "canyon/aiding/visibility.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/sat_id.h"
#include "canyon/raytrace/skymask.h"

namespace canyon::aiding {

struct Cn0CalibrationOptions {
  double margin_rad = 3.0 * gnss::kDegToRad;
  // Fewer samples of either class: no calibration (the given levels stay).
  int min_samples = 50;
  // A constellation's offset needs this many predicted-LOS samples of its own.
  int min_constellation_samples = 25;
  // The levels must be this far apart (dB) to be used: a receiver whose C/N0 does not tell
  // LOS from NLOS in this city gives no calibration.
  double min_separation_db = 3.0;

  std::string Validate() const;
};

struct Cn0Class {
  double sum_dbhz = 0.0;
  long long count = 0;
  double Mean() const { return count > 0 ? sum_dbhz / static_cast<double>(count) : 0.0; }
};

class Cn0Calibrator {
 public:
  explicit Cn0Calibrator(const Cn0CalibrationOptions& options = {});

  // The tracked satellites (with C/N0) of one epoch against the skymask at its fix.
  void AddEpoch(const raytrace::Skymask& skymask_at_fix,
                std::span<const ObservedSatellite> satellites);

  // `base` with the calibrated levels and offsets; nullopt when the samples are too few or
  // the levels too close.
  std::optional<LosProbabilityOptions> Calibrated(const LosProbabilityOptions& base) const;

  const Cn0Class& los() const { return los_; }
  const Cn0Class& nlos() const { return nlos_; }
  const std::array<Cn0Class, gnss::kNumConstellations>& los_by_constellation() const {
    return los_by_;
  }

 private:
  Cn0CalibrationOptions options_;
  Cn0Class los_, nlos_;
  std::array<Cn0Class, gnss::kNumConstellations> los_by_{}, nlos_by_{};
};

}  // namespace canyon::aiding
