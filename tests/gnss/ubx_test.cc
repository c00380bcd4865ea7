// The UBX decoder on frames built here with known values (frame_builder.h: the test's own
// Fletcher checksum and byte layout, after the u-blox ZED-F9P Interface Description, UBX-18010854
// R04, "UBX-RXM-RAWX", "UBX-RXM-SFRBX", "UBX-NAV-PVT"): every expected number is computed in the
// test from the fields it put into the frame, not taken from the decoder.
#include "canyon/gnss/ubx.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/receiver_log.h"
#include "frame_builder.h"
#include "obs_lookup.h"

namespace canyon::gnss {
namespace {

using testing::Bytes;
using testing::Concat;
using testing::LeWriter;
using testing::UbxFrame;

constexpr int kWeek = 2327;  // 2024-08-11 .. 2024-08-17

struct RawxMeas {
  double pr_m = 0.0, cp_cycles = 0.0;
  float doppler_hz = 0.0f;
  int gnss_id = 0, sv_id = 1, sig_id = 0, freq_id = 0;
  int lock_ms = 0, cno_dbhz = 0;
  int pr_std = 0, cp_std = 0, do_std = 0;
  int trk_stat = 0;
};

// UBX-RXM-RAWX: 16-byte header (rcvTow R8, week U2, leapS I1, numMeas U1, recStat X1,
// version U1, 2 reserved) and 32 bytes per measurement.
Bytes Rawx(double rcv_tow_s, int week, const std::vector<RawxMeas>& meas) {
  LeWriter w;
  w.R8(rcv_tow_s).U2(week).U1(18).U1(static_cast<std::uint32_t>(meas.size())).U1(1).U1(1).Zeros(2);
  for (const RawxMeas& m : meas) {
    w.R8(m.pr_m).R8(m.cp_cycles).R4(m.doppler_hz);
    w.U1(m.gnss_id).U1(m.sv_id).U1(m.sig_id).U1(m.freq_id);
    w.U2(m.lock_ms).U1(m.cno_dbhz).U1(m.pr_std).U1(m.cp_std).U1(m.do_std).U1(m.trk_stat).U1(0);
  }
  return UbxFrame(0x02, 0x15, w.bytes());
}

using testing::ObsValueAt;

Parsed<ReceiverLog> Decode(const Bytes& bytes) { return DecodeUbx(bytes, "test.ubx"); }

TEST(UbxRawx, ValuesFlagsAndStandardDeviationsOfTheMessage) {
  RawxMeas gps;
  gps.pr_m = 21'234'567.891;
  gps.cp_cycles = 111'587'654.321;
  gps.doppler_hz = -1234.5f;
  gps.gnss_id = 0, gps.sv_id = 5, gps.sig_id = 0;
  gps.lock_ms = 20'000, gps.cno_dbhz = 43;
  gps.pr_std = 5, gps.cp_std = 3, gps.do_std = 4;
  gps.trk_stat = 0x1 | 0x2 | 0x4;  // prValid, cpValid, halfCyc
  RawxMeas glo;                    // GLONASS slot 3 on frequency k = -4 (freqId = k + 7)
  glo.pr_m = 19'876'543.21;
  glo.cp_cycles = 106'123'456.5;
  glo.doppler_hz = 987.25f;
  glo.gnss_id = 6, glo.sv_id = 3, glo.sig_id = 0, glo.freq_id = 3;
  glo.lock_ms = 500, glo.cno_dbhz = 38;
  glo.cp_std = 15;           // 15: no phase standard deviation
  glo.trk_stat = 0x1 | 0x2;  // no half-cycle resolution
  RawxMeas no_code = gps;    // prValid unset: no pseudorange, the phase stays
  no_code.sv_id = 7;
  no_code.trk_stat = 0x2 | 0x4;
  const double tow_s = 223'793.0;
  const auto r = Decode(Rawx(tow_s, kWeek, {gps, glo, no_code}));
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.warnings.empty());
  const ObsData& obs = r.value.obs;
  ASSERT_EQ(obs.epochs.size(), 1u);
  EXPECT_EQ(obs.epochs[0].time, GpsTime::FromWeekTow(kWeek, tow_s));
  const SatId g05{Constellation::kGps, 5}, g07{Constellation::kGps, 7},
      r03{Constellation::kGlonass, 3};
  ASSERT_TRUE(ObsValueAt(obs, 0, g05, "C1C")->present);
  EXPECT_DOUBLE_EQ(ObsValueAt(obs, 0, g05, "C1C")->value, gps.pr_m);
  EXPECT_DOUBLE_EQ(ObsValueAt(obs, 0, g05, "L1C")->value, gps.cp_cycles);
  EXPECT_DOUBLE_EQ(ObsValueAt(obs, 0, g05, "D1C")->value, -1234.5);
  EXPECT_DOUBLE_EQ(ObsValueAt(obs, 0, g05, "S1C")->value, 43.0);
  // The first phase of a signal starts an ambiguity: LLI bit 0; half cycle resolved: no bit 1.
  EXPECT_EQ(ObsValueAt(obs, 0, g05, "L1C")->lli, 1);
  // Without halfCyc the phase may be off by half a cycle: LLI bit 1 (RINEX 3.04 5.3).
  EXPECT_EQ(ObsValueAt(obs, 0, r03, "L1C")->lli, 1 | 2);
  EXPECT_DOUBLE_EQ(ObsValueAt(obs, 0, r03, "C1C")->value, glo.pr_m);
  const ObsValue* no_pr = ObsValueAt(obs, 0, g07, "C1C");
  EXPECT_TRUE(no_pr == nullptr || !no_pr->present);
  ASSERT_TRUE(ObsValueAt(obs, 0, g07, "L1C")->present);
  EXPECT_TRUE(ObsValueAt(obs, 0, g07, "L1C")->present);
  // GLONASS frequency number from freqId - 7, into the header's GLONASS SLOT / FRQ #.
  bool found_slot = false;
  for (const auto& [sat, k] : obs.header.glonass_slots) {
    if (sat == r03) {
      found_slot = true;
      EXPECT_EQ(k, -4);
    }
  }
  EXPECT_TRUE(found_slot);
  // Standard deviations (RXM-RAWX table: prStdev 0.01 * 2^n m, cpStdev 0.004 * n cycles,
  // doStdev 0.002 * 2^n Hz) and the lock time.
  bool found_quality = false;
  for (const SignalQuality& q : r.value.quality) {
    if (q.sat == g05) {
      found_quality = true;
      EXPECT_DOUBLE_EQ(q.pseudorange_std_m, 0.01 * 32);
      EXPECT_DOUBLE_EQ(q.phase_std_cycles, 0.004 * 3);
      EXPECT_DOUBLE_EQ(q.doppler_std_hz, 0.002 * 16);
      EXPECT_DOUBLE_EQ(q.lock_time_s, 20.0);
    }
    if (q.sat == r03) {
      EXPECT_LT(q.phase_std_cycles, 0.0);
    }
  }
  EXPECT_TRUE(found_quality);
  EXPECT_EQ(r.value.stats.messages.at("RXM-RAWX"), 1u);
}

// The loss-of-lock indicator from the lock time: continuous tracking makes it grow by the time
// between epochs; a smaller growth, or a change of subHalfCyc, is a slip.
TEST(UbxRawx, LossOfLockFromTheLockTimeAndTheHalfCycleFlag) {
  RawxMeas m;
  m.pr_m = 22e6;
  m.cp_cycles = 1.2e8;
  m.gnss_id = 0, m.sv_id = 9;
  m.cno_dbhz = 40;
  m.trk_stat = 0x1 | 0x2 | 0x4;
  Bytes log;
  // epoch (tow, lock ms, subHalfCyc): 1 s apart.
  const int locks[] = {5000, 6000, 6500, 7500, 8500};
  const bool sub_half[] = {false, false, false, false, true};
  for (int i = 0; i < 5; ++i) {
    RawxMeas e = m;
    e.lock_ms = locks[i];
    e.cp_cycles += 1000.0 * i;
    if (sub_half[i]) e.trk_stat |= 0x8;
    log = Concat({log, Rawx(100.0 + i, kWeek, {e})});
  }
  const auto r = Decode(log);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.value.obs.epochs.size(), 5u);
  const SatId g09{Constellation::kGps, 9};
  const int expected[] = {1, 0, 1, 0, 1};  // first; +1 s; +0.5 s in 1 s; +1 s; half-cycle change
  for (std::size_t i = 0; i < 5; ++i) {
    ASSERT_TRUE(ObsValueAt(r.value.obs, i, g09, "L1C")->present);
    EXPECT_EQ(ObsValueAt(r.value.obs, i, g09, "L1C")->lli, expected[i]) << "epoch " << i;
  }
}

