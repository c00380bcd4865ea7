// Open-sky C/N0 curves of the built-in receiver models against real receivers:
//  - ublox-f9p: the HK TST F9P file (../shared/data/hk-tst-f9p-static-2020), the satellites the
//    PolyU TST model predicts visible at the surveyed point (line of sight as in
//    tests/raytrace/hk_tst_validation_realdata_test.cc). The model is GNSS-RUMS's M8T curve
//    shape, 10 log10(a el_deg + b), moved per constellation; the test holds the mean residual of
//    every constellation and every 10-degree elevation bin to it, and prints the free fit of
//    that form beside it.
//  - geodetic: the SLAC CORS station (Trimble NetR9, TRM59800.80 choke ring; open sky), every
//    GPS satellite above 10 deg. The model is a table of the 10-degree bin means.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/citymodels/load.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/measurement.h"
#include "canyon/gnss/orbit.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/rinex_obs.h"
#include "canyon/raytrace/los.h"
#include "canyon/raytrace/scene.h"
#include "canyon/sim/receiver_model.h"
#include "drive_truth.h"
#include "los_classification.h"
#include "shared_datasets.h"
#include "test_paths.h"

namespace canyon::sim {
namespace {

using canyon::testing::SharedDataPath;
using gnss::kDegToRad;
using gnss::kRadToDeg;

struct Sample {
  gnss::Constellation constellation;
  double el_deg;
  double cn0_dbhz;
};

using Mean = canyon::testing::RunningMean;

// Least squares of y = a x + b on (el_deg, 10^(C/N0/10)).
OpenSkyCn0Curve Fit(const std::vector<Sample>& samples) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const Sample& s : samples) {
    const double y = std::pow(10.0, s.cn0_dbhz / 10.0);
    sx += s.el_deg;
    sy += y;
    sxx += s.el_deg * s.el_deg;
    sxy += s.el_deg * y;
  }
  const double n = static_cast<double>(samples.size());
  const double a = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  OpenSkyCn0Curve fit;
  fit.a_per_deg = a;
  fit.b = (sy - a * sx) / n;
  return fit;
}

void PrintByElevation(const char* title,
                      const std::vector<Sample>& samples,
                      const OpenSkyCn0Curve& fit,
                      const OpenSkyCn0Curve& model) {
  std::printf("%s: fit a = %.2f, b = %.1f (%.1f dB-Hz at 10 deg, %.1f at 90 deg); model %.1f / %.1f\n",
              title, fit.a_per_deg, fit.b, fit.Cn0_dbhz(10 * kDegToRad), fit.Cn0_dbhz(90 * kDegToRad),
              model.Cn0_dbhz(10 * kDegToRad), model.Cn0_dbhz(90 * kDegToRad));
  std::printf("| elevation (deg) | n | mean C/N0 | fit | model |\n|---|---|---|---|---|\n");
  for (int lo = 0; lo < 90; lo += 10) {
    double sum = 0;
    int n = 0;
    for (const Sample& s : samples) {
      if (s.el_deg >= lo && s.el_deg < lo + 10) {
        sum += s.cn0_dbhz;
        ++n;
      }
    }
    if (n == 0) continue;
    const double mid = (lo + 5) * kDegToRad;
    std::printf("| %d-%d | %d | %.1f | %.1f | %.1f |\n", lo, lo + 10, n, sum / n, fit.Cn0_dbhz(mid),
                model.Cn0_dbhz(mid));
  }
  std::map<gnss::Constellation, std::pair<double, int>> by_system;
  for (const Sample& s : samples) {
    auto& [sum, n] = by_system[s.constellation];
    sum += s.cn0_dbhz - fit.Cn0_dbhz(s.el_deg * kDegToRad);
    ++n;
  }
  for (const auto& [c, v] : by_system) {
    std::printf("  %s: %d observations, mean residual to the fit %+.2f dB\n",
                std::string(gnss::ToString(c)).c_str(), v.second, v.first / v.second);
  }
}

