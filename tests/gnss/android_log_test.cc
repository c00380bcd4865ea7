// The GnssLogger decoder on a log written here: Raw rows whose pseudoranges the test computes
// from Android's documented definitions (developer.android.com GnssMeasurement /
// GnssClock; GSA white paper "Using GNSS Raw Measurements on Android Devices", 2.4):
//   t_rx = TimeNanos + TimeOffsetNanos - (FullBiasNanos + BiasNanos), taken in the
//   constellation's scale and period (GPS / Galileo week, BeiDou week of BDT = GPST - 14 s,
//   GLONASS day of UTC(SU) + 3 h, Galileo 100 ms with only the E1C secondary code),
//   pseudorange = (t_rx - ReceivedSvTimeNanos) c.
#include "canyon/gnss/android_log.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>

#include "canyon/gnss/receiver_log.h"
#include "frame_builder.h"
#include "obs_lookup.h"

namespace canyon::gnss {
namespace {

constexpr double kC = 299792458.0;
constexpr std::int64_t kNsPerWeekT = 604800LL * 1'000'000'000LL;
constexpr std::int64_t kNsPerDayT = 86400LL * 1'000'000'000LL;
constexpr int kWeek = 2327;
constexpr std::int64_t kTowNs = 223'793'000'000'000LL;  // Tuesday 14:09:53 GPST
constexpr std::int64_t kTimeNanos = 5'000'000'000'000LL;
// FullBiasNanos: TimeNanos - FullBiasNanos is the GPS time since 1980-01-06.
constexpr std::int64_t kFullBias = kTimeNanos - (kWeek * kNsPerWeekT + kTowNs);
constexpr double kBiasNanos = 0.375, kTimeOffsetNanos = 0.125;

const std::string kHeader = testing::kGnssLoggerHeader;

struct Row {
  std::int64_t epoch_s = 0;  // seconds after the first epoch
  int constellation = 1, svid = 1;
  std::uint32_t state = 0;
  std::int64_t received_sv_time_ns = 0;
  std::int64_t uncertainty_ns = 10;
  double cn0 = 40.0, prr_mps = 0.0;
  std::uint32_t adr_state = 0;
  double adr_m = 0.0;
  double freq_hz = 1575.42e6;
  std::string code = "C";
};

std::string RawLine(const Row& r) {
  char buf[512];
  std::snprintf(
      buf,
      sizeof buf,
      "Raw,0,%lld,18,%lld,%.3f,0,%d,%.3f,%u,%lld,%lld,%.1f,%.3f,0.1,%u,%.3f,0.01,%.1f,%d,%s\n",
      static_cast<long long>(kTimeNanos + r.epoch_s * 1'000'000'000LL),
      static_cast<long long>(kFullBias),
      kBiasNanos,
      r.svid,
      kTimeOffsetNanos,
      r.state,
      static_cast<long long>(r.received_sv_time_ns),
      static_cast<long long>(r.uncertainty_ns),
      r.cn0,
      r.prr_mps,
      r.adr_state,
      r.adr_m,
      r.freq_hz,
      r.constellation,
      r.code.c_str());
  return buf;
}

// The travel time (ns) the test puts into ReceivedSvTimeNanos, and the pseudorange the
// definition gives for it: (travel + TimeOffsetNanos - BiasNanos) c.
double Pseudorange_m(std::int64_t travel_ns) {
  return (static_cast<double>(travel_ns) + kTimeOffsetNanos - kBiasNanos) * 1e-9 * kC;
}

using testing::ObsValueAt;

constexpr std::uint32_t kCodeLock = 1, kTowDecoded = 8, kGloTodDecoded = 128, kGalE1c2nd = 2048,
                        kTowKnown = 16384;

TEST(AndroidLog, PseudorangesOfEachConstellationFromTheDocumentedDefinition) {
  const std::int64_t gps_travel = 71'234'567, gal_travel = 83'000'111, gal2_travel = 84'500'000,
                     bds_travel = 75'000'123, glo_travel = 68'100'001;
  Row gps{0, 1, 5, kCodeLock | kTowDecoded, kTowNs - gps_travel};
  Row gal{0, 6, 11, kCodeLock | kTowDecoded | kTowKnown, kTowNs - gal_travel};
  // Only the E1C secondary code: the time of week modulo 100 ms.
  Row gal2{0, 6, 12, kCodeLock | kGalE1c2nd, (kTowNs - gal2_travel) % 100'000'000};
  // BeiDou: BDT time of week.
  Row bds{0, 5, 20, kCodeLock | kTowDecoded, kTowNs - 14'000'000'000LL - bds_travel};
  bds.freq_hz = 1561.098e6;
  bds.code = "I";
  // GLONASS: time of day in UTC(SU) + 3 h = GPST + 3 h - 18 s (LeapSecond 18).
  const std::int64_t glo_tod =
      ((kWeek * kNsPerWeekT + kTowNs) + (10800 - 18) * 1'000'000'000LL) % kNsPerDayT;
  Row glo{0, 3, 5, kCodeLock | kGloTodDecoded, glo_tod - glo_travel};
  glo.freq_hz = 1602e6 - 3 * 562.5e3;
  // Not valid: GPS without TOW decoded; a time uncertainty above 500 ns.
  Row no_tow{0, 1, 7, kCodeLock, kTowNs - gps_travel};
  Row uncertain{0, 1, 8, kCodeLock | kTowDecoded, kTowNs - gps_travel};
  uncertain.uncertainty_ns = 1000;
  std::string log = kHeader;
  for (const Row& r : {gps, gal, gal2, bds, glo, no_tow, uncertain}) log += RawLine(r);
  const auto r = DecodeAndroidGnssLog(log, "test.txt");
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front().ToString();
  const ObsData& obs = r.value.obs;
  ASSERT_EQ(obs.epochs.size(), 1u);
  EXPECT_EQ(obs.epochs[0].time, GpsTime::FromWeekTowNs(kWeek, kTowNs));
  EXPECT_NEAR(
      ObsValueAt(obs, 0, {Constellation::kGps, 5}, "C1C")->value, Pseudorange_m(gps_travel), 1e-6);
  EXPECT_NEAR(
      ObsValueAt(obs, 0, {Constellation::kGalileo, 11}, "C1C")->value, Pseudorange_m(gal_travel), 1e-6);
  EXPECT_NEAR(
      ObsValueAt(obs, 0, {Constellation::kGalileo, 12}, "C1C")->value, Pseudorange_m(gal2_travel), 1e-6);
  EXPECT_NEAR(
      ObsValueAt(obs, 0, {Constellation::kBeidou, 20}, "C2I")->value, Pseudorange_m(bds_travel), 1e-6);
  EXPECT_NEAR(
      ObsValueAt(obs, 0, {Constellation::kGlonass, 5}, "C1C")->value, Pseudorange_m(glo_travel), 1e-6);
  for (const int prn : {7, 8}) {
    const ObsValue* v = ObsValueAt(obs, 0, {Constellation::kGps, prn}, "C1C");
    EXPECT_TRUE(v == nullptr || !v->present) << prn;
  }
  EXPECT_EQ(r.value.stats.rejected.at(
                "Raw pseudorange not valid: time of week not decoded (STATE_TOW_DECODED / _KNOWN "
                "unset)"),
            1u);
  EXPECT_EQ(r.value.stats.rejected.at(
                "Raw pseudorange not valid: ReceivedSvTimeUncertaintyNanos above the limit"),
            1u);
  // The GLONASS frequency number from CarrierFrequencyHz.
  bool slot = false;
  for (const auto& [sat, k] : obs.header.glonass_slots) {
    if (sat == SatId{Constellation::kGlonass, 5}) slot = k == -3;
  }
  EXPECT_TRUE(slot);
  EXPECT_EQ(obs.header.receiver_type, "Android Google Pixel 7 Pro");
}

// ADR: valid and not reset -> phase ADR / lambda; the first phase, ADR_STATE_CYCLE_SLIP or a
// reset -> LLI bit 0; a half cycle reported but not resolved -> LLI bit 1.
TEST(AndroidLog, CarrierPhaseDopplerAndLossOfLockFromTheAdrState) {
  const double f = 1575.42e6, lambda = kC / f;
  const std::uint32_t valid = 1, reset = 2, slip = 4, half_resolved = 8, half_reported = 16;
  const std::uint32_t states[] = {valid,
                                  valid,
                                  valid | slip,
                                  valid | half_reported,
                                  valid | half_reported | half_resolved,
                                  valid | reset};
  const int expected_lli[] = {1, 0, 1, 2, 0, -1};  // -1: no phase
  std::string log = kHeader;
  for (int i = 0; i < 6; ++i) {
    Row r{i, 1, 9, kCodeLock | kTowDecoded, kTowNs + i * 1'000'000'000LL - 70'000'000};
    r.prr_mps = -321.5;
    r.adr_state = states[i];
    r.adr_m = 1000.25 + 10.0 * i;
    log += RawLine(r);
  }
  const auto r = DecodeAndroidGnssLog(log, "test.txt");
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.value.obs.epochs.size(), 6u);
  const SatId g09{Constellation::kGps, 9};
  for (std::size_t i = 0; i < 6; ++i) {
    const ObsValue* l = ObsValueAt(r.value.obs, i, g09, "L1C");
    if (expected_lli[i] < 0) {
      EXPECT_TRUE(l == nullptr || !l->present) << i;
      continue;
    }
    ASSERT_TRUE(l->present) << i;
    EXPECT_NEAR(l->value, (1000.25 + 10.0 * i) / lambda, 1e-6) << i;
    EXPECT_EQ(l->lli, expected_lli[i]) << i;
    EXPECT_NEAR(ObsValueAt(r.value.obs, i, g09, "D1C")->value, 321.5 / lambda, 1e-6) << i;
  }
}

// Fields that would overflow the nanosecond arithmetic (TimeNanos - FullBiasNanos beyond
// int64, a time of 1e12 s) are bad content: the row is dropped with its reason.
TEST(AndroidLog, TimesOutsideTheRepresentableRangeAreRejected) {
  Row gps{0, 1, 5, kCodeLock | kTowDecoded, kTowNs - 70'000'000};
  std::string row = RawLine(gps);
  const std::string bias = std::to_string(kFullBias);
  row.replace(row.find(bias), bias.size(), "9223372036854775807");
  std::string log = std::string(kHeader) + row;
  log += "Fix,gps,22.3,114.1,50.5,0.0,3.9,0.0,9000000000000000,6.5\n";  // line 5
  const auto r = DecodeAndroidGnssLog(log, "test.txt");
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.value.obs.epochs.empty());
  EXPECT_EQ(r.value.stats.rejected.at(
                "Raw row whose TimeNanos - FullBiasNanos is no GPS time of 1980-2171"),
            1u);
  EXPECT_TRUE(r.value.fixes.empty());
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0].ToString(),
            "test.txt:5: Fix: UnixTimeMillis outside 1980-2150: row skipped");
}

TEST(AndroidLog, FixRowsAndBadRowsLocatedByLine) {
  std::string log = kHeader;
  Row gps{0, 1, 5, kCodeLock | kTowDecoded, kTowNs - 70'000'000};
  log += RawLine(gps);                                                           // line 4
  log += "Fix,gps,22.3045678,114.1795123,50.5,0.0,3.9,0.0,1723558175000,6.5\n";  // line 5
  std::string bad = RawLine(gps);
  bad.replace(bad.find(",18,"), 4, ",1x,");  // LeapSecond
  log += bad;                                // line 6
  log += "Raw,0,123";                        // line 7, cut
  const auto r = DecodeAndroidGnssLog(log, "test.txt");
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.value.fixes.size(), 1u);
  const ReceiverFix& fix = r.value.fixes[0];
  // UnixTimeMillis is UTC: GPST = it - 315964800 s (1980-01-06) + 18 leap seconds.
  EXPECT_EQ(fix.time, GpsTime::FromNs((1723558175LL - 315964800LL + 18LL) * 1'000'000'000LL));
  EXPECT_DOUBLE_EQ(fix.lat_deg, 22.3045678);
  EXPECT_DOUBLE_EQ(fix.horizontal_accuracy_m, 3.9);
  EXPECT_DOUBLE_EQ(fix.vertical_accuracy_m, 6.5);
  EXPECT_EQ(fix.source, "Android Fix gps");
  ASSERT_EQ(r.warnings.size(), 2u);
  EXPECT_EQ(r.warnings[0].ToString(),
            "test.txt:6: LeapSecond: expected a number, got '1x': row skipped");
  EXPECT_EQ(r.warnings[1].line, 7);
  EXPECT_NE(r.warnings[1].message.find("the log ends inside this row"), std::string::npos);
}

}  // namespace
}  // namespace canyon::gnss
