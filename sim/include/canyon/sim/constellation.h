// Synthetic broadcast constellations: Walker patterns with nominal orbits, written as
// ordinary broadcast ephemerides so the whole positioning chain runs on them unchanged.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/ephemeris.h"
#include "canyon/gnss/time.h"

namespace canyon::sim {

struct WalkerPattern {
  gnss::Constellation constellation = gnss::Constellation::kGps;
  int num_satellites = 24;  // t
  int num_planes = 6;       // p
  int phasing = 2;          // f: phase offset between adjacent planes = f * 360 / t degrees
  double semi_major_axis_m = 26559.7e3;
  double inclination_rad = 55.0 * gnss::kDegToRad;
  double eccentricity = 0.005;
  double first_plane_raan_rad = 0.0;
};

// Walker 24/6/2 at 55 deg and 26 559.7 km: the shape of the GPS baseline 24-slot
// constellation (GPS SPS Performance Standard 2020, section 3.1), not its exact slots.
WalkerPattern GpsNominalPattern();
// Walker 24/3/1 at 56 deg and 29 600 km (Galileo OS SDD 2019, section 2.1).
WalkerPattern GalileoNominalPattern();
// BeiDou-3 MEO: Walker 24/3/1 at 55 deg and 27 906 km (BDS-OS-PS-3.0, section 3.1).
WalkerPattern BeidouMeoNominalPattern();

struct SyntheticNavOptions {
  gnss::GpsTime toe;              // reference time of every ephemeris (also toc)
  double validity_span_s = 7200;  // ephemerides are made every span over [start, end]
  gnss::GpsTime end;              // last instant that must be covered
  std::uint64_t seed = 1;         // satellite clock offsets are drawn from it
  double clock_bias_sigma_s = 1e-4;
  double clock_drift_sigma = 1e-11;
  double group_delay_sigma_s = 3e-9;
  double accuracy_m = 2.0;  // broadcast URA

  // "" or the first invalid member with its value.
  std::string Validate() const;
};

// Broadcast ephemerides of a Walker pattern, one per satellite per validity span from
// options.toe to options.end, PRNs 1..t. The orbit is exactly the Keplerian model, so the
// synthetic "truth" and the broadcast orbit coincide.
void AddWalkerEphemerides(const WalkerPattern& pattern,
                          const SyntheticNavOptions& options,
                          gnss::NavData& nav);

// GLONASS: 24 slots in 3 planes 120 deg apart, 8 per plane 45 deg apart, planes shifted by
// 15 deg, 64.8 deg inclination, 25 510 km (GLONASS ICD 5.1, section 3.1), with the FDMA
// channels k of the slots as broadcast in 2020 (antipodal slots share k). One ephemeris
// every 30 min (tb on the half hour); each broadcast state is the previous one integrated with
// canyon's own GLONASS model, so the synthetic truth and the broadcast orbit coincide.
void AddGlonassEphemerides(const SyntheticNavOptions& options, gnss::NavData& nav);
// FDMA channel number of a GLONASS slot 1..24 in the synthetic constellation.
int GlonassChannelOfSlot(int slot);

// BeiDou GEO (C01-C05 at 140, 80, 110.5, 160, 58.75 deg E) and IGSO (C06-C10: 55 deg
// inclination, ascending nodes at 118 deg E spread in time) ephemerides, in the broadcast
// conventions of BDS-SIS-ICD-B1I 3.0 5.2.4.12 (GEO elements in the 5 deg tilted frame).
void AddBeidouGeoIgsoEphemerides(const SyntheticNavOptions& options, gnss::NavData& nav);

// Every requested constellation (GPS, GLONASS, Galileo, BeiDou MEO+IGSO+GEO) and the typical
// Klobuchar parameters: the navigation data of the simulator when no RINEX file is given.
gnss::NavData SynthesizeNavData(const std::array<bool, gnss::kNumConstellations>& systems,
                                const SyntheticNavOptions& options);

// Klobuchar coefficients typical of a solar-minimum day (those broadcast on 2020-06-03).
gnss::KlobucharParams TypicalKlobuchar();

}  // namespace canyon::sim