TEST(ReceiverModelRealData, F9pCurveFromHkTstLineOfSightSatellites) {
  constexpr char kKml[] = "hk-tst-model/demo_HK_TST_fix.kml";
  CANYON_REQUIRE_SHARED_DATA(kKml);
  CANYON_REQUIRE_SHARED_DATA(canyon::testing::kHkTstObs);
  const gnss::Geodetic rx_geo{canyon::testing::kHkTstTruthLatDeg * kDegToRad,
                              canyon::testing::kHkTstTruthLonDeg * kDegToRad,
                              canyon::testing::kHkTstTruthHeightM};
  citymodels::LoadOptions load;
  load.origin = gnss::Geodetic{rx_geo.lat_rad, rx_geo.lon_rad, 0.0};
  const auto model = citymodels::LoadCityModel(SharedDataPath(kKml), load);
  ASSERT_TRUE(model.ok());
  std::string error;
  const auto scene = raytrace::Scene::Build(model.value, &error);
  ASSERT_NE(scene, nullptr) << error;
  const auto obs = gnss::ReadRinexObsFile(SharedDataPath(canyon::testing::kHkTstObs));
  ASSERT_TRUE(obs.ok());
  std::vector<std::string> navs;
  for (const auto& n : canyon::testing::kHkTstNavs) navs.push_back(SharedDataPath(n));
  const auto nav = gnss::ReadRinexNavFiles(navs);
  ASSERT_TRUE(nav.ok());

  std::vector<Sample> los;
  for (const auto& m : canyon::testing::ClassifyByLineOfSight(obs.value, nav.value, *scene, rx_geo)) {
    if (m.los) los.push_back({m.sat.constellation, m.azel.elevation_rad * kRadToDeg, m.cn0_dbhz});
  }
  ASSERT_GT(los.size(), 3000u);
  const OpenSkyCn0Curve fit = Fit(los);
  const ReceiverModel f9p = *ReceiverModelByName("ublox-f9p");
  Mean gps;
  for (const Sample& x : los) {
    if (x.constellation == gnss::Constellation::kGps) gps.Add(x.cn0_dbhz);
  }
  std::printf("HK TST F9P, predicted-LOS satellites: %zu observations, GPS %d with mean C/N0 %.1f "
              "dB-Hz\n", los.size(), gps.n, gps.Value());
  PrintByElevation("ublox-f9p", los, fit, f9p.cn0_curve);
  // The independent check of the data set's NOTES.md: 4592 predicted-LOS GPS observations with
  // a mean C/N0 of 42.4 dB-Hz.
  EXPECT_NEAR(gps.Value(), 42.4, 0.3);
  EXPECT_NEAR(gps.n, 4592, 100);
  // The model (curve + offset of each constellation) leaves no mean residual per constellation,
  // and at most 3 dB in any 10-degree bin holding 300 observations or more.
  std::map<gnss::Constellation, Mean> by_system;
  std::map<int, Mean> by_bin;
  for (const Sample& x : los) {
    const double r = x.cn0_dbhz - f9p.OpenSkyCn0_dbhz(x.constellation, x.el_deg * kDegToRad);
    by_system[x.constellation].Add(r);
    by_bin[10 * static_cast<int>(x.el_deg / 10.0)].Add(r);
  }
  for (const auto& [c, m] : by_system) {
    std::printf("  ublox-f9p model, %s: mean residual %+.2f dB (%d)\n",
                std::string(gnss::ToString(c)).c_str(), m.Value(), m.n);
    EXPECT_NEAR(m.Value(), 0.0, 0.5) << gnss::ToString(c);
  }
  for (const auto& [lo, m] : by_bin) {
    std::printf("  ublox-f9p model, %d-%d deg: mean residual %+.2f dB (%d)\n", lo, lo + 10,
                m.Value(), m.n);
    if (m.n >= 300) {
      EXPECT_NEAR(m.Value(), 0.0, 3.0) << lo;
    }
  }
}

