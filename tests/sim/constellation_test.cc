// Synthetic constellations: orbits with the right shape, broadcast ephemerides consistent
// with canyon's own orbit models, and a full-constellation SPP that returns the truth.
#include "canyon/sim/constellation.h"

#include <cmath>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/orbit.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/spp.h"
#include "canyon/sim/open_sky.h"

namespace canyon::sim {
namespace {

using gnss::Constellation;
using gnss::GpsTime;
using gnss::kDegToRad;

class SyntheticNav : public ::testing::Test {
 protected:
  void SetUp() override {
    options_.toe = gnss::GpsTimeFromCivil(gnss::CivilTime{2026, 12, 12, 2, 0, 0});
    options_.end = options_.toe + 7200.0;
    std::array<bool, gnss::kNumConstellations> all{};
    for (Constellation c : {Constellation::kGps,
                            Constellation::kGlonass,
                            Constellation::kGalileo,
                            Constellation::kBeidou}) {
      all[gnss::Index(c)] = true;
    }
    nav_ = SynthesizeNavData(all, options_);
  }
  gnss::SatState State(const gnss::SatId& sat, const GpsTime& t) const {
    const auto s = gnss::BroadcastSatState(nav_, sat, t, gnss::EphemerisSelectionOptions{});
    EXPECT_TRUE(s.has_value()) << sat.ToString();
    return s.value_or(gnss::SatState{});
  }
  SyntheticNavOptions options_;
  gnss::NavData nav_;
};

TEST_F(SyntheticNav, EverySystemHasItsSatellites) {
  std::array<int, gnss::kNumConstellations> sats{};
  for (const auto& [sat, list] : nav_.kepler) ++sats[gnss::Index(sat.constellation)];
  for (const auto& [sat, list] : nav_.glonass) ++sats[gnss::Index(sat.constellation)];
  EXPECT_EQ(sats[gnss::Index(Constellation::kGps)], 24);
  EXPECT_EQ(sats[gnss::Index(Constellation::kGlonass)], 24);
  EXPECT_EQ(sats[gnss::Index(Constellation::kGalileo)], 24);
  EXPECT_EQ(sats[gnss::Index(Constellation::kBeidou)], 34);  // 5 GEO, 5 IGSO, 24 MEO
  EXPECT_TRUE(nav_.kepler.count({Constellation::kBeidou, 1}));
  EXPECT_TRUE(nav_.kepler.count({Constellation::kBeidou, 34}));
  // GLONASS every 30 min of UTC over 02:00-04:00 GPST (01:59:42-03:59:42 UTC): tb from
  // 01:30 to 04:00 UTC.
  const auto& r01 = nav_.glonass.begin()->second;
  EXPECT_EQ(r01.size(), 6u);
  EXPECT_EQ(gnss::CivilFromGpsTime(r01.front().toe, gnss::TimeSystem::kUtc),
            (gnss::CivilTime{2026, 12, 12, 1, 30, 0}));
}

TEST_F(SyntheticNav, OrbitRadii) {
  const GpsTime t = options_.toe + 1000.0;
  EXPECT_NEAR(State({Constellation::kGps, 5}, t).pos_ecef.norm(), 26559.7e3, 0.006 * 26559.7e3);
  EXPECT_NEAR(State({Constellation::kGalileo, 5}, t).pos_ecef.norm(), 29600.3e3, 10e3);
  EXPECT_NEAR(State({Constellation::kBeidou, 20}, t).pos_ecef.norm(), 27906.1e3, 20e3);
  EXPECT_NEAR(State({Constellation::kGlonass, 7}, t).pos_ecef.norm(), 25510e3, 30e3);
  EXPECT_NEAR(State({Constellation::kBeidou, 3}, t).pos_ecef.norm(), 42164.2e3, 1e3);
}

TEST_F(SyntheticNav, BeidouGeoStaysOverItsLongitude) {
  const double expected_lon_deg[5] = {140.0, 80.0, 110.5, 160.0, 58.75};
  for (int prn = 1; prn <= 5; ++prn) {
    for (double dt = 0.0; dt <= 7200.0; dt += 900.0) {
      const gnss::Geodetic g =
          gnss::GeodeticFromEcef(State({Constellation::kBeidou, prn}, options_.toe + dt).pos_ecef);
      EXPECT_NEAR(g.lon_rad / kDegToRad, expected_lon_deg[prn - 1], 0.01) << prn << " +" << dt;
      EXPECT_NEAR(g.lat_rad / kDegToRad, 0.0, 0.01) << prn << " +" << dt;
    }
  }
}

TEST_F(SyntheticNav, BeidouIgsoTracesItsFigureEight) {
  double max_lat = 0.0, min_lon = 1e9, max_lon = -1e9;
  for (double dt = 0.0; dt < 86400.0; dt += 600.0) {
    gnss::KeplerEphemeris e = nav_.kepler.at({Constellation::kBeidou, 6}).front();
    const gnss::Geodetic h =
        gnss::GeodeticFromEcef(gnss::KeplerSatState(e, options_.toe + dt).pos_ecef);
    max_lat = std::max(max_lat, std::abs(h.lat_rad / kDegToRad));
    min_lon = std::min(min_lon, h.lon_rad / kDegToRad);
    max_lon = std::max(max_lon, h.lon_rad / kDegToRad);
  }
  EXPECT_NEAR(max_lat, 55.0, 0.5);
  EXPECT_NEAR(0.5 * (min_lon + max_lon), 118.0, 1.0);
}

TEST_F(SyntheticNav, GlonassEphemeridesContinueEachOther) {
  // Each broadcast state is the previous one integrated: at the midpoint between two tb the
  // two ephemerides agree to the integrator's accuracy.
  for (const auto& [sat, list] : nav_.glonass) {
    for (std::size_t k = 0; k + 1 < list.size(); ++k) {
      const GpsTime mid = list[k].toe + 900.0;
      const auto a = gnss::GlonassSatState(list[k], mid);
      const auto b = gnss::GlonassSatState(list[k + 1], mid);
      ASSERT_LT((a.pos_ecef - b.pos_ecef).norm(), 1e-3) << sat.ToString();
      ASSERT_NEAR(a.clock_bias_s, b.clock_bias_s, 1e-15);
    }
    EXPECT_EQ(list.front().frequency_number, GlonassChannelOfSlot(sat.prn));
  }
  // Antipodal slots (4 apart in a plane) share a channel.
  for (int slot = 1; slot <= 20; ++slot) {
    if ((slot - 1) % 8 < 4) {
      EXPECT_EQ(GlonassChannelOfSlot(slot), GlonassChannelOfSlot(slot + 4));
    }
  }
}

TEST_F(SyntheticNav, SurvivesARinexRoundTrip) {
  std::ostringstream out;
  ASSERT_EQ(gnss::WriteRinexNav(nav_, out), "");
  const auto back = gnss::ReadRinexNav(out.str(), "synthetic.rnx");
  ASSERT_TRUE(back.ok()) << back.errors.front().ToString();
  EXPECT_EQ(back.value.NumEphemerides(), nav_.NumEphemerides());
  const GpsTime t = options_.toe + 3000.0;
  for (const gnss::SatId sat : {gnss::SatId{Constellation::kGps, 3},
                                gnss::SatId{Constellation::kGlonass, 9},
                                gnss::SatId{Constellation::kGalileo, 14},
                                gnss::SatId{Constellation::kBeidou, 2},
                                gnss::SatId{Constellation::kBeidou, 8},
                                gnss::SatId{Constellation::kBeidou, 25}}) {
    const auto a = gnss::BroadcastSatState(nav_, sat, t, {});
    const auto b = gnss::BroadcastSatState(back.value, sat, t, {});
    ASSERT_TRUE(a && b) << sat.ToString();
    EXPECT_LT((a->pos_ecef - b->pos_ecef).norm(), 1e-3) << sat.ToString();
    EXPECT_NEAR(a->clock_bias_s, b->clock_bias_s, 1e-15) << sat.ToString();
  }
}

TEST_F(SyntheticNav, FourConstellationSppReturnsTheTruth) {
  SimulatedReceiver rx;
  rx.rx_pos_ecef = gnss::EcefFromGeodetic({22.2983 * kDegToRad, 114.1796 * kDegToRad, 12.0});
  OpenSkyOptions exact;
  exact.noise = false;
  exact.iono_truth_scale = 1.0;
  exact.tropo_truth_relative_humidity = 0.7;
  std::mt19937_64 rng(3);
  const gnss::ObsHeader header = OpenSkyHeader(rx, nav_);
  const gnss::SppSolver solver(gnss::SppOptions{});
  for (double dt : {0.0, 1800.0, 5400.0}) {
    const GpsTime t = options_.toe + dt;
    const gnss::ObsEpoch epoch = SimulateOpenSkyEpoch(rx, nav_, t, options_.toe, exact, rng);
    const auto meas = gnss::ExtractCodeMeasurements(
        header, epoch, gnss::SignalPreferences::SingleFrequencyDefaults());
    const gnss::SppSolution s = solver.Solve(t, meas, nav_);
    ASSERT_EQ(s.status, gnss::SppStatus::kConverged);
    EXPECT_LT((s.rx_pos_ecef - rx.rx_pos_ecef).norm(), 5e-3) << "+" << dt;
    for (Constellation c : {Constellation::kGps,
                            Constellation::kGlonass,
                            Constellation::kGalileo,
                            Constellation::kBeidou}) {
      EXPECT_TRUE(s.rx_clock_bias_m[gnss::Index(c)].has_value()) << gnss::ToString(c);
    }
    EXPECT_GT(s.used.size(), 25u);  // four constellations over Hong Kong
  }
}

// The synthesizer's options name the invalid member with its value (the CLI's `canyon ephemeris
// synth` checks them before synthesizing).
TEST(SyntheticNavOptions, ValidateNamesTheMemberAndItsValue) {
  SyntheticNavOptions o;
  o.toe = gnss::GpsTimeFromCivil(gnss::CivilTime{2020, 6, 3, 3, 0, 0});
  o.end = o.toe + 3600.0;
  EXPECT_EQ(o.Validate(), "");
  SyntheticNavOptions bad = o;
  bad.validity_span_s = 0.0;
  EXPECT_EQ(bad.Validate(), "SyntheticNavOptions::validity_span_s = 0.000000, must be in (0, 86400]");
  bad = o;
  bad.end = o.toe - 1.0;
  EXPECT_EQ(bad.Validate(),
            "SyntheticNavOptions::end = 2020/06/03 02:59:59 GPST, must not be before toe = "
            "2020/06/03 03:00:00 GPST");
  bad = o;
  bad.clock_drift_sigma = -1e-11;
  EXPECT_EQ(bad.Validate(), "SyntheticNavOptions::clock_drift_sigma = -0.000000, must be >= 0");
  bad = o;
  bad.accuracy_m = std::nan("");
  EXPECT_EQ(bad.Validate(), "SyntheticNavOptions::accuracy_m = nan, must be >= 0");
}

}  // namespace
}  // namespace canyon::sim