TEST(UbxRawx, BadChecksumIsCountedLocatedAndTheOtherFramesRead) {
  RawxMeas m;
  m.pr_m = 22e6;
  m.gnss_id = 0, m.sv_id = 2;
  m.cno_dbhz = 40;
  m.trk_stat = 1;
  const Bytes a = Rawx(10.0, kWeek, {m});
  Bytes b = Rawx(11.0, kWeek, {m});
  const Bytes c = Rawx(12.0, kWeek, {m});
  b[20] ^= 0x10;  // a payload byte: Fletcher fails
  const auto r = Decode(Concat({a, b, c}));
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.value.stats.bad_frames, 1u);
  EXPECT_EQ(r.value.stats.frames, 2u);
  ASSERT_EQ(r.value.obs.epochs.size(), 2u);
  EXPECT_EQ(r.value.obs.epochs[1].time, GpsTime::FromWeekTow(kWeek, 12.0));
  ASSERT_FALSE(r.warnings.empty());
  const std::string first = r.warnings.front().ToString();
  EXPECT_EQ(first.rfind("test.ubx:byte " + std::to_string(a.size()) + ": RXM-RAWX: ", 0), 0u)
      << first;
  EXPECT_NE(first.find("checksum"), std::string::npos) << first;
  // strict: the same text as an error.
  ReceiverReadOptions strict;
  strict.strict = true;
  const auto s = DecodeUbx(Concat({a, b, c}), "test.ubx", strict);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.errors.front().ToString(), first);
}

