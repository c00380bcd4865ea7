// The RTCM 3 decoder on the real streams of ../shared/data/receiver-formats/rtcm, with RTKLIB
// 2.4.3's convbin run on the same file in the same test (NOTES.md commands, `-tr` giving it the
// date): observations equal epoch by epoch, satellite by satellite, signal by signal, every
// difference named with who is right and why; ephemerides against convbin's navigation file;
// the week found from the stream itself equals the one convbin is given.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/receiver_log.h"
#include "canyon/gnss/rtcm3.h"
#include "convbin_peer.h"
#include "shared_datasets.h"
#include "test_paths.h"

namespace canyon::gnss {
namespace {

using testing::ReceiverSample;

// Who is right where canyon and convbin differ, for RTCM 3:
//  - GMSD7_20121014: the Trimble NetR9's BeiDou MSM (1127) carry GPST in DF427 (the same time of
//    week as the GPS, GLONASS and QZSS MSM of their epoch, the last message of the epoch with the
//    multiple-message bit 0), where RTCM 10403.3 defines BDT = GPST - 14 s. RTKLIB reads BDT,
//    puts the BeiDou measurements 14 s late, opens a new epoch and loses every other system's
//    measurements: its file has BeiDou only. canyon reads the chain's time (warning), keeps all
//    systems, and its BeiDou values equal convbin's 14 s earlier;
//  - pygpsdata-NTRIP-USCL00CHL0: G31 is only in the legacy 1002/1004 (not in the MSM): canyon
//    does not decode the legacy observables (docs/formats.md);
//  - the loss-of-lock bit: RTKLIB 2.4.3 adds 3 for an unresolved half cycle (lossoflock + 3), so
//    a slip with a half cycle reads 4 (5 with its first-epoch flag): read here as both bits;
//    canyon flags the first phase of every signal (RTKLIB only a first lock time of 0), and a
//    lock time that grew by less than the time since the previous epoch (RTKLIB only a
//    decrease: an indicator that stays put over a gap is a slip it misses) and a phase that
//    returns after an epoch without one (RTKLIB's lock history runs on across the gap).
struct Explained {
  std::size_t gmsd7_other_systems = 0, legacy_only = 0, other_values = 0;
  std::size_t lli_canyon_first = 0, lli_canyon_continuity = 0, lli_canyon_after_gap = 0,
              lli_convbin_first = 0, lli_other = 0;
};

Explained Explain(const testing::ObsComparison& c, const ReceiverLog& log,
                  const std::string& name) {
  Explained e;
  for (const testing::OneSided& o : c.canyon_only) {
    if (name == "GMSD7_20121014" && o.sat.constellation != Constellation::kBeidou) {
      ++e.gmsd7_other_systems;
      continue;
    }
    if (++e.other_values <= 5) {
      ADD_FAILURE() << name << ": unexplained value only canyon has: " << o.sat.ToString() << " "
                    << o.code << " at " << o.time.Tow_s();
    }
  }
  for (const testing::OneSided& o : c.convbin_only) {
    if (name == "pygpsdata-NTRIP-USCL00CHL0" && o.sat == SatId{Constellation::kGps, 31}) {
      ++e.legacy_only;
      continue;
    }
    if (++e.other_values <= 5) {
      ADD_FAILURE() << name << ": unexplained value only convbin has: " << o.sat.ToString() << " "
                    << o.code << " at " << o.time.Tow_s();
    }
  }
  std::map<std::tuple<SatId, char, char>, std::map<std::int64_t, double>> locks;
  for (const SignalQuality& q : log.quality) {
    locks[{q.sat, q.band, q.attribute}][log.obs.epochs[q.epoch].time.ns()] = q.lock_time_s;
  }
  for (const testing::LliDifference& d : c.lli_differences) {
    if (d.canyon_half != d.convbin_half) {
      if (++e.lli_other <= 5) {
        ADD_FAILURE() << name << ": half-cycle bits differ at " << d.sat.ToString() << " " << d.code
                      << " t " << d.time.Tow_s() << ": canyon " << int(d.canyon.lli) << " convbin "
                      << int(d.convbin.lli);
      }
      continue;
    }
    if (d.canyon_slip && d.canyon.first_in_log) {
      ++e.lli_canyon_first;
      continue;
    }
    if (d.convbin_slip && d.convbin.first_in_log) {
      ++e.lli_convbin_first;
      continue;
    }
    if (d.canyon_slip && !d.canyon.previous_epoch_had_phase) {
      // The phase returns after an epoch without one (its lock time fell to 0 there): a new
      // ambiguity. RTKLIB keeps the lock history across the gap and, the lock time growing
      // again, flags nothing.
      ++e.lli_canyon_after_gap;
      continue;
    }
    if (d.canyon_slip) {
      const auto& series = locks[{d.sat, d.code[1], d.code[2]}];
      const auto it = series.find(d.time.ns());
      if (it != series.end() && it != series.begin()) {
        const auto prev = std::prev(it);
        const double elapsed_s = static_cast<double>(it->first - prev->first) * 1e-9;
        if (it->second < prev->second + elapsed_s) {
          ++e.lli_canyon_continuity;
          continue;
        }
      }
    }
    if (++e.lli_other <= 5) {
      ADD_FAILURE() << name << ": unexplained LLI difference at " << d.sat.ToString() << " "
                    << d.code << " t " << d.time.Tow_s() << ": canyon " << int(d.canyon.lli)
                    << " convbin " << int(d.convbin.lli);
    }
  }
  return e;
}

TEST(Rtcm3RealData, ObservationsEqualConvbinSignalBySignal) {
  if (!testing::ConvbinAvailable()) GTEST_SKIP() << "convbin not installed (apt-get install rtklib)";
  for (const ReceiverSample& sample : testing::RtcmSamples()) {
    SCOPED_TRACE(sample.stem);
    if (!testing::SharedDataPresent(sample.rel)) {
      GTEST_SKIP() << "real data not found: " << testing::SharedDataPath(sample.rel);
    }
    const auto dir = testing::MakeTempDir("rtcm-" + sample.stem);
    const std::string input = testing::SharedDataPath(sample.rel);
    // No date given: the week comes from the stream.
    auto log = ReadReceiverFile(input);
    ASSERT_TRUE(log.ok()) << log.errors.front().ToString();
    ASSERT_EQ(log.value.format, ReceiverFormat::kRtcm3);
    const auto run = testing::RunConvbin("rtcm3", input, dir, sample.stem, sample.convbin_tr);
    ASSERT_TRUE(run);
    auto peer = ReadRinexObsFile(run->obs.string());
    ASSERT_TRUE(peer.ok());
    testing::ObsCompareOptions options;
    options.convbin_lli_sum = true;
    if (sample.stem == "GMSD7_20121014") {
      options.convbin_shift_s[Index(Constellation::kBeidou)] = -14.0;
    }
    const auto c = testing::CompareObs(log.value.obs, peer.value, options);
    std::printf("%s", c.Summary(sample.stem).c_str());
    EXPECT_TRUE(c.canyon_only_epochs.empty());
    EXPECT_TRUE(c.convbin_only_epochs.empty());
    if (!c.over_tolerance.empty()) {
      const auto& f = c.over_tolerance.front();
      ADD_FAILURE() << c.over_tolerance.size() << " values differ, first " << f.sat.ToString()
                    << " " << f.code << " at " << f.time.Tow_s() << ": " << f.canyon << " vs "
                    << f.convbin;
    }
    const Explained e = Explain(c, log.value, sample.stem);
    std::printf("  explained: %zu values of the systems convbin loses (GMSD7), %zu of legacy "
                "messages only; LLI: %zu first phases canyon flags, %zu lock times that grew less "
                "than the elapsed time, %zu phases after an epoch without, %zu first phases "
                "convbin flags\n",
                e.gmsd7_other_systems, e.legacy_only, e.lli_canyon_first,
                e.lli_canyon_continuity, e.lli_canyon_after_gap, e.lli_convbin_first);
    EXPECT_EQ(e.other_values, 0u);
    EXPECT_EQ(e.lli_other, 0u);
    if (sample.stem == "GMSD7_20121014") {
      EXPECT_EQ(log.value.stats.messages.at("BeiDou MSM epochs read as GPST"), 257u);
      ASSERT_FALSE(log.warnings.empty());
      bool named = false;
      for (const auto& w : log.warnings) named |= w.message.find("it is GPST") != std::string::npos;
      EXPECT_TRUE(named);
      EXPECT_GT(e.gmsd7_other_systems, 10000u);
    }
  }
}

TEST(Rtcm3RealData, EphemeridesGiveConvbinsSatellitePositions) {
  if (!testing::ConvbinAvailable()) GTEST_SKIP() << "convbin not installed (apt-get install rtklib)";
  for (const ReceiverSample& sample : testing::RtcmSamples()) {
    SCOPED_TRACE(sample.stem);
    if (!testing::SharedDataPresent(sample.rel)) GTEST_SKIP() << "real data not found";
    const auto dir = testing::MakeTempDir("rtcm-nav-" + sample.stem);
    const std::string input = testing::SharedDataPath(sample.rel);
    auto log = ReadReceiverFile(input);
    ASSERT_TRUE(log.ok());
    const auto run = testing::RunConvbin("rtcm3", input, dir, sample.stem, sample.convbin_tr);
    ASSERT_TRUE(run);
    if (!run->has_nav) {
      EXPECT_EQ(log.value.nav.NumEphemerides(), 0u);
      continue;
    }
    auto nav = ReadRinexNavFile(run->nav.string());
    ASSERT_TRUE(nav.ok());
    const auto n = testing::CompareNav(log.value.nav, nav.value);
    std::printf("%s: convbin %zu ephemerides, canyon %zu; %zu matched, largest position "
                "difference %.2e m, clock %.2e m over %zu evaluations\n",
                sample.stem.c_str(), n.convbin_records, log.value.nav.NumEphemerides(), n.matched,
                n.max_position_diff_m, n.max_clock_diff_m, n.evaluations);
    EXPECT_EQ(n.matched, n.convbin_records);
    EXPECT_TRUE(n.unmatched.empty()) << n.unmatched.front();
    EXPECT_EQ(log.value.nav.NumEphemerides(), n.convbin_records);
    EXPECT_LT(n.max_position_diff_m, 0.01);
    EXPECT_LT(n.max_clock_diff_m, 0.01);
  }
}

// The epochs placed from the stream's own dating (1013, the ephemerides' weeks, the GLONASS
// day of 1020, a UBX NAV-PVT in the stream) equal those placed from the date given, across the
// GPS week roll-overs of GMSD7 and STR24.
TEST(Rtcm3RealData, WeekFromTheStreamEqualsTheGivenDate) {
  for (const ReceiverSample& sample : testing::RtcmSamples()) {
    SCOPED_TRACE(sample.stem);
    if (!testing::SharedDataPresent(sample.rel)) GTEST_SKIP() << "real data not found";
    const std::string input = testing::SharedDataPath(sample.rel);
    const auto found = ReadReceiverFile(input);
    ReceiverReadOptions dated;
    dated.date = ParseCivilTime(sample.date + " 12:00:00");
    ASSERT_TRUE(dated.date);
    const auto given = ReadReceiverFile(input, dated);
    ASSERT_TRUE(found.ok());
    ASSERT_TRUE(given.ok());
    ASSERT_EQ(found.value.obs.epochs.size(), given.value.obs.epochs.size());
    for (std::size_t i = 0; i < found.value.obs.epochs.size(); ++i) {
      ASSERT_EQ(found.value.obs.epochs[i].time, given.value.obs.epochs[i].time) << i;
    }
    const auto& comments = found.value.obs.header.comments;
    std::printf("%s: %zu epochs %s .. %s; %s\n", sample.stem.c_str(),
                found.value.obs.epochs.size(),
                FormatCivil(CivilFromGpsTime(found.value.obs.epochs.front().time), 1).c_str(),
                FormatCivil(CivilFromGpsTime(found.value.obs.epochs.back().time), 1).c_str(),
                comments.size() > 1 ? comments[1].c_str() : "");
  }
  // GMSD7 and STR24 cross the Saturday/Sunday boundary of the GPS week.
  const auto gmsd7 = ReadReceiverFile(testing::SharedDataPath(testing::RtcmSamples()[0].rel));
  ASSERT_TRUE(gmsd7.ok());
  EXPECT_EQ(gmsd7.value.obs.epochs.front().time.Week(), 1709);
  EXPECT_EQ(gmsd7.value.obs.epochs.back().time.Week(), 1710);
  const auto str24 = ReadReceiverFile(testing::SharedDataPath(testing::RtcmSamples()[2].rel));
  ASSERT_TRUE(str24.ok());
  EXPECT_EQ(str24.value.obs.epochs.front().time.Week(), 2009);
  EXPECT_EQ(str24.value.obs.epochs.back().time.Week(), 2010);
}

TEST(Rtcm3RealData, StationAndReceiverFromTheStream) {
  const ReceiverSample& sample = testing::RtcmSamples()[2];
  ASSERT_EQ(sample.stem, "week-rollover-STR24");
  CANYON_REQUIRE_SHARED_DATA(sample.rel);
  const auto log = ReadReceiverFile(testing::SharedDataPath(sample.rel));
  ASSERT_TRUE(log.ok());
  // NOTES.md: 1033 "TRIMBLE NETR9", firmware 5.33, LEIAR25.R3; 1006 near 35.32 S 149.01 E; the
  // first 208 bytes are no whole frame (the stream was cut), 1230 are read.
  const ObsHeader& h = log.value.obs.header;
  EXPECT_EQ(h.receiver_type, "TRIMBLE NETR9");
  EXPECT_EQ(h.receiver_version.substr(0, 4), "5.33");
  EXPECT_EQ(h.antenna_type.substr(0, 10), "LEIAR25.R3");
  ASSERT_TRUE(h.approx_pos_ecef);
  const Geodetic g = GeodeticFromEcef(*h.approx_pos_ecef);
  EXPECT_NEAR(g.lat_rad * kRadToDeg, -35.32, 0.01);
  EXPECT_NEAR(g.lon_rad * kRadToDeg, 149.01, 0.01);
  EXPECT_EQ(log.value.stats.skipped_bytes, 208u);
  ASSERT_EQ(log.warnings.size(), 1u);
  EXPECT_EQ(log.warnings[0].byte, 0);
  EXPECT_EQ(log.value.stats.messages.at("RTCM 1230"), 113u);
}

// A u-blox base's mixed stream: NMEA, UBX and RTCM 3 interleaved; the 158 short 1230 (no biases,
// 4 bytes) that convbin reports as "length error" are valid messages.
TEST(Rtcm3RealData, MixedStreamReadsEveryFrame) {
  const ReceiverSample& sample = testing::RtcmSamples()[3];
  ASSERT_EQ(sample.stem, "pygpsdata-rtcm3");
  CANYON_REQUIRE_SHARED_DATA(sample.rel);
  const auto log = ReadReceiverFile(testing::SharedDataPath(sample.rel));
  ASSERT_TRUE(log.ok());
  EXPECT_TRUE(log.warnings.empty());
  const DecodeStats& s = log.value.stats;
  EXPECT_EQ(s.skipped_bytes, 0u);
  EXPECT_EQ(s.messages.at("RTCM 1230"), 158u);
  EXPECT_EQ(s.messages.at("RTCM 1077"), 158u);
  EXPECT_EQ(s.not_decoded.at("NMEA sentence"), 4661u);
  EXPECT_EQ(s.not_decoded.at("UBX NAV-PVT"), 158u);
  EXPECT_EQ(log.value.fixes.size(), 158u);
  EXPECT_EQ(log.value.obs.epochs.size(), 158u);
}

}  // namespace
}  // namespace canyon::gnss
