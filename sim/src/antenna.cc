#include "canyon/sim/antenna.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "canyon/gnss/constants.h"

namespace canyon::sim {

double AntennaModel::LhcpRejection_db(double arrival_elevation_rad) const {
  // Linear in elevation from the horizon value to the zenith value (docs/simulator.md).
  const double frac = std::clamp(arrival_elevation_rad / (0.5 * gnss::kPi), 0.0, 1.0);
  return lhcp_rejection_horizon_db + (lhcp_rejection_zenith_db - lhcp_rejection_horizon_db) * frac;
}

double AntennaModel::RhcpGain_db(double arrival_elevation_rad) const {
  if (!use_elevation_pattern) return 0.0;
  const double el_deg = std::clamp(arrival_elevation_rad * gnss::kRadToDeg, -90.0, 90.0);
  const double zenith = pattern_a_per_deg * 90.0 + pattern_b;
  if (el_deg >= 0.0) {
    return 10.0 * std::log10((pattern_a_per_deg * el_deg + pattern_b) / zenith);
  }
  const double horizon_db = 10.0 * std::log10(pattern_b / zenith);
  return horizon_db - below_horizon_extra_loss_db * (-el_deg / 90.0);
}

std::complex<double> AntennaModel::MountFactor(double arrival_elevation_rad,
                                               double carrier_hz) const {
  if (!vehicle.enabled) return {1.0, 0.0};
  const double psi = std::atan2(vehicle.roof_height_m, vehicle.roof_edge_m);
  if (arrival_elevation_rad < -psi) return {std::pow(10.0, -vehicle.roof_shadow_db / 20.0), 0.0};
  if (arrival_elevation_rad <= psi) return {1.0, 0.0};
  const double g = std::pow(10.0, -vehicle.front_to_back_db / 20.0);
  const double extra_path_m = 2.0 * vehicle.roof_height_m * std::sin(arrival_elevation_rad);
  const double phase = -2.0 * gnss::kPi * extra_path_m * carrier_hz / gnss::kSpeedOfLight_mps;
  return std::complex<double>(1.0, 0.0) - g * std::polar(1.0, phase);
}

std::string AntennaModel::Validate() const {
  std::ostringstream out;
  auto bad = [&](const char* name, double v, const char* must) {
    out << "AntennaModel::" << name << " = " << v << ", must be " << must;
    return out.str();
  };
  if (!(lhcp_rejection_zenith_db >= 0.0 && std::isfinite(lhcp_rejection_zenith_db))) {
    return bad("lhcp_rejection_zenith_db", lhcp_rejection_zenith_db, "finite and >= 0");
  }
  if (!(lhcp_rejection_horizon_db >= 0.0 && std::isfinite(lhcp_rejection_horizon_db))) {
    return bad("lhcp_rejection_horizon_db", lhcp_rejection_horizon_db, "finite and >= 0");
  }
  if (!(pattern_b > 0.0 && std::isfinite(pattern_b))) {
    return bad("pattern_b", pattern_b, "finite and > 0");
  }
  if (!(pattern_a_per_deg >= 0.0 && std::isfinite(pattern_a_per_deg))) {
    return bad("pattern_a_per_deg", pattern_a_per_deg, "finite and >= 0");
  }
  if (!(below_horizon_extra_loss_db >= 0.0 && std::isfinite(below_horizon_extra_loss_db))) {
    return bad("below_horizon_extra_loss_db", below_horizon_extra_loss_db, "finite and >= 0");
  }
  if (vehicle.enabled) {
    if (!(vehicle.roof_height_m > 0.0 && vehicle.roof_height_m <= 1.0)) {
      return bad("vehicle.roof_height_m", vehicle.roof_height_m, "in (0, 1]");
    }
    if (!(vehicle.roof_edge_m > 0.0 && vehicle.roof_edge_m <= 5.0)) {
      return bad("vehicle.roof_edge_m", vehicle.roof_edge_m, "in (0, 5]");
    }
    if (!(vehicle.front_to_back_db >= 0.0 && vehicle.front_to_back_db <= 60.0)) {
      return bad("vehicle.front_to_back_db", vehicle.front_to_back_db, "in [0, 60]");
    }
    if (!(vehicle.roof_shadow_db >= 0.0 && vehicle.roof_shadow_db <= 60.0)) {
      return bad("vehicle.roof_shadow_db", vehicle.roof_shadow_db, "in [0, 60]");
    }
  }
  return "";
}

}  // namespace canyon::sim
