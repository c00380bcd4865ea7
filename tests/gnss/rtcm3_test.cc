// The RTCM 3 decoder on messages built here with known values (frame_builder.h: the test's own
// bit packing and CRC-24Q). Field layouts after RTCM 10403.3: the MSM header (table 3.5-78),
// satellite data (3.5-79..81), signal data (3.5-84..86), 1019 (3.5-21), 1020 (3.5-11), 1005/1006
// (3.5-5/-6), 1013 (3.5-4). Every expected number is computed in the test from the raw fields.
#include "canyon/gnss/rtcm3.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/receiver_log.h"
#include "frame_builder.h"
#include "obs_lookup.h"

namespace canyon::gnss {
namespace {

using testing::BitPacker;
using testing::Bytes;
using testing::Concat;
using testing::Rtcm3Frame;

constexpr double kC = 299792458.0;
constexpr int kWeek = 2327;  // 2024-08-11 .. 2024-08-17

struct MsmSatData {
  int id = 1;          // satellite mask bit, 1..64
  int rough_ms = 70;   // DF397
  int rough_mod = 0;   // DF398, 1/1024 ms
  int ext_info = 15;   // DF419 (MSM5/7)
  int rough_rate = 0;  // DF399 m/s (MSM5/7)
};
struct MsmCellData {
  std::int64_t fine_pr = 0;     // DF400 (2^-24 ms) / DF405 (2^-29 ms)
  std::int64_t fine_phase = 0;  // DF401 (2^-29 ms) / DF406 (2^-31 ms)
  int lock = 0;                 // DF402 / DF407
  int half = 0;                 // DF420
  int cnr = 0;                  // DF403 (dB-Hz) / DF408 (2^-4 dB-Hz)
  std::int64_t fine_rate = 0;   // DF404 (0.0001 m/s), MSM5/7
};

// An MSM4..7 frame. `cell_mask` is satellite-major (one bool per satellite x signal); `cells`
// holds the data of the set cells in that order.
Bytes Msm(int number,
          std::uint32_t epoch_field,
          bool more,
          const std::vector<MsmSatData>& sats,
          const std::vector<int>& signal_ids,
          const std::vector<bool>& cell_mask,
          const std::vector<MsmCellData>& cells) {
  const int kind = number % 10;
  const bool full = kind == 5 || kind == 7, extended = kind == 6 || kind == 7;
  BitPacker b;
  b.U(static_cast<std::uint64_t>(number), 12).U(1234, 12).U(epoch_field, 30).U(more ? 1 : 0, 1);
  b.U(0, 3).U(0, 7).U(0, 2).U(0, 2).U(0, 1).U(0, 3);
  std::uint64_t sat_mask = 0;
  for (const MsmSatData& s : sats) sat_mask |= 1ull << (64 - s.id);
  std::uint32_t sig_mask = 0;
  for (const int id : signal_ids) sig_mask |= 1u << (32 - id);
  b.U(sat_mask, 64).U(sig_mask, 32);
  for (const bool c : cell_mask) b.U(c ? 1 : 0, 1);
  for (const MsmSatData& s : sats) b.U(static_cast<std::uint64_t>(s.rough_ms), 8);
  if (full)
    for (const MsmSatData& s : sats) b.U(static_cast<std::uint64_t>(s.ext_info), 4);
  for (const MsmSatData& s : sats) b.U(static_cast<std::uint64_t>(s.rough_mod), 10);
  if (full)
    for (const MsmSatData& s : sats) b.S(s.rough_rate, 14);
  for (const MsmCellData& c : cells) b.S(c.fine_pr, extended ? 20 : 15);
  for (const MsmCellData& c : cells) b.S(c.fine_phase, extended ? 24 : 22);
  for (const MsmCellData& c : cells) b.U(static_cast<std::uint64_t>(c.lock), extended ? 10 : 4);
  for (const MsmCellData& c : cells) b.U(static_cast<std::uint64_t>(c.half), 1);
  for (const MsmCellData& c : cells) b.U(static_cast<std::uint64_t>(c.cnr), extended ? 10 : 6);
  if (full)
    for (const MsmCellData& c : cells) b.S(c.fine_rate, 15);
  return Rtcm3Frame(b.bytes());
}

// A one-satellite, one-signal MSM7 (e.g. GPS 1C) at a time of week.
Bytes SimpleMsm7(int number, std::uint32_t epoch_field, bool more, int sat_id, int signal_id) {
  MsmSatData s;
  s.id = sat_id;
  s.rough_ms = 72;
  s.ext_info = 0;
  MsmCellData c;
  c.fine_pr = 1000;
  c.fine_phase = 2000;
  c.lock = 600;
  c.cnr = 40 * 16;
  return Msm(number, epoch_field, more, {s}, {signal_id}, {true}, {c});
}

GpsTime At(int week, double tow_s) { return GpsTime::FromWeekTow(week, tow_s); }

ReceiverReadOptions WithDate(const GpsTime& t) {
  ReceiverReadOptions o;
  o.date = t;
  return o;
}

using testing::ObsValueAt;

bool HasSat(const ObsEpoch& e, SatId sat) {
  for (const SatObservation& s : e.sats) {
    if (s.sat == sat) return true;
  }
  return false;
}

TEST(Rtcm3Msm7, RoughAndFineRangesReassembled) {
  // GPS G03 (1C and 2L) and G17 (1C): cell mask 1 1 / 1 0.
  MsmSatData g03{3, 70, 300, 0, -1234};
  MsmSatData g17{17, 81, 1000, 0, 2345};
  MsmCellData c1{123456, 3456789, 500, 0, 728, 1234};  // CNR 45.5 dB-Hz
  MsmCellData c2{-234567, -1234567, 100, 1, 612, -4321};
  MsmCellData c3{-5, 77, 704, 0, 640, 0};
  const std::uint32_t tow_ms = 216'000'000;  // Tuesday 12:00 GPST
  const Bytes frame =
      Msm(1077, tow_ms, false, {g03, g17}, {2, 16}, {true, true, true, false}, {c1, c2, c3});
  const auto r = DecodeRtcm3(frame, "test.rtcm3", WithDate(At(kWeek, 200000.0)));
  ASSERT_TRUE(r.ok()) << r.errors.front().ToString();
  EXPECT_TRUE(r.warnings.empty());
  const ObsData& obs = r.value.obs;
  ASSERT_EQ(obs.epochs.size(), 1u);
  EXPECT_EQ(obs.epochs[0].time, At(kWeek, 216000.0));
  const double l1 = 1575.42e6, l2 = 1227.60e6;
  const auto range_ms = [](const MsmSatData& s, double fine) {
    return s.rough_ms + s.rough_mod / 1024.0 + fine;
  };
  const SatId G03{Constellation::kGps, 3}, G17{Constellation::kGps, 17};
  EXPECT_NEAR(
      ObsValueAt(obs, 0, G03, "C1C")->value, range_ms(g03, std::ldexp(123456.0, -29)) * kC * 1e-3, 1e-6);
  EXPECT_NEAR(ObsValueAt(obs, 0, G03, "C2L")->value,
              range_ms(g03, std::ldexp(-234567.0, -29)) * kC * 1e-3,
              1e-6);
  EXPECT_NEAR(
      ObsValueAt(obs, 0, G17, "C1C")->value, range_ms(g17, std::ldexp(-5.0, -29)) * kC * 1e-3, 1e-6);
  // Phase in cycles: the range in metres times f / c.
  EXPECT_NEAR(ObsValueAt(obs, 0, G03, "L1C")->value,
              range_ms(g03, std::ldexp(3456789.0, -31)) * 1e-3 * l1,
              1e-6);
  EXPECT_NEAR(ObsValueAt(obs, 0, G03, "L2L")->value,
              range_ms(g03, std::ldexp(-1234567.0, -31)) * 1e-3 * l2,
              1e-6);
  // Doppler = -(rough + fine phase-range rate) f / c.
  EXPECT_NEAR(ObsValueAt(obs, 0, G03, "D1C")->value, -(-1234 + 0.1234) * l1 / kC, 1e-6);
  EXPECT_NEAR(ObsValueAt(obs, 0, G03, "D2L")->value, -(-1234 - 0.4321) * l2 / kC, 1e-6);
  EXPECT_NEAR(ObsValueAt(obs, 0, G17, "D1C")->value, -2345 * l1 / kC, 1e-6);
  EXPECT_DOUBLE_EQ(ObsValueAt(obs, 0, G03, "S1C")->value, 45.5);
  EXPECT_DOUBLE_EQ(ObsValueAt(obs, 0, G03, "S2L")->value, 612 / 16.0);
  // The first phase of each signal: LLI bit 0; DF420 = 1: the half-cycle bit.
  EXPECT_EQ(ObsValueAt(obs, 0, G03, "L1C")->lli, 1);
  EXPECT_EQ(ObsValueAt(obs, 0, G03, "L2L")->lli, 1 | 2);
  // No cell for G17 2L.
  const ObsValue* none = ObsValueAt(obs, 0, G17, "C2L");
  EXPECT_TRUE(none == nullptr || !none->present);
  // Lock time: DF407 = 500 is 2^(k+1) (i - 64 - 32k) + 64 2^k ms with k = (500 - 64) / 32 = 13.
  for (const SignalQuality& q : r.value.quality) {
    if (q.sat == G03 && q.band == '1') {
      const int k = (500 - 64) / 32;
      EXPECT_DOUBLE_EQ(
          q.lock_time_s,
          (std::ldexp(1.0, k + 1) * (500 - 64 - 32 * k) + 64.0 * std::ldexp(1.0, k)) * 1e-3);
    }
  }
}

TEST(Rtcm3Msm, LockTimeIndicatorTables) {
  // Table 3.5-74 (DF402): indicator i >= 1 stands for [2^(i+4), 2^(i+5)) ms.
  EXPECT_EQ(MsmLockTime(0, false).max_ms, 32.0);
  EXPECT_EQ(MsmLockTime(3, false).min_ms, 128.0);
  EXPECT_EQ(MsmLockTime(3, false).max_ms, 256.0);
  EXPECT_EQ(MsmLockTime(15, false).min_ms, 524288.0);
  EXPECT_LT(MsmLockTime(15, false).max_ms, 0.0);
  // Table 3.5-75 (DF407): 0-63 in 1 ms, 64-95 2 i - 64, 96-127 4 i - 256, ..., 704 = 67108864.
  EXPECT_EQ(MsmLockTime(63, true).min_ms, 63.0);
  EXPECT_EQ(MsmLockTime(80, true).min_ms, 2 * 80 - 64.0);
  EXPECT_EQ(MsmLockTime(100, true).min_ms, 4 * 100 - 256.0);
  EXPECT_EQ(MsmLockTime(100, true).max_ms, 4 * 101 - 256.0);
  EXPECT_EQ(MsmLockTime(704, true).min_ms, 67108864.0);
}

// A lock time that grows less than the time between two epochs is a loss of lock.
TEST(Rtcm3Msm7, LossOfLockFromTheLockTimeIndicator) {
  const auto epoch = [](std::uint32_t tow_ms, int lock) {
    MsmSatData s{5, 75, 0, 0, 0};
    MsmCellData c{100, 200, lock, 0, 640, 0};
    return Msm(1077, tow_ms, false, {s}, {2}, {true}, {c});
  };
  // DF407 below 64 is the lock time in ms; 64..95 stand for [2 i - 64, 2 i - 62) ms.
  const Bytes stream = Concat({epoch(1000, 60), epoch(2000, 63 + 1), epoch(2100, 63)});
  const auto r = DecodeRtcm3(stream, "test.rtcm3", WithDate(At(kWeek, 0.0)));
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.value.obs.epochs.size(), 3u);
  const SatId g05{Constellation::kGps, 5};
  EXPECT_EQ(ObsValueAt(r.value.obs, 0, g05, "L1C")->lli, 1);  // first
  // 60 ms then, 1 s later, at most 66 ms (indicator 64 = [64, 66) ms): lock lost in between.
  EXPECT_EQ(ObsValueAt(r.value.obs, 1, g05, "L1C")->lli, 1);
  // The indicator decreased: lost.
  EXPECT_EQ(ObsValueAt(r.value.obs, 2, g05, "L1C")->lli, 1);
  const Bytes steady = Concat({epoch(1000, 60), epoch(1005, 65), epoch(1010, 70)});
  const auto s = DecodeRtcm3(steady, "test.rtcm3", WithDate(At(kWeek, 0.0)));
  ASSERT_EQ(s.value.obs.epochs.size(), 3u);
  EXPECT_EQ(ObsValueAt(s.value.obs, 1, g05, "L1C")->lli, 0);
  EXPECT_EQ(ObsValueAt(s.value.obs, 2, g05, "L1C")->lli, 0);
}

// The 1020 layout up to N4 (table 3.5-11), 360 bits: slot, frequency channel, x position.
Bytes Glonass1020(int slot, int k, std::int64_t x_sm27) {
  BitPacker b;
  b.U(1020, 12).U(static_cast<std::uint64_t>(slot), 6).U(static_cast<std::uint64_t>(k + 7), 5);
  b.U(0, 1 + 1 + 2).U(0, 12).U(0, 1).U(0, 1).U(48, 7);  // DF104-106, tk, Bn, P2, tb = 12:00
  b.SM(0, 24).SM(x_sm27, 27).SM(0, 5);                  // DF111-113
  b.SM(0, 24).SM(0, 27).SM(0, 5).SM(0, 24).SM(0, 27).SM(0, 5);
  b.U(0, 1).SM(0, 11).U(0, 2).U(0, 1).SM(0, 22).SM(0, 5).U(0, 5).U(0, 1).U(0, 4);
  b.U(0, 11).U(0, 2).U(0, 1).U(0, 11).U(0, 32).U(0, 5).U(0, 22).U(0, 1).U(0, 7);
  EXPECT_EQ(b.bits(), 360u);
  return Rtcm3Frame(b.bytes());
}

// GLONASS MSM epoch field: DF416 day of week (3 bits) and DF034 time of day (27 bits, ms) in
// GLONASS time, UTC(SU) + 3 h = GPST + 3 h - 18 s in 2024.
std::uint32_t GlonassEpoch(int dow, double glonass_tod_s) {
  return (static_cast<std::uint32_t>(dow) << 27) |
         static_cast<std::uint32_t>(std::lround(glonass_tod_s * 1e3));
}

TEST(Rtcm3Glonass, FrequencyFrom1020ForMsm4AndFromTheExtendedInfoOfMsm5) {
  // GPST Tuesday 12:00:00 = GLONASS Tuesday 14:59:42.
  const std::uint32_t field = GlonassEpoch(2, 15 * 3600.0 - 18.0);
  MsmSatData r05{5, 68, 512, 15, 0};
  MsmCellData c4{2000, 40000, 9, 0, 41, 0};
  const Bytes msm4 = Msm(1084, field, true, {r05}, {2}, {true}, {c4});
  MsmSatData r07{7, 69, 256, 5 + 7, 100};  // DF419 = k + 7, k = +5; no 1020 for R07
  MsmCellData c5{-3000, -50000, 9, 0, 44, 5000};
  const Bytes msm5 = Msm(1085, field, false, {r07}, {2}, {true}, {c5});
  const std::int64_t x_raw = 12345678;  // DF112, 2^-11 km
  // The 1020 comes after the MSM4: the frequency numbers of the whole stream are used.
  const auto r = DecodeRtcm3(
      Concat({msm4, msm5, Glonass1020(5, -3, x_raw)}), "test.rtcm3", WithDate(At(kWeek, 216000.0)));
  ASSERT_TRUE(r.ok());
  const ObsData& obs = r.value.obs;
  ASSERT_EQ(obs.epochs.size(), 1u);
  EXPECT_EQ(obs.epochs[0].time, At(kWeek, 216000.0));
  const double f5 = 1602e6 + (-3) * 562.5e3, f7 = 1602e6 + 5 * 562.5e3;  // GLONASS ICD 3.3.1.1
  const SatId R05{Constellation::kGlonass, 5}, R07{Constellation::kGlonass, 7};
  const double range5_ms = 68 + 512 / 1024.0;
  EXPECT_NEAR(
      ObsValueAt(obs, 0, R05, "C1C")->value, (range5_ms + std::ldexp(2000.0, -24)) * kC * 1e-3, 1e-6);
  EXPECT_NEAR(
      ObsValueAt(obs, 0, R05, "L1C")->value, (range5_ms + std::ldexp(40000.0, -29)) * 1e-3 * f5, 1e-6);
  EXPECT_DOUBLE_EQ(ObsValueAt(obs, 0, R05, "S1C")->value, 41.0);
  const double range7_ms = 69 + 256 / 1024.0;
  EXPECT_NEAR(
      ObsValueAt(obs, 0, R07, "L1C")->value, (range7_ms + std::ldexp(-50000.0, -29)) * 1e-3 * f7, 1e-6);
  EXPECT_NEAR(ObsValueAt(obs, 0, R07, "D1C")->value, -(100 + 0.5) * f7 / kC, 1e-6);
  std::map<SatId, int> slots(obs.header.glonass_slots.begin(), obs.header.glonass_slots.end());
  EXPECT_EQ(slots.at(R05), -3);
  EXPECT_EQ(slots.at(R07), 5);
  ASSERT_EQ(r.value.nav.glonass.count(R05), 1u);
  EXPECT_EQ(r.value.nav.glonass.at(R05)[0].frequency_number, -3);
  EXPECT_DOUBLE_EQ(r.value.nav.glonass.at(R05)[0].pos_ecef_m.x(),
                   std::ldexp(12345678.0, -11) * 1e3);
}

TEST(Rtcm3Glonass, PhaseWithoutAFrequencyNumberIsRejectedNotGuessed) {
  MsmSatData r09{9, 68, 0, 15, 0};
  MsmCellData c{2000, 40000, 9, 0, 41, 0};
  const Bytes msm4 = Msm(1084, GlonassEpoch(2, 3600.0), false, {r09}, {2}, {true}, {c});
  const auto r = DecodeRtcm3(msm4, "test.rtcm3", WithDate(At(kWeek, 216000.0)));
  ASSERT_EQ(r.value.obs.epochs.size(), 1u);
  const SatId R09{Constellation::kGlonass, 9};
  EXPECT_TRUE(ObsValueAt(r.value.obs, 0, R09, "C1C")->present);
  const ObsValue* phase = ObsValueAt(r.value.obs, 0, R09, "L1C");
  EXPECT_TRUE(phase == nullptr || !phase->present);
  EXPECT_EQ(r.value.stats.rejected.at(
                "GLONASS phase without a frequency number (no 1020 or MSM5/7 gives it)"),
            1u);
}

// GPS (1077) and Galileo (1097) with DF393 = 1, then BeiDou (1127) with DF393 = 0: one epoch.
// A BeiDou MSM whose field is the GPS time of week (not BDT = GPST - 14 s) is put in its
// chain's epoch, said once; without the chain (DF393 = 0 on GPS) it stays 14 s later.
TEST(Rtcm3Msm, MultipleMessageBitAssemblesOneEpochAndTheBeidouGpstQuirk) {
  const std::uint32_t tow_ms = 216'000'000;
  const GpsTime t = At(kWeek, 216000.0);
  const SatId G04{Constellation::kGps, 4}, E11{Constellation::kGalileo, 11},
      C20{Constellation::kBeidou, 20};
  // BDT as RTCM defines it.
  {
    const Bytes s = Concat({SimpleMsm7(1077, tow_ms, true, 4, 2),
                            SimpleMsm7(1097, tow_ms, true, 11, 2),
                            SimpleMsm7(1127, tow_ms - 14000, false, 20, 2)});
    const auto r = DecodeRtcm3(s, "test.rtcm3", WithDate(t));
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(r.warnings.empty());
    ASSERT_EQ(r.value.obs.epochs.size(), 1u);
    EXPECT_EQ(r.value.obs.epochs[0].time, t);
    EXPECT_TRUE(HasSat(r.value.obs.epochs[0], G04));
    EXPECT_TRUE(HasSat(r.value.obs.epochs[0], E11));
    EXPECT_TRUE(HasSat(r.value.obs.epochs[0], C20));
  }
  // GPST in the BeiDou field, within the chain: one epoch and one located warning.
  const Bytes gps = SimpleMsm7(1077, tow_ms, true, 4, 2);
  const Bytes gal = SimpleMsm7(1097, tow_ms, true, 11, 2);
  {
    const auto r = DecodeRtcm3(
        Concat({gps, gal, SimpleMsm7(1127, tow_ms, false, 20, 2)}), "test.rtcm3", WithDate(t));
    ASSERT_EQ(r.value.obs.epochs.size(), 1u);
    EXPECT_TRUE(HasSat(r.value.obs.epochs[0], C20));
    ASSERT_EQ(r.warnings.size(), 1u);
    EXPECT_EQ(r.warnings[0].byte, static_cast<long long>(gps.size() + gal.size()));
    EXPECT_EQ(r.warnings[0].field, "RTCM 1127");
  }
  // The same BeiDou message after a chain that ended (DF393 = 0 on Galileo): its own epoch,
  // read as BDT, 14 s later.
  {
    const Bytes gal_last = SimpleMsm7(1097, tow_ms, false, 11, 2);
    const auto r = DecodeRtcm3(
        Concat({gps, gal_last, SimpleMsm7(1127, tow_ms, false, 20, 2)}), "test.rtcm3", WithDate(t));
    ASSERT_EQ(r.value.obs.epochs.size(), 2u);
    EXPECT_EQ(r.value.obs.epochs[1].time - r.value.obs.epochs[0].time, 14.0);
    EXPECT_TRUE(HasSat(r.value.obs.epochs[1], C20));
    EXPECT_TRUE(r.warnings.empty());
  }
}

// 1013 (table 3.5-4): DF051 MJD, DF052 seconds of the UTC day, DF053, DF054 leap seconds.
Bytes Msg1013(int mjd, int utc_sod) {
  BitPacker b;
  b.U(1013, 12).U(1234, 12).U(static_cast<std::uint64_t>(mjd), 16);
  b.U(static_cast<std::uint64_t>(utc_sod), 17).U(0, 5).U(18, 8);
  return Rtcm3Frame(b.bytes());
}

TEST(Rtcm3Week, AcrossTheWeekRollOverFromAGivenDateOrFrom1013) {
  // Saturday 23:59:50 GPST of week 2327, then Sunday 00:00:05 of week 2328: the MSM times of
  // week roll over, the week follows.
  const Bytes s =
      Concat({SimpleMsm7(1077, 604'790'000, false, 4, 2), SimpleMsm7(1077, 5'000, false, 4, 2)});
  for (const bool from_1013 : {false, true}) {
    // 2024-08-17 is MJD 60539 (MJD 44244 = 1980-01-06 plus 16295 days); 23:59:00 UTC.
    const Bytes stream = from_1013 ? Concat({Msg1013(60539, 86340), s}) : s;
    const auto r = from_1013 ? DecodeRtcm3(stream, "test.rtcm3")
                             : DecodeRtcm3(stream, "test.rtcm3", WithDate(At(kWeek, 604000.0)));
    ASSERT_TRUE(r.ok()) << from_1013;
    ASSERT_EQ(r.value.obs.epochs.size(), 2u);
    EXPECT_EQ(r.value.obs.epochs[0].time, At(kWeek, 604790.0)) << from_1013;
    EXPECT_EQ(r.value.obs.epochs[1].time, At(kWeek + 1, 5.0)) << from_1013;
  }
  // Nothing dates the stream: one error naming the option.
  const auto r = DecodeRtcm3(s, "test.rtcm3");
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].field, "week");
  EXPECT_NE(r.errors[0].message.find("--date"), std::string::npos);
}

// 1019 (table 3.5-21), the DF order of RTCM 10403.3.
struct Gps1019 {
  int prn = 8, week10 = kWeek - 2048, ura = 1, codes = 1, iode = 77, iodc = 77;
  std::int64_t idot = -300, af2 = 0, af1 = -25, af0 = 98765, crs = -400, dn = 3333,
               m0 = -1111111111, cuc = 55, cus = -66, cic = 7, omega0 = 222222222, cis = -8,
               i0 = 666666666, crc = 9999, omega = -333333333, omegadot = -24000, tgd = -5;
  std::uint64_t toc16 = 14400, ecc = 9876543, sqrta = 2702100000ull, toe16 = 14400;
  Bytes Frame() const {
    BitPacker b;
    b.U(1019, 12).U(prn, 6).U(week10, 10).U(ura, 4).U(codes, 2).S(idot, 14).U(iode, 8);
    b.U(toc16, 16).S(af2, 8).S(af1, 16).S(af0, 22).U(iodc, 10).S(crs, 16).S(dn, 16).S(m0, 32);
    b.S(cuc, 16).U(ecc, 32).S(cus, 16).U(sqrta, 32).U(toe16, 16).S(cic, 16).S(omega0, 32);
    b.S(cis, 16).S(i0, 32).S(crc, 16).S(omega, 32).S(omegadot, 24).S(tgd, 8).U(0, 6).U(0, 1);
    b.U(0, 1);
    EXPECT_EQ(b.bits(), 488u);
    return Rtcm3Frame(b.bytes());
  }
};

TEST(Rtcm3Ephemeris, Gps1019FieldsAndTheWeekItGivesTheStream) {
  const Gps1019 m;
  const double pi = 3.1415926535898;
  // No date: the week modulo 1024 of 1019, in the cycle of 2019-2038 (said in a warning).
  const auto r =
      DecodeRtcm3(Concat({m.Frame(), SimpleMsm7(1077, 216'000'000, false, 4, 2)}), "test.rtcm3");
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0].field, "week");
  ASSERT_EQ(r.value.obs.epochs.size(), 1u);
  EXPECT_EQ(r.value.obs.epochs[0].time, At(kWeek, 216000.0));
  const SatId g08{Constellation::kGps, 8};
  ASSERT_EQ(r.value.nav.kepler.count(g08), 1u);
  const KeplerEphemeris& e = r.value.nav.kepler.at(g08)[0];
  EXPECT_EQ(e.toe, At(kWeek, 14400 * 16.0));
  EXPECT_EQ(e.toc, At(kWeek, 14400 * 16.0));
  EXPECT_DOUBLE_EQ(e.sqrt_a_sqrtm, std::ldexp(2702100000.0, -19));
  EXPECT_DOUBLE_EQ(e.eccentricity, std::ldexp(9876543.0, -33));
  EXPECT_DOUBLE_EQ(e.m0_rad, std::ldexp(-1111111111.0, -31) * pi);
  EXPECT_DOUBLE_EQ(e.omega0_rad, std::ldexp(222222222.0, -31) * pi);
  EXPECT_DOUBLE_EQ(e.omega_rad, std::ldexp(-333333333.0, -31) * pi);
  EXPECT_DOUBLE_EQ(e.i0_rad, std::ldexp(666666666.0, -31) * pi);
  EXPECT_DOUBLE_EQ(e.omega_dot_rad_per_s, std::ldexp(-24000.0, -43) * pi);
  EXPECT_DOUBLE_EQ(e.idot_rad_per_s, std::ldexp(-300.0, -43) * pi);
  EXPECT_DOUBLE_EQ(e.delta_n_rad_per_s, std::ldexp(3333.0, -43) * pi);
  EXPECT_DOUBLE_EQ(e.af0_s, std::ldexp(98765.0, -31));
  EXPECT_DOUBLE_EQ(e.af1_s_per_s, std::ldexp(-25.0, -43));
  EXPECT_DOUBLE_EQ(e.crs_m, -400 / 32.0);
  EXPECT_DOUBLE_EQ(e.crc_m, 9999 / 32.0);
  EXPECT_DOUBLE_EQ(e.cuc_rad, std::ldexp(55.0, -29));
  EXPECT_DOUBLE_EQ(e.cis_rad, std::ldexp(-8.0, -29));
  EXPECT_DOUBLE_EQ(e.tgd_s, std::ldexp(-5.0, -31));
  EXPECT_DOUBLE_EQ(e.iode, 77.0);
}

