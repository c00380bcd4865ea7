// Inter-receiver code double differences on simulated open-sky data, where the baseline is
// known exactly, and the DD covariance checked against D Sigma D^T by hand.
#include "canyon/gnss/double_difference.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"
#include "canyon/sim/constellation.h"
#include "canyon/sim/open_sky.h"

namespace canyon::gnss {
namespace {

class DoubleDifferenceSimulated : public ::testing::Test {
 protected:
  void SetUp() override {
    t0_ = GpsTimeFromCivil(CivilTime{2020, 6, 3, 3, 0, 0});
    sim::SyntheticNavOptions o;
    o.toe = t0_;
    o.end = t0_ + 3600.0;
    sim::AddWalkerEphemerides(sim::GpsNominalPattern(), o, nav_);
    sim::AddWalkerEphemerides(sim::GalileoNominalPattern(), o, nav_);
    sim::AddGlonassEphemerides(o, nav_);
    nav_.gps_klobuchar = sim::TypicalKlobuchar();
    base_.id = "base";
    base_.rx_pos_ecef = EcefFromGeodetic({22.2983 * kDegToRad, 114.1796 * kDegToRad, 12.0});
    base_.clock = {1.0e-4, 5.0e-9};
    // Rover 120 m east, 80 m south and 15 m above the base, with a clock of its own.
    const LocalEnuFrame enu = LocalEnuFrame::AtEcef(base_.rx_pos_ecef);
    rover_.id = "rover";
    rover_.rx_pos_ecef = enu.EcefFromEnu(Eigen::Vector3d(120.0, -80.0, 15.0));
    rover_.clock = {-3.0e-4, -2.0e-8};
    // The receiver's atmosphere models are the truth: noise-free DDs are then exact up to the
    // simulator's 1 mm rounding of the pseudoranges.
    exact_.noise = false;
    exact_.iono_truth_scale = 1.0;
    exact_.tropo_truth_relative_humidity = 0.7;
  }

  std::vector<CodeMeasurement> Measure(const sim::SimulatedReceiver& rx,
                                       const GpsTime& t,
                                       const sim::OpenSkyOptions& o) {
    const ObsEpoch epoch = sim::SimulateOpenSkyEpoch(rx, nav_, t, t0_, o, rng_);
    return ExtractCodeMeasurements(
        sim::OpenSkyHeader(rx, nav_), epoch, SignalPreferences::SingleFrequencyDefaults());
  }

  Eigen::Vector3d TrueBaselineEcef() const { return rover_.rx_pos_ecef - base_.rx_pos_ecef; }

  // A rover a-priori position tens of metres off, as an SPP solution may be.
  Eigen::Vector3d RoverApriori() const {
    return rover_.rx_pos_ecef + Eigen::Vector3d(25.0, -40.0, 30.0);
  }

  DdSolution Solve(const DdOptions& o,
                   const GpsTime& t,
                   const std::vector<CodeMeasurement>& rover,
                   const std::vector<CodeMeasurement>& base) const {
    return DoubleDifferenceSolver(o).Solve(
        {t, rover, RoverApriori()}, {t, base, base_.rx_pos_ecef}, nav_);
  }

  double BaselineErrorM(const DdSolution& s) const {
    return (s.baseline_ecef - TrueBaselineEcef()).norm();
  }

  static const DdConstellationReport* Report(const DdSolution& s, Constellation c) {
    for (const auto& r : s.constellations) {
      if (r.constellation == c) return &r;
    }
    return nullptr;
  }

  static const DdSatelliteReport* Report(const DdSolution& s, const SatId& sat) {
    for (const auto& r : s.satellites) {
      if (r.sat == sat) return &r;
    }
    return nullptr;
  }

  // The GPS satellite used in a DD (not the reference) with the highest elevation above
  // min_elevation_rad... or any one when none is that high.
  static SatId HighGpsNonReference(const DdSolution& s) {
    SatId best;
    double best_el = -1.0;
    for (const DoubleDifference& dd : s.dds) {
      if (dd.constellation == Constellation::kGps && dd.elevation_rad > best_el) {
        best = dd.sat;
        best_el = dd.elevation_rad;
      }
    }
    return best;
  }

