// Code double differences on a real 3.3 km baseline (GEONET 0759 rover, 3040 base, 2005,
// Trimble 5700, GPS L1 C/A), against the L1+L2 fixed static solution of RTKLIB's rnx2rtkp run
// on the same files in the same test. Data: ../shared/data/geonet-baseline-2005 (NOTES.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include <gtest/gtest.h>

#include "canyon/gnss/double_difference.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/rinex_obs.h"
#include "rtklib_peer.h"
#include "shared_datasets.h"
#include "test_paths.h"

namespace canyon::gnss {
namespace {

using canyon::testing::SharedDataPath;

const std::string kBaseObs = "geonet-baseline-2005/30400920.05o";
const std::string kBaseNav = "geonet-baseline-2005/30400920.05n";
// The base position RTKLIB's own test uses (NOTES.md; app/rnx2rtkp/gcc/makefile), ECEF m.
const Eigen::Vector3d kBaseEcef(-3978241.958, 3382840.234, 3649900.853);

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1.0 - f) + v[i + 1] * f : v[i];
}

ObsData LoadObs(const std::string& relative) {
  auto o = ReadRinexObsFile(SharedDataPath(relative));
  EXPECT_TRUE(o.ok()) << (o.errors.empty() ? "" : o.errors.front().ToString());
  return std::move(o.value);
}

