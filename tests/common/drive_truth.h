// Reference trajectories of the real drives in ../shared/data (see their NOTES.md), read into
// one form: GPST instants with ECEF positions, linearly interpolated between rows.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/time.h"

namespace canyon::testing {

// Berlin Potsdamer Platz (smartLoc): a car, u-blox L1 GPS + GLONASS at 5 Hz, RINEX 2.11; the
// GPS and GLONASS broadcast files of the day. Truth: `point3 t X Y Z ...`, t = GPST - first
// epoch (2016-06-06 11:10:41.7 GPST).
inline const std::string kBerlinObs = "berlin-smartloc-potsdamer-2016/Berlin_Potsdamer_Platz.obs";
inline const std::vector<std::string> kBerlinNavs = {"berlin-smartloc-potsdamer-2016/brdc1580.16n",
                                                     "berlin-smartloc-potsdamer-2016/brdc1580.16g"};
inline const std::string kBerlinTruth =
    "berlin-smartloc-potsdamer-2016/Berlin_Potsdamer_Platz_GT.txt";

// Kowloon (PolyU IPNL): a car, u-blox F9P at 1 Hz, RINEX 3.03; the HKSC mixed broadcast file
// and base station. Truth: columns 3-6 = GPS TOW (GPST), latitude, longitude, height.
inline const std::string kKowloonObs = "hk-kowloon-f9p-rtk-2021/20210610.klt1.ublox.f9p.obs";
inline const std::vector<std::string> kKowloonNavs = {"hk-kowloon-f9p-rtk-2021/hksc1610.nav"};
inline const std::string kKowloonTruth = "hk-kowloon-f9p-rtk-2021/ground_truth.txt";

class Trajectory {
 public:
  void Add(const gnss::GpsTime& t, const Eigen::Vector3d& pos_ecef) { rows_[t.ns()] = pos_ecef; }
  std::size_t size() const { return rows_.size(); }

  // The position at t, linearly interpolated between the two rows around it when they are at
  // most max_gap_s apart; a row within 1 ms is taken as it is. nullopt outside.
  std::optional<Eigen::Vector3d> At(const gnss::GpsTime& t, double max_gap_s = 1.5) const {
    if (rows_.empty()) return std::nullopt;
    const std::int64_t ns = t.ns();
    auto hi = rows_.lower_bound(ns);
    if (hi != rows_.end() && std::llabs(hi->first - ns) <= 1000000) return hi->second;
    if (hi != rows_.begin()) {
      auto lo = std::prev(hi);
      if (std::llabs(lo->first - ns) <= 1000000) return lo->second;
      if (hi == rows_.end()) return std::nullopt;
      const double gap = static_cast<double>(hi->first - lo->first) * 1e-9;
      if (gap > max_gap_s) return std::nullopt;
      const double f = static_cast<double>(ns - lo->first) * 1e-9 / gap;
      return lo->second + f * (hi->second - lo->second);
    }
    return std::nullopt;
  }

 private:
  std::map<std::int64_t, Eigen::Vector3d> rows_;
};

inline Trajectory ReadBerlinTruth(const std::string& path) {
  Trajectory out;
  const gnss::GpsTime t0 =
      gnss::GpsTimeFromCivil(gnss::CivilTime{2016, 6, 6, 11, 10, 41'700'000'000LL},
                             gnss::TimeSystem::kGpst);
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string tag;
    double t = 0, x = 0, y = 0, z = 0;
    if (!(ss >> tag >> t >> x >> y >> z) || tag != "point3") continue;
    // The stamps are float32 seconds (0.29999995): round to the millisecond.
    out.Add(t0 + std::round(t * 1000.0) / 1000.0, Eigen::Vector3d(x, y, z));
  }
  return out;
}

inline Trajectory ReadKowloonTruth(const std::string& path) {
  Trajectory out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    double unix_s = 0, week = 0, tow = 0, lat = 0, lon = 0, h = 0;
    if (!(ss >> unix_s >> week >> tow >> lat >> lon >> h)) continue;
    out.Add(gnss::GpsTime::FromWeekTow(static_cast<int>(week), tow),
            gnss::EcefFromGeodetic({lat * gnss::kDegToRad, lon * gnss::kDegToRad, h}));
  }
  return out;
}

// Horizontal error (m) of pos_ecef against truth_ecef, in the truth's horizon.
inline double HorizontalErrorM(const Eigen::Vector3d& truth_ecef, const Eigen::Vector3d& pos_ecef) {
  const gnss::LocalEnuFrame frame(gnss::GeodeticFromEcef(truth_ecef));
  const Eigen::Vector3d e = frame.EnuFromEcef(pos_ecef);
  return std::hypot(e.x(), e.y());
}

// Median and 95th percentile (nearest rank) of a sample.
struct ErrorStats {
  std::size_t n = 0;
  double median_m = NAN, p95_m = NAN, max_m = NAN;
};
inline ErrorStats StatsOf(std::vector<double> v) {
  ErrorStats s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  s.median_m = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  s.p95_m = v[std::min(n - 1, static_cast<std::size_t>(std::ceil(0.95 * n)) - 1)];
  s.max_m = v.back();
  return s;
}

// The epochs more than beyond_m from the truth where a reference method (wls-fde) was within
// within_m (the "no blow-ups"); the two error lists are epoch by epoch.
inline int BlowUps(const std::vector<double>& method_m,
                   const std::vector<double>& reference_m,
                   double beyond_m = 100.0,
                   double within_m = 30.0) {
  int n = 0;
  for (std::size_t i = 0; i < method_m.size() && i < reference_m.size(); ++i) {
    n += method_m[i] > beyond_m && reference_m[i] <= within_m;
  }
  return n;
}

// One row of a results table: "  name  N epochs  median .. m  p95 .. m  max .. m".
inline void PrintStats(const std::string& name, const ErrorStats& s) {
  std::printf("  %-22s %4zu epochs  median %6.2f m  p95 %6.2f m  max %7.2f m\n",
              name.c_str(),
              s.n,
              s.median_m,
              s.p95_m,
              s.max_m);
}

}  // namespace canyon::testing
