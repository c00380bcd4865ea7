// Library <-> message conversions (dds/convert.h): exact round trips, through the CDR bytes
// that go on the wire too, on hand-made values and on the repository's RINEX samples.
#include "canyon/dds/convert.h"

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "canyon/dds/qos.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/rinex_obs.h"
#include "canyon/msg/NavDataPubSubTypes.h"
#include "canyon/msg/RawEpochPubSubTypes.h"
#include "canyon/msg/ServerStatusPubSubTypes.h"
#include "canyon/msg/SolutionPubSubTypes.h"
#include "dds_test_support.h"
#include "test_paths.h"

namespace canyon::dds {
namespace {

using ::canyon::dds::testing::ThroughCdr;
using ::canyon::testing::TestDataPath;

void ExpectSame(const gnss::CodeMeasurement& a, const gnss::CodeMeasurement& b, std::size_t i) {
  SCOPED_TRACE("measurement " + std::to_string(i) + " (" + a.sat.ToString() + ")");
  EXPECT_EQ(a.sat, b.sat);
  EXPECT_EQ(a.code, b.code);
  EXPECT_EQ(a.pseudorange_m, b.pseudorange_m);  // bit for bit
  EXPECT_EQ(a.cn0_dbhz, b.cn0_dbhz);
  EXPECT_EQ(a.lli, b.lli);
}

void ExpectSame(const std::vector<gnss::CodeMeasurement>& a,
                const std::vector<gnss::CodeMeasurement>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ExpectSame(a[i], b[i], i);
}

gnss::ObsData ReadObs(const std::string& name) {
  const gnss::Parsed<gnss::ObsData> parsed = gnss::ReadRinexObsFile(TestDataPath("rinex/" + name));
  for (const gnss::Diagnostic& d : parsed.errors) ADD_FAILURE() << d.ToString();
  return parsed.value;
}

gnss::NavData ReadNav(const std::vector<std::string>& names) {
  std::vector<std::string> paths;
  for (const std::string& n : names) paths.push_back(TestDataPath("rinex/nav/" + n));
  const gnss::Parsed<gnss::NavData> parsed = gnss::ReadRinexNavFiles(paths);
  for (const gnss::Diagnostic& d : parsed.errors) ADD_FAILURE() << d.ToString();
  return parsed.value;
}

void ExpectSameNav(const gnss::NavData& a, const gnss::NavData& b) {
  EXPECT_EQ(a.kepler, b.kepler);  // KeplerEphemeris::operator== compares every orbit field
  EXPECT_EQ(a.glonass, b.glonass);
  EXPECT_EQ(a.gps_klobuchar, b.gps_klobuchar);
  EXPECT_EQ(a.bds_klobuchar, b.bds_klobuchar);
  EXPECT_EQ(a.qzss_klobuchar, b.qzss_klobuchar);
  EXPECT_EQ(a.galileo_nequick_ai, b.galileo_nequick_ai);
  EXPECT_EQ(a.time_corrections, b.time_corrections);
  EXPECT_EQ(a.leap_seconds, b.leap_seconds);
}

TEST(DdsConvert, TypeNamesAreTheRos2Mapping) {
  EXPECT_EQ(msg::RawEpochPubSubType().getName(), TypeName(Topic::kRaw));
  EXPECT_EQ(msg::NavDataPubSubType().getName(), TypeName(Topic::kNav));
  EXPECT_EQ(msg::SolutionPubSubType().getName(), TypeName(Topic::kSolution));
  EXPECT_EQ(msg::ServerStatusPubSubType().getName(), TypeName(Topic::kStatus));
  EXPECT_EQ(TypeName(Topic::kRaw), "canyon::msg::dds_::RawEpoch_");
  EXPECT_EQ(TopicName(Topic::kRaw), "rt/canyon/raw");
  EXPECT_EQ(TopicName(Topic::kNav), "rt/canyon/nav");
  EXPECT_EQ(TopicName(Topic::kSolution), "rt/canyon/solution");
  EXPECT_EQ(TopicName(Topic::kStatus), "rt/canyon/status");
}

TEST(DdsConvert, TimeRoundTripIsExact) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::int64_t> ns(0, 3000 * gnss::kNsPerWeek);
  std::vector<gnss::GpsTime> times = {gnss::GpsTime::FromNs(0),
                                      gnss::GpsTime::FromWeekTowNs(2108, 0),
                                      gnss::GpsTime::FromWeekTowNs(2108, gnss::kNsPerWeek - 1),
                                      testing::TestEpochTime()};
  for (int i = 0; i < 10000; ++i) times.push_back(gnss::GpsTime::FromNs(ns(rng)));
  for (const gnss::GpsTime& t : times) {
    const msg::GnssTime m = ToMessage(t);
    ASSERT_EQ(FromMessage(m), t) << t.ns();
    ASSERT_EQ(m.week(), t.Week());
    ASSERT_GE(m.tow_ns(), 0);
    ASSERT_LT(m.tow_ns(), gnss::kNsPerWeek);
  }
}

TEST(DdsConvert, SatelliteIdsOfEveryConstellation) {
  for (gnss::Constellation c : gnss::kAllConstellations) {
    for (int prn = 1; prn <= gnss::MaxPrn(c); ++prn) {
      const gnss::SatId sat{c, prn};
      ASSERT_EQ(FromMessage(ToMessage(sat)), sat) << sat.ToString();
    }
  }
  EXPECT_EQ(ToMessage(gnss::SatId{gnss::Constellation::kBeidou, 59}).constellation(),
            msg::CONSTELLATION_BEIDOU);
}

// CodeMeasurement -> message -> CDR -> message -> CodeMeasurement gives the same values, with
// and without C/N0, over random pseudoranges (every bit of the double).
TEST(DdsConvert, CodeMeasurementsRoundTripExactly) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> range(1.9e7, 4.2e7);
  std::vector<gnss::CodeMeasurement> in;
  for (int prn = 1; prn <= 32; ++prn) {
    gnss::CodeMeasurement m;
    m.sat = {gnss::Constellation::kGps, prn};
    m.code = *gnss::ObsCode::Parse(prn % 3 == 0 ? "C1W" : "C1C");
    m.pseudorange_m = range(rng);
    if (prn % 4 != 0) m.cn0_dbhz = 25.0 + prn * 0.75;
    m.lli = static_cast<std::uint8_t>(prn % 3);
    in.push_back(m);
  }
  const gnss::GpsTime t = testing::TestEpochTime().PlusNs(987654321);
  const Result<msg::RawEpoch> m = ToRawEpochMessage({"rover-1", 42, "u-blox F9P"}, t, in);
  ASSERT_TRUE(m.ok()) << m.error;
  EXPECT_EQ(m.value.agent_id(), "rover-1");
  EXPECT_EQ(m.value.sequence_number(), 42u);
  EXPECT_EQ(m.value.receiver_model(), "u-blox F9P");
  const msg::RawEpoch wire = ThroughCdr<msg::RawEpochPubSubType>(m.value);
  EXPECT_EQ(wire, m.value);
  ExpectSame(CodeMeasurementsFromMessage(wire), in);