TEST(UbxRawx, PayloadLengthThatContradictsNumMeasIsSkipped) {
  RawxMeas m;
  m.pr_m = 22e6;
  m.trk_stat = 1;
  Bytes payload = Rawx(10.0, kWeek, {m});
  payload = Bytes(payload.begin() + 6, payload.end() - 2);
  payload[11] = 2;  // numMeas 2 with room for one
  const auto r = Decode(UbxFrame(0x02, 0x15, payload));
  EXPECT_TRUE(r.value.obs.epochs.empty());
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0].ToString(),
            "test.ubx:byte 0: RXM-RAWX: payload of 48 bytes for numMeas 2, expected 80: frame "
            "skipped");
}

TEST(UbxStream, LeadingTextNmeaAndACutFrameAreCountedNotDecoded) {
  RawxMeas m;
  m.pr_m = 22e6;
  m.trk_stat = 1;
  const Bytes text = testing::BytesOf("{\"class\":\"VERSION\"}\n");
  // $GPGGA checksum: XOR of the characters between '$' and '*'.
  std::string body = "GPGGA,000000.00,,,,,0,00,99.99,,,,,,";
  unsigned x = 0;
  for (const char ch : body) x ^= static_cast<unsigned char>(ch);
  char hex[3];
  std::snprintf(hex, sizeof hex, "%02X", x);
  const Bytes nmea = testing::BytesOf("$" + body + "*" + hex + "\r\n");
  const Bytes a = Rawx(10.0, kWeek, {m});
  const Bytes b = Rawx(11.0, kWeek, {m});
  const Bytes cut(b.begin(), b.begin() + 30);
  const auto r = Decode(Concat({text, nmea, a, cut}));
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.value.stats.frames, 1u);
  EXPECT_EQ(r.value.stats.other_protocol_bytes, text.size() + nmea.size());
  EXPECT_EQ(r.value.stats.truncated_bytes, 30u);
  EXPECT_EQ(r.value.stats.skipped_bytes, 0u);
  ASSERT_EQ(r.value.obs.epochs.size(), 1u);
  ASSERT_EQ(r.warnings.size(), 1u);  // the cut frame only; text and NMEA are not warned about
  EXPECT_EQ(r.warnings[0].byte, static_cast<long long>(text.size() + nmea.size() + a.size()));
}

