// fgo and sdm-fgo on the static u-blox F9P in Tsim Sha Tsui (../shared/data/hk-tst-f9p-static-
// 2020) with the PolyU model of the place (hk-tst-model), against wls-fde and the per-epoch
// aided methods of canyon solve. The surveyed point is the truth. The table printed is the one
// of docs/validation.md.
#include <cstdio>
#include <map>

#include <gtest/gtest.h>

#include "canyon/aiding/aided_solver.h"
#include "canyon/citymodels/load.h"
#include "canyon/fusion/gnss_graph.h"
#include "canyon/fusion/sdm_graph.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/rinex_obs.h"
#include "canyon/raytrace/scene.h"
#include "drive_truth.h"
#include "shared_datasets.h"
#include "test_paths.h"

namespace canyon::fusion {
namespace {

using testing::ErrorStats;
using testing::SharedDataPath;
using testing::StatsOf;

constexpr char kModel[] = "hk-tst-model/tst_enu.obj";

class HkTstSdmFgo : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!testing::SharedDataPresent(testing::kHkTstObs) || !testing::SharedDataPresent(kModel)) {
      GTEST_SKIP() << "real data not found under " << SharedDataPath("")
                   << " (the ../shared/data folder is absent; this test needs it)";
    }
    auto obs = gnss::ReadRinexObsFile(SharedDataPath(testing::kHkTstObs));
    ASSERT_TRUE(obs.ok());
    std::vector<std::string> navs;
    for (const auto& n : testing::kHkTstNavs) navs.push_back(SharedDataPath(n));
    auto nav = gnss::ReadRinexNavFiles(navs);
    ASSERT_TRUE(nav.ok());
    obs_ = std::move(obs.value);
    nav_ = std::move(nav.value);
    // The mesh's local metres refer to this point (docs/validation.md, "Issue 5").
    citymodels::LoadOptions load;
    load.origin = gnss::Geodetic{22.2998 * gnss::kDegToRad, 114.1782 * gnss::kDegToRad, 0.0};
    auto mesh = citymodels::LoadCityModel(SharedDataPath(kModel), load);
    ASSERT_TRUE(mesh.ok()) << mesh.errors.front().ToString();
    mesh_ = std::move(mesh.value);
    std::string error;
    scene_ = raytrace::Scene::Build(mesh_, &error);
    ASSERT_NE(scene_, nullptr) << error;
    truth_ = gnss::EcefFromGeodetic({testing::kHkTstTruthLatDeg * gnss::kDegToRad,
                                     testing::kHkTstTruthLonDeg * gnss::kDegToRad,
                                     testing::kHkTstTruthHeightM});
  }

  std::vector<double> Errors(const std::vector<gnss::SppSolution>& sols) const {
    std::vector<double> out;
    for (const auto& s : sols) {
      out.push_back(gnss::HasPosition(s.status) ? testing::HorizontalErrorM(truth_, s.rx_pos_ecef)
                                                : 1e9);
    }
    return out;
  }
  // The antenna stands 4.89 m above the model's ground (its surveyed height), as in
  // docs/validation.md.
  aiding::ShadowMatchingOptions Sdm() const {
    aiding::ShadowMatchingOptions o;
    o.height_above_ground_m = 4.89;
    o.grid.threads = 2;
    return o;
  }

  gnss::ObsData obs_;
  gnss::NavData nav_;
  citymodels::CityMesh mesh_;
  std::unique_ptr<raytrace::Scene> scene_;
  Eigen::Vector3d truth_;
};


std::vector<gnss::SppSolution> Solutions(const std::vector<FgoEpochResult>& r) {
  std::vector<gnss::SppSolution> out;
  for (const auto& e : r) out.push_back(e.solution);
  return out;
}

TEST_F(HkTstSdmFgo, FgoBeatsWlsFdeAndNothingBlowsUp) {
  const auto prefs = gnss::SignalPreferences::SingleFrequencyDefaults();
  const gnss::SppSolver spp{gnss::SppOptions{}};
  const std::vector<double> wls_m = Errors(gnss::SolveObservations(spp, obs_, nav_, prefs));
  const ErrorStats wls = StatsOf(wls_m);
  std::printf("HK TST static F9P, %zu epochs:\n", wls_m.size());
  testing::PrintStats("wls-fde", wls);
  for (const double memory_s : {0.0, 5.0}) {
    for (const aiding::AidedMethod method :
         {aiding::AidedMethod::kSdm, aiding::AidedMethod::kSdmNeWls}) {
      aiding::AidedOptions ao;
      ao.method = method;
      ao.sdm = Sdm();
      ao.sdm_memory_s = memory_s;
      aiding::AidedSolver solver(*scene_, ao);
      std::vector<gnss::SppSolution> sols;
      for (const auto& e : aiding::SolveObservationsAided(solver, obs_, nav_, prefs)) {
        sols.push_back(e.solution);
      }
      const std::vector<double> m = Errors(sols);
      const std::string name = std::string(aiding::ToString(method)) +
                               (memory_s > 0 ? " (tracked)" : " (snapshot)");
      testing::PrintStats(name, StatsOf(m));
      EXPECT_EQ(testing::BlowUps(m, wls_m), 0) << name;
    }
  }
  std::map<std::string, ErrorStats> fgo, sdm_fgo;
  for (const FgoMode mode : {FgoMode::kBatch, FgoMode::kWindow}) {
    const std::string tag(ToString(mode));
    FgoOptions fo;
    fo.mode = mode;
    fo.covariance = false;
    fgo[tag] = StatsOf(Errors(Solutions(SolveObservationsFgo(fo, obs_, nav_, prefs))));
    SdmFgoOptions so;
    so.fgo = fo;
    so.tracker.sdm = Sdm();
    const SdmFgoRun run = SolveObservationsSdmFgo(*scene_, so, obs_, nav_, prefs);
    std::vector<gnss::SppSolution> sols;
    for (const auto& e : run.epochs) sols.push_back(e.result.solution);
    const std::vector<double> m = Errors(sols);
    sdm_fgo[tag] = StatsOf(m);
    testing::PrintStats("fgo " + tag, fgo[tag]);
    testing::PrintStats("sdm-fgo " + tag, sdm_fgo[tag]);
    std::printf("    C/N0 levels %s %.1f / %.1f dB-Hz\n",
                run.calibrated ? "calibrated" : "as given",
                run.levels.nlos_cn0_dbhz,
                run.levels.los_cn0_dbhz);
    EXPECT_LT(fgo[tag].median_m, wls.median_m) << tag;
    EXPECT_LT(fgo[tag].p95_m, wls.p95_m) << tag;
    EXPECT_EQ(testing::BlowUps(m, wls_m), 0) << tag;
    // The city moves the factor graph by little here: the fix is within 1.5 m of the
    // surveyed point already, and the consistent region of shadow matching at this junction is
    // ~10 m wide and off-centre (docs/aiding.md). Within half a metre of fgo either way.
    EXPECT_LT(std::abs(sdm_fgo[tag].median_m - fgo[tag].median_m), 0.5) << tag;
    EXPECT_LT(std::abs(sdm_fgo[tag].p95_m - fgo[tag].p95_m), 1.0) << tag;
  }
}

}  // namespace
}  // namespace canyon::fusion
