// The sdm and sdm-ne-wls pipelines on exact synthetic measurements in the street canyon
// (synthetic_epoch.h): NLOS satellites 40 m long at 25 dB-Hz, LOS ones exact at 45 dB-Hz.
#include "canyon/aiding/aided_solver.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "canyon/aiding/street.h"
#include "canyon/gnss/constants.h"
#include "canyon/raytrace/scene.h"
#include "street_canyon.h"
#include "synthetic_epoch.h"

namespace canyon::aiding {
namespace {


const gnss::Geodetic& kOrigin = testing::kCanyonOrigin;
constexpr double kCanyonHeight = testing::kHalfSkyHeight;

class AidedSolverTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string error;
    scene_ = raytrace::Scene::Build(testing::StreetCanyon(kOrigin, kCanyonHeight), &error);
    ASSERT_NE(scene_, nullptr) << error;
    nav_ = testing::SyntheticNav();
  }
  AidedOptions Options(AidedMethod method) const {
    AidedOptions o;
    o.method = method;
    o.spp = testing::SyntheticSppOptions(gnss::SppMethod::kWlsFde);
    o.sdm.height_above_ground_m = 1.5;
    o.sdm.grid.threads = 1;
    return o;
  }
  StreetErrors Errors(const Eigen::Vector3d& pos_ecef, const Eigen::Vector3d& truth_enu) const {
    const Eigen::Vector3d d = frame_.EnuFromEcef(pos_ecef) - truth_enu;
    return AlongCrossStreetErrors(d.head<2>(), 0.0);  // the street runs north
  }
  const gnss::LocalEnuFrame frame_{kOrigin};
  std::unique_ptr<raytrace::Scene> scene_;
  gnss::NavData nav_;
};

TEST(AidedMethod, NamesRoundTrip) {
  for (const AidedMethod m : {AidedMethod::kSdm, AidedMethod::kSdmNeWls}) {
    EXPECT_EQ(AidedMethodFromString(ToString(m)), m);
  }
  EXPECT_EQ(ToString(AidedMethod::kSdmNeWls), "sdm-ne-wls");
  EXPECT_FALSE(AidedMethodFromString("wls-fde"));
  AidedOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.sdm.grid.radius_m = -1.0;
  EXPECT_EQ(o.Validate(), "ShadowMatchingOptions::grid.radius_m = -1, must be >= 0");
  o = AidedOptions();
  o.sdm_memory_s = -3.0;
  EXPECT_EQ(o.Validate(), "AidedOptions::sdm_memory_s = -3.000000, must be >= 0");
}

// The integrity check's options, on their own and through AidedOptions.
TEST(IntegrityOptions, ValidateNamesTheMemberAndItsValue) {
  EXPECT_EQ(IntegrityOptions{}.Validate(), "");
  IntegrityOptions i;
  i.k_h = 0.0;
  EXPECT_EQ(i.Validate(), "IntegrityOptions::k_h = 0.000000, must be > 0");
  i = IntegrityOptions();
  i.min_protection_m = -1.0;
  EXPECT_EQ(i.Validate(), "IntegrityOptions::min_protection_m = -1.000000, must be >= 0");
  i.min_protection_m = std::nan("");
  EXPECT_EQ(i.Validate(), "IntegrityOptions::min_protection_m = nan, must be >= 0");
  AidedOptions o;
  o.integrity = i;
  EXPECT_EQ(o.Validate(), i.Validate());
}