// 1005 / 1006: the antenna reference point (DF025-027, 0.1 mm) and 1006's height (DF028).
Bytes Station(int number, std::int64_t x, std::int64_t y, std::int64_t z, int height) {
  BitPacker b;
  b.U(static_cast<std::uint64_t>(number), 12).U(2003, 12).U(0, 6).U(1, 1).U(0, 1).U(0, 1).U(0, 1);
  b.S(x, 38).U(0, 1).U(0, 1).S(y, 38).U(0, 2).S(z, 38);
  if (number == 1006) b.U(static_cast<std::uint64_t>(height), 16);
  return Rtcm3Frame(b.bytes());
}

TEST(Rtcm3Station, AntennaReferencePointAndMarkerFrom1005And1006) {
  const std::int64_t x = -24142669197, y = 53867689868, z = 24074600314;  // 0.1 mm
  const Eigen::Vector3d arp(x * 1e-4, y * 1e-4, z * 1e-4);
  const Bytes msm = SimpleMsm7(1077, 216'000'000, false, 4, 2);
  const auto a = DecodeRtcm3(
      Concat({Station(1005, x, y, z, 0), msm}), "test.rtcm3", WithDate(At(kWeek, 216000.0)));
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(a.value.obs.header.approx_pos_ecef.has_value());
  EXPECT_NEAR((*a.value.obs.header.approx_pos_ecef - arp).norm(), 0.0, 1e-6);
  EXPECT_EQ(a.value.obs.header.marker_name, "STATION 2003");
  // 1006 with 1.5 m: the marker 1.5 m below the ARP along the ellipsoid normal.
  const auto b = DecodeRtcm3(
      Concat({Station(1006, x, y, z, 15000), msm}), "test.rtcm3", WithDate(At(kWeek, 216000.0)));
  ASSERT_TRUE(b.ok());
  const Eigen::Vector3d marker = *b.value.obs.header.approx_pos_ecef;
  EXPECT_NEAR((arp - marker).norm(), 1.5, 1e-6);
  EXPECT_GT(arp.norm(), marker.norm());
  EXPECT_DOUBLE_EQ(b.value.obs.header.antenna_delta_hen_m.x(), 1.5);
}