// Issue 16: the open-sky curves of ublox-f9p and ublox-m8t against the two real drives, where
// no model of the streets is at hand: per 10-degree bin the upper quartile of the GPS C/N0
// (most of a drive's strongest quarter is line of sight above 20 deg) beside the model's
// open-sky value at the bin centre. Satellite elevations at the reference trajectory. Printed
// for docs/validation.md with each drive's installation offset (the median of quartile - model
// over the 20-50 deg bins). Asserted: the curve's shape carries over, the quartile - model
// differences of the 20-50 deg bins (300 observations or more each) within 3 dB of each
// other; the level does not (docs/validation.md).
struct DriveCn0 {
  std::map<int, std::vector<double>> gps_cn0_by_bin;  // 10-degree bins
};

DriveCn0 GpsCn0ByElevation(const gnss::ObsData& obs,
                           const gnss::NavData& nav,
                           const canyon::testing::Trajectory& truth) {
  DriveCn0 out;
  const auto preferences = gnss::SignalPreferences::SingleFrequencyDefaults();
  for (const gnss::ObsEpoch& epoch : obs.epochs) {
    if (!epoch.IsObservation()) continue;
    const auto rx = truth.At(epoch.time);
    if (!rx) continue;
    for (const gnss::CodeMeasurement& m :
         gnss::ExtractCodeMeasurements(obs.header, epoch, preferences)) {
      if (m.sat.constellation != gnss::Constellation::kGps || !m.cn0_dbhz) continue;
      const auto sat = gnss::SatelliteAtReception(nav, m.sat, epoch.time, m.pseudorange_m, *rx, {});
      if (!sat) continue;
      const double el_deg = gnss::AzElFromEcef(*rx, sat->sat.pos_ecef).elevation_rad * kRadToDeg;
      if (el_deg < 0.0) continue;
      out.gps_cn0_by_bin[10 * static_cast<int>(el_deg / 10.0)].push_back(*m.cn0_dbhz);
    }
  }
  return out;
}

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

void CheckDrive(const char* name, const DriveCn0& d, const ReceiverModel& model) {
  std::printf("%s, GPS C/N0 by elevation against %s's open-sky curve:\n"
              "| elevation | n | median | upper quartile | p90 | model | quartile - model |\n"
              "|---|---|---|---|---|---|---|\n",
              name, model.name.c_str());
  std::vector<double> shape_db;  // quartile - model, 20-50 deg
  for (const auto& [lo, v] : d.gps_cn0_by_bin) {
    const double model_dbhz =
        model.OpenSkyCn0_dbhz(gnss::Constellation::kGps, (lo + 5.0) * kDegToRad);
    const double q75 = Quantile(v, 0.75);
    std::printf("| %d-%d | %zu | %.1f | %.1f | %.1f | %.1f | %+.1f |\n", lo, lo + 10, v.size(),
                Quantile(v, 0.5), q75, Quantile(v, 0.9), model_dbhz, q75 - model_dbhz);
    if (lo >= 20 && lo < 50) {
      EXPECT_GE(v.size(), 300u) << name << " " << lo;
      shape_db.push_back(q75 - model_dbhz);
    }
  }
  ASSERT_EQ(shape_db.size(), 3u) << name;
  std::sort(shape_db.begin(), shape_db.end());
  const double spread_db = shape_db.back() - shape_db.front();
  std::printf("%s: installation offset %+.1f dB (20-50 deg), spread %.1f dB\n", name,
              shape_db[1], spread_db);
  EXPECT_LE(spread_db, 3.0) << name;
}