// A week field beyond any time GpsTime holds (found by the UBSan run of the damaged copies:
// a burst of flips that left the checksum good): bad content, never an overflow.
TEST(UbxRawx, WeekBeyondTheRepresentableRangeIsRejected) {
  RawxMeas m;
  m.pr_m = 22e6;
  m.trk_stat = 1;
  const auto r = Decode(Concat({Rawx(10.0, 35181, {m}), Rawx(11.0, kWeek, {m})}));
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.value.obs.epochs.size(), 1u);
  EXPECT_EQ(r.value.obs.epochs[0].time, GpsTime::FromWeekTow(kWeek, 11.0));
  EXPECT_EQ(r.value.stats.rejected.at("RXM-RAWX without a valid week / time of week"), 1u);
}

// ---- NAV-PVT ---------------------------------------------------------------------------------

// The NAV-PVT fields the decoder reads (2024-08-13 14:09:35 UTC, a 3D fix by default).
struct PvtFields {
  std::uint32_t itow_ms = (2 * 86400 + 14 * 3600 + 9 * 60 + 35 + 18) * 1000u;
  int year = 2024, month = 8, day = 13, hour = 14, minute = 9, second = 35;
  int valid = 0x3;  // validDate, validTime
  int fix_type = 3, flags = 0x1, num_sv = 17;
  double lon_deg = 114.1795123, lat_deg = 22.3045678, height_m = 45.321;
  double h_acc_m = 1.25, v_acc_m = 2.5;
};

// UBX-NAV-PVT, 92 bytes: iTOW, year .. sec, valid, tAcc, nano, fixType, flags, flags2, numSV,
// lon, lat, height, hMSL, hAcc, vAcc, then fields not read (zeros).
Bytes NavPvt(const PvtFields& f) {
  LeWriter w;
  w.U4(f.itow_ms).U2(f.year).U1(f.month).U1(f.day).U1(f.hour).U1(f.minute).U1(f.second);
  w.U1(f.valid).U4(20).I4(0).U1(f.fix_type).U1(f.flags).U1(0).U1(f.num_sv);
  w.I4(static_cast<std::int32_t>(std::lround(f.lon_deg * 1e7)));
  w.I4(static_cast<std::int32_t>(std::lround(f.lat_deg * 1e7)));
  w.I4(static_cast<std::int32_t>(std::lround(f.height_m * 1e3)));
  w.I4(static_cast<std::int32_t>(std::lround((f.height_m - 20.0) * 1e3)));  // hMSL
  w.U4(static_cast<std::uint32_t>(std::lround(f.h_acc_m * 1e3)));
  w.U4(static_cast<std::uint32_t>(std::lround(f.v_acc_m * 1e3)));
  w.Zeros(92 - 48);
  return UbxFrame(0x01, 0x07, w.bytes());
}

