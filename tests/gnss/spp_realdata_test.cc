// SPP on real receiver files with ground truth, with RTKLIB's rnx2rtkp run on the same files
// in the same test as the peer. Data: ../shared/data (see each folder's NOTES.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/rinex_obs.h"
#include "canyon/gnss/spp.h"
#include "canyon/gnss/statistics.h"
#include "rtklib_peer.h"
#include "shared_datasets.h"
#include "test_paths.h"

namespace canyon::gnss {
namespace {

using canyon::testing::SharedDataPath;

double HorizontalError(const LocalEnuFrame& truth, const Eigen::Vector3d& pos_ecef) {
  const Eigen::Vector3d e = truth.EnuFromEcef(pos_ecef);
  return std::hypot(e.x(), e.y());
}

struct Dataset {
  ObsData obs;
  NavData nav;
};

Dataset Load(const std::string& obs, const std::vector<std::string>& navs) {
  Dataset d;
  auto o = ReadRinexObsFile(SharedDataPath(obs));
  EXPECT_TRUE(o.ok()) << (o.errors.empty() ? "" : o.errors.front().ToString());
  std::vector<std::string> paths;
  for (const auto& n : navs) paths.push_back(SharedDataPath(n));
  auto n = ReadRinexNavFiles(paths);
  EXPECT_TRUE(n.ok()) << (n.errors.empty() ? "" : n.errors.front().ToString());
  d.obs = std::move(o.value);
  d.nav = std::move(n.value);
  return d;
}

std::size_t ObservationEpochs(const ObsData& obs) {
  return static_cast<std::size_t>(
      std::count_if(obs.epochs.begin(), obs.epochs.end(), [](const ObsEpoch& e) {
        return e.IsObservation() && e.has_time;
      }));
}

// Epochs are matched to the nearest 0.1 s: RTKLIB tags its single solutions with the
// receiver time corrected by the estimated clock offset (up to a millisecond for u-blox).
long long EpochKey(const GpsTime& t) { return std::llround(static_cast<double>(t.ns()) * 1e-8); }

// Horizontal errors of the canyon solutions, keyed by EpochKey.
std::map<long long, double> Errors(const std::vector<SppSolution>& sols,
                                   const LocalEnuFrame& truth) {
  std::map<long long, double> out;
  for (const auto& s : sols) {
    if (HasPosition(s.status)) out[EpochKey(s.time)] = HorizontalError(truth, s.rx_pos_ecef);
  }
  return out;
}

std::vector<double> Values(const std::map<long long, double>& m) {
  std::vector<double> v;
  for (const auto& [k, e] : m) v.push_back(e);
  return v;
}

TEST(SppRealData, SlacStaticEverySolvedWithinThreeMetres) {
  CANYON_REQUIRE_SHARED_DATA(canyon::testing::kSlacObs);
  const Dataset d = Load(canyon::testing::kSlacObs, {canyon::testing::kSlacNav});
  // Ground truth: the station position in the header (NOTES.md).
  const Eigen::Vector3d truth_ecef(canyon::testing::kSlacTruthEcef);
  ASSERT_TRUE(d.obs.header.approx_pos_ecef);
  EXPECT_LT((*d.obs.header.approx_pos_ecef - truth_ecef).norm(), 1e-3);
  const LocalEnuFrame truth = LocalEnuFrame::AtEcef(truth_ecef);

  for (SppMethod method : {SppMethod::kLs, SppMethod::kWls, SppMethod::kWlsFde}) {
    SppOptions o;
    o.method = method;
    const auto sols =
        SolveObservations(SppSolver(o), d.obs, d.nav, SignalPreferences::SingleFrequencyDefaults());
    const auto errors = Errors(sols, truth);
    EXPECT_EQ(sols.size(), 241u);
    EXPECT_EQ(errors.size(), 241u) << ToString(method) << ": every epoch must be solved";
    const double median = Median(Values(errors));
    std::printf("SLAC %-7s: %zu/%zu epochs, horizontal median %.2f m\n",
                std::string(ToString(method)).c_str(),
                errors.size(),
                sols.size(),
                median);
    EXPECT_LE(median, 3.0) << ToString(method);
  }
}

TEST(SppRealData, SlacAgreesWithRtklibEpochByEpoch) {
  CANYON_REQUIRE_SHARED_DATA(canyon::testing::kSlacObs);
  if (!canyon::testing::Rnx2rtkpAvailable())
    GTEST_SKIP() << "rnx2rtkp not installed (apt-get install rtklib)";
  const auto dir = canyon::testing::MakeTempDir("spp-slac");
  // Single mode with the broadcast ionosphere and Saastamoinen (rnx2rtkp's command-line
  // `-p 0` alone applies neither; that is the 2.8 m of the issue), GPS only, RAIM off.
  const auto conf = canyon::testing::WriteRtklibSingleConfig(dir, 1, false);
  const auto peer = canyon::testing::RunRnx2rtkp(
      "-k '" + conf.string() + "'",
      {SharedDataPath(canyon::testing::kSlacObs), SharedDataPath(canyon::testing::kSlacNav)},
      dir / "rtklib.pos");
  ASSERT_TRUE(peer);
  ASSERT_EQ(peer->size(), 241u);
  const Dataset d = Load(canyon::testing::kSlacObs, {canyon::testing::kSlacNav});
  const LocalEnuFrame truth =
      LocalEnuFrame::AtEcef(Eigen::Vector3d(canyon::testing::kSlacTruthEcef));
  SppOptions o;
  o.method = SppMethod::kWls;  // RTKLIB's single mode: WLS with its elevation error model
  const auto sols =
      SolveObservations(SppSolver(o), d.obs, d.nav, SignalPreferences::SingleFrequencyDefaults());
  std::map<long long, Eigen::Vector3d> ours;
  for (const auto& s : sols) {
    if (HasPosition(s.status)) ours[EpochKey(s.time)] = s.rx_pos_ecef;
  }
  std::vector<double> diffs, peer_errors;
  for (const auto& p : *peer) {
    const long long key = EpochKey(GpsTime::FromWeekTow(p.week, p.tow_s));
    ASSERT_TRUE(ours.count(key));
    diffs.push_back((ours[key] - p.pos_ecef).norm());
    peer_errors.push_back(HorizontalError(truth, p.pos_ecef));
  }
  const double max_diff = *std::max_element(diffs.begin(), diffs.end());
  std::printf(
      "SLAC canyon wls vs rnx2rtkp single: median 3D difference %.3f m, max %.3f m; "
      "RTKLIB horizontal median error %.2f m\n",
      Median(diffs),
      max_diff,
      Median(peer_errors));
  // Same models (broadcast orbits and clocks, Klobuchar, Saastamoinen, an RTKLIB-style
  // elevation weighting): the two agree to centimetres (measured: median 0.07 m, max 0.33 m,
  // mostly a 7 cm difference in height). What remains is in the details: Saastamoinen's
  // bending term, which RTKLIB leaves out (12 cm of slant delay at 15 deg), the gravity factor
  // on the wet part, and RTKLIB's rounding of the broadcast accuracy to URA-index bounds.
  EXPECT_LT(Median(diffs), 0.10);
  EXPECT_LT(max_diff, 0.50);
}

TEST(SppRealData, GeonetWithSpliceEventsEveryEpochSolved) {
  CANYON_REQUIRE_SHARED_DATA(canyon::testing::kGeonet0759Obs);
  const Dataset d = Load(canyon::testing::kGeonet0759Obs, {canyon::testing::kGeonet0759Nav});
  // RTKLIB's fixed static solution of 0759 against 3040 (the issue; NOTES.md).
  const LocalEnuFrame truth =
      LocalEnuFrame::AtEcef(Eigen::Vector3d(canyon::testing::kGeonet0759TruthEcef));
  ASSERT_EQ(ObservationEpochs(d.obs), 120u);
  const auto sols = SolveObservations(
      SppSolver(SppOptions{}), d.obs, d.nav, SignalPreferences::SingleFrequencyDefaults());
  const auto errors = Errors(sols, truth);
  EXPECT_EQ(errors.size(), 120u);
  const double median = Median(Values(errors));
  std::printf(
      "GEONET 0759 wls-fde: %zu/120 epochs, horizontal median %.2f m\n", errors.size(), median);
  EXPECT_LE(median, 2.0);
}

TEST(SppRealData, HongKongUrbanFdeSolvesAndBeatsRtklibRaim) {
  const std::string obs_rel = canyon::testing::kHkTstObs;
  CANYON_REQUIRE_SHARED_DATA(obs_rel);
  const std::vector<std::string> navs = canyon::testing::kHkTstNavs;
  const Dataset d = Load(obs_rel, navs);
  // Ground truth (groundTruth_TST.csv, NOTES.md): 22.299915404, 114.177707462, 4.890 m.
  const LocalEnuFrame truth(Geodetic{canyon::testing::kHkTstTruthLatDeg * kDegToRad,
                                     canyon::testing::kHkTstTruthLonDeg * kDegToRad,
                                     canyon::testing::kHkTstTruthHeightM});
  const std::size_t total = ObservationEpochs(d.obs);
  ASSERT_EQ(total, 986u);

  const auto sols = SolveObservations(
      SppSolver(SppOptions{}), d.obs, d.nav, SignalPreferences::SingleFrequencyDefaults());
  const auto errors = Errors(sols, truth);
  const double solved_fraction = static_cast<double>(errors.size()) / static_cast<double>(total);
  std::printf("HK TST wls-fde: %zu/%zu epochs solved (%.1f %%), horizontal median %.2f m\n",
              errors.size(),
              total,
              100 * solved_fraction,
              Median(Values(errors)));
  EXPECT_GE(solved_fraction, 0.95);

  if (!canyon::testing::Rnx2rtkpAvailable())
    GTEST_SKIP() << "rnx2rtkp not installed (apt-get install rtklib)";
  const auto dir = canyon::testing::MakeTempDir("spp-hk");
  // RTKLIB single mode, all systems (GPS, GLONASS, Galileo, QZSS, BeiDou), RAIM FDE on.
  const auto conf = canyon::testing::WriteRtklibSingleConfig(dir, 1 + 4 + 8 + 16 + 32, true);
  std::vector<std::string> files = {SharedDataPath(obs_rel)};
  for (const auto& n : navs) files.push_back(SharedDataPath(n));
  const auto peer =
      canyon::testing::RunRnx2rtkp("-k '" + conf.string() + "'", files, dir / "rtklib.pos");
  ASSERT_TRUE(peer);
  ASSERT_GT(peer->size(), 100u);
  std::vector<double> ours_common, peer_common;
  for (const auto& p : *peer) {
    const long long key = EpochKey(GpsTime::FromWeekTow(p.week, p.tow_s));
    const auto it = errors.find(key);
    if (it == errors.end()) continue;
    ours_common.push_back(it->second);
    peer_common.push_back(HorizontalError(truth, p.pos_ecef));
  }
  std::printf(
      "HK TST on the %zu epochs RTKLIB solves (of %zu): canyon median %.2f m, RTKLIB "
      "median %.2f m\n",
      ours_common.size(),
      peer->size(),
      Median(ours_common),
      Median(peer_common));
  EXPECT_GE(ours_common.size(), peer->size() * 95 / 100);
  EXPECT_LE(Median(ours_common), Median(peer_common));
}

// The HKSC CORS base of the Kowloon data set, which was refused whole until its blank
// SYS / PHASE SHIFT corrections became warnings (docs/rinex.md, "Deviations"), solved by
// canyon and by rnx2rtkp on the same two files; errors against the station's header position.
//  - `canyon solve`'s defaults (WLS-FDE, elevation weighting, 15 deg, GRECJ) against rnx2rtkp
//    single with all systems and RAIM: measured 0.818 m and 0.912 m horizontal medians;
//  - GPS alone, WLS against rnx2rtkp single without RAIM (the models compared as for SLAC):
//    epoch by epoch 0.098 m apart in the median (3D).
// With BeiDou the two differ by 1.2-1.6 m epoch by epoch (RTKLIB 2.4.3's BeiDou handling, not
// the reader's: GPS + GLONASS + Galileo agree to 0.22 m).
struct PeerComparison {
  std::size_t ours = 0, peer = 0, common = 0;
  double ours_median_m = NAN, peer_median_m = NAN, diff_median_m = NAN;
};

PeerComparison CompareWithRtklib(const Dataset& d,
                                 const SppOptions& options,
                                 int navsys,
                                 bool raim,
                                 const std::vector<std::string>& files,
                                 const LocalEnuFrame& truth,
                                 const std::string& name) {
  PeerComparison c;
  const auto sols = SolveObservations(
      SppSolver(options), d.obs, d.nav, SignalPreferences::SingleFrequencyDefaults());
  std::map<long long, Eigen::Vector3d> ours;
  for (const auto& s : sols) {
    if (HasPosition(s.status)) ours[EpochKey(s.time)] = s.rx_pos_ecef;
  }
  c.ours = ours.size();
  const auto dir = canyon::testing::MakeTempDir(name);
  const auto conf = canyon::testing::WriteRtklibSingleConfig(dir, navsys, raim);
  const auto peer =
      canyon::testing::RunRnx2rtkp("-k '" + conf.string() + "'", files, dir / "rtklib.pos");
  EXPECT_TRUE(peer);
  if (!peer) return c;
  c.peer = peer->size();
  std::vector<double> ours_common, peer_common, diffs;
  for (const auto& p : *peer) {
    const auto it = ours.find(EpochKey(GpsTime::FromWeekTow(p.week, p.tow_s)));
    if (it == ours.end()) continue;
    ours_common.push_back(HorizontalError(truth, it->second));
    peer_common.push_back(HorizontalError(truth, p.pos_ecef));
    diffs.push_back((it->second - p.pos_ecef).norm());
  }
  c.common = diffs.size();
  c.ours_median_m = Median(ours_common);
  c.peer_median_m = Median(peer_common);
  c.diff_median_m = Median(diffs);
  std::filesystem::remove_all(dir);
  return c;
}

TEST(SppRealData, KowloonBaseWithBlankPhaseShiftsAgreesWithRtklib) {
  const std::string obs_rel = canyon::testing::kKowloonBaseObs;
  const std::string nav_rel = canyon::testing::kKowloonNav;
  CANYON_REQUIRE_SHARED_DATA(obs_rel);
  const Dataset d = Load(obs_rel, {nav_rel});
  ASSERT_EQ(ObservationEpochs(d.obs), 205u);
  if (!canyon::testing::Rnx2rtkpAvailable())
    GTEST_SKIP() << "rnx2rtkp not installed (apt-get install rtklib)";
  const LocalEnuFrame truth =
      LocalEnuFrame::AtEcef(Eigen::Vector3d(canyon::testing::kKowloonBaseEcef));
  const std::vector<std::string> files = {SharedDataPath(obs_rel), SharedDataPath(nav_rel)};

  // canyon solve's defaults; rnx2rtkp with GPS, GLONASS, Galileo, QZSS, BeiDou and RAIM FDE.
  const PeerComparison all =
      CompareWithRtklib(d, SppOptions{}, 1 + 4 + 8 + 16 + 32, true, files, truth, "spp-hksc");
  std::printf(
      "HKSC base, canyon solve defaults vs rnx2rtkp single GRECJ + RAIM: %zu and %zu of 205 "
      "epochs; horizontal median canyon %.3f m, RTKLIB %.3f m on the %zu common epochs\n",
      all.ours,
      all.peer,
      all.ours_median_m,
      all.peer_median_m,
      all.common);
  EXPECT_EQ(all.ours, 205u);
  EXPECT_EQ(all.common, 205u);
  EXPECT_LT(all.ours_median_m, 1.5);
  EXPECT_LT(std::abs(all.ours_median_m - all.peer_median_m), 0.15);

  // GPS alone, the same models on both sides: agreement epoch by epoch.
  SppOptions gps;
  gps.method = SppMethod::kWls;
  gps.systems = *ParseConstellationSet("G");
  const PeerComparison g = CompareWithRtklib(d, gps, 1, false, files, truth, "spp-hksc-g");
  std::printf(
      "HKSC base, GPS, canyon wls vs rnx2rtkp single: horizontal median canyon %.3f m, RTKLIB "
      "%.3f m; median 3D difference %.3f m over %zu epochs\n",
      g.ours_median_m,
      g.peer_median_m,
      g.diff_median_m,
      g.common);
  EXPECT_EQ(g.common, 205u);
  EXPECT_LT(g.diff_median_m, 0.15);
  EXPECT_LT(std::abs(g.ours_median_m - g.peer_median_m), 0.05);
}

}  // namespace
}  // namespace canyon::gnss
