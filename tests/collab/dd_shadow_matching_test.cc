// The single-difference shadow matching of dd_shadow_matching.h against closed forms, on
// noise-free open-sky measurements (sim/open_sky.h: the receiver's atmosphere models are the
// truth, so what is left of a single difference between receivers 40 m apart is their clock
// difference and millimetres) and skymasks written by hand: the cost of each candidate, what
// cancels in the difference, the clock groups, the NLOS rule, the helpers' check and the
// helpers that have too few satellites in common with the rover. And DdMatchOptions::Validate:
// every member named with its value, and the message passed on by CollabOptions::Validate,
// where the options enter from the commands.
#include "canyon/collab/dd_shadow_matching.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/aiding/shadow_matching.h"
#include "canyon/aiding/visibility.h"
#include "canyon/collab/collaborative.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/measurement.h"
#include "canyon/sim/constellation.h"
#include "canyon/sim/open_sky.h"

namespace canyon::collab {
namespace {

class DdShadowMatchClosedForm : public ::testing::Test {
 protected:
  void SetUp() override {
    t0_ = gnss::GpsTimeFromCivil(gnss::CivilTime{2020, 6, 3, 3, 0, 0});
    sim::SyntheticNavOptions o;
    o.toe = t0_;
    o.end = t0_ + 3600.0;
    std::array<bool, gnss::kNumConstellations> systems{};
    systems[gnss::Index(gnss::Constellation::kGps)] = true;
    systems[gnss::Index(gnss::Constellation::kGalileo)] = true;
    nav_ = sim::SynthesizeNavData(systems, o);
    // The rover on a lattice point 30 m east, 20 m north of it, the
    // helper 40 m west of the rover, each with its own clock.
    rover_truth_enu_ = Eigen::Vector3d(30.0, 20.0, 1.5);
    rover_.id = "rover";
    rover_.rx_pos_ecef = frame_.EcefFromEnu(rover_truth_enu_);
    rover_.clock = {-3.0e-4, -2.0e-8};
    helper_.id = "helper";
    helper_.rx_pos_ecef = frame_.EcefFromEnu(Eigen::Vector3d(-10.0, 20.0, 1.5));
    helper_.clock = {1.0e-4, 5.0e-9};
    exact_.noise = false;
    exact_.iono_truth_scale = 1.0;
    exact_.tropo_truth_relative_humidity = 0.7;
    t_ = t0_ + 60.0;
    rover_m_ = Measure(rover_);
    helper_m_ = Measure(helper_);
    satellites_ = aiding::EpochSatellites(nav_, t_, rover_m_, rover_.rx_pos_ecef, {});
    // Candidates every 2 m within 6 m of the rover, all under an open sky.
    open_.elevation_rad.assign(361, 0.0);
    for (int i = -3; i <= 3; ++i) {
      for (int j = -3; j <= 3; ++j) {
        aiding::Candidate c;
        c.pos_enu = rover_truth_enu_ + Eigen::Vector3d(2.0 * i, 2.0 * j, 0.0);
        c.skymask = &open_;
        candidates_.push_back(c);
        if (i == 0 && j == 0) truth_index_ = candidates_.size() - 1;
      }
    }
    options_.cn0_weight = 0.0;  // the ranging part alone unless a test says otherwise
    options_.tie = 0.0;         // the best candidate alone
  }

  std::vector<gnss::CodeMeasurement> Measure(const sim::SimulatedReceiver& rx) {
    const gnss::ObsEpoch epoch = sim::SimulateOpenSkyEpoch(rx, nav_, t_, t0_, exact_, rng_);
    return gnss::ExtractCodeMeasurements(sim::OpenSkyHeader(rx, nav_), epoch,
                                         gnss::SignalPreferences::SingleFrequencyDefaults());
  }

  DdMatchResult Match(const std::vector<gnss::CodeMeasurement>& rover_m,
                      const std::vector<gnss::CodeMeasurement>& helper_m,
                      const std::set<gnss::SatId>& helper_kept = {}) const {
    const DdMatchReceiver rover{t_, rover_m, {}, rover_.rx_pos_ecef};
    const std::vector<DdMatchReceiver> helpers = {
        {t_, helper_m, helper_kept, helper_.rx_pos_ecef, 0, 2.0}};
    return DdShadowMatch(candidates_, frame_, satellites_, rover, helpers, nav_, options_);
  }

  static void AddBias(std::vector<gnss::CodeMeasurement>& m, const gnss::SatId& sat, double b) {
    for (gnss::CodeMeasurement& x : m) {
      if (x.sat == sat) x.pseudorange_m += b;
    }
  }