TEST(UbxNavPvt, TheReceiversFixAtTheGpsTimeOfItsUtcDate) {
  // 2024-08-13 (Tuesday) 14:09:35 UTC = GPST week 2327, tow 2 d + 14:09:35 + 18 s.
  const PvtFields fields;
  const std::uint32_t itow_ms = (2 * 86400 + 14 * 3600 + 9 * 60 + 35 + 18) * 1000u;
  const Bytes good = NavPvt(fields);
  PvtFields no_date_fields = fields;  // validDate unset: no time
  no_date_fields.itow_ms += 1000;
  no_date_fields.valid = 0x2;
  PvtFields no_fix_fields = fields;  // a valid time without a fix
  no_fix_fields.itow_ms += 2000;
  no_fix_fields.fix_type = 0;
  no_fix_fields.flags = 0;
  const auto r = Decode(Concat({good, NavPvt(no_date_fields), NavPvt(no_fix_fields)}));
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.value.fixes.size(), 2u);
  const ReceiverFix& f = r.value.fixes[0];
  EXPECT_EQ(f.time, GpsTime::FromWeekTow(kWeek, itow_ms * 1e-3));
  EXPECT_TRUE(f.valid);
  EXPECT_EQ(f.fix_type, 3);
  EXPECT_EQ(f.num_sats, 17);
  EXPECT_NEAR(f.lat_deg, 22.3045678, 1e-9);
  EXPECT_NEAR(f.lon_deg, 114.1795123, 1e-9);
  EXPECT_NEAR(f.height_m, 45.321, 1e-9);
  EXPECT_NEAR(f.horizontal_accuracy_m, 1.25, 1e-9);
  EXPECT_NEAR(f.vertical_accuracy_m, 2.5, 1e-9);
  // The ECEF position from the geodetic one (WGS-84 a = 6378137, f = 1/298.257223563).
  const double a = 6378137.0, e2 = (2.0 - 1.0 / 298.257223563) / 298.257223563;
  const double lat = 22.3045678 * kDegToRad, lon = 114.1795123 * kDegToRad;
  const double n = a / std::sqrt(1.0 - e2 * std::sin(lat) * std::sin(lat));
  EXPECT_NEAR(f.pos_ecef.x(), (n + 45.321) * std::cos(lat) * std::cos(lon), 1e-3);
  EXPECT_NEAR(f.pos_ecef.z(), (n * (1.0 - e2) + 45.321) * std::sin(lat), 1e-3);
  EXPECT_FALSE(r.value.fixes[1].valid);  // no fix: kept, not valid
  EXPECT_EQ(r.value.stats.rejected.at("NAV-PVT without a valid date and time"), 1u);
  // A year no receiver writes (a corrupted field): no time, no fix.
  PvtFields far = fields;
  far.year = 60000;
  EXPECT_TRUE(Decode(NavPvt(far)).value.fixes.empty());
}

// ---- SFRBX: a GPS LNAV ephemeris built here --------------------------------------------------

// IS-GPS-200N 20.3.5.2, table 20-XIV: the parity of 24 data bits d1..d24 (d1 = bit 23) given
// D29*, D30* of the previous word; the transmitted word is d_i xor D30* and the parity.
std::uint32_t LnavWord(std::uint32_t data24, unsigned d29s, unsigned d30s) {
  const auto d = [data24](int i) { return (data24 >> (24 - i)) & 1u; };
  const auto x = [&d](std::initializer_list<int> bits) {
    unsigned v = 0;
    for (const int b : bits) v ^= d(b);
    return v;
  };
  const unsigned p25 = d29s ^ x({1, 2, 3, 5, 6, 10, 11, 12, 13, 14, 17, 18, 20, 23});
  const unsigned p26 = d30s ^ x({2, 3, 4, 6, 7, 11, 12, 13, 14, 15, 18, 19, 21, 24});
  const unsigned p27 = d29s ^ x({1, 3, 4, 5, 7, 8, 12, 13, 14, 15, 16, 19, 20, 22});
  const unsigned p28 = d30s ^ x({2, 4, 5, 6, 8, 9, 13, 14, 15, 16, 17, 20, 21, 23});
  const unsigned p29 = d30s ^ x({1, 3, 5, 6, 7, 9, 10, 14, 15, 16, 17, 18, 21, 22, 24});
  const unsigned p30 = d29s ^ x({3, 5, 6, 8, 9, 10, 11, 13, 15, 19, 22, 23, 24});
  const std::uint32_t sent = d30s ? (~data24 & 0xFFFFFFu) : data24;
  return (sent << 6) | (p25 << 5) | (p26 << 4) | (p27 << 3) | (p28 << 2) | (p29 << 1) | p30;
}

