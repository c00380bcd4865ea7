// Open-sky raw measurements: geometry, clocks, atmosphere and noise, without buildings, for
// the closed-form SPP tests and `canyon demo --open-sky`. The full simulator (generator.h)
// covers open sky too, with every receiver model, and is what `canyon simulate` runs.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/ephemeris.h"
#include "canyon/gnss/observation.h"
#include "canyon/gnss/time.h"

namespace canyon::sim {

struct ReceiverClock {
  double bias_s = 1.0e-4;         // at t0
  double drift_s_per_s = 5.0e-9;  // TCXO-like frequency offset
};

struct OpenSkyOptions {
  double elevation_cutoff_rad = 5.0 * gnss::kDegToRad;
  double pseudorange_sigma_m = 0.5;  // zenith, grows as 1 / sin(el)
  // The simulated ionosphere and troposphere differ from the receiver's models by these
  // factors, so the corrections do not cancel exactly.
  double iono_truth_scale = 1.2;
  double tropo_truth_relative_humidity = 0.5;  // the model assumes 0.7
  bool noise = true;
  double cn0_zenith_dbhz = 45.6;  // GNSS-RUMS M8T curve at 90 deg (DESIGN.md)

  // "" or the first invalid member with its value.
  std::string Validate() const;
};

struct SimulatedReceiver {
  std::string id;
  Eigen::Vector3d rx_pos_ecef = Eigen::Vector3d::Zero();
  ReceiverClock clock;
};

// Header codes written by the open-sky simulator for each constellation: C1C L1C D1C S1C.
gnss::ObsHeader OpenSkyHeader(const SimulatedReceiver& rx, const gnss::NavData& nav);

// One epoch at the receiver time tag rx_time (true time = rx_time - receiver clock bias).
// The emission time of each signal is solved from the true geometry, including the Earth's
// rotation during the flight, so SPP of noise-free data returns rx_pos_ecef exactly. Options
// must be valid (assert).
gnss::ObsEpoch SimulateOpenSkyEpoch(const SimulatedReceiver& rx,
                                    const gnss::NavData& nav,
                                    const gnss::GpsTime& rx_time,
                                    const gnss::GpsTime& t0,
                                    const OpenSkyOptions& options,
                                    std::mt19937_64& rng);

}  // namespace canyon::sim