  const collab::ReceiverEpochInput input =
      ReceiverEpochInputFromMessage(wire, gnss::SignalPreferences::SingleFrequencyDefaults());
  EXPECT_EQ(input.id, "rover-1");
  EXPECT_EQ(input.rx_time, t);
  ExpectSame(input.measurements, in);  // one signal per satellite already
}

// Every observation epoch of the repository's RINEX samples (versions 2.10 to 4.00; GPS,
// GLONASS, Galileo, BeiDou, QZSS, SBAS, NavIC): the message carries each pseudorange with its
// carrier phase, Doppler and C/N0, and the measurements chosen back from it are those
// gnss::ExtractCodeMeasurements chooses from the file, for the single-frequency defaults and
// for a dual-frequency preference.
TEST(DdsConvert, RinexEpochsRoundTripAsExtractCodeMeasurementsChooses) {
  gnss::SignalPreferences l2 = gnss::SignalPreferences::SingleFrequencyDefaults();
  l2.pseudorange_codes[gnss::Index(gnss::Constellation::kGps)] = {*gnss::ObsCode::Parse("C2W"),
                                                                  *gnss::ObsCode::Parse("C1C")};
  int epochs = 0;
  std::size_t measurements = 0;
  for (const char* name : {"v210_gps_events.99o",
                           "v211_mixed_14sats.21o",
                           "v211_glonass_glo_time.21o",
                           "v302_mixed_beidou.obs",
                           "v303_gps_scale.obs",
                           "v304_mixed_events.rnx",
                           "v305_beidou_bdt.obs",
                           "v400_mixed.rnx"}) {
    SCOPED_TRACE(name);
    const gnss::ObsData obs = ReadObs(name);
    for (const gnss::ObsEpoch& epoch : obs.epochs) {
      if (!epoch.IsObservation() || !epoch.has_time) continue;
      const Result<msg::RawEpoch> m = ToRawEpochMessage({"mix1", 0, ""}, obs.header, epoch);
      ASSERT_TRUE(m.ok()) << m.error;
      const msg::RawEpoch wire = ThroughCdr<msg::RawEpochPubSubType>(m.value);
      ASSERT_EQ(wire, m.value);
      EXPECT_EQ(FromMessage(wire.rx_time()), epoch.time);
      EXPECT_EQ(wire.has_rx_clock_offset(), epoch.rx_clock_offset_s.has_value());
      if (epoch.rx_clock_offset_s) {
        EXPECT_EQ(wire.rx_clock_offset_s(), *epoch.rx_clock_offset_s);
      }
      for (const gnss::SignalPreferences& p :
           {gnss::SignalPreferences::SingleFrequencyDefaults(), l2}) {
        ExpectSame(CodeMeasurementsFromMessage(wire, p),
                   gnss::ExtractCodeMeasurements(obs.header, epoch, p));
      }
      measurements += wire.measurements().size();
      ++epochs;
    }
  }
  EXPECT_GE(epochs, 10);
  EXPECT_GE(measurements, 50u);

  const gnss::ObsData obs = ReadObs("v211_mixed_14sats.21o");
  // The first satellite of the first epoch (G01), as the file writes it: C1 20000000.125,
  // L1 105000000.500, D1 -100.250, S1 40.500 (RINEX 2 C1/L1/D1/S1 are read as C1C/L1C/D1C/S1C).
  const Result<msg::RawEpoch> first = ToRawEpochMessage({"mix1", 0, ""}, obs.header, obs.epochs[0]);
  ASSERT_TRUE(first.ok());
  const msg::RawMeasurement& g01 = first.value.measurements().front();
  EXPECT_EQ(FromMessage(g01.sat()), (gnss::SatId{gnss::Constellation::kGps, 1}));
  EXPECT_EQ(g01.signal_band(), '1');
  EXPECT_EQ(g01.signal_attribute(), 'C');
  EXPECT_EQ(g01.pseudorange_m(), 20000000.125);
  EXPECT_TRUE(g01.has_carrier_phase());
  EXPECT_EQ(g01.carrier_phase_cycles(), 105000000.5);
  EXPECT_TRUE(g01.has_doppler());
  EXPECT_EQ(g01.doppler_hz(), -100.25);
  EXPECT_TRUE(g01.has_cn0());
  EXPECT_EQ(g01.cn0_dbhz(), 40.5);
  EXPECT_FALSE(g01.has_lock_time());  // RINEX carries none
  EXPECT_FALSE(g01.has_std());
}