TEST(Rtcm3Stream, CrcFailureCountedLocatedAndTheOtherFramesRead) {
  const Bytes a = SimpleMsm7(1077, 1000, false, 4, 2);
  Bytes b = SimpleMsm7(1077, 2000, false, 4, 2);
  const Bytes c = SimpleMsm7(1077, 3000, false, 4, 2);
  b[10] ^= 0x01;
  const Bytes cut(c.begin(), c.begin() + 12);
  const auto r = DecodeRtcm3(Concat({a, b, c, cut}), "test.rtcm3", WithDate(At(kWeek, 0.0)));
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.value.stats.bad_frames, 1u);
  EXPECT_EQ(r.value.stats.frames, 2u);
  EXPECT_EQ(r.value.stats.truncated_bytes, 12u);
  ASSERT_EQ(r.value.obs.epochs.size(), 2u);
  EXPECT_EQ(r.value.obs.epochs[0].time, At(kWeek, 1.0));
  EXPECT_EQ(r.value.obs.epochs[1].time, At(kWeek, 3.0));
  ASSERT_FALSE(r.warnings.empty());
  const std::string first = r.warnings.front().ToString();
  EXPECT_EQ(first.rfind("test.rtcm3:byte " + std::to_string(a.size()) + ": RTCM 1077: CRC-24Q", 0),
            0u)
      << first;
  EXPECT_EQ(r.warnings.back().byte, static_cast<long long>(a.size() + b.size() + c.size()));
}

TEST(Rtcm3Stream, ShortMessagesAreSkippedWithTheirLength) {
  BitPacker b;
  b.U(1019, 12).U(3, 6).U(0, 30);  // 48 bits of a 488-bit message
  const auto r = DecodeRtcm3(Rtcm3Frame(b.bytes()), "test.rtcm3", WithDate(At(kWeek, 0.0)));
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0].ToString(),
            "test.rtcm3:byte 0: RTCM 1019: message of 48 bits, expected at least 488: skipped");
}

}  // namespace
}  // namespace canyon::gnss