TEST(DoubleDifferenceRealData, GeonetBaselineAgreesWithRtklibFixedSolution) {
  CANYON_REQUIRE_SHARED_DATA(canyon::testing::kGeonet0759Obs);
  CANYON_REQUIRE_SHARED_DATA(kBaseObs);
  if (!canyon::testing::Rnx2rtkpAvailable()) {
    GTEST_SKIP() << "rnx2rtkp not installed (apt-get install rtklib)";
  }

  // Reference: RTKLIB static relative positioning, L1+L2 carrier and code, integer ambiguities
  // fixed and held, GPS, 15 deg mask, the base held at kBaseEcef. Its last fixed epoch is the
  // rover position (the static filter has converged by then).
  const auto dir = canyon::testing::MakeTempDir("dd-geonet");
  char base_opt[128];
  std::snprintf(
      base_opt, sizeof base_opt, "-r %.4f %.4f %.4f", kBaseEcef.x(), kBaseEcef.y(), kBaseEcef.z());
  const auto peer =
      canyon::testing::RunRnx2rtkp(std::string("-p 3 -f 2 -h -m 15 -sys G ") + base_opt,
                                   {SharedDataPath(canyon::testing::kGeonet0759Obs),
                                    SharedDataPath(kBaseObs),
                                    SharedDataPath(canyon::testing::kGeonet0759Nav)},
                                   dir / "rtklib-static.pos");
  ASSERT_TRUE(peer) << "rnx2rtkp failed";
  std::vector<canyon::testing::PeerSolution> fixed;
  for (const auto& p : *peer) {
    if (p.quality == 1) fixed.push_back(p);
  }
  ASSERT_GE(fixed.size(), 100u) << "RTKLIB fixed " << fixed.size() << " of " << peer->size();
  const Eigen::Vector3d reference_ecef = fixed.back().pos_ecef;
  // It agrees with the fixed solution recorded with the data set (NOTES.md, shared_datasets.h).
  const double vs_recorded =
      (reference_ecef - Eigen::Vector3d(canyon::testing::kGeonet0759TruthEcef)).norm();
  EXPECT_LT(vs_recorded, 0.05);
  const LocalEnuFrame reference = LocalEnuFrame::AtEcef(reference_ecef);

  // canyon: per-epoch code DDs (GPS L1 C/A), the rover's SPP as its a-priori position.
  const ObsData rover_obs = LoadObs(canyon::testing::kGeonet0759Obs);
  const ObsData base_obs = LoadObs(kBaseObs);
  auto nav = ReadRinexNavFiles(
      {SharedDataPath(canyon::testing::kGeonet0759Nav), SharedDataPath(kBaseNav)});
  ASSERT_TRUE(nav.ok()) << (nav.errors.empty() ? "" : nav.errors.front().ToString());
  const DoubleDifferenceSolver solver{DdOptions{}};
  const std::vector<DdSolution> sols = SolveDoubleDifferenceObservations(
      solver, DdBatchOptions{}, rover_obs, base_obs, kBaseEcef, nav.value);

  std::vector<double> horizontal, vertical, baseline_diff;
  int epochs_with_exclusions = 0, exclusions = 0, not_isolated = 0, no_base = 0;
  double dd_count = 0.0;
  for (const DdSolution& s : sols) {
    if (s.status == DdStatus::kNoBaseEpoch) {
      ++no_base;
      continue;
    }
    // The consistency check never leaves an epoch without a baseline.
    ASSERT_TRUE(HasBaseline(s.status))
        << "epoch " << s.time.Tow_s() << ": " << ToString(s.status) << " " << s.error;
    const Eigen::Vector3d e = reference.EnuFromEcef(s.rover_pos_ecef);
    horizontal.push_back(std::hypot(e.x(), e.y()));
    vertical.push_back(std::abs(e.z()));
    baseline_diff.push_back(s.baseline_ecef.norm() - (reference_ecef - kBaseEcef).norm());
    exclusions += static_cast<int>(s.excluded.size());
    epochs_with_exclusions += s.excluded.empty() ? 0 : 1;
    not_isolated += s.status == DdStatus::kFaultNotIsolated ? 1 : 0;
    dd_count += static_cast<double>(s.dds.size());
  }
  const std::size_t n = horizontal.size();
  ASSERT_GT(n, 0u);
  const double mean = std::accumulate(horizontal.begin(), horizontal.end(), 0.0) / n;
  std::printf(
      "GEONET 0759-3040 (%.1f m) code-DD vs RTKLIB fixed static: %zu/%zu epochs solved "
      "(%d without a base epoch), %.1f DDs per epoch\n",
      (reference_ecef - kBaseEcef).norm(),
      n,
      sols.size(),
      no_base,
      dd_count / n);
  std::printf("  horizontal error: mean %.3f m, median %.3f m, p95 %.3f m, max %.3f m\n",
              mean,
              Quantile(horizontal, 0.5),
              Quantile(horizontal, 0.95),
              Quantile(horizontal, 1.0));
  std::printf(
      "  vertical |error|: median %.3f m, p95 %.3f m; baseline length error median %.3f m\n",
      Quantile(vertical, 0.5),
      Quantile(vertical, 0.95),
      Quantile(baseline_diff, 0.5));
  std::printf("  consistency check: %d exclusions in %d epochs, %d epochs fault-not-isolated\n",
              exclusions,
              epochs_with_exclusions,
              not_isolated);
  std::printf("  RTKLIB: %zu/%zu epochs fixed; reference vs recorded fix %.4f m\n",
              fixed.size(),
              peer->size(),
              vs_recorded);
  EXPECT_EQ(no_base, 0);
  EXPECT_EQ(n, 120u);
  EXPECT_LE(Quantile(horizontal, 0.5), 1.0);
}

}  // namespace
}  // namespace canyon::gnss