TEST(DdsConvert, GlonassFrequencyNumbersComeFromTheHeader) {
  const gnss::ObsData obs = ReadObs("v302_mixed_beidou.obs");
  ASSERT_FALSE(obs.header.glonass_slots.empty());
  const Result<msg::RawEpoch> m = ToRawEpochMessage({"bds", 0, ""}, obs.header, obs.epochs[0]);
  ASSERT_TRUE(m.ok()) << m.error;
  int glonass = 0;
  for (const msg::RawMeasurement& r : m.value.measurements()) {
    const gnss::SatId sat = FromMessage(r.sat());
    if (sat.constellation != gnss::Constellation::kGlonass) {
      EXPECT_EQ(r.glonass_frequency_number(), 0);
      continue;
    }
    for (const auto& [slot, k] : obs.header.glonass_slots) {
      if (slot == sat) {
        EXPECT_EQ(r.glonass_frequency_number(), k) << sat.ToString();
      }
    }
    ++glonass;
  }
  EXPECT_GT(glonass, 0);
}

TEST(DdsConvert, WhatDoesNotFitIsAnErrorNotATruncation) {
  gnss::ObsEpoch event;
  event.flag = gnss::EpochFlag::kNewSite;
  event.has_time = false;
  EXPECT_EQ(ToRawEpochMessage({"a", 0, ""}, gnss::ObsHeader{}, event).error,
            "epoch flag 3 without a time: not an observation epoch");

  const std::vector<gnss::CodeMeasurement> none;
  EXPECT_EQ(ToRawEpochMessage({std::string(256, 'x'), 0, ""}, gnss::GpsTime{}, none).error,
            "agent_id: 256 characters, at most 255 fit a message");
  EXPECT_EQ(ToRawEpochMessage({"a", 0, std::string(65, 'm')}, gnss::GpsTime{}, none).error,
            "receiver_model: 65 characters, at most 64 fit a message");
  const std::vector<gnss::CodeMeasurement> too_many(1025);
  EXPECT_EQ(ToRawEpochMessage({"a", 0, ""}, gnss::GpsTime{}, too_many).error,
            "1025 measurements, at most 1024 fit a message");
  // 500 do fit (and validation rejects them: validate_test.cc).
  EXPECT_TRUE(
      ToRawEpochMessage({"a", 0, ""}, gnss::GpsTime{}, std::vector<gnss::CodeMeasurement>(500))
          .ok());
}