// One subframe's 240 data bits, written by the ICD's bit numbers (1..300, parity positions
// excluded), then encoded word by word into the u-blox SFRBX layout (D29*, D30* in bits 31-30).
class LnavSubframe {
 public:
  LnavSubframe(int id, std::uint32_t tow_count) {
    Put(1, 8, 0x8B);  // TLM preamble
    Put(31, 17, tow_count);
    Put(50, 3, static_cast<std::uint32_t>(id));
  }
  // `n` bits (<= 32) from ICD bit `first`, within one word's data bits.
  LnavSubframe& Put(int first, int n, std::uint64_t value) {
    for (int i = 0; i < n; ++i) {
      const int bit = first + i;
      const int word = (bit - 1) / 30, pos = (bit - 1) % 30;  // pos 0..23 are data
      EXPECT_LT(pos, 24) << "bit " << bit << " is a parity bit";
      const unsigned v = (value >> (n - 1 - i)) & 1u;
      data_[word] = (data_[word] & ~(1u << (23 - pos))) | (v << (23 - pos));
    }
    return *this;
  }
  LnavSubframe& PutSigned(int first, int n, std::int64_t v) {
    return Put(first, n, static_cast<std::uint64_t>(v) & ((1ull << n) - 1));
  }
  // `flip`: bits xor-ed into word `flip_word` after encoding (a bit error on the way).
  Bytes Sfrbx(int sv, int flip_word = -1, std::uint32_t flip = 0) const {
    LeWriter w;
    w.U1(0).U1(sv).U1(0).U1(0).U1(10).U1(0).U1(2).U1(0);
    unsigned d29s = 0, d30s = 0;
    for (int i = 0; i < 10; ++i) {
      const std::uint32_t word = LnavWord(data_[i], d29s, d30s);
      w.U4(((d29s << 31) | (d30s << 30) | word) ^ (i == flip_word ? flip : 0u));
      d29s = (word >> 1) & 1u;
      d30s = word & 1u;
    }
    return UbxFrame(0x02, 0x13, w.bytes());
  }

 private:
  std::uint32_t data_[10] = {};
};

