#include "canyon/sim/open_sky.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>

#include "canyon/gnss/atmosphere.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/orbit.h"
#include "canyon/sim/random.h"

namespace canyon::sim {

using gnss::Constellation;
using gnss::GpsTime;
using gnss::kSpeedOfLight_mps;

namespace {

// The single-frequency signal simulated per constellation: L1 C/A (GPS, QZSS, SBAS), G1 C/A
// (GLONASS), E1 C (Galileo), B1I (BeiDou, band 2 in RINEX 3.03+).
gnss::ObsCode PseudorangeCode(Constellation c) {
  return c == Constellation::kBeidou ? gnss::ObsCode{'C', '2', 'I'} : gnss::ObsCode{'C', '1', 'C'};
}

gnss::ObsCode WithType(gnss::ObsCode code, char type) {
  code.type = type;
  return code;
}

// C, L, D, S of the simulated signal, the column order of SimulateOpenSkyEpoch's values.
std::vector<gnss::ObsCode> CodesOf(Constellation c) {
  const gnss::ObsCode code = PseudorangeCode(c);
  return {code, WithType(code, 'L'), WithType(code, 'D'), WithType(code, 'S')};
}

// Open-sky C/N0 of a u-blox M8T against elevation, GNSS-RUMS's fit (DESIGN.md):
// 10 log10(a el_deg + b), a = 385.10, b = 2010.90, rescaled to the chosen zenith value.
double OpenSkyCn0_dbhz(double elevation_rad, double zenith_dbhz) {
  const double el_deg = elevation_rad * gnss::kRadToDeg;
  return 10.0 * std::log10(385.10 * el_deg + 2010.90) - 45.64 + zenith_dbhz;
}

}  // namespace

gnss::ObsHeader OpenSkyHeader(const SimulatedReceiver& rx, const gnss::NavData& nav) {
  gnss::ObsHeader h;
  h.version = 3.04;
  h.file_system = 'M';
  h.program = "canyon sim";
  h.marker_name = rx.id;
  h.marker_type = "GEODETIC";
  h.receiver_type = "CANYON OPEN-SKY SIM";
  h.antenna_type = "ISOTROPIC";
  h.approx_pos_ecef = rx.rx_pos_ecef;
  h.signal_strength_unit = "DBHZ";
  h.comments.push_back("simulated by canyon: open sky, no buildings");
  for (const auto& [sat, list] : nav.kepler) {
    h.codes[gnss::Index(sat.constellation)] = CodesOf(sat.constellation);
  }
  if (!nav.glonass.empty()) {
    h.codes[gnss::Index(Constellation::kGlonass)] = CodesOf(Constellation::kGlonass);
  }
  return h;
}

std::string OpenSkyOptions::Validate() const {
  const auto n = [](double v) { return std::to_string(v); };
  if (!(elevation_cutoff_rad >= 0.0 && elevation_cutoff_rad < 0.5 * gnss::kPi)) {
    return "OpenSkyOptions::elevation_cutoff_rad = " + n(elevation_cutoff_rad) +
           ", must be in [0, pi/2)";
  }
  if (!(pseudorange_sigma_m >= 0.0 && std::isfinite(pseudorange_sigma_m))) {
    return "OpenSkyOptions::pseudorange_sigma_m = " + n(pseudorange_sigma_m) + ", must be >= 0";
  }
  if (!(iono_truth_scale >= 0.0 && std::isfinite(iono_truth_scale))) {
    return "OpenSkyOptions::iono_truth_scale = " + n(iono_truth_scale) + ", must be >= 0";
  }
  if (!(tropo_truth_relative_humidity >= 0.0 && tropo_truth_relative_humidity <= 1.0)) {
    return "OpenSkyOptions::tropo_truth_relative_humidity = " + n(tropo_truth_relative_humidity) +
           ", must be in [0, 1]";
  }
  if (!(cn0_zenith_dbhz > 0.0 && cn0_zenith_dbhz < 100.0)) {
    return "OpenSkyOptions::cn0_zenith_dbhz = " + n(cn0_zenith_dbhz) + ", must be in (0, 100)";
  }
  return "";
}

gnss::ObsEpoch SimulateOpenSkyEpoch(const SimulatedReceiver& rx,
                                    const gnss::NavData& nav,
                                    const GpsTime& rx_time,
                                    const GpsTime& t0,
                                    const OpenSkyOptions& options,
                                    std::mt19937_64& rng) {
  assert(options.Validate().empty());
  const auto normal = [](std::mt19937_64& r) { return BitStableStandardNormal(r); };
  const double elapsed_s = rx_time - t0;
  const double rx_clock_s = rx.clock.bias_s + rx.clock.drift_s_per_s * elapsed_s;
  const GpsTime true_time = rx_time - rx_clock_s;
  const gnss::Geodetic rx_geo = gnss::GeodeticFromEcef(rx.rx_pos_ecef);
  const gnss::LocalEnuFrame enu(rx_geo);
  const gnss::EphemerisSelectionOptions selection;

  gnss::ObsEpoch epoch;
  epoch.time = rx_time;
  std::vector<gnss::SatId> sats;
  for (const auto& [sat, list] : nav.kepler) sats.push_back(sat);
  for (const auto& [sat, list] : nav.glonass) sats.push_back(sat);
  for (const gnss::SatId& sat : sats) {
    // Light time with the Earth's rotation during the flight, solved by fixed point.
    double flight_s = 0.075;
    std::optional<gnss::SatState> state;
    Eigen::Vector3d sat_rx = Eigen::Vector3d::Zero();
    for (int i = 0; i < 6; ++i) {
      state = gnss::BroadcastSatState(nav, sat, true_time - flight_s, selection);
      if (!state) break;
      const double theta = gnss::kGpsEarthRate_radps * flight_s;
      const Eigen::Vector3d& p = state->pos_ecef;
      sat_rx = {std::cos(theta) * p.x() + std::sin(theta) * p.y(),
                -std::sin(theta) * p.x() + std::cos(theta) * p.y(),
                p.z()};
      flight_s = (sat_rx - rx.rx_pos_ecef).norm() / kSpeedOfLight_mps;
    }
    if (!state) continue;
    const gnss::AzEl azel = gnss::AzElFromEnu(enu.enu_from_ecef() * (sat_rx - rx.rx_pos_ecef));
    if (azel.elevation_rad < options.elevation_cutoff_rad) continue;
    const gnss::ObsCode code = PseudorangeCode(sat.constellation);
    const auto f_hz =
        gnss::CarrierFrequency_hz(sat, code, gnss::GlonassFrequencyNumber(nav, sat));
    const double f_signal_hz = f_hz.value_or(gnss::kGpsL1_hz);
    const gnss::KeplerEphemeris* eph =
        sat.constellation == Constellation::kGlonass
            ? nullptr
            : gnss::SelectKepler(nav, sat, true_time - flight_s, selection);
    const double group_delay_s = eph ? gnss::BroadcastGroupDelay_s(*eph, code) : 0.0;
    // The receiver's Klobuchar correction scales with (f_L1 / f)^2; so does the true delay.
    const double iono_scale = (gnss::kGpsL1_hz / f_signal_hz) * (gnss::kGpsL1_hz / f_signal_hz);

    const double iono_m = options.iono_truth_scale * iono_scale *
                          gnss::KlobucharL1Delay_m(nav.gps_klobuchar, true_time, rx_geo, azel);
    const double tropo_m = gnss::SaastamoinenDelay_m(
        rx_geo, azel.elevation_rad, options.tropo_truth_relative_humidity);
    const double sin_el = std::sin(azel.elevation_rad);
    const double noise_m = options.noise ? options.pseudorange_sigma_m / sin_el * normal(rng) : 0.0;
    const double light_m = flight_s * kSpeedOfLight_mps;
    const double clock_terms_m =
        kSpeedOfLight_mps * (rx_clock_s - state->clock_bias_s + group_delay_s);
    const double pseudorange_m = light_m + clock_terms_m + iono_m + tropo_m + noise_m;

    const double wavelength_m = kSpeedOfLight_mps / f_signal_hz;
    // Carrier: the ionosphere advances the phase; an arbitrary integer ambiguity per satellite.
    const double ambiguity_cycles = 1000.0 * sat.prn;
    const double carrier_cycles =
        (light_m + clock_terms_m - iono_m + tropo_m) / wavelength_m + ambiguity_cycles;
    const Eigen::Vector3d los = (sat_rx - rx.rx_pos_ecef).normalized();
    const double range_rate_mps = los.dot(state->vel_ecef);
    const double doppler_hz = -(range_rate_mps + kSpeedOfLight_mps * (rx.clock.drift_s_per_s -
                                                                      state->clock_drift_s_per_s)) /
                              wavelength_m;
    const double cn0 = OpenSkyCn0_dbhz(azel.elevation_rad, options.cn0_zenith_dbhz);

    gnss::SatObservation so;
    so.sat = sat;
    auto value = [](double v) {
      gnss::ObsValue o;
      o.value = v;
      o.present = true;
      return o;
    };
    so.values = {value(std::round(pseudorange_m * 1e3) / 1e3),
                 value(std::round(carrier_cycles * 1e3) / 1e3),
                 value(std::round(doppler_hz * 1e3) / 1e3),
                 value(std::round(cn0 * 1e3) / 1e3)};
    epoch.sats.push_back(std::move(so));
  }
  return epoch;
}

}  // namespace canyon::sim