// The repository's navigation samples (every constellation's layout, Klobuchar of GPS,
// BeiDou and QZSS, NeQuick, time-system corrections, leap seconds; GLONASS from two files)
// come back equal from the message and its CDR bytes.
TEST(DdsConvert, NavDataRoundTripsExactly) {
  const gnss::NavData nav = ReadNav({"mixed_v304.rnx", "glonass_v211.20g", "gps_v210.05n"});
  ASSERT_GE(nav.kepler.size(), 5u);
  ASSERT_FALSE(nav.glonass.empty());
  ASSERT_TRUE(nav.galileo_nequick_ai.has_value());
  ASSERT_TRUE(nav.bds_klobuchar.valid);
  const Result<msg::NavData> m = ToNavMessage("hksc-replay", nav);
  ASSERT_TRUE(m.ok()) << m.error;
  EXPECT_EQ(m.value.kepler().size() + m.value.glonass().size(), nav.NumEphemerides());
  const msg::NavData wire = ThroughCdr<msg::NavDataPubSubType>(m.value);
  EXPECT_EQ(wire, m.value);
  EXPECT_EQ(wire.source_id(), "hksc-replay");
  ExpectSameNav(NavDataFromMessage(wire), nav);

  // 2048 Kepler sets fit, 2049 do not: the error says what to do.
  const gnss::NavData full = testing::SyntheticNav(2048);
  EXPECT_TRUE(ToNavMessage("s", full).ok());
  ExpectSameNav(NavDataFromMessage(ToNavMessage("s", full).value), full);
  const gnss::NavData over = testing::SyntheticNav(2049);
  EXPECT_EQ(ToNavMessage("s", over).error,
            "2049 Kepler ephemerides, at most 2048 fit a message (send the ones near the current "
            "time: NavDataWindow)");
}

TEST(DdsConvert, NavDataWindowKeepsTheEphemeridesNearATime) {
  const gnss::NavData nav = testing::SyntheticNav(96);  // 32 satellites at t, t + 1 h, t + 2 h
  const gnss::NavData window = NavDataWindow(nav, testing::TestEpochTime() + 3600.0, 1800.0);
  EXPECT_EQ(window.NumEphemerides(), 32u);
  for (const auto& [sat, list] : window.kepler) {
    ASSERT_EQ(list.size(), 1u);
    EXPECT_EQ(list[0].toe, testing::TestEpochTime() + 3600.0);
  }
  EXPECT_EQ(window.gps_klobuchar, nav.gps_klobuchar);
  EXPECT_EQ(NavDataWindow(nav, testing::TestEpochTime() + 1e6, 1800.0).NumEphemerides(), 0u);
}

