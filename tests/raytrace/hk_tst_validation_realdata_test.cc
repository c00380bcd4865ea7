// The Hong Kong TST fixture against independent results and real signals:
//  - canyon's skymask from PolyU's TST KML against the AAE6102 skymask of the same model;
//  - the same model as OBJ (kml2obj.py) gives the same skymask as the KML;
//  - line of sight predicted with the model against the C/N0 a u-blox F9P recorded at the
//    surveyed point (../shared/data/hk-tst-f9p-static-2020): blocked satellites must be much
//    weaker than visible ones. The figures printed here are the table of docs/validation.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include <gtest/gtest.h>

#include "canyon/citymodels/load.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/measurement.h"
#include "canyon/gnss/orbit.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/rinex_obs.h"
#include "canyon/gnss/statistics.h"
#include "canyon/raytrace/los.h"
#include "canyon/raytrace/scene.h"
#include "canyon/raytrace/skymask.h"
#include "canyon/raytrace/skymask_io.h"
#include "los_classification.h"
#include "shared_datasets.h"
#include "test_paths.h"

namespace canyon::raytrace {
namespace {

using canyon::testing::SharedDataPath;
using gnss::kDegToRad;
using gnss::kRadToDeg;

constexpr char kKml[] = "hk-tst-model/demo_HK_TST_fix.kml";
constexpr char kObj[] = "hk-tst-model/tst_enu.obj";
constexpr char kAae6102Skymask[] = "hk-tst-model/skymask_TST_AAE6102_2413d9d.csv";

// The point the AAE6102 skymask was computed at (its provenance, hk-tst-f9p NOTES.md).
const gnss::Geodetic kSkymaskPoint{22.2998974 * kDegToRad, 114.1777367 * kDegToRad, 4.89};

std::unique_ptr<Scene> BuildScene(const std::string& rel, const gnss::Geodetic& origin) {
  citymodels::LoadOptions options;
  options.origin = origin;
  const auto model = citymodels::LoadCityModel(SharedDataPath(rel), options);
  EXPECT_TRUE(model.ok()) << (model.errors.empty() ? "" : model.errors.front().ToString());
  std::string error;
  auto scene = Scene::Build(model.value, &error);
  EXPECT_NE(scene, nullptr) << error;
  return scene;
}

struct Differences {
  double median_deg = 0.0, max_deg = 0.0;
};
Differences Compare(const Skymask& a, const Skymask& b) {
  EXPECT_EQ(a.elevation_rad.size(), b.elevation_rad.size());
  std::vector<double> d;
  for (std::size_t k = 0; k < std::min(a.elevation_rad.size(), b.elevation_rad.size()); ++k) {
    d.push_back(std::abs(a.elevation_rad[k] - b.elevation_rad[k]) * kRadToDeg);
  }
  return {gnss::Median(d), d.empty() ? NAN : *std::max_element(d.begin(), d.end())};
}

TEST(HkTstValidation, SkymaskFromTheKmlReproducesAae6102) {
  CANYON_REQUIRE_SHARED_DATA(kKml);
  CANYON_REQUIRE_SHARED_DATA(kAae6102Skymask);
  const gnss::Geodetic origin{kSkymaskPoint.lat_rad, kSkymaskPoint.lon_rad, 0.0};
  const auto scene = BuildScene(kKml, origin);
  ASSERT_NE(scene, nullptr);
  const Skymask ours = ComputeSkymask(*scene, {0.0, 0.0, kSkymaskPoint.height_m});
  const auto text = ReadTextFile(SharedDataPath(kAae6102Skymask));
  ASSERT_TRUE(text.ok());
  const auto reference = ParseAzimuthElevationCsv(text.value, kAae6102Skymask);
  ASSERT_TRUE(reference.ok()) << reference.errors.front().ToString();
  ASSERT_EQ(reference.value.elevation_rad.size(), 361u);
  const Differences d = Compare(ours, reference.value);
  std::printf("TST skymask, canyon (KML) vs AAE6102: median |diff| %.3f deg, max %.3f deg\n",
              d.median_deg, d.max_deg);
  EXPECT_LE(d.median_deg, 0.5);
}

TEST(HkTstValidation, ObjAndKmlGiveTheSameSkymask) {
  CANYON_REQUIRE_SHARED_DATA(kKml);
  CANYON_REQUIRE_SHARED_DATA(kObj);
  // tst_enu.obj is in ENU at 22.2998, 114.1782, h 0 (its header); the KML is placed at the
  // same origin so that both describe the same points.
  const gnss::Geodetic obj_origin{22.2998 * kDegToRad, 114.1782 * kDegToRad, 0.0};
  const auto kml_scene = BuildScene(kKml, obj_origin);
  const auto obj_scene = BuildScene(kObj, obj_origin);
  ASSERT_NE(kml_scene, nullptr);
  ASSERT_NE(obj_scene, nullptr);
  const gnss::LocalEnuFrame frame(obj_origin);
  const Eigen::Vector3d point_enu = frame.EnuFromEcef(gnss::EcefFromGeodetic(kSkymaskPoint));
  const Differences d =
      Compare(ComputeSkymask(*kml_scene, point_enu), ComputeSkymask(*obj_scene, point_enu));
  std::printf("TST skymask, KML vs OBJ of the same model: median |diff| %.3f deg, max %.3f deg\n",
              d.median_deg, d.max_deg);
  EXPECT_LE(d.max_deg, 0.1);
}

using Cn0Stats = canyon::testing::RunningMean;

TEST(HkTstValidation, PredictedBlockedSatellitesAreWeakInRealData) {
  CANYON_REQUIRE_SHARED_DATA(kKml);
  CANYON_REQUIRE_SHARED_DATA(canyon::testing::kHkTstObs);
  // The receiver at the surveyed point (groundTruth_TST.csv); the model in ENU around it.
  const gnss::Geodetic rx_geo{canyon::testing::kHkTstTruthLatDeg * kDegToRad,
                              canyon::testing::kHkTstTruthLonDeg * kDegToRad,
                              canyon::testing::kHkTstTruthHeightM};
  const auto scene = BuildScene(kKml, gnss::Geodetic{rx_geo.lat_rad, rx_geo.lon_rad, 0.0});
  ASSERT_NE(scene, nullptr);
  const auto obs = gnss::ReadRinexObsFile(SharedDataPath(canyon::testing::kHkTstObs));
  ASSERT_TRUE(obs.ok());
  std::vector<std::string> navs;
  for (const auto& n : canyon::testing::kHkTstNavs) navs.push_back(SharedDataPath(n));
  const auto nav = gnss::ReadRinexNavFiles(navs);
  ASSERT_TRUE(nav.ok());

  // Per constellation and for all: C/N0 of the satellites predicted visible and blocked.
  std::map<gnss::Constellation, std::pair<Cn0Stats, Cn0Stats>> by_system;
  Cn0Stats all_los, all_nlos;
  for (const auto& m : canyon::testing::ClassifyByLineOfSight(obs.value, nav.value, *scene, rx_geo)) {
    auto& stats = by_system[m.sat.constellation];
    (m.los ? stats.first : stats.second).Add(m.cn0_dbhz);
    (m.los ? all_los : all_nlos).Add(m.cn0_dbhz);
  }
  std::printf("LOS prediction vs recorded C/N0 at the TST point (%zu epochs):\n",
              obs.value.epochs.size());
  std::printf("| system | predicted LOS: n | mean C/N0 | predicted NLOS: n | mean C/N0 | difference |\n");
  for (const auto& [c, s] : by_system) {
    std::printf("| %s | %d | %.1f | %d | %.1f | %.1f |\n", std::string(gnss::ToString(c)).c_str(),
                s.first.n, s.first.Value(), s.second.n, s.second.Value(),
                s.first.Value() - s.second.Value());
  }
  std::printf("| all | %d | %.1f | %d | %.1f | %.1f |\n", all_los.n, all_los.Value(), all_nlos.n,
              all_nlos.Value(), all_los.Value() - all_nlos.Value());
  const auto& gps = by_system[gnss::Constellation::kGps];
  ASSERT_GT(gps.first.n, 1000);
  ASSERT_GT(gps.second.n, 500);
  EXPECT_GE(gps.first.Value() - gps.second.Value(), 12.0);
  EXPECT_GE(all_los.Value() - all_nlos.Value(), 12.0);
}

}  // namespace
}  // namespace canyon::raytrace