// Across the street the shadows tell where the receiver is; the NLOS-biased SPP fix does not.
// Printed: the errors of each step, for a receiver at several points across the street.
TEST_F(AidedSolverTest, ShadowMatchingAndExclusionBeatTheBiasedFix) {
  const gnss::GpsTime t = testing::SyntheticEpoch();
  int checked = 0, within_cell = 0;
  for (const double x_true : {-6.7, -3.1, 0.4, 3.3, 7.2}) {
    const Eigen::Vector3d truth(x_true, 12.0, 1.5);
    const auto data = testing::MeasureAt(*scene_, nav_, t, truth, 120.0, 40.0);
    AidedSolver sdm(*scene_, Options(AidedMethod::kSdm));
    AidedSolver ne(*scene_, Options(AidedMethod::kSdmNeWls));
    const AidedEpoch a = sdm.Solve(t, data.measurements, nav_);
    const AidedEpoch b = ne.Solve(t, data.measurements, nav_);
    ASSERT_TRUE(gnss::HasPosition(a.initial.status));
    ASSERT_TRUE(a.matched()) << ToString(a.sdm.status);
    ASSERT_TRUE(gnss::HasPosition(b.solution.status));
    const StreetErrors spp = Errors(a.initial.rx_pos_ecef, truth);
    const StreetErrors matched = Errors(a.solution.rx_pos_ecef, truth);
    const double spp_3d = (frame_.EnuFromEcef(a.initial.rx_pos_ecef) - truth).norm();
    const double ne_3d = (frame_.EnuFromEcef(b.solution.rx_pos_ecef) - truth).norm();
    std::printf(
        "x %5.1f: %zu sats, %zu NLOS; wls-fde cross %6.2f along %6.2f (3D %.2f); sdm "
        "cross %5.2f along %6.2f (%d best of %d); sdm-ne-wls 3D %.3f, %zu excluded\n",
        x_true,
        data.measurements.size(),
        data.blocked.size(),
        spp.cross_m,
        spp.along_m,
        spp_3d,
        matched.cross_m,
        matched.along_m,
        a.sdm.num_best,
        a.sdm.num_candidates,
        ne_3d,
        b.excluded_nlos.size());
    // sdm: the shadow-matching position with the SPP clock and bookkeeping, at 1.5 m.
    EXPECT_EQ(a.solution.rx_pos_ecef, a.sdm.pos_ecef);
    EXPECT_EQ(a.solution.rx_clock_bias_m, a.initial.rx_clock_bias_m);
    EXPECT_NEAR(frame_.EnuFromEcef(a.solution.rx_pos_ecef).z(), 1.5, 1e-6);
    // Scored satellites carry their C/N0's probability: 1 or 0 here.
    for (const ObservedSatellite& s : a.satellites) {
      EXPECT_TRUE(s.los_probability == 0.0 || s.los_probability == 1.0);
    }
    // The constellation's shadow edges rarely fall within a metre of the receiver, so the
    // closed-form bound (half a cell, shadow_matching_test.cc) becomes: never worse across
    // the street than the fix, or than one cell.
    EXPECT_LE(std::abs(matched.cross_m), std::max(2.0, std::abs(spp.cross_m))) << x_true;
    within_cell += std::abs(matched.cross_m) <= 2.0;
    // sdm-ne-wls: the hidden satellites go; what is left is exact.
    if (b.excluded_nlos.size() == data.blocked.size()) {
      auto e = b.excluded_nlos, d = data.blocked;
      std::sort(e.begin(), e.end());
      std::sort(d.begin(), d.end());
      EXPECT_EQ(e, d);
      EXPECT_LT(ne_3d, 0.01);
      ++checked;
    }
    EXPECT_LT(ne_3d, spp_3d);
  }
  EXPECT_GE(checked, 3);  // the shadow-matching position predicts the truth's NLOS set
  EXPECT_GE(within_cell, 3);
}

TEST_F(AidedSolverTest, WithoutAnInitialFixTheEpochHasNoPosition) {
  AidedSolver solver(*scene_, Options(AidedMethod::kSdmNeWls));
  const AidedEpoch e = solver.Solve(testing::SyntheticEpoch(), {}, nav_);
  EXPECT_FALSE(gnss::HasPosition(e.solution.status));
  EXPECT_FALSE(e.matched());
}