TEST(ReceiverModelRealData, DriveCn0AgainstTheOpenSkyCurves) {
  CANYON_REQUIRE_SHARED_DATA(canyon::testing::kKowloonObs);
  CANYON_REQUIRE_SHARED_DATA(canyon::testing::kBerlinObs);
  for (const bool kowloon : {true, false}) {
    const auto obs = gnss::ReadRinexObsFile(
        SharedDataPath(kowloon ? canyon::testing::kKowloonObs : canyon::testing::kBerlinObs));
    ASSERT_TRUE(obs.ok());
    std::vector<std::string> navs;
    for (const auto& n : kowloon ? canyon::testing::kKowloonNavs : canyon::testing::kBerlinNavs) {
      navs.push_back(SharedDataPath(n));
    }
    const auto nav = gnss::ReadRinexNavFiles(navs);
    ASSERT_TRUE(nav.ok());
    const canyon::testing::Trajectory truth =
        kowloon ? canyon::testing::ReadKowloonTruth(SharedDataPath(canyon::testing::kKowloonTruth))
                : canyon::testing::ReadBerlinTruth(SharedDataPath(canyon::testing::kBerlinTruth));
    ASSERT_GT(truth.size(), 100u);
    CheckDrive(kowloon ? "Kowloon F9P drive" : "Berlin u-blox drive",
               GpsCn0ByElevation(obs.value, nav.value, truth),
               *ReceiverModelByName(kowloon ? "ublox-f9p" : "ublox-m8t"));
  }
}

TEST(ReceiverModelRealData, GeodeticCurveFromSlacChokeRing) {
  CANYON_REQUIRE_SHARED_DATA(canyon::testing::kSlacObs);
  const auto obs = gnss::ReadRinexObsFile(SharedDataPath(canyon::testing::kSlacObs));
  ASSERT_TRUE(obs.ok());
  const auto nav = gnss::ReadRinexNavFiles({SharedDataPath(canyon::testing::kSlacNav)});
  ASSERT_TRUE(nav.ok());
  const Eigen::Vector3d rx_ecef(canyon::testing::kSlacTruthEcef[0], canyon::testing::kSlacTruthEcef[1],
                                canyon::testing::kSlacTruthEcef[2]);
  std::vector<Sample> samples;
  const auto preferences = gnss::SignalPreferences::SingleFrequencyDefaults();
  for (const gnss::ObsEpoch& epoch : obs.value.epochs) {
    if (!epoch.IsObservation()) continue;
    for (const gnss::CodeMeasurement& m :
         gnss::ExtractCodeMeasurements(obs.value.header, epoch, preferences)) {
      if (!m.cn0_dbhz || m.sat.constellation != gnss::Constellation::kGps) continue;
      const auto sat = gnss::SatelliteAtReception(nav.value, m.sat, epoch.time, m.pseudorange_m,
                                                  rx_ecef, gnss::EphemerisSelectionOptions{});
      if (!sat) continue;
      const gnss::AzEl azel = gnss::AzElFromEcef(rx_ecef, sat->sat.pos_ecef);
      if (azel.elevation_rad < 10.0 * kDegToRad) continue;
      samples.push_back({m.sat.constellation, azel.elevation_rad * kRadToDeg, *m.cn0_dbhz});
    }
  }
  ASSERT_GT(samples.size(), 1000u);
  const OpenSkyCn0Curve fit = Fit(samples);
  const ReceiverModel geodetic = *ReceiverModelByName("geodetic");
  PrintByElevation("geodetic (SLAC NetR9, GPS L1)", samples, fit, geodetic.cn0_curve);
  // The table is the bin means: each 10-degree bin from 10 to 70 deg at its centre, 70-90 merged
  // at 80 deg, within 0.1 dB (the table's rounding).
  std::map<int, Mean> bins;
  for (const Sample& x : samples) {
    bins[std::min(70, 10 * static_cast<int>(x.el_deg / 10.0))].Add(x.cn0_dbhz);
  }
  ASSERT_EQ(bins.size(), 7u);
  for (const auto& [lo, m] : bins) {
    const double centre_deg = lo == 70 ? 80.0 : lo + 5.0;
    EXPECT_NEAR(geodetic.cn0_curve.Cn0_dbhz(centre_deg * kDegToRad), m.Value(), 0.1) << lo;
  }
  // Between nodes the table interpolates, and it holds the last value to the zenith.
  EXPECT_NEAR(geodetic.cn0_curve.Cn0_dbhz(20 * kDegToRad), 0.5 * (37.6 + 41.7), 1e-9);
  EXPECT_DOUBLE_EQ(geodetic.cn0_curve.Cn0_dbhz(90 * kDegToRad), 50.7);
}

}  // namespace
}  // namespace canyon::sim
