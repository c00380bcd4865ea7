// The receiving antenna as the signal models see it: a right-hand circularly polarised (RHCP)
// antenna whose left-hand (LHCP) gain is lower by an elevation-dependent rejection, and an
// optional RHCP elevation gain pattern. Angles are of the direction of arrival at the antenna
// (elevation above the receiver's horizon, negative from below). docs/simulator.md, "Materials
// and reflection", gives the values and their sources.
#pragma once

#include <complex>
#include <string>

namespace canyon::sim {

struct AntennaModel {
  // RHCP minus LHCP gain, dB (>= 0), at zenith and at the horizon; linear in elevation in
  // between, the horizon value below the horizon. 12 dB at zenith, 0 dB at the horizon: a
  // small patch on a ground plane (a patch's axial ratio is ~1-3 dB at zenith, i.e. a
  // cross-polar rejection of 15-25 dB, and degrades towards linear polarisation at the
  // horizon; Groves 2013, "Principles of GNSS, inertial and multisensor integrated navigation
  // systems", 2nd ed., section 9.1.2 and 10.4: "typically 10-20 dB" at high elevation).
  double lhcp_rejection_zenith_db = 12.0;
  double lhcp_rejection_horizon_db = 0.0;

  // Off by default (GNSS-RUMS uses no pattern; the open-sky C/N0 curve already holds the
  // pattern for the direct signal at the satellite's elevation). When on, a ray arriving at
  // elevation el_arr from a satellite at el_sat is scaled in power by
  // G(el_arr) / G(el_sat), with G the RHCP pattern below.
  bool use_elevation_pattern = false;
  // RHCP pattern above the horizon: G(el) = (a el_deg + b) / (90 a + b), the shape of the
  // receiver's open-sky C/N0 curve (GNSS-RUMS's M8T fit by default: -12.6 dB at the horizon).
  double pattern_a_per_deg = 385.10;
  double pattern_b = 2010.90;
  // Below the horizon the pattern falls linearly in elevation from G(0) by this much at the
  // nadir (the back lobe of a patch on a ground plane, a front-to-back ratio of ~20 dB).
  double below_horizon_extra_loss_db = 10.0;

  // The antenna on a car's roof (off by default: a ground plane of its own, as a surveyed or
  // a static receiver). The roof is a metal plate under the antenna: a ray arriving from above
  // at elevation el > psi = atan(roof_height_m / roof_edge_m) also reaches the antenna after a
  // bounce on the roof, from -el, 2 h sin(el) later (at most 2 h: 1e-4 chip, so only its
  // phase counts), with the metal's reflection coefficient -1 (a perfect conductor; the
  // bounce turns RHCP into LHCP) and the back lobe's gain for it, front_to_back_db below the
  // front: the ray's amplitude is multiplied by 1 - g exp(-j 4 pi h sin(el) / lambda),
  // g = 10^(-front_to_back_db / 20), a ripple of +-20 log10(1 + g) dB in elevation (the
  // two-ray ground-plane interference of a patch over a finite plane: Kaplan & Hegarty 2006,
  // section 6.2; Groves 2013, section 9.1.2). The body: a ray arriving from below the roof's
  // edge (el < -psi) is shadowed by the car and loses roof_shadow_db; between -psi and psi the
  // roof neither reflects nor shadows it.
  struct VehicleMount {
    bool enabled = false;
    double roof_height_m = 0.07;      // phase centre above the roof (a magnetic-mount puck)
    double roof_edge_m = 0.6;         // horizontal distance to the nearest roof edge
    double front_to_back_db = 15.0;   // a patch's back lobe (Groves 2013: 10-20 dB)
    double roof_shadow_db = 20.0;     // through the car's body
  };
  VehicleMount vehicle;

  // The factor the mount puts on a ray's complex amplitude at an arrival elevation and carrier
  // (1 when vehicle.enabled is false).
  std::complex<double> MountFactor(double arrival_elevation_rad, double carrier_hz) const;

  // LHCP rejection at an arrival elevation, dB (>= 0).
  double LhcpRejection_db(double arrival_elevation_rad) const;
  // RHCP gain relative to zenith at an arrival elevation, dB (<= 0); 0 when the pattern is off.
  double RhcpGain_db(double arrival_elevation_rad) const;

  // "" or a message naming the first invalid member.
  std::string Validate() const;
};

}  // namespace canyon::sim