// A file of three identical epochs through SolveObservationsAided: every epoch solved, the
// second and third from the candidate cache; with stride 2, epochs 1 and 3.
TEST_F(AidedSolverTest, SolvesEveryObservationEpochOfAFile) {
  const Eigen::Vector3d truth(3.3, 12.0, 1.5);
  const gnss::GpsTime t = testing::SyntheticEpoch();
  gnss::ObsData obs;
  obs.header.signal_strength_unit = "DBHZ";
  for (const gnss::Constellation c :
       {gnss::Constellation::kGps, gnss::Constellation::kGalileo, gnss::Constellation::kBeidou}) {
    const char band = c == gnss::Constellation::kBeidou ? '2' : '1';
    const char attribute = c == gnss::Constellation::kBeidou ? 'I' : 'C';
    obs.header.codes[gnss::Index(c)] = {{'C', band, attribute}, {'S', band, attribute}};
  }
  for (int k = 0; k < 3; ++k) {
    const auto data = testing::MeasureAt(*scene_, nav_, t + k, truth, 120.0, 40.0);
    gnss::ObsEpoch epoch;
    epoch.time = t + k;
    for (const gnss::CodeMeasurement& m : data.measurements) {
      gnss::SatObservation s;
      s.sat = m.sat;
      s.values = {gnss::ObsValue{m.pseudorange_m, true}, gnss::ObsValue{*m.cn0_dbhz, true}};
      epoch.sats.push_back(s);
    }
    obs.epochs.push_back(epoch);
  }
  AidedSolver solver(*scene_, Options(AidedMethod::kSdmNeWls));
  std::size_t last_done = 0;
  const auto all = SolveObservationsAided(solver,
                                          obs,
                                          nav_,
                                          gnss::SignalPreferences::SingleFrequencyDefaults(),
                                          [&](std::size_t done, std::size_t total) {
                                            EXPECT_EQ(total, 3u);
                                            last_done = done;
                                          });
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(last_done, 3u);
  for (const AidedEpoch& e : all) {
    EXPECT_TRUE(e.matched());
    EXPECT_LT((frame_.EnuFromEcef(e.solution.rx_pos_ecef) - truth).norm(), 0.05);
  }
  EXPECT_EQ(all[1].sdm.grid.traced, 0);  // the same search area: all from the cache
  const auto strided = SolveObservationsAided(
      solver, obs, nav_, gnss::SignalPreferences::SingleFrequencyDefaults(), {}, 2);
  ASSERT_EQ(strided.size(), 2u);
  EXPECT_EQ(strided[1].solution.time, t + 2);
}

}  // namespace
}  // namespace canyon::aiding

namespace canyon::aiding {
namespace {

// The integrity check: a correction beyond the fix's protection level falls back to the fix,
// flagged; within it, it passes.
TEST_F(AidedSolverTest, ACorrectionBeyondTheProtectionLevelFallsBackFlagged) {
  const gnss::GpsTime t = testing::SyntheticEpoch();
  const auto data = testing::MeasureAt(*scene_, nav_, t, {-6.7, 12.0, 1.5}, 120.0, 40.0);
  for (const AidedMethod method : {AidedMethod::kSdm, AidedMethod::kSdmNeWls}) {
    AidedSolver loose(*scene_, Options(method));
    const AidedEpoch a = loose.Solve(t, data.measurements, nav_);
    ASSERT_TRUE(a.matched());
    EXPECT_EQ(a.integrity, gnss::Integrity::kPassed) << ToString(method);
    EXPECT_EQ(a.solution.integrity, gnss::Integrity::kPassed);
    EXPECT_GT(a.integrity_distance_m, 5.0);  // the correction of a biased fix
    EXPECT_LE(a.integrity_distance_m, a.protection_level_m);
    EXPECT_GE(a.protection_level_m, 40.0);  // the default floor
    AidedOptions o = Options(method);
    o.integrity.min_protection_m = 1.0;
    o.integrity.k_h = 0.1;
    AidedSolver strict(*scene_, o);
    const AidedEpoch b = strict.Solve(t, data.measurements, nav_);
    EXPECT_EQ(b.integrity, gnss::Integrity::kFellBack) << ToString(method);
    EXPECT_EQ(b.solution.integrity, gnss::Integrity::kFellBack);
    EXPECT_EQ(b.solution.rx_pos_ecef, b.initial.rx_pos_ecef);
    EXPECT_GT(b.integrity_distance_m, b.protection_level_m);
  }
  AidedOptions off = Options(AidedMethod::kSdm);
  off.integrity.enabled = false;
  AidedSolver unchecked(*scene_, off);
  EXPECT_EQ(unchecked.Solve(t, data.measurements, nav_).integrity, gnss::Integrity::kNotChecked);
}

// Tracked shadow matching in the aided solver: the epochs after the first carry the belief.
TEST_F(AidedSolverTest, TrackedShadowMatchingCarriesTheModes) {
  AidedOptions o = Options(AidedMethod::kSdm);
  o.sdm_memory_s = 5.0;
  AidedSolver solver(*scene_, o);
  const gnss::GpsTime t = testing::SyntheticEpoch();
  for (int k = 0; k < 3; ++k) {
    const auto data = testing::MeasureAt(*scene_, nav_, t + k, {3.3, 12.0, 1.5}, 120.0, 40.0);
    const AidedEpoch e = solver.Solve(t + k, data.measurements, nav_);
    ASSERT_TRUE(e.matched()) << k;
    EXPECT_FALSE(e.modes.empty());
    EXPECT_LE(std::abs(frame_.EnuFromEcef(e.solution.rx_pos_ecef).x() - 3.3), 4.0) << k;
  }
}

}  // namespace
}  // namespace canyon::aiding