TEST(UbxSfrbx, GpsLnavEphemerisFromItsThreeSubframes) {
  const double pi = 3.1415926535898;  // IS-GPS-200 20.3.3.4.3
  // Raw field values (IS-GPS-200N tables 20-I, 20-III).
  const int wn10 = kWeek % 1024, iodc = 0x155, iode = 0x55;
  const int toc16 = 14400, toe16 = 14400;  // x 16 s = 230400 s
  const std::int64_t af0 = -123456, af1 = -42, crs = 1234, dn = 4567, m0 = 123456789, cuc = -321,
                     cus = 654, cic = -11, cis = 22, crc = 7890, omega0 = -987654321,
                     i0 = 654321987, omega = 111222333, omegadot = -22222, idot = -333;
  const std::uint64_t ecc = 12345678, sqrta = 2702000000ull;
  RawxMeas m;  // one RAWX first: the receiver time that resolves the 10-bit week
  m.pr_m = 22e6;
  m.trk_stat = 1;
  const Bytes rawx = Rawx(229'000.0, kWeek, {m});
  const std::uint32_t tow_count = 229'000 / 6;
  LnavSubframe s1(1, tow_count);
  s1.Put(61, 10, wn10).Put(71, 2, 1).Put(73, 4, 2).Put(77, 6, 0).Put(83, 2, iodc >> 8);
  s1.PutSigned(197, 8, -7);  // TGD
  s1.Put(211, 8, iodc & 0xFF).Put(219, 16, toc16);
  s1.PutSigned(241, 8, 0).PutSigned(249, 16, af1).PutSigned(271, 22, af0);
  LnavSubframe s2(2, tow_count + 1);
  s2.Put(61, 8, iode).PutSigned(69, 16, crs).PutSigned(91, 16, dn);
  s2.Put(107, 8, (static_cast<std::uint64_t>(m0) >> 24) & 0xFF).Put(121, 24, m0 & 0xFFFFFF);
  s2.PutSigned(151, 16, cuc).Put(167, 8, ecc >> 24).Put(181, 24, ecc & 0xFFFFFF);
  s2.PutSigned(211, 16, cus).Put(227, 8, sqrta >> 24).Put(241, 24, sqrta & 0xFFFFFF);
  s2.Put(271, 16, toe16).Put(287, 1, 0);
  LnavSubframe s3(3, tow_count + 2);
  const auto u32 = [](std::int64_t v) { return static_cast<std::uint64_t>(v) & 0xFFFFFFFFu; };
  s3.PutSigned(61, 16, cic).Put(77, 8, u32(omega0) >> 24).Put(91, 24, u32(omega0) & 0xFFFFFF);
  s3.PutSigned(121, 16, cis).Put(137, 8, u32(i0) >> 24).Put(151, 24, u32(i0) & 0xFFFFFF);
  s3.PutSigned(181, 16, crc).Put(197, 8, u32(omega) >> 24).Put(211, 24, u32(omega) & 0xFFFFFF);
  s3.PutSigned(241, 24, omegadot).Put(271, 8, iode).PutSigned(279, 14, idot);
  const Bytes bad = s2.Sfrbx(12, 4, 1u << 10);  // one data bit of word 5, a second copy
  const auto r = Decode(Concat({rawx, bad, s1.Sfrbx(12), s2.Sfrbx(12), s3.Sfrbx(12)}));
  ASSERT_TRUE(r.ok());
  const SatId g12{Constellation::kGps, 12};
  ASSERT_EQ(r.value.nav.kepler.count(g12), 1u);
  ASSERT_EQ(r.value.nav.kepler.at(g12).size(), 1u);
  const KeplerEphemeris& e = r.value.nav.kepler.at(g12)[0];
  EXPECT_EQ(e.toe, GpsTime::FromWeekTow(kWeek, toe16 * 16.0));
  EXPECT_EQ(e.toc, GpsTime::FromWeekTow(kWeek, toc16 * 16.0));
  EXPECT_DOUBLE_EQ(e.iode, iode);
  EXPECT_DOUBLE_EQ(e.iodc, iodc);
  EXPECT_DOUBLE_EQ(e.af0_s, std::ldexp(static_cast<double>(af0), -31));
  EXPECT_DOUBLE_EQ(e.af1_s_per_s, std::ldexp(static_cast<double>(af1), -43));
  EXPECT_DOUBLE_EQ(e.tgd_s, std::ldexp(-7.0, -31));
  EXPECT_DOUBLE_EQ(e.crs_m, std::ldexp(static_cast<double>(crs), -5));
  EXPECT_DOUBLE_EQ(e.delta_n_rad_per_s, std::ldexp(static_cast<double>(dn), -43) * pi);
  EXPECT_DOUBLE_EQ(e.m0_rad, std::ldexp(static_cast<double>(m0), -31) * pi);
  EXPECT_DOUBLE_EQ(e.cuc_rad, std::ldexp(static_cast<double>(cuc), -29));
  EXPECT_DOUBLE_EQ(e.eccentricity, std::ldexp(static_cast<double>(ecc), -33));
  EXPECT_DOUBLE_EQ(e.cus_rad, std::ldexp(static_cast<double>(cus), -29));
  EXPECT_DOUBLE_EQ(e.sqrt_a_sqrtm, std::ldexp(static_cast<double>(sqrta), -19));
  EXPECT_DOUBLE_EQ(e.cic_rad, std::ldexp(static_cast<double>(cic), -29));
  EXPECT_DOUBLE_EQ(e.omega0_rad, std::ldexp(static_cast<double>(omega0), -31) * pi);
  EXPECT_DOUBLE_EQ(e.cis_rad, std::ldexp(static_cast<double>(cis), -29));
  EXPECT_DOUBLE_EQ(e.i0_rad, std::ldexp(static_cast<double>(i0), -31) * pi);
  EXPECT_DOUBLE_EQ(e.crc_m, std::ldexp(static_cast<double>(crc), -5));
  EXPECT_DOUBLE_EQ(e.omega_rad, std::ldexp(static_cast<double>(omega), -31) * pi);
  EXPECT_DOUBLE_EQ(e.omega_dot_rad_per_s, std::ldexp(static_cast<double>(omegadot), -43) * pi);
  EXPECT_DOUBLE_EQ(e.idot_rad_per_s, std::ldexp(static_cast<double>(idot), -43) * pi);
  EXPECT_DOUBLE_EQ(e.codes_on_l2, 1.0);
  // The corrupted copy: a parity failure, counted and located at its frame.
  EXPECT_EQ(r.value.stats.rejected.at("GPS LNAV subframe: parity / CRC failed"), 1u);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0].byte, static_cast<long long>(rawx.size()));
  EXPECT_EQ(r.warnings[0].field, "RXM-SFRBX");
}

}  // namespace
}  // namespace canyon::gnss
