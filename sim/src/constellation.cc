#include "canyon/sim/constellation.h"

#include <cassert>
#include <cmath>
#include <random>
#include <string>
#include <utility>

#include <Eigen/Geometry>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/orbit.h"
#include "canyon/sim/random.h"

namespace canyon::sim {

using gnss::Constellation;
using gnss::GpsTime;
using gnss::KeplerEphemeris;
using gnss::kPi;

WalkerPattern GpsNominalPattern() { return WalkerPattern{}; }

WalkerPattern GalileoNominalPattern() {
  WalkerPattern p;
  p.constellation = Constellation::kGalileo;
  p.num_satellites = 24;
  p.num_planes = 3;
  p.phasing = 1;
  p.semi_major_axis_m = 29600.318e3;
  p.inclination_rad = 56.0 * gnss::kDegToRad;
  p.eccentricity = 0.0002;
  p.first_plane_raan_rad = 0.3;
  return p;
}

WalkerPattern BeidouMeoNominalPattern() {
  WalkerPattern p;
  p.constellation = Constellation::kBeidou;
  p.num_satellites = 24;
  p.num_planes = 3;
  p.phasing = 1;
  p.semi_major_axis_m = 27906.1e3;
  p.inclination_rad = 55.0 * gnss::kDegToRad;
  p.eccentricity = 0.0005;
  p.first_plane_raan_rad = 1.1;
  return p;
}

namespace {

double GmOf(Constellation c) {
  switch (c) {
    case Constellation::kGalileo:
      return gnss::kGalileoGm_m3ps2;
    case Constellation::kBeidou:
      return gnss::kBeidouGm_m3ps2;
    default:
      return gnss::kGpsGm_m3ps2;
  }
}

double EarthRateOf(Constellation c) {
  switch (c) {
    case Constellation::kGalileo:
      return gnss::kGalileoEarthRate_radps;
    case Constellation::kBeidou:
      return gnss::kBeidouEarthRate_radps;
    default:
      return gnss::kGpsEarthRate_radps;
  }
}

}  // namespace

std::string SyntheticNavOptions::Validate() const {
  const auto n = [](double v) { return std::to_string(v); };
  if (!(validity_span_s > 0.0 && validity_span_s <= 86400.0)) {
    return "SyntheticNavOptions::validity_span_s = " + n(validity_span_s) +
           ", must be in (0, 86400]";
  }
  if (!(end >= toe)) {
    return "SyntheticNavOptions::end = " + gnss::FormatCivil(gnss::CivilFromGpsTime(end), 0) +
           " GPST, must not be before toe = " +
           gnss::FormatCivil(gnss::CivilFromGpsTime(toe), 0) + " GPST";
  }
  for (const auto& [name, v] : {std::pair{"clock_bias_sigma_s", clock_bias_sigma_s},
                                {"clock_drift_sigma", clock_drift_sigma},
                                {"group_delay_sigma_s", group_delay_sigma_s},
                                {"accuracy_m", accuracy_m}}) {
    if (!(v >= 0.0 && std::isfinite(v))) {
      return std::string("SyntheticNavOptions::") + name + " = " + n(v) + ", must be >= 0";
    }
  }
  return "";
}

void AddWalkerEphemerides(const WalkerPattern& p,
                          const SyntheticNavOptions& o,
                          gnss::NavData& nav) {
  assert(o.Validate().empty());
  std::mt19937_64 rng(o.seed * 7919 + static_cast<std::uint64_t>(gnss::Index(p.constellation)));
  const auto normal = [](std::mt19937_64& r) { return BitStableStandardNormal(r); };
  const int per_plane = p.num_satellites / p.num_planes;
  const double gm = GmOf(p.constellation);
  const double earth_rate = EarthRateOf(p.constellation);
  const double mean_motion = std::sqrt(gm / std::pow(p.semi_major_axis_m, 3));
  // Nodal regression from J2 for these orbits, about -8e-9 rad/s (Vallado 4th ed. eq. 9-41).
  const double j2 = 1.08263e-3;
  const double omega_dot = -1.5 * mean_motion * j2 *
                           std::pow(gnss::kWgs84SemiMajorAxis_m / p.semi_major_axis_m, 2) *
                           std::cos(p.inclination_rad);

  for (int i = 0; i < p.num_satellites; ++i) {
    const int plane = i / per_plane;
    const int slot = i % per_plane;
    const double raan_ecef_at_toe = p.first_plane_raan_rad + plane * 2.0 * kPi / p.num_planes;
    const double arg_latitude =
        slot * 2.0 * kPi / per_plane + plane * p.phasing * 2.0 * kPi / p.num_satellites;
    const double perigee = 0.25 * kPi * (i % 8);
    const double clock_bias_s = o.clock_bias_sigma_s * normal(rng);
    const double clock_drift = o.clock_drift_sigma * normal(rng);
    const double tgd_s = o.group_delay_sigma_s * normal(rng);

    KeplerEphemeris first;
    for (GpsTime toe = o.toe; toe <= o.end + o.validity_span_s * 0.5;
         toe = toe + o.validity_span_s) {
      const double dt = toe - o.toe;
      KeplerEphemeris e;
      // BeiDou MEO take C11 onwards; C01-C10 are the GEO and IGSO satellites.
      const int prn_offset = p.constellation == Constellation::kBeidou ? 10 : 0;
      e.sat = gnss::SatId{p.constellation, prn_offset + i + 1};
      e.toe = toe;
      e.toc = toe;
      // Week and seconds of week in the system's own time (BDT for BeiDou).
      const bool bdt = p.constellation == Constellation::kBeidou;
      e.toe_sow_s = bdt ? gnss::BdsSow_s(toe) : toe.Tow_s();
      e.week = bdt ? gnss::BdsWeek(toe) : toe.Week();
      e.sqrt_a_sqrtm = std::sqrt(p.semi_major_axis_m);
      e.eccentricity = p.eccentricity;
      e.i0_rad = p.inclination_rad;
      e.omega_rad = perigee;
      e.omega_dot_rad_per_s = omega_dot;
      // Mean anomaly at this toe: the same arc as the first ephemeris, advanced.
      e.m0_rad = std::remainder(arg_latitude - perigee + mean_motion * dt, 2.0 * kPi);
      // IS-GPS-200 table 20-IV: Omega(t) = Omega0 + (Omega_dot - w_e) tk - w_e toe_sow, so the
      // node's ECEF longitude at toe is Omega0 - w_e toe_sow.
      const double raan_ecef = raan_ecef_at_toe + (omega_dot - earth_rate) * dt;
      e.omega0_rad = std::remainder(raan_ecef + earth_rate * e.toe_sow_s, 2.0 * kPi);
      e.af0_s = clock_bias_s + clock_drift * dt;
      e.af1_s_per_s = clock_drift;
      e.iode = static_cast<double>((static_cast<long long>(dt / o.validity_span_s) + 1) % 256);
      e.iodc = e.iode;
      e.accuracy_m = o.accuracy_m;
      e.tgd_s = tgd_s;
      e.transmission_time_sow_s = bdt ? gnss::BdsSow_s(toe - 1800.0) : (toe - 1800.0).Tow_s();
      if (p.constellation == Constellation::kGalileo) {
        e.codes_on_l2 = gnss::kGalileoInavE1B | gnss::kGalileoInavE5b | gnss::kGalileoClockE5b;
        e.tgd2_s = tgd_s;  // BGD(E1,E5b) used by E1 I/NAV users
        e.iodc = 0.0;
      } else {
        e.codes_on_l2 = 1.0;
        e.fit_interval_h = 4.0;
      }
      nav.kepler[e.sat].push_back(e);
    }
  }
  nav.Normalize();
}

namespace {

// One Keplerian ephemeris on a circular orbit; the caller sets the orbit-specific fields.
KeplerEphemeris CircularEphemeris(const gnss::SatId& sat,
                                  const GpsTime& toe,
                                  double semi_major_axis_m,
                                  double inclination_rad,
                                  double accuracy_m) {
  KeplerEphemeris e;
  e.sat = sat;
  e.toe = toe;
  e.toc = toe;
  e.week = gnss::BdsWeek(toe);
  e.toe_sow_s = gnss::BdsSow_s(toe);
  e.sqrt_a_sqrtm = std::sqrt(semi_major_axis_m);
  e.i0_rad = inclination_rad;
  e.accuracy_m = accuracy_m;
  e.transmission_time_sow_s = gnss::BdsSow_s(toe - 600.0);
  return e;
}

}  // namespace

int GlonassChannelOfSlot(int slot) {
  // FDMA channels of slots 1..24 (GLONASS constellation status, IAC, 2020).
  static constexpr int kChannel[24] = {1,  -4, 5,  6, 1,  -4, 5,  6,  -2, -7, 0, -1,
                                       -2, -7, 0,  -1, 4, -3, 3,  2,  4,  -3, 3, 2};
  return slot >= 1 && slot <= 24 ? kChannel[slot - 1] : 0;
}

void AddGlonassEphemerides(const SyntheticNavOptions& o, gnss::NavData& nav) {
  assert(o.Validate().empty());
  std::mt19937_64 rng(o.seed * 7919 + 101);
  const auto normal = [](std::mt19937_64& r) { return BitStableStandardNormal(r); };
  constexpr double kSemiMajorAxis_m = 25510.0e3;
  constexpr double kInclination_rad = 64.8 * gnss::kDegToRad;
  const double mean_motion = std::sqrt(gnss::kGlonassGm_m3ps2 / std::pow(kSemiMajorAxis_m, 3));
  // tb on the half hour of UTC(SU) at or before the start: the broadcast tb is a multiple of
  // 15 min of GLONASS time (GLONASS ICD 5.1, 4.4), and readers such as RTKLIB round the record
  // epoch to that grid.
  gnss::CivilTime utc = gnss::CivilFromGpsTime(o.toe, gnss::TimeSystem::kUtc);
  utc.minute = utc.minute / 30 * 30;
  utc.second_ns = 0;
  const GpsTime first_tb = gnss::GpsTimeFromCivil(utc, gnss::TimeSystem::kUtc);
  for (int slot = 1; slot <= 24; ++slot) {
    const int plane = (slot - 1) / 8;
    const double raan = plane * 2.0 * kPi / 3.0;
    const double u = ((slot - 1) % 8) * kPi / 4.0 + plane * 15.0 * gnss::kDegToRad;
    // Circular orbit in a frame that coincides with PZ-90 at the first tb; the ECEF velocity
    // is the inertial one minus omega x r.
    const Eigen::Vector3d node(std::cos(raan), std::sin(raan), 0.0);
    const Eigen::Vector3d normal_axis(std::sin(raan) * std::sin(kInclination_rad),
                                      -std::cos(raan) * std::sin(kInclination_rad),
                                      std::cos(kInclination_rad));
    const Eigen::Vector3d in_plane = normal_axis.cross(node);
    const Eigen::Vector3d r = kSemiMajorAxis_m * (std::cos(u) * node + std::sin(u) * in_plane);
    const Eigen::Vector3d v_inertial =
        kSemiMajorAxis_m * mean_motion * (-std::sin(u) * node + std::cos(u) * in_plane);
    const Eigen::Vector3d omega(0.0, 0.0, gnss::kGlonassEarthRate_radps);

    gnss::GlonassEphemeris e;
    e.sat = gnss::SatId{Constellation::kGlonass, slot};
    e.toe = first_tb;
    e.pos_ecef_m = r;
    e.vel_ecef_mps = v_inertial - omega.cross(r);
    e.frequency_number = GlonassChannelOfSlot(slot);
    e.clock_bias_s = o.clock_bias_sigma_s * normal(rng);
    e.gamma_n = o.clock_drift_sigma * normal(rng);
    for (GpsTime tb = first_tb; tb <= o.end + 900.0; tb = tb + 1800.0) {
      if (tb != first_tb) {
        const gnss::SatState next = gnss::GlonassSatState(e, tb);
        e.clock_bias_s += e.gamma_n * (tb - e.toe);
        e.toe = tb;
        e.pos_ecef_m = next.pos_ecef;
        e.vel_ecef_mps = next.vel_ecef;
      }
      e.message_frame_time_s = std::fmod((tb - 900.0).Tow_s(), 86400.0);
      nav.glonass[e.sat].push_back(e);
    }
  }
  nav.Normalize();
}

void AddBeidouGeoIgsoEphemerides(const SyntheticNavOptions& o, gnss::NavData& nav) {
  assert(o.Validate().empty());
  std::mt19937_64 rng(o.seed * 7919 + 303);
  const auto normal = [](std::mt19937_64& r) { return BitStableStandardNormal(r); };
  // Geosynchronous radius: mean motion equal to the BeiDou Earth rate.
  const double a_m = std::cbrt(gnss::kBeidouGm_m3ps2 /
                               (gnss::kBeidouEarthRate_radps * gnss::kBeidouEarthRate_radps));
  constexpr double kGeoLongitudes_deg[5] = {140.0, 80.0, 110.5, 160.0, 58.75};
  for (int prn = 1; prn <= 10; ++prn) {
    const double clock_bias_s = o.clock_bias_sigma_s * normal(rng);
    const double clock_drift = o.clock_drift_sigma * normal(rng);
    for (GpsTime toe = o.toe; toe <= o.end + o.validity_span_s * 0.5; toe = toe + o.validity_span_s) {
      const double dt = toe - o.toe;
      KeplerEphemeris e = CircularEphemeris({Constellation::kBeidou, prn}, toe, a_m, 0.0,
                                            o.accuracy_m);
      if (prn <= 5) {
        // GEO (BDS-SIS-ICD-B1I 5.2.4.12): elements in the frame tilted by 5 deg, with the
        // node Omega_k = Omega0 - w_e toe placed on the -x axis and a 5 deg inclination, so
        // that the rotation R_X(-5 deg) lays the orbit in the equator; the satellite then
        // sits at longitude u + 180 deg. Each ephemeris's frame is anchored at its own toe, so
        // the argument of latitude at toe is the same for all of them.
        e.i0_rad = 5.0 * gnss::kDegToRad;
        e.omega0_rad = std::remainder(kPi + gnss::kBeidouEarthRate_radps * e.toe_sow_s, 2 * kPi);
        const double lon = kGeoLongitudes_deg[prn - 1] * gnss::kDegToRad;
        e.m0_rad = std::remainder(lon - kPi, 2 * kPi);
      } else {
        // IGSO: 55 deg, ascending node at 118 deg E, the five spread along the figure eight.
        e.i0_rad = 55.0 * gnss::kDegToRad;
        const double node_lon = 118.0 * gnss::kDegToRad;
        e.omega0_rad = std::remainder(node_lon + gnss::kBeidouEarthRate_radps * e.toe_sow_s, 2 * kPi);
        const double u0 = (prn - 6) * 2.0 * kPi / 5.0;
        e.m0_rad = std::remainder(u0 + gnss::kBeidouEarthRate_radps * dt, 2 * kPi);
      }
      e.af0_s = clock_bias_s + clock_drift * dt;
      e.af1_s_per_s = clock_drift;
      e.iode = static_cast<double>((static_cast<long long>(dt / o.validity_span_s) + 1) % 256);
      e.iodc = e.iode;
      nav.kepler[e.sat].push_back(e);
    }
  }
  nav.Normalize();
}

gnss::NavData SynthesizeNavData(const std::array<bool, gnss::kNumConstellations>& systems,
                                const SyntheticNavOptions& options) {
  gnss::NavData nav;
  if (systems[gnss::Index(Constellation::kGps)]) {
    AddWalkerEphemerides(GpsNominalPattern(), options, nav);
  }
  if (systems[gnss::Index(Constellation::kGlonass)]) AddGlonassEphemerides(options, nav);
  if (systems[gnss::Index(Constellation::kGalileo)]) {
    AddWalkerEphemerides(GalileoNominalPattern(), options, nav);
  }
  if (systems[gnss::Index(Constellation::kBeidou)]) {
    AddWalkerEphemerides(BeidouMeoNominalPattern(), options, nav);
    AddBeidouGeoIgsoEphemerides(options, nav);
  }
  nav.gps_klobuchar = TypicalKlobuchar();
  nav.comments.push_back("synthetic constellations by canyon (sim/constellation.h)");
  return nav;
}

gnss::KlobucharParams TypicalKlobuchar() {
  gnss::KlobucharParams k;
  k.alpha = {6.5193e-09, 2.2352e-08, -5.9605e-08, -1.1921e-07};
  k.beta = {8.6016e+04, 9.8304e+04, -6.5536e+04, -5.2429e+05};
  k.valid = true;
  return k;
}

}  // namespace canyon::sim