  static void AddBias(std::vector<CodeMeasurement>& meas, const SatId& sat, double bias_m) {
    for (auto& m : meas) {
      if (m.sat == sat) m.pseudorange_m += bias_m;
    }
  }

  GpsTime t0_;
  NavData nav_;
  sim::SimulatedReceiver base_, rover_;
  sim::OpenSkyOptions exact_;
  std::mt19937_64 rng_{11};
};

TEST(DoubleDifferenceOperator, ByHand) {
  // Three satellites, the second the reference: DD_1 = SD_0 - SD_1, DD_2 = SD_2 - SD_1.
  const Eigen::MatrixXd d = DoubleDifferenceOperator(3, 1);
  Eigen::MatrixXd expected(2, 3);
  expected << 1, -1, 0,  //
      0, -1, 1;
  EXPECT_EQ(d, expected);
  // Sigma_SD = diag(1, 4, 9): D Sigma D^T = [[1 + 4, 4], [4, 9 + 4]].
  const Eigen::Vector3d sd_var(1.0, 4.0, 9.0);
  Eigen::Matrix2d cov_expected;
  cov_expected << 5, 4,  //
      4, 13;
  EXPECT_EQ(Eigen::MatrixXd(d * sd_var.asDiagonal() * d.transpose()), cov_expected);
  // Two satellites, the first the reference.
  Eigen::MatrixXd two(1, 2);
  two << -1, 1;
  EXPECT_EQ(DoubleDifferenceOperator(2, 0), two);
}

TEST(DoubleDifferenceOptions, ValidateNamesTheMember) {
  EXPECT_EQ(DdOptions{}.Validate(), "");
  DdOptions o;
  o.elevation_mask_rad = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(o.Validate(), "DdOptions::elevation_mask_rad = nan, must be in [0, pi/2)");
  o = DdOptions{};
  o.min_dds = 3;
  EXPECT_NE(o.Validate().find("min_dds >= 4"), std::string::npos);
  o = DdOptions{};
  o.false_alarm_probability = 0.0;
  EXPECT_NE(o.Validate().find("false_alarm_probability"), std::string::npos);
  o = DdOptions{};
  o.systems.fill(false);
  EXPECT_EQ(o.Validate(), "DdOptions::systems: no constellation enabled");
  for (DdReferenceChoice c : {DdReferenceChoice::kHighestElevation, DdReferenceChoice::kBestCn0}) {
    EXPECT_EQ(DdReferenceChoiceFromString(ToString(c)), c);
  }
  EXPECT_FALSE(DdReferenceChoiceFromString("highest").has_value());
}

TEST(DoubleDifferenceOptions, BatchOptionsPassTheRoverSppMessageOn) {
  DdBatchOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.rover_spp.snr_mask_dbhz = -1.0;
  EXPECT_EQ(o.Validate(), "SppOptions::snr_mask_dbhz = -1.000000, must be in [0, 100)");
}

TEST_F(DoubleDifferenceSimulated, ZeroBaselineGivesZero) {
  // Identical observations (noise included) at both receivers: every DD is 0, so is the
  // baseline, whatever the a-priori position.
  sim::OpenSkyOptions noisy = exact_;
  noisy.noise = true;
  const auto meas = Measure(base_, t0_, noisy);
  const DdSolution s =
      DoubleDifferenceSolver(DdOptions{})
          .Solve({t0_, meas, base_.rx_pos_ecef + Eigen::Vector3d(30.0, -20.0, 10.0)},
                 {t0_, meas, base_.rx_pos_ecef},
                 nav_);
  ASSERT_EQ(s.status, DdStatus::kConverged) << s.error;
  EXPECT_LT(s.baseline_ecef.norm(), 1e-3);
  EXPECT_LT(s.baseline_enu.norm(), 1e-3);
  EXPECT_GE(s.dds.size(), 10u);
  for (const DoubleDifference& dd : s.dds) {
    EXPECT_EQ(dd.dd_m, 0.0);
    EXPECT_LT(std::abs(dd.residual_m), 1e-3);
  }
  EXPECT_LT(s.chi2_statistic, 1e-6);
  EXPECT_TRUE(s.excluded.empty());
}

TEST_F(DoubleDifferenceSimulated, NoiseFreeBaselineToTheMillimetre) {
  const DdOptions o;
  const LocalEnuFrame enu = LocalEnuFrame::AtEcef(base_.rx_pos_ecef);
  for (double dt : {0.0, 900.0, 2400.0}) {
    const GpsTime t = t0_ + dt;
    const DdSolution s = Solve(o, t, Measure(rover_, t, exact_), Measure(base_, t, exact_));
    ASSERT_EQ(s.status, DdStatus::kConverged) << ToString(s.status) << " " << s.error;
    EXPECT_LT(BaselineErrorM(s), 2e-3) << "at +" << dt << " s";
    EXPECT_LT((s.baseline_enu - Eigen::Vector3d(120.0, -80.0, 15.0)).norm(), 2e-3);
    EXPECT_LT((s.rover_pos_ecef - rover_.rx_pos_ecef).norm(), 2e-3);
    EXPECT_LT((s.baseline_enu - enu.enu_from_ecef() * s.baseline_ecef).norm(), 1e-9);
    // Three constellations, one reference each, and DDs from all of them.
    ASSERT_EQ(s.constellations.size(), 3u);
    for (const DdConstellationReport& r : s.constellations) {
      EXPECT_EQ(r.use, DdConstellationUse::kUsed) << ToString(r.constellation);
      ASSERT_TRUE(r.reference.has_value());
      EXPECT_EQ(r.num_dds, r.common_satellites - 1);
    }
    EXPECT_EQ(s.redundancy, static_cast<int>(s.dds.size()) - 3);
    EXPECT_LT(s.chi2_statistic, s.chi2_threshold);
    EXPECT_TRUE(s.excluded.empty());
    // Covariance and DOPs are consistent: PDOP^2 = HDOP^2 + VDOP^2, and the ENU covariance is
    // the rotated ECEF one.
    EXPECT_NEAR(
        s.dops.pdop * s.dops.pdop, s.dops.hdop * s.dops.hdop + s.dops.vdop * s.dops.vdop, 1e-9);
    EXPECT_GT(s.dops.pdop, 0.5);
    EXPECT_NEAR(s.baseline_cov_enu.trace(), s.baseline_cov_ecef.trace(), 1e-9);
  }
}

TEST_F(DoubleDifferenceSimulated, FarAprioriConverges) {
  const auto rover = Measure(rover_, t0_, exact_);
  const auto base = Measure(base_, t0_, exact_);
  // The base position itself as the rover's a-priori (144 m off), and a point 3 km away.
  for (const Eigen::Vector3d& start :
       {base_.rx_pos_ecef,
        Eigen::Vector3d(rover_.rx_pos_ecef + Eigen::Vector3d(2000, 1500, -1500))}) {
    const DdSolution s = DoubleDifferenceSolver(DdOptions{})
                             .Solve({t0_, rover, start}, {t0_, base, base_.rx_pos_ecef}, nav_);
    ASSERT_EQ(s.status, DdStatus::kConverged);
    EXPECT_LT(BaselineErrorM(s), 2e-3);
  }
}

TEST_F(DoubleDifferenceSimulated, CovarianceIsDSigmaDTransposed) {
  const DdSolution s =
      Solve(DdOptions{}, t0_, Measure(rover_, t0_, exact_), Measure(base_, t0_, exact_));
  ASSERT_EQ(s.status, DdStatus::kConverged);
  const int n = static_cast<int>(s.dds.size());
  ASSERT_EQ(s.dd_cov_m2.rows(), n);
  ASSERT_EQ(s.dd_cov_m2.cols(), n);
  // Each receiver's sigma from the weighting model at its own elevation; the SD variance is
  // their sum (the default DD model: elevation terms only, no broadcast-model terms).
  const WeightingOptions w = DefaultDdWeighting();
  const auto sd_var = [&](const SatId& sat) {
    const DdSatelliteReport* r = Report(s, sat);
    EXPECT_NE(r, nullptr);
    MeasurementQuality q;
    q.constellation = sat.constellation;
    q.elevation_rad = r->base_azel.elevation_rad;
    const double sb = PseudorangeSigma_m(w, q);
    // The rover's elevation was taken at the a-priori position; recompute it there.
    const auto state = SatelliteAtReception(nav_, sat, t0_, 2.2e7, RoverApriori(), {});
    EXPECT_TRUE(state.has_value());
    q.elevation_rad = AzElFromEcef(RoverApriori(), state->sat.pos_ecef).elevation_rad;
    const double sr = PseudorangeSigma_m(w, q);
    EXPECT_NEAR(r->sd_sigma_m * r->sd_sigma_m, sb * sb + sr * sr, 1e-6);
    return r->sd_sigma_m * r->sd_sigma_m;
  };
  // Closed form of D Sigma_SD D^T: sigma_s^2 + sigma_ref^2 on the diagonal, sigma_ref^2
  // between DDs sharing a reference, 0 across constellations.
  for (int k = 0; k < n; ++k) {
    for (int l = 0; l < n; ++l) {
      const DoubleDifference& a = s.dds[k];
      const DoubleDifference& b = s.dds[l];
      double expected = 0.0;
      if (k == l) {
        expected = sd_var(a.sat) + sd_var(a.reference);
      } else if (a.constellation == b.constellation) {
        EXPECT_EQ(a.reference, b.reference);
        expected = sd_var(a.reference);
      }
      EXPECT_NEAR(s.dd_cov_m2(k, l), expected, 1e-9) << k << ", " << l;
    }
    EXPECT_NEAR(s.dds[k].sigma_m, std::sqrt(s.dd_cov_m2(k, k)), 1e-12);
  }
}

TEST_F(DoubleDifferenceSimulated, BaselineDoesNotDependOnTheReference) {
  // With the full covariance the DD least-squares solution is the same whichever satellite is
  // the reference (a diagonal covariance would not be). Noisy data, so it could differ.
  sim::OpenSkyOptions noisy = exact_;
  noisy.noise = true;
  auto rover = Measure(rover_, t0_, noisy);
  auto base = Measure(base_, t0_, noisy);
  DdOptions by_elevation;
  const DdSolution a = Solve(by_elevation, t0_, rover, base);
  ASSERT_EQ(a.status, DdStatus::kConverged);
  // Give the lowest GPS satellite the best C/N0 at both receivers.
  SatId lowest;
  double lowest_el = 10.0;
  for (const DoubleDifference& dd : a.dds) {
    if (dd.constellation == Constellation::kGps && dd.elevation_rad < lowest_el) {
      lowest = dd.sat;
      lowest_el = dd.elevation_rad;
    }
  }
  for (auto* list : {&rover, &base}) {
    for (auto& m : *list) {
      if (m.sat == lowest) m.cn0_dbhz = 60.0;
    }
  }
  DdOptions by_cn0;
  by_cn0.reference = DdReferenceChoice::kBestCn0;
  const DdSolution b = Solve(by_cn0, t0_, rover, base);
  ASSERT_EQ(b.status, DdStatus::kConverged);
  ASSERT_TRUE(Report(b, Constellation::kGps)->reference.has_value());
  EXPECT_EQ(*Report(b, Constellation::kGps)->reference, lowest);
  EXPECT_NE(*Report(a, Constellation::kGps)->reference, lowest);
  EXPECT_GT(BaselineErrorM(a), 1e-3);  // the noise moves it
  EXPECT_LT((a.baseline_ecef - b.baseline_ecef).norm(), 1e-6);
  EXPECT_NEAR(a.chi2_statistic, b.chi2_statistic, 1e-6 * (1.0 + a.chi2_statistic));
  EXPECT_LT((a.baseline_cov_ecef - b.baseline_cov_ecef).norm(), 1e-9);
}

TEST_F(DoubleDifferenceSimulated, ReferenceChangesWhenTheHighestSatelliteSets) {
  const DdOptions o;
  const GpsTime t1 = t0_ + 30.0;
  const DdSolution first = Solve(o, t0_, Measure(rover_, t0_, exact_), Measure(base_, t0_, exact_));
  ASSERT_EQ(first.status, DdStatus::kConverged);
  const SatId ref = *Report(first, Constellation::kGps)->reference;
  // The reference is the highest GPS satellite of the epoch.
  for (const DoubleDifference& dd : first.dds) {
    if (dd.constellation == Constellation::kGps) {
      EXPECT_GE(dd.reference_elevation_rad, dd.elevation_rad);
    }
  }
  // Next epoch: the highest satellite is lost by both receivers (e.g. blocked).
  auto rover = Measure(rover_, t1, exact_);
  auto base = Measure(base_, t1, exact_);
  const auto drop = [&](std::vector<CodeMeasurement>& v) {
    v.erase(
        std::remove_if(v.begin(), v.end(), [&](const CodeMeasurement& m) { return m.sat == ref; }),
        v.end());
  };
  drop(rover);
  drop(base);
  const DdSolution second = Solve(o, t1, rover, base);
  ASSERT_EQ(second.status, DdStatus::kConverged);
  const SatId new_ref = *Report(second, Constellation::kGps)->reference;
  EXPECT_NE(new_ref, ref);
  EXPECT_EQ(Report(second, ref), nullptr);
  for (const DoubleDifference& dd : second.dds) {
    EXPECT_NE(dd.sat, ref);
    if (dd.constellation == Constellation::kGps) {
      EXPECT_EQ(dd.reference, new_ref);
    }
  }
  EXPECT_LT(BaselineErrorM(first), 2e-3);
  EXPECT_LT(BaselineErrorM(second), 2e-3);
  // Third epoch: it is back, and so is it as the reference.
  const GpsTime t2 = t0_ + 60.0;
  const DdSolution third = Solve(o, t2, Measure(rover_, t2, exact_), Measure(base_, t2, exact_));
  ASSERT_EQ(third.status, DdStatus::kConverged);
  EXPECT_EQ(*Report(third, Constellation::kGps)->reference, ref);
  EXPECT_LT(BaselineErrorM(third), 2e-3);
}

TEST_F(DoubleDifferenceSimulated, ConstellationWithOneCommonSatelliteIsReported) {
  auto rover = Measure(rover_, t0_, exact_);
  const auto base = Measure(base_, t0_, exact_);
  // The rover keeps one Galileo satellite and no GLONASS at all.
  SatId kept;
  bool have = false;
  std::vector<CodeMeasurement> kept_meas;
  for (const auto& m : rover) {
    if (m.sat.constellation == Constellation::kGlonass) continue;
    if (m.sat.constellation == Constellation::kGalileo) {
      if (have) continue;
      kept = m.sat;
      have = true;
    }
    kept_meas.push_back(m);
  }
  ASSERT_TRUE(have);
  const DdSolution s = Solve(DdOptions{}, t0_, kept_meas, base);
  ASSERT_EQ(s.status, DdStatus::kConverged);
  EXPECT_LT(BaselineErrorM(s), 2e-3);

  const DdConstellationReport* gal = Report(s, Constellation::kGalileo);
  ASSERT_NE(gal, nullptr);
  EXPECT_EQ(gal->use, DdConstellationUse::kOneCommonSatellite);
  EXPECT_EQ(gal->common_satellites, 1);
  EXPECT_EQ(gal->num_dds, 0);
  EXPECT_FALSE(gal->reference.has_value());
  EXPECT_EQ(Report(s, kept)->use, DdSatelliteUse::kAloneInConstellation);
  const DdConstellationReport* glo = Report(s, Constellation::kGlonass);
  ASSERT_NE(glo, nullptr);
  EXPECT_EQ(glo->use, DdConstellationUse::kNoCommonSatellite);
  EXPECT_EQ(glo->num_dds, 0);
  EXPECT_EQ(Report(s, Constellation::kGps)->use, DdConstellationUse::kUsed);
  for (const DoubleDifference& dd : s.dds) EXPECT_EQ(dd.constellation, Constellation::kGps);
  for (const DdSatelliteReport& r : s.satellites) {
    if (r.sat.constellation == Constellation::kGlonass ||
        (r.sat.constellation == Constellation::kGalileo && r.sat != kept)) {
      EXPECT_EQ(r.use, DdSatelliteUse::kNotCommon) << r.sat.ToString();
      EXPECT_TRUE(r.at_base);
      EXPECT_FALSE(r.at_rover);
    }
  }
}

TEST_F(DoubleDifferenceSimulated, ConsistencyCheckExcludesABiasedBaseSatellite) {
  const auto rover = Measure(rover_, t0_, exact_);
  auto base = Measure(base_, t0_, exact_);
  const DdSolution clean = Solve(DdOptions{}, t0_, rover, base);
  ASSERT_EQ(clean.status, DdStatus::kConverged);
  const SatId faulty = HighGpsNonReference(clean);
  AddBias(base, faulty, 50.0);  // e.g. an NLOS reception at the base

  DdOptions unchecked;
  unchecked.consistency_check = false;
  const DdSolution plain = Solve(unchecked, t0_, rover, base);
  ASSERT_EQ(plain.status, DdStatus::kConverged);
  EXPECT_GT(BaselineErrorM(plain), 0.3);  // the fault pulls the unchecked baseline
  EXPECT_GT(plain.chi2_statistic, plain.chi2_threshold);

  const DdSolution s = Solve(DdOptions{}, t0_, rover, base);
  ASSERT_EQ(s.status, DdStatus::kConverged);
  ASSERT_EQ(s.excluded.size(), 1u);
  const DdExclusion& ex = s.excluded.front();
  EXPECT_EQ(ex.sat, faulty);
  EXPECT_EQ(ex.reference, *Report(clean, Constellation::kGps)->reference);
  EXPECT_GT(ex.chi2_statistic, ex.chi2_threshold);
  EXPECT_GT(ex.normalized_residual, 10.0);
  EXPECT_NEAR(ex.estimated_bias_m, -50.0, 0.05);  // SD = rover - base
  ASSERT_TRUE(ex.final_residual_m.has_value());
  EXPECT_NEAR(*ex.final_residual_m, -50.0, 0.01);
  EXPECT_EQ(Report(s, faulty)->use, DdSatelliteUse::kExcludedByConsistencyCheck);
  EXPECT_LT(BaselineErrorM(s), 0.02);
  EXPECT_LE(s.chi2_statistic, s.chi2_threshold);
  EXPECT_EQ(s.dds.size() + 1, clean.dds.size());
}

TEST_F(DoubleDifferenceSimulated, ConsistencyCheckExcludesTwoBiasedSatellites) {
  const auto rover = Measure(rover_, t0_, exact_);
  auto base = Measure(base_, t0_, exact_);
  const DdSolution clean = Solve(DdOptions{}, t0_, rover, base);
  ASSERT_EQ(clean.status, DdStatus::kConverged);
  // One GPS and one Galileo satellite, neither a reference.
  SatId gps = HighGpsNonReference(clean), gal;
  for (const DoubleDifference& dd : clean.dds) {
    if (dd.constellation == Constellation::kGalileo) gal = dd.sat;
  }
  ASSERT_EQ(gal.constellation, Constellation::kGalileo);
  AddBias(base, gps, 50.0);
  AddBias(base, gal, 35.0);
  const DdSolution s = Solve(DdOptions{}, t0_, rover, base);
  ASSERT_EQ(s.status, DdStatus::kConverged);
  std::vector<SatId> excluded;
  for (const auto& e : s.excluded) excluded.push_back(e.sat);
  std::sort(excluded.begin(), excluded.end());
  std::vector<SatId> faulty = {gps, gal};
  std::sort(faulty.begin(), faulty.end());
  EXPECT_EQ(excluded, faulty);
  EXPECT_LT(BaselineErrorM(s), 0.02);
}

TEST_F(DoubleDifferenceSimulated, ConsistencyCheckFindsAFaultyReference) {
  auto rover = Measure(rover_, t0_, exact_);
  const auto base = Measure(base_, t0_, exact_);
  const DdSolution clean = Solve(DdOptions{}, t0_, rover, base);
  const SatId ref = *Report(clean, Constellation::kGps)->reference;
  AddBias(rover, ref, 50.0);  // every GPS DD carries -50 m
  const DdSolution s = Solve(DdOptions{}, t0_, rover, base);
  ASSERT_EQ(s.status, DdStatus::kConverged);
  ASSERT_EQ(s.excluded.size(), 1u);
  EXPECT_EQ(s.excluded.front().sat, ref);
  EXPECT_EQ(s.excluded.front().reference, ref);  // it was the reference
  EXPECT_NEAR(s.excluded.front().estimated_bias_m, 50.0, 0.05);
  const SatId new_ref = *Report(s, Constellation::kGps)->reference;
  EXPECT_NE(new_ref, ref);
  ASSERT_TRUE(s.excluded.front().final_residual_m.has_value());
  EXPECT_NEAR(*s.excluded.front().final_residual_m, 50.0, 0.01);
  EXPECT_LT(BaselineErrorM(s), 0.02);
}

TEST_F(DoubleDifferenceSimulated, ConsistencyCheckKeepsTheGeometry) {
  // GPS only, five common satellites: 4 DDs, redundancy 1. A fault is detected but excluding
  // anything would leave 3 DDs, below min_dds = 4: the solution stays, flagged.
  DdOptions o;
  o.systems = {true, false, false, false, false, false, false};
  auto rover = Measure(rover_, t0_, exact_);
  auto base = Measure(base_, t0_, exact_);
  std::vector<SatId> gps;
  for (const auto& m : base) {
    if (m.sat.constellation == Constellation::kGps) gps.push_back(m.sat);
  }
  ASSERT_GE(gps.size(), 6u);
  const DdSolution all = Solve(o, t0_, rover, base);
  ASSERT_EQ(all.status, DdStatus::kConverged);
  // Keep the reference and the four highest others (all above the mask).
  std::vector<DoubleDifference> dds = all.dds;
  std::sort(dds.begin(), dds.end(), [](const auto& a, const auto& b) {
    return a.elevation_rad > b.elevation_rad;
  });
  std::vector<SatId> keep = {dds[0].reference};
  for (int i = 0; i < 4; ++i) keep.push_back(dds[i].sat);
  const auto only = [&](std::vector<CodeMeasurement> v) {
    v.erase(std::remove_if(v.begin(),
                           v.end(),
                           [&](const CodeMeasurement& m) {
                             return std::find(keep.begin(), keep.end(), m.sat) == keep.end();
                           }),
            v.end());
    return v;
  };
  rover = only(rover);
  base = only(base);
  AddBias(base, keep[2], 50.0);
  const DdSolution s = Solve(o, t0_, rover, base);
  EXPECT_EQ(s.status, DdStatus::kFaultNotIsolated);
  EXPECT_TRUE(s.excluded.empty());
  EXPECT_EQ(s.dds.size(), 4u);
  EXPECT_EQ(s.redundancy, 1);
  EXPECT_GT(s.chi2_statistic, s.chi2_threshold);
  EXPECT_TRUE(HasBaseline(s.status));
}

TEST_F(DoubleDifferenceSimulated, BadInputIsAnErrorNotACrash) {
  const auto rover = Measure(rover_, t0_, exact_);
  const auto base = Measure(base_, t0_, exact_);
  const DoubleDifferenceSolver solver{DdOptions{}};
  {
    const DdSolution s =
        solver.Solve({t0_, rover, RoverApriori()}, {t0_, base, Eigen::Vector3d::Zero()}, nav_);
    EXPECT_EQ(s.status, DdStatus::kInvalidInput);
    EXPECT_EQ(s.error,
              "base position (0.000, 0.000, 0.000) m is not near the Earth's surface "
              "(|r| must be in 6000..10000 km)");
  }
  {
    const Eigen::Vector3d nan_pos =
        Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    const DdSolution s = solver.Solve({t0_, rover, nan_pos}, {t0_, base, base_.rx_pos_ecef}, nav_);
    EXPECT_EQ(s.status, DdStatus::kInvalidInput);
    EXPECT_EQ(s.error.rfind("rover a-priori position (nan, nan, nan) m", 0), 0u) << s.error;
  }
  {
    const DdSolution s =
        solver.Solve({t0_ + 30.0, rover, RoverApriori()}, {t0_, base, base_.rx_pos_ecef}, nav_);
    EXPECT_EQ(s.status, DdStatus::kInvalidInput);
    EXPECT_EQ(s.error,
              "rover and base time tags differ by 30.000000 s, more than max_epoch_offset_s = "
              "0.050000 s");
  }
  {
    auto twice = rover;
    twice.push_back(rover.front());
    const DdSolution s =
        solver.Solve({t0_, twice, RoverApriori()}, {t0_, base, base_.rx_pos_ecef}, nav_);
    EXPECT_EQ(s.status, DdStatus::kInvalidInput);
    EXPECT_EQ(s.error, "rover: " + rover.front().sat.ToString() + " measured twice in one epoch");
  }
  {
    // A NaN pseudorange loses that satellite, not the epoch.
    auto with_nan = rover;
    const SatId sat = with_nan[3].sat;
    with_nan[3].pseudorange_m = std::numeric_limits<double>::quiet_NaN();
    const DdSolution s =
        solver.Solve({t0_, with_nan, RoverApriori()}, {t0_, base, base_.rx_pos_ecef}, nav_);
    ASSERT_EQ(s.status, DdStatus::kConverged);
    EXPECT_EQ(Report(s, sat)->use, DdSatelliteUse::kInvalidMeasurement);
    EXPECT_LT(BaselineErrorM(s), 2e-3);
  }
  {
    // No measurements at all: a status, not a crash.
    const DdSolution s =
        solver.Solve({t0_, {}, RoverApriori()}, {t0_, base, base_.rx_pos_ecef}, nav_);
    EXPECT_EQ(s.status, DdStatus::kTooFewDoubleDifferences);
    EXPECT_FALSE(HasBaseline(s.status));
  }
}

TEST_F(DoubleDifferenceSimulated, ObservationFilesArePairedByEpoch) {
  ObsData rover_obs, base_obs;
  rover_obs.header = sim::OpenSkyHeader(rover_, nav_);
  base_obs.header = sim::OpenSkyHeader(base_, nav_);
  rover_obs.header.approx_pos_ecef = RoverApriori();
  for (int i = 0; i < 4; ++i) {
    const GpsTime t = t0_ + 30.0 * i;
    rover_obs.epochs.push_back(sim::SimulateOpenSkyEpoch(rover_, nav_, t, t0_, exact_, rng_));
    if (i != 2)
      base_obs.epochs.push_back(sim::SimulateOpenSkyEpoch(base_, nav_, t, t0_, exact_, rng_));
  }
  const auto sols = SolveDoubleDifferenceObservations(DoubleDifferenceSolver(DdOptions{}),
                                                      DdBatchOptions{},
                                                      rover_obs,
                                                      base_obs,
                                                      base_.rx_pos_ecef,
                                                      nav_);
  ASSERT_EQ(sols.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(sols[i].time, t0_ + 30.0 * i);
    if (i == 2) {
      EXPECT_EQ(sols[i].status, DdStatus::kNoBaseEpoch);
      continue;
    }
    ASSERT_EQ(sols[i].status, DdStatus::kConverged) << i;
    EXPECT_LT(BaselineErrorM(sols[i]), 2e-3) << i;
  }
}

}  // namespace
}  // namespace canyon::gnss
