// The Google Smartphone Decimeter Challenge companions of a GnssLogger log (device_gnss.csv: the
// pipeline's pseudoranges and satellite states; ground_truth.csv), and broadcast-like
// ephemerides made from those satellite states for logs whose day has no RINEX navigation file
// here: a Keplerian orbit osculating at the state (GPS, QZSS, Galileo) with the satellite clock
// of the same row.
#pragma once

#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/ephemeris.h"
#include "canyon/gnss/orbit.h"
#include "canyon/gnss/sat_id.h"
#include "canyon/gnss/time.h"

namespace canyon::testing {

// A CSV with a header row, as rows of name -> text.
inline std::vector<std::map<std::string, std::string>> ReadCsvByName(const std::string& path) {
  std::vector<std::map<std::string, std::string>> rows;
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> names;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::vector<std::string> f;
    std::string cell;
    std::istringstream s(line);
    while (std::getline(s, cell, ',')) f.push_back(cell);
    if (!line.empty() && line.back() == ',') f.emplace_back();
    if (names.empty()) {
      names = f;
      continue;
    }
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < names.size() && i < f.size(); ++i) row[names[i]] = f[i];
    rows.push_back(std::move(row));
  }
  return rows;
}

inline std::optional<double> Number(const std::map<std::string, std::string>& row,
                                    const std::string& name) {
  const auto it = row.find(name);
  if (it == row.end() || it->second.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  if (end == it->second.c_str()) return std::nullopt;
  return v;
}

// GnssStatus constellation types of the Android API.
inline std::optional<gnss::SatId> AndroidSatId(int constellation_type, int svid) {
  switch (constellation_type) {
    case 1: return gnss::SatId{gnss::Constellation::kGps, svid};
    case 3: return gnss::SatId{gnss::Constellation::kGlonass, svid};
    case 4: return gnss::SatId{gnss::Constellation::kQzss, svid - 192};
    case 5: return gnss::SatId{gnss::Constellation::kBeidou, svid};
    case 6: return gnss::SatId{gnss::Constellation::kGalileo, svid};
    default: return std::nullopt;
  }
}

// A Keplerian ephemeris osculating at (pos, vel) in ECEF at GPST t (zero perturbations and
// rates), with the clock bias and drift of that instant (the relativistic term canyon's clock
// model adds is taken out of af0, af1).
inline gnss::KeplerEphemeris OsculatingKepler(const gnss::SatId& sat,
                                              const gnss::GpsTime& t,
                                              const Eigen::Vector3d& pos_ecef,
                                              const Eigen::Vector3d& vel_ecef,
                                              double clock_bias_s,
                                              double clock_drift_s_per_s) {
  const bool galileo = sat.constellation == gnss::Constellation::kGalileo ||
                       sat.constellation == gnss::Constellation::kBeidou;
  const double gm = galileo ? gnss::kGalileoGm_m3ps2 : gnss::kGpsGm_m3ps2;
  const double we = sat.constellation == gnss::Constellation::kBeidou
                        ? gnss::kBeidouEarthRate_radps
                        : gnss::kGpsEarthRate_radps;
  // The inertial frame that coincides with ECEF at t.
  const Eigen::Vector3d r = pos_ecef;
  const Eigen::Vector3d v = vel_ecef + Eigen::Vector3d(0, 0, we).cross(r);
  const Eigen::Vector3d h = r.cross(v);
  const Eigen::Vector3d node = Eigen::Vector3d::UnitZ().cross(h);
  const Eigen::Vector3d e_vec = v.cross(h) / gm - r.normalized();
  const double e = e_vec.norm();
  const double a = 1.0 / (2.0 / r.norm() - v.squaredNorm() / gm);
  const Eigen::Vector3d hn = h.normalized();
  const double inc = std::acos(hn.z());
  const double raan = std::atan2(node.y(), node.x());
  const double argp = std::atan2(node.normalized().cross(e_vec).dot(hn), node.normalized().dot(e_vec));
  const double nu = std::atan2(e_vec.cross(r).dot(hn), e_vec.dot(r));
  const double ecc_anomaly = 2.0 * std::atan(std::sqrt((1.0 - e) / (1.0 + e)) * std::tan(nu / 2.0));
  const double mean_anomaly = ecc_anomaly - e * std::sin(ecc_anomaly);

  gnss::KeplerEphemeris eph;
  eph.sat = sat;
  eph.toe = eph.toc = t;
  if (sat.constellation == gnss::Constellation::kBeidou) {
    eph.week = gnss::BdsWeek(t);
    eph.toe_sow_s = gnss::BdsSow_s(t);
  } else {
    eph.week = t.Week();
    eph.toe_sow_s = t.Tow_s();
  }
  eph.sqrt_a_sqrtm = std::sqrt(a);
  eph.eccentricity = e;
  eph.i0_rad = inc;
  eph.omega_rad = argp;
  eph.m0_rad = mean_anomaly;
  // canyon's node: Omega_0 + (Omega_dot - omega_e) tk - omega_e toe, = raan at tk = 0.
  eph.omega0_rad = raan + we * eph.toe_sow_s;
  const double rel_s = gnss::kRelativisticF_s_per_sqrtm * e * std::sqrt(a) * std::sin(ecc_anomaly);
  const double n = std::sqrt(gm / (a * a * a));
  const double rel_rate = gnss::kRelativisticF_s_per_sqrtm * e * std::sqrt(a) *
                          std::cos(ecc_anomaly) * n / (1.0 - e * std::cos(ecc_anomaly));
  eph.af0_s = clock_bias_s - rel_s;
  eph.af1_s_per_s = clock_drift_s_per_s - rel_rate;
  eph.accuracy_m = 2.0;
  eph.transmission_time_sow_s = eph.toe_sow_s;
  if (sat.constellation == gnss::Constellation::kGalileo) {
    eph.codes_on_l2 = gnss::kGalileoInavE1B | gnss::kGalileoClockE5b;
  }
  return eph;
}

// Ephemerides from device_gnss.csv: for each satellite the first row of its L1/E1 signal.
// `fit_residual_m` gets the largest distance between the fitted orbit and the file's positions
// over every row of the satellite. GLONASS is left out: the file's GLONASS velocities disagree
// with its own positions by 0.1-0.3 m/s and the positions bend by up to 0.7 m over 4 s from any
// orbit canyon's (or a two-body) integration gives, while its GPS and Galileo states agree with
// a two-body orbit to a centimetre.
inline gnss::NavData NavFromDeviceGnss(const std::vector<std::map<std::string, std::string>>& rows,
                                       double* fit_residual_m = nullptr) {
  gnss::NavData nav;
  std::map<gnss::SatId, bool> done;
  double worst = 0.0;
  std::vector<std::tuple<gnss::SatId, gnss::GpsTime, Eigen::Vector3d>> checks;
  for (const auto& row : rows) {
    const auto type = Number(row, "ConstellationType"), svid = Number(row, "Svid");
    const auto tx_ns = Number(row, "ReceivedSvTimeNanosSinceGpsEpoch");
    const auto x = Number(row, "SvPositionXEcefMeters"), y = Number(row, "SvPositionYEcefMeters"),
               z = Number(row, "SvPositionZEcefMeters");
    const auto vx = Number(row, "SvVelocityXEcefMetersPerSecond"),
               vy = Number(row, "SvVelocityYEcefMetersPerSecond"),
               vz = Number(row, "SvVelocityZEcefMetersPerSecond");
    const auto bias = Number(row, "SvClockBiasMeters"),
               drift = Number(row, "SvClockDriftMetersPerSecond");
    const auto freq = Number(row, "CarrierFrequencyHz");
    if (!type || !svid || !tx_ns || !x || !vx || !bias || !drift || !freq) continue;
    const auto sat = AndroidSatId(static_cast<int>(*type), static_cast<int>(*svid));
    if (!sat || sat->constellation == gnss::Constellation::kGlonass) continue;
    const gnss::GpsTime t = gnss::GpsTime::FromNs(static_cast<std::int64_t>(std::llround(*tx_ns)));
    const Eigen::Vector3d pos(*x, *y, *z), vel(*vx, *vy, *vz);
    checks.emplace_back(*sat, t, pos);
    // The L1 band (1559-1610 MHz) carries the clock the default signals use.
    if (!(*freq > 1.55e9) || done[*sat]) continue;
    done[*sat] = true;
    const double c = gnss::kSpeedOfLight_mps;
    nav.kepler[*sat].push_back(OsculatingKepler(*sat, t, pos, vel, *bias / c, *drift / c));
  }
  for (const auto& [sat, t, pos] : checks) {
    const auto state = gnss::BroadcastSatState(nav, sat, t, gnss::EphemerisSelectionOptions{});
    if (state) worst = std::max(worst, (state->pos_ecef - pos).norm());
  }
  if (fit_residual_m) *fit_residual_m = worst;
  nav.comments.push_back("from device_gnss.csv satellite states (test fixture)");
  nav.Normalize();
  return nav;
}

}  // namespace canyon::testing