// A receiver epoch result as the collaborative solver makes it: RX2 bad, corrected by RX1
// and RX3 (RX4 tried, not used).
collab::ReceiverEpochResult SampleResult() {
  collab::ReceiverEpochResult r;
  r.id = "RX2";
  r.rx_time = testing::TestEpochTime();
  r.ls.status = gnss::SppStatus::kConverged;
  r.ls.rx_pos_ecef = {-2418000.125, 5385000.25, 2405000.5};
  r.ls.pos_cov_ecef << 4.0, 0.5, -0.25, 0.5, 9.0, 0.125, -0.25, 0.125, 16.0;
  r.ls.used = {{gnss::Constellation::kGps, 1}, {gnss::Constellation::kGps, 7}};
  gnss::SppSolution& wls = r.aided.initial;
  wls.status = gnss::SppStatus::kFaultNotIsolated;
  wls.rx_pos_ecef = {-2418001.0, 5385001.0, 2405001.0};
  wls.pos_cov_ecef = Eigen::Matrix3d::Identity() * 2.5;
  wls.used = {{gnss::Constellation::kGps, 1}, {gnss::Constellation::kGlonass, 3}};
  wls.excluded = {{gnss::Constellation::kGps, 7}};
  r.aided.solution = wls;
  r.aided.solution.status = gnss::SppStatus::kConverged;
  r.aided.solution.rx_pos_ecef = {-2418002.0, 5385002.0, 2405002.0};
  r.aided.excluded_nlos = {{gnss::Constellation::kGlonass, 5}};
  r.sdm_pos_ecef = Eigen::Vector3d(-2418003.0, 5385003.0, 2405003.0);
  r.predicted_class = aiding::ErrorClass::kBad;
  r.predicted_error_m = 23.75;
  r.cp_3dma.status = collab::CollabStatus::kCorrected;
  r.cp_3dma.pos_ecef = {-2418004.0, 5385004.0, 2405004.0};
  for (const char* id : {"RX1", "RX3", "RX4"}) {
    collab::HelperContribution h;
    h.helper_id = id;
    h.used = std::string(id) != "RX4";
    r.cp_3dma.helpers.push_back(h);
  }
  r.cp_dd2cc.status = collab::CollabStatus::kNoFix;
  // The factor graph: fgo solved (one satellite down-weighted), sdm-fgo fell back to it with
  // a position of its own here (the message carries what the result holds).
  fusion::SdmFgoEpoch g;
  g.fgo.status = fusion::FgoStatus::kSolved;
  g.fgo.solution = wls;
  g.fgo.solution.status = gnss::SppStatus::kConverged;
  g.fgo.solution.rx_pos_ecef = {-2418005.0, 5385005.0, 2405005.0};
  g.fgo.solution.excluded = {{gnss::Constellation::kGlonass, 3}};
  g.result = g.fgo;
  g.result.solution.rx_pos_ecef = {-2418006.0, 5385006.0, 2405006.0};
  g.result.solution.excluded.clear();
  r.factor_graph = g;
  return r;
}