  gnss::GpsTime t0_, t_;
  gnss::NavData nav_;
  // The mesh frame's origin.
  gnss::LocalEnuFrame frame_{
      gnss::Geodetic{22.2983 * gnss::kDegToRad, 114.1796 * gnss::kDegToRad, 10.0}};
  Eigen::Vector3d rover_truth_enu_;
  sim::SimulatedReceiver rover_, helper_;
  sim::OpenSkyOptions exact_;
  std::mt19937_64 rng_{3};
  std::vector<gnss::CodeMeasurement> rover_m_, helper_m_;
  std::vector<aiding::ObservedSatellite> satellites_;
  raytrace::Skymask open_;
  std::vector<aiding::Candidate> candidates_;
  std::size_t truth_index_ = 0;
  DdMatchOptions options_;
};

TEST_F(DdShadowMatchClosedForm, NoiseFreeSingleDifferencesPutTheRoverOnItsTruePosition) {
  ASSERT_GE(satellites_.size(), 10u);
  const DdMatchResult m = Match(rover_m_, helper_m_);
  ASSERT_TRUE(m.matched);
  EXPECT_EQ(m.num_helpers, 1);
  EXPECT_EQ(m.num_satellites, static_cast<int>(satellites_.size()));
  EXPECT_EQ(m.helper_common, std::vector<int>{m.num_satellites});
  EXPECT_EQ(m.helper_used, std::vector<bool>{true});
  // At the truth every residual is the clock difference, which the median removes: cost 0 to
  // the millimetre; 2 m away the geometry leaves residuals of up to 2 m.
  EXPECT_NEAR(m.candidate_cost[truth_index_], 0.0, 1e-4);
  EXPECT_EQ(m.num_best, 1);
  EXPECT_NEAR((m.pos_enu - rover_truth_enu_).norm(), 0.0, 1e-9);
  EXPECT_NEAR((m.pos_ecef - rover_.rx_pos_ecef).norm(), 0.0, 1e-6);
  for (std::size_t k = 0; k < candidates_.size(); ++k) {
    if (k != truth_index_) {
      EXPECT_GT(m.candidate_cost[k], 0.01) << k;
    }
  }
}

TEST_F(DdShadowMatchClosedForm, HelperClockAndSatelliteErrorsCancel) {
  const DdMatchResult clean = Match(rover_m_, helper_m_);
  // A helper clock 1 km off, and a satellite error (its clock or orbit) of 7 m on the signals
  // both receive: every single difference is the same, and so is every cost, but for the
  // satellites' motion over the 3.3 us the helper's emission instants move (about 1 cm of
  // range: a few thousandths of the cost at residuals of metres).
  std::vector<gnss::CodeMeasurement> helper = helper_m_, rover = rover_m_;
  for (gnss::CodeMeasurement& x : helper) x.pseudorange_m += 1000.0;
  AddBias(helper, rover_m_[2].sat, 7.0);
  AddBias(rover, rover_m_[2].sat, 7.0);
  const DdMatchResult shifted = Match(rover, helper);
  ASSERT_TRUE(shifted.matched);
  for (std::size_t k = 0; k < candidates_.size(); ++k) {
    EXPECT_NEAR(shifted.candidate_cost[k], clean.candidate_cost[k], 0.01) << k;
  }
  EXPECT_NEAR(shifted.candidate_cost[truth_index_], 0.0, 1e-4);
  EXPECT_EQ(shifted.pos_enu, clean.pos_enu);
}

TEST_F(DdShadowMatchClosedForm, ABiasOnOneLineOfSightSatelliteCostsItsTruncatedGaussian) {
  // One rover satellite b metres long: at the truth the median of the residuals stays 0 (one
  // of ten or more), so that satellite alone costs min(b^2 / (2 sigma^2), truncation).
  for (const double b_m : {3.0, 6.0, 30.0}) {
    std::vector<gnss::CodeMeasurement> rover = rover_m_;
    AddBias(rover, satellites_[0].sat, b_m);
    const DdMatchResult m = Match(rover, helper_m_);
    const double expected =
        std::min(b_m * b_m / (2.0 * options_.sigma_m * options_.sigma_m), options_.truncation);
    EXPECT_NEAR(m.candidate_cost[truth_index_], expected, 1e-3) << b_m;
  }
}

TEST_F(DdShadowMatchClosedForm, APredictedNlosSatelliteCostsTheNlosCostUnlessItsResidualIsNegative) {
  // The truth's skymask blocks one satellite, one whose azimuth is at least 5 degrees from
  // every other's: its boundary 1 degree above it over the samples within 2 degrees of it.
  const auto isolated = [&](const aiding::ObservedSatellite& x) {
    return std::none_of(satellites_.begin(), satellites_.end(), [&](const auto& y) {
      const double d = std::remainder(x.azel.azimuth_rad - y.azel.azimuth_rad, 2.0 * M_PI);
      return y.sat != x.sat && std::abs(d) < 5.0 * gnss::kDegToRad;
    });
  };
  const auto it = std::find_if(satellites_.begin(), satellites_.end(), isolated);
  ASSERT_NE(it, satellites_.end());
  const aiding::ObservedSatellite& s = *it;
  raytrace::Skymask blocked = open_;
  const double az_deg = s.azel.azimuth_rad / gnss::kDegToRad;
  for (int k = static_cast<int>(std::floor(az_deg)) - 2; k <= static_cast<int>(az_deg) + 3; ++k) {
    const int i = ((k % 360) + 360) % 360;
    blocked.elevation_rad[i] = s.azel.elevation_rad + 1.0 * gnss::kDegToRad;
    if (i == 0) blocked.elevation_rad[360] = blocked.elevation_rad[0];
  }
  ASSERT_TRUE(blocked.IsBlocked(s.azel));
  for (const aiding::ObservedSatellite& y : satellites_) {
    if (y.sat != s.sat) {
      ASSERT_FALSE(blocked.IsBlocked(y.azel)) << y.sat.ToString();
    }
  }
  candidates_[truth_index_].skymask = &blocked;
  // A reflection delays it by 25 m: a positive residual, the fixed NLOS cost.
  std::vector<gnss::CodeMeasurement> delayed = rover_m_;
  AddBias(delayed, s.sat, 25.0);
  EXPECT_NEAR(Match(delayed, helper_m_).candidate_cost[truth_index_], options_.nlos_cost, 1e-3);
  // 10 m short of the geometric range cannot be a reflection: the Gaussian of a 10 m residual.
  std::vector<gnss::CodeMeasurement> short_m = rover_m_;
  AddBias(short_m, s.sat, -10.0);
  const double gauss = std::min(100.0 / (2.0 * options_.sigma_m * options_.sigma_m),
                                options_.truncation);
  EXPECT_NEAR(Match(short_m, helper_m_).candidate_cost[truth_index_], gauss, 1e-3);
  // With the C/N0 evidence, the candidate's shadow-matching score is subtracted.
  options_.cn0_weight = 1.0;
  const double score = aiding::CandidateScore(blocked, satellites_, 0.0);
  EXPECT_NEAR(Match(delayed, helper_m_).candidate_cost[truth_index_],
              options_.nlos_cost - score,
              1e-3);
}

TEST_F(DdShadowMatchClosedForm, OneClockPerConstellationAbsorbsAnInterSystemBias) {
  // The rover's Galileo signals 20 m late against its GPS ones (a receiver of another make).
  std::vector<gnss::CodeMeasurement> rover = rover_m_;
  for (gnss::CodeMeasurement& x : rover) {
    if (x.sat.constellation == gnss::Constellation::kGalileo) x.pseudorange_m += 20.0;
  }
  options_.common_clock = false;
  const DdMatchResult per_system = Match(rover, helper_m_);
  EXPECT_NEAR(per_system.candidate_cost[truth_index_], 0.0, 1e-4);
  EXPECT_NEAR((per_system.pos_enu - rover_truth_enu_).norm(), 0.0, 1e-9);
  // One clock for all: the bias of the system that is not the median's stays in its residuals.
  options_.common_clock = true;
  EXPECT_GT(Match(rover, helper_m_).candidate_cost[truth_index_], 1.0);
}

TEST_F(DdShadowMatchClosedForm, AHelperWithTooFewSatellitesInCommonIsNotUsed) {
  // The helper may use three of the rover's satellites: fewer than min_satellites (4).
  const std::set<gnss::SatId> three = {satellites_[0].sat, satellites_[1].sat,
                                       satellites_[2].sat};
  const DdMatchResult m = Match(rover_m_, helper_m_, three);
  EXPECT_FALSE(m.matched);
  EXPECT_EQ(m.num_helpers, 0);
  EXPECT_EQ(m.helper_common, std::vector<int>{3});
  EXPECT_EQ(m.helper_used, std::vector<bool>{false});
  // Four are enough.
  std::set<gnss::SatId> four = three;
  four.insert(satellites_[3].sat);
  const DdMatchResult m4 = Match(rover_m_, helper_m_, four);
  EXPECT_TRUE(m4.matched);
  EXPECT_EQ(m4.helper_used, std::vector<bool>{true});
  EXPECT_EQ(m4.num_satellites, 4);
}

TEST_F(DdShadowMatchClosedForm, ThreeHelpersOneFaultySatelliteLeavesItOutOfEveryPairItIsIn) {
  // Three helpers at their true positions (the helper, and two more 20 m north and south of
  // it), +50 m on one satellite at the first: the two pairs with the first flag it, so it is
  // left out of all three (of a pair, there is no telling which one carries it); nobody is
  // dropped. With the first one 100 m off, every one of its single differences disagrees and
  // it is dropped, the less trusted of each pair (more FDE exclusions).
  sim::SimulatedReceiver north = helper_, south = helper_;
  north.rx_pos_ecef = frame_.EcefFromEnu(Eigen::Vector3d(-10.0, 40.0, 1.5));
  south.rx_pos_ecef = frame_.EcefFromEnu(Eigen::Vector3d(-10.0, 0.0, 1.5));
  const std::vector<gnss::CodeMeasurement> north_m = Measure(north), south_m = Measure(south);
  std::vector<gnss::CodeMeasurement> faulty = helper_m_;
  const gnss::SatId sat = helper_m_[1].sat;
  AddBias(faulty, sat, 50.0);
  std::vector<DdMatchReceiver> helpers = {{t_, faulty, {}, helper_.rx_pos_ecef, 0, 2.0},
                                          {t_, north_m, {}, north.rx_pos_ecef, 0, 3.0},
                                          {t_, south_m, {}, south.rx_pos_ecef, 0, 4.0}};
  const HelperCheck one = CheckHelpers(helpers, nav_, options_);
  EXPECT_TRUE(one.dropped.empty());
  const std::set<std::pair<std::size_t, gnss::SatId>> expected = {{0, sat}, {1, sat}, {2, sat}};
  EXPECT_EQ(std::set(one.excluded.begin(), one.excluded.end()), expected);
  helpers[0].measurements = helper_m_;
  helpers[0].pos_ecef = frame_.EcefFromEnu(Eigen::Vector3d(-110.0, 20.0, 1.5));
  helpers[0].fde_exclusions = 2;
  EXPECT_EQ(CheckHelpers(helpers, nav_, options_).dropped, std::vector<std::size_t>{0});
  // Clean and in place: nothing to say.
  helpers[0].pos_ecef = helper_.rx_pos_ecef;
  const HelperCheck clean = CheckHelpers(helpers, nav_, options_);
  EXPECT_TRUE(clean.dropped.empty());
  EXPECT_TRUE(clean.excluded.empty());
}

TEST(DdMatchOptions, ValidateNamesTheMemberAndItsValue) {
  EXPECT_EQ(DdMatchOptions{}.Validate(), "");
  const auto message = [](auto change) {
    DdMatchOptions o;
    change(o);
    return o.Validate();
  };
  EXPECT_EQ(message([](DdMatchOptions& o) { o.sigma_m = 0.0; }),
            "DdMatchOptions::sigma_m = 0.000, must be > 0");
  EXPECT_EQ(message([](DdMatchOptions& o) { o.sigma_m = NAN; }),
            "DdMatchOptions::sigma_m = nan, must be > 0");
  EXPECT_EQ(message([](DdMatchOptions& o) { o.truncation = -2.5; }),
            "DdMatchOptions::truncation = -2.500, must be > 0");
  EXPECT_EQ(message([](DdMatchOptions& o) { o.nlos_cost = -1.0; }),
            "DdMatchOptions::nlos_cost = -1.000, must be >= 0");
  EXPECT_EQ(message([](DdMatchOptions& o) { o.tie = INFINITY; }),
            "DdMatchOptions::tie = inf, must be >= 0");
  EXPECT_EQ(message([](DdMatchOptions& o) { o.min_satellites = 1; }),
            "DdMatchOptions::min_satellites = 1, must be >= 2");
  EXPECT_EQ(message([](DdMatchOptions& o) { o.cn0_weight = -0.5; }),
            "DdMatchOptions::cn0_weight = -0.500, must be >= 0");
  EXPECT_EQ(message([](DdMatchOptions& o) { o.helper_consistency_m = 0.0; }),
            "DdMatchOptions::helper_consistency_m = 0.000, must be > 0");
  EXPECT_EQ(message([](DdMatchOptions& o) { o.max_inconsistent_per_pair = -1; }),
            "DdMatchOptions::max_inconsistent_per_pair = -1, must be >= 0");
  // The ephemeris selection's own message.
  DdMatchOptions o;
  o.ephemeris.max_age_s[0] = -1.0;
  gnss::EphemerisSelectionOptions e;
  e.max_age_s[0] = -1.0;
  EXPECT_FALSE(e.Validate().empty());
  EXPECT_EQ(o.Validate(), e.Validate());
}

TEST(DdMatchOptions, CollabOptionsPassTheMessageOn) {
  CollabOptions o;
  o.dd_match.min_satellites = 0;
  EXPECT_EQ(o.Validate(), "DdMatchOptions::min_satellites = 0, must be >= 2");
}

}  // namespace
}  // namespace canyon::collab