namespace canyon::gnss {
namespace {

// The consistency check on real noise: a 50 m fault added to one satellite's pseudorange at
// the base in every epoch (as an NLOS reception would add path) is excluded wherever the
// redundancy allows, and the rover position stays as good as without it, while the unchecked
// solution is pulled by metres. Truth: the recorded RTKLIB fix (shared_datasets.h).
TEST(DoubleDifferenceRealData, GeonetInjectedBaseFaultIsExcluded) {
  CANYON_REQUIRE_SHARED_DATA(canyon::testing::kGeonet0759Obs);
  CANYON_REQUIRE_SHARED_DATA(kBaseObs);
  const ObsData rover_obs = LoadObs(canyon::testing::kGeonet0759Obs);
  ObsData base_obs = LoadObs(kBaseObs);
  auto nav = ReadRinexNavFiles(
      {SharedDataPath(canyon::testing::kGeonet0759Nav), SharedDataPath(kBaseNav)});
  ASSERT_TRUE(nav.ok());
  const DoubleDifferenceSolver solver{DdOptions{}};
  const auto clean = SolveDoubleDifferenceObservations(
      solver, DdBatchOptions{}, rover_obs, base_obs, kBaseEcef, nav.value);

  const SatId faulty{Constellation::kGps, 28};
  const int c1 = base_obs.header.IndexOf(Constellation::kGps, ObsCode{'C', '1', 'C'});
  ASSERT_GE(c1, 0);
  for (ObsEpoch& e : base_obs.epochs) {
    for (SatObservation& so : e.sats) {
      if (so.sat == faulty && so.values[c1].present) so.values[c1].value += 50.0;
    }
  }
  const auto faulted = SolveDoubleDifferenceObservations(
      solver, DdBatchOptions{}, rover_obs, base_obs, kBaseEcef, nav.value);
  DdOptions unchecked_options;
  unchecked_options.consistency_check = false;
  const auto unchecked =
      SolveDoubleDifferenceObservations(DoubleDifferenceSolver(unchecked_options),
                                        DdBatchOptions{},
                                        rover_obs,
                                        base_obs,
                                        kBaseEcef,
                                        nav.value);
  ASSERT_EQ(clean.size(), faulted.size());
  ASSERT_EQ(clean.size(), unchecked.size());
  const LocalEnuFrame truth =
      LocalEnuFrame::AtEcef(Eigen::Vector3d(canyon::testing::kGeonet0759TruthEcef));
  const auto horizontal = [&](const DdSolution& s) {
    const Eigen::Vector3d e = truth.EnuFromEcef(s.rover_pos_ecef);
    return std::hypot(e.x(), e.y());
  };
  std::vector<double> h_clean, h_faulted, h_unchecked;
  int testable = 0, excluded_right = 0, excluded_wrong = 0;
  std::vector<double> diff;
  for (std::size_t i = 0; i < clean.size(); ++i) {
    ASSERT_TRUE(HasBaseline(faulted[i].status)) << ToString(faulted[i].status);
    const bool used = std::any_of(clean[i].dds.begin(), clean[i].dds.end(), [&](const auto& d) {
      return d.sat == faulty || d.reference == faulty;
    });
    // Exclusion needs 5 DDs or more (4 remain, redundancy 1).
    if (!used || clean[i].dds.size() < 5) continue;
    ++testable;
    for (const DdExclusion& ex : faulted[i].excluded) {
      (ex.sat == faulty ? excluded_right : excluded_wrong)++;
    }
    diff.push_back((faulted[i].rover_pos_ecef - clean[i].rover_pos_ecef).norm());
    h_clean.push_back(horizontal(clean[i]));
    h_faulted.push_back(horizontal(faulted[i]));
    h_unchecked.push_back(horizontal(unchecked[i]));
  }
  std::printf(
      "GEONET with +50 m on the base's G28: %d testable epochs, excluded in %d, "
      "%d other exclusions; |faulted - clean| median %.3f m, p95 %.3f m\n",
      testable,
      excluded_right,
      excluded_wrong,
      Quantile(diff, 0.5),
      Quantile(diff, 0.95));
  std::printf(
      "  horizontal error median over those epochs: clean %.3f m, faulted with the check "
      "%.3f m, faulted without it %.3f m\n",
      Quantile(h_clean, 0.5),
      Quantile(h_faulted, 0.5),
      Quantile(h_unchecked, 0.5));
  ASSERT_GT(testable, 50);
  EXPECT_LE(Quantile(h_faulted, 0.5), 1.0);
  EXPECT_GT(Quantile(h_unchecked, 0.5), 2.0 * Quantile(h_faulted, 0.5));
  EXPECT_EQ(excluded_right, testable);
  EXPECT_EQ(excluded_wrong, 0);
}

}  // namespace
}  // namespace canyon::gnss