TEST(DdsConvert, SolutionsOfEveryMethodRoundTrip) {
  const collab::ReceiverEpochResult r = SampleResult();
  struct Expected {
    std::string method;
    bool has_position;
    Eigen::Vector3d pos_ecef;
    gnss::SppStatus status;
    std::size_t excluded;
    std::string collab_status;
    std::vector<std::string> helpers;
  };
  const std::vector<Expected> expected = {
      {"ls", true, r.ls.rx_pos_ecef, gnss::SppStatus::kConverged, 0, "", {}},
      {"wls-fde", true, r.aided.initial.rx_pos_ecef, gnss::SppStatus::kFaultNotIsolated, 1, "", {}},
      {"sdm", true, *r.sdm_pos_ecef, gnss::SppStatus::kFaultNotIsolated, 1, "", {}},
      {"sdm-ne-wls", true, r.aided.solution.rx_pos_ecef, gnss::SppStatus::kConverged, 2, "", {}},
      {"fgo", true, r.fgo()->rx_pos_ecef, gnss::SppStatus::kConverged, 1, "", {}},
      {"sdm-fgo", true, r.sdm_fgo()->rx_pos_ecef, gnss::SppStatus::kConverged, 0, "", {}},
      {"cp-dd2cc",
       false,
       Eigen::Vector3d::Zero(),
       gnss::SppStatus::kTooFewSatellites,
       1,
       "no-fix",
       {}},
      {"cp-3dma",
       true,
       r.cp_3dma.pos_ecef,
       gnss::SppStatus::kFaultNotIsolated,
       1,
       "corrected",
       {"RX1", "RX3"}},
  };
  // One message, every method in kSolutionMethods' order, through CDR and back.
  const Result<msg::Solution> m = ToSolutionMessage(r);
  ASSERT_TRUE(m.ok()) << m.error;
  const msg::Solution wire = ThroughCdr<msg::SolutionPubSubType>(m.value);
  ASSERT_EQ(wire, m.value);
  const std::vector<AgentSolution> back = SolutionsFromMessage(wire);
  ASSERT_EQ(back.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    const Expected& e = expected[k];
    const AgentSolution& a = back[k];
    SCOPED_TRACE(e.method);
    EXPECT_EQ(a.agent_id, "RX2");
    EXPECT_EQ(a.method, e.method);
    EXPECT_EQ(a.has_position, e.has_position);
    EXPECT_EQ(a.solution.status, e.status);
    EXPECT_EQ(a.solution.time, r.rx_time);
    if (e.has_position) {
      EXPECT_EQ(a.solution.rx_pos_ecef, e.pos_ecef);
    }
    EXPECT_EQ(a.solution.excluded.size(), e.excluded);
    EXPECT_EQ(a.collab_status, e.collab_status);
    EXPECT_EQ(a.helpers, e.helpers);
    EXPECT_EQ(a.predicted_class, aiding::ErrorClass::kBad);
    EXPECT_EQ(a.predicted_error_m, 23.75);
  }
  // The covariance (row-major on the wire) and the satellites of ls, exactly.
  const AgentSolution& ls = back[0];
  EXPECT_EQ(ls.solution.pos_cov_ecef, r.ls.pos_cov_ecef);
  EXPECT_EQ(ls.solution.used, r.ls.used);
  // sdm-ne-wls: FDE's exclusions, then the NLOS ones.
  const AgentSolution& ne = back[3];
  EXPECT_EQ(ne.solution.excluded,
            (std::vector<gnss::SatId>{{gnss::Constellation::kGps, 7},
                                      {gnss::Constellation::kGlonass, 5}}));

  // A receiver without a factor graph, or whose graph has no solution yet: fgo and sdm-fgo
  // without a position, still in the message.
  collab::ReceiverEpochResult no_graph = r;
  no_graph.factor_graph.reset();
  for (const char* method : {"fgo", "sdm-fgo"}) {
    const Result<msg::MethodSolution> m = ToMethodSolution(no_graph, method);
    ASSERT_TRUE(m.ok()) << m.error;
    EXPECT_FALSE(m.value.has_position()) << method;
    EXPECT_EQ(m.value.spp_status(), "too-few-satellites") << method;
  }
  no_graph.factor_graph = r.factor_graph;
  no_graph.factor_graph->result.status = fusion::FgoStatus::kNoSolution;
  EXPECT_FALSE(ToMethodSolution(no_graph, "sdm-fgo").value.has_position());
  EXPECT_TRUE(ToMethodSolution(no_graph, "fgo").value.has_position());
  EXPECT_EQ(ToSolutionMessage(no_graph).value.methods().size(), 8u);

  // A borrowed position where the SPP had none is "converged", as canyon run writes it.
  collab::ReceiverEpochResult no_spp = r;
  no_spp.aided.initial.status = gnss::SppStatus::kTooFewSatellites;
  EXPECT_EQ(ToMethodSolution(no_spp, "cp-3dma").value.spp_status(), "converged");
  EXPECT_FALSE(ToMethodSolution(no_spp, "wls-fde").value.has_position());
  // No predicted error (off the map): absent, not NaN.
  no_spp.predicted_error_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(ToSolutionMessage(no_spp).value.has_predicted_error());
  EXPECT_FALSE(SolutionsFromMessage(ToSolutionMessage(no_spp).value)[0].predicted_error_m);

  EXPECT_EQ(ToMethodSolution(r, "rtk").error,
            "method 'rtk': expected ls, wls-fde, sdm, sdm-ne-wls, fgo, sdm-fgo, cp-dd2cc or "
            "cp-3dma");
  // A list over its capacity fails the message, with the method named.
  collab::ReceiverEpochResult crowded = r;
  crowded.cp_3dma.helpers.assign(kHelperCapacity + 1, r.cp_3dma.helpers[0]);
  EXPECT_EQ(ToSolutionMessage(crowded).error, "cp-3dma: 17 helpers, at most 16 fit a message");
}

TEST(DdsConvert, ServerStatusRoundTrips) {
  ServerStatus s;
  s.server_id = "canyon-server";
  s.time = testing::TestEpochTime().PlusNs(5);
  s.uptime_s = 3600.25;
  s.agents_seen = 5;
  s.agents_alive = 4;
  s.epochs_processed = 18000;
  s.samples_received = 18010;
  s.samples_rejected = 10;
  s.last_rejection = "agent_id: empty, must be 1..64 characters";
  s.latency_p50_s = 0.012;
  s.latency_p90_s = 0.031;
  s.latency_p99_s = 0.094;
  s.latency_max_s = 0.25;
  EXPECT_EQ(StatusFromMessage(ThroughCdr<msg::ServerStatusPubSubType>(ToStatusMessage(s))), s);
}

}  // namespace
}  // namespace canyon::dds
