// RTCM 3 streams into ObsData and NavData. Field names DFnnn and table numbers are those of
// RTCM 10403.3 (2016): 3.5-78 (MSM header), 3.5-79..86 (MSM satellite and signal data),
// 3.5-91/96/99/102/105/108 (the signal identifiers of each system), 3.5-21 (1019), 3.5-?? the
// other messages as named in each function.
#include "canyon/gnss/rtcm3.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <map>
#include <optional>
#include <vector>

#include "binary.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/nav_message.h"
#include "canyon/gnss/orbit.h"
#include "canyon/gnss/ubx.h"
#include "obs_builder.h"
#include "stream_scan.h"

namespace canyon::gnss {
namespace {

constexpr double kIcdPi = 3.1415926535898;  // IS-GPS-200 20.3.3.4.3; RTCM scales semicircles
constexpr double P2(int n) { return std::ldexp(1.0, n); }
constexpr double kMsToM = kSpeedOfLight_mps * 1e-3;  // a millisecond of range

struct Frame {
  std::size_t offset = 0;
  std::span<const std::uint8_t> payload;
  int number = 0;  // DF002
};

enum class MsmKind { kNone, kMsm4, kMsm5, kMsm6, kMsm7 };

struct MsmType {
  Constellation system = Constellation::kGps;
  MsmKind kind = MsmKind::kNone;
};

// 1071-1077 GPS, 1081-1087 GLONASS, 1091-1097 Galileo, 1101-1107 SBAS, 1111-1117 QZSS,
// 1121-1127 BeiDou (RTCM 10403.3 3.5.16); MSM1-3 (compact) are not decoded.
std::optional<MsmType> MsmOf(int number) {
  if (number < 1071 || number > 1137) return std::nullopt;
  const int group = (number - 1070) / 10;  // 0 GPS, 1 GLONASS, ...
  const int msm = (number - 1070) % 10;
  if (msm < 1 || msm > 7) return std::nullopt;
  static constexpr std::array<Constellation, 7> kSystems = {
      Constellation::kGps,  Constellation::kGlonass, Constellation::kGalileo, Constellation::kSbas,
      Constellation::kQzss, Constellation::kBeidou,  Constellation::kIrnss};
  MsmType t;
  t.system = kSystems[static_cast<std::size_t>(group)];
  switch (msm) {
    case 4: t.kind = MsmKind::kMsm4; break;
    case 5: t.kind = MsmKind::kMsm5; break;
    case 6: t.kind = MsmKind::kMsm6; break;
    case 7: t.kind = MsmKind::kMsm7; break;
    default: t.kind = MsmKind::kNone; break;
  }
  return t;
}

// The RINEX 3.04 code of signal mask bit `id` (1..32) of a system (tables 3.5-91 GPS, 3.5-96
// GLONASS, 3.5-99 Galileo, 3.5-102 SBAS, 3.5-105 QZSS, 3.5-108 BeiDou); "" when reserved.
const char* MsmSignal(Constellation c, int id) {
  static constexpr const char* kGps[33] = {
      "",   "",   "1C", "1P", "1W", "",   "",   "",   "2C", "2P", "2W", "", "", "", "", "2S", "2L",
      "2X", "",   "",   "",   "",   "5I", "5Q", "5X", "",   "",   "",   "", "", "1S", "1L", "1X"};
  static constexpr const char* kGlonass[33] = {"", "", "1C", "1P", "", "", "", "", "2C", "2P"};
  static constexpr const char* kGalileo[33] = {
      "",   "",   "1C", "1A", "1B", "1X", "1Z", "",   "6C", "6A", "6B", "6X", "6Z", "", "7I", "7Q",
      "7X", "",   "8I", "8Q", "8X", "",   "5I", "5Q", "5X"};
  static constexpr const char* kSbas[33] = {"", "", "1C", "", "", "", "", "", "", "", "", "",
                                            "", "", "",   "", "", "", "", "", "", "", "5I", "5Q",
                                            "5X"};
  static constexpr const char* kQzss[33] = {
      "",   "",   "1C", "",   "",   "",   "",   "",   "",   "6S", "6L", "6X", "", "", "", "2S", "2L",
      "2X", "",   "",   "",   "",   "5I", "5Q", "5X", "",   "",   "",   "", "", "1S", "1L", "1X"};
  static constexpr const char* kBeidou[33] = {
      "",   "",   "2I", "2Q", "2X", "",   "",   "",   "6I", "6Q", "6X", "", "", "", "7I", "7Q",
      "7X", "",   "",   "",   "",   "",   "5D", "5P", "5X", "7D", "",   "", "", "", "1D", "1P", "1X"};
  if (id < 1 || id > 32) return "";
  const char* s = "";
  switch (c) {
    case Constellation::kGps: s = kGps[id]; break;
    case Constellation::kGlonass: s = kGlonass[id]; break;
    case Constellation::kGalileo: s = kGalileo[id]; break;
    case Constellation::kSbas: s = kSbas[id]; break;
    case Constellation::kQzss: s = kQzss[id]; break;
    case Constellation::kBeidou: s = kBeidou[id]; break;
    case Constellation::kIrnss: s = id == 22 ? "5A" : ""; break;
  }
  return s ? s : "";
}

// Satellite mask bit `i` (1..64) as a SatId (3.5.16.?: QZSS PRN 192 + i, SBAS PRN 119 + i).
std::optional<SatId> MsmSat(Constellation c, int i) {
  switch (c) {
    case Constellation::kGps:
      return i <= 32 ? std::optional<SatId>(SatId{c, i}) : std::nullopt;
    case Constellation::kGlonass:
      return i <= 24 ? std::optional<SatId>(SatId{c, i}) : std::nullopt;
    case Constellation::kGalileo:
      return i <= 36 ? std::optional<SatId>(SatId{c, i}) : std::nullopt;
    case Constellation::kSbas:
      return i <= 39 ? std::optional<SatId>(SatId{c, 19 + i}) : std::nullopt;
    case Constellation::kQzss:
      return i <= 10 ? std::optional<SatId>(SatId{c, i}) : std::nullopt;
    case Constellation::kBeidou:
      return i <= 63 ? std::optional<SatId>(SatId{c, i}) : std::nullopt;
    case Constellation::kIrnss:
      return i <= 14 ? std::optional<SatId>(SatId{c, i}) : std::nullopt;
  }
  return std::nullopt;
}

// The GLONASS day within the four-year interval (1 = 1 January of the leap year) of a Moscow
// calendar day counted from the GPS epoch: GLONASS ICD 5.1 4.4, NT.
int GlonassDayInFourYears(const GpsTime& t_gpst) {
  const GpsTime moscow = t_gpst + (10800.0 - GpsMinusUtcSeconds(t_gpst));
  const CivilTime c = CivilFromGpsTime(moscow);
  // Days from 1996-01-01 (a leap year) to the date.
  CivilTime jan1996;
  jan1996.year = 1996;
  jan1996.month = 1;
  jan1996.day = 1;
  CivilTime day = c;
  day.hour = day.minute = 0;
  day.second_ns = 0;
  const std::int64_t days = (GpsTimeFromCivil(day).ns() - GpsTimeFromCivil(jan1996).ns()) /
                            (86400 * kNsPerSecond);
  return static_cast<int>(((days % 1461) + 1461) % 1461) + 1;
}

// One MSM's measurements before they go into an epoch (its time decided with its chain).
struct DecodedMsm {
  std::size_t offset = 0;
  int number = 0;
  Constellation system = Constellation::kGps;
  int priority = 0;
  bool more_follow = false;   // DF393
  GpsTime time;               // GPST as the standard defines the epoch field
  std::vector<SignalMeasurement> signals;
};

struct LockHistory {
  GpsTime time;
  LockTimeRange lock;
  bool slip = false;  // the verdict at `time`
};

class Rtcm3Decoder {
 public:
  Rtcm3Decoder(std::span<const std::uint8_t> bytes, const std::string& name,
               const ReceiverReadOptions& options)
      : bytes_(bytes),
        options_(options),
        sink_(name, options.strict),
        diagnostics_(sink_, options.max_diagnostics_per_kind),
        gaps_(log_.stats, diagnostics_, "RTCM 3") {}

  Parsed<ReceiverLog> Run() {
    log_.format = ReceiverFormat::kRtcm3;
    log_.stats.bytes = bytes_.size();
    Scan();
    Prepare();
    if (!reference_) {
      sink_.Add(0,
                "week",
                "the MSM epochs carry only a time of week and nothing in the stream gives the "
                "week (no 1013, 1019/1020/1042/1044/1045/1046 ephemeris or UBX NAV-PVT): give "
                "the date (--date YYYY-MM-DD)");
    } else {
      for (const Frame& f : frames_) Decode(f);
      FlushChain();
    }
    Finish();
    return DecoderResult(std::move(log_), sink_);
  }

 private:
  bool WholeFrameAfter(std::size_t from) const {
    for (std::size_t i = from; i + 6 <= bytes_.size(); ++i) {
      if (bytes_[i] == 0xD3 && scan::MatchRtcm3(bytes_, i).match == scan::Match::kFrame) return true;
    }
    return false;
  }

  void Scan() {
    std::size_t pos = 0;
    while (pos < bytes_.size()) {
      const scan::Found rtcm = scan::MatchRtcm3(bytes_, pos);
      if (rtcm.match == scan::Match::kFrame) {
        gaps_.Flush();
        Frame f;
        f.offset = pos;
        f.payload = bytes_.subspan(pos + 3, rtcm.length - 6);
        f.number = f.payload.size() >= 2 ? static_cast<int>(binary::BitReader(f.payload).Unsigned(0, 12)) : 0;
        frames_.push_back(f);
        ++log_.stats.frames;
        pos += rtcm.length;
        continue;
      }
      if (rtcm.match == scan::Match::kBadCheck) {
        gaps_.Flush();
        ++log_.stats.bad_frames;
        const std::size_t length = rtcm.length - 6;
        const int number = length >= 2 ? static_cast<int>(binary::BitReader(bytes_.subspan(pos + 3, 2)).Unsigned(0, 12)) : 0;
        diagnostics_.WarnAtByte("crc",
                                static_cast<long long>(pos),
                                "RTCM " + std::to_string(number),
                                "CRC-24Q does not match (" + std::to_string(length) +
                                    "-byte message): frame skipped");
        log_.stats.skipped_bytes += 1;
        pos += 1;  // the length may be the corrupted field: resynchronise
        continue;
      }
      if (rtcm.match == scan::Match::kTruncated && !WholeFrameAfter(pos + 1)) {
        gaps_.Flush();
        const std::size_t n = bytes_.size() - pos;
        log_.stats.truncated_bytes += n;
        const int number = n >= 5 ? static_cast<int>(binary::BitReader(bytes_.subspan(pos + 3, 2)).Unsigned(0, 12)) : 0;
        diagnostics_.WarnAtByte("cut frame",
                                static_cast<long long>(pos),
                                number > 0 ? "RTCM " + std::to_string(number) : "RTCM 3",
                                "the input ends inside this frame (" + std::to_string(n) +
                                    " of its bytes present): read to the last whole frame");
        return;
      }
      // A u-blox base interleaves UBX (NAV-PVT dates the stream) and NMEA.
      const scan::Found ubx = scan::MatchUbx(bytes_, pos);
      if (ubx.match == scan::Match::kFrame) {
        gaps_.Flush();
        gaps_.OtherProtocol(ubx.length);
        const auto payload = bytes_.subspan(pos + 6, ubx.length - 8);
        const std::string name = UbxMessageName(bytes_[pos + 2], bytes_[pos + 3]);
        ++log_.stats.not_decoded["UBX " + name];
        if (bytes_[pos + 2] == 0x01 && bytes_[pos + 3] == 0x07) {
          if (const auto fix = DecodeUbxNavPvt(payload)) {
            if (!ubx_time_) ubx_time_ = fix->time;
            log_.fixes.push_back(*fix);
          }
        }
        pos += ubx.length;
        continue;
      }
      if (const std::size_t n = gaps_.NmeaOrTextLine(bytes_, pos); n > 0) {
        pos += n;
        continue;
      }
      gaps_.Skipped(pos, 1);
      ++pos;
    }
    gaps_.Flush();
  }

  // Before decoding: the GLONASS frequency numbers (1020, MSM5/7 extended satellite info) of
  // the whole stream, so that MSM4/6 phases of satellites whose 1020 comes later are still
  // converted to cycles; and the date.
  void Prepare() {
    std::optional<GpsTime> full_date;      // 1013, 1042, 1045/1046 give the whole date
    std::optional<int> gps_week_mod_1024;  // 1019, 1044
    std::optional<double> gps_toe_s;
    std::optional<int> glonass_nt, glonass_n4;
    for (const Frame& f : frames_) {
      const binary::BitReader r(f.payload);
      const std::size_t bits = f.payload.size() * 8;
      if (f.number == 1020 && bits >= 360) {
        const int slot = static_cast<int>(r.Unsigned(12, 6));
        const int k = static_cast<int>(r.Unsigned(18, 5)) - 7;
        if (slot >= 1 && slot <= 24 && k >= -7 && k <= 6) glonass_k_.emplace(slot, k);
        // DF129 NT (bits 268-278), DF131 additional data available (281), DF134 N4 (325-329).
        const int nt = static_cast<int>(r.Unsigned(268, 11));
        const bool additional = r.Unsigned(281, 1) != 0;
        const int n4 = static_cast<int>(r.Unsigned(325, 5));
        if (nt >= 1 && nt <= 1461 && !glonass_nt) glonass_nt = nt;
        if (additional && n4 >= 1 && n4 <= 31 && !glonass_n4) glonass_n4 = n4;
      }
      if (const auto msm = MsmOf(f.number);
          msm && msm->system == Constellation::kGlonass &&
          (msm->kind == MsmKind::kMsm5 || msm->kind == MsmKind::kMsm7)) {
        CollectMsmGlonassK(f);
      }
      if (full_date) continue;
      if (f.number == 1013 && bits >= 70) {
        const int mjd = static_cast<int>(r.Unsigned(24, 16));
        const int sod = static_cast<int>(r.Unsigned(40, 17));
        // MJD 44244 is 1980-01-06; seconds of the UTC day.
        const std::int64_t utc_s = (static_cast<std::int64_t>(mjd) - 44244) * 86400 + sod;
        if (mjd > 44244 && sod < 86400) {
          const GpsTime approx = GpsTime::FromNs(utc_s * kNsPerSecond);
          full_date = approx + static_cast<double>(GpsMinusUtcSeconds(approx));
          date_source_ = "1013 (MJD)";
        }
      } else if ((f.number == 1045 || f.number == 1046) && bits >= 496) {
        const int gst_week = static_cast<int>(r.Unsigned(18, 12));
        const double toe_s = static_cast<double>(r.Unsigned(294, 14)) * 60.0;  // DF304
        full_date = GpsTime::FromWeekTow(gst_week + 1024, toe_s);
        date_source_ = "Galileo ephemeris " + std::to_string(f.number) + " (GST week)";
      } else if (f.number == 1042 && bits >= 511) {
        const int bdt_week = static_cast<int>(r.Unsigned(18, 13));
        const double toe_s = static_cast<double>(r.Unsigned(299, 17)) * 8.0;  // DF505
        full_date = GpsTimeFromBdsWeekSow(bdt_week, toe_s);
        date_source_ = "BeiDou ephemeris 1042 (BDT week)";
      } else if ((f.number == 1019 && bits >= 488) && !gps_week_mod_1024) {
        gps_week_mod_1024 = static_cast<int>(r.Unsigned(18, 10));
        gps_toe_s = static_cast<double>(r.Unsigned(288, 16)) * 16.0;  // DF093
      }
    }
    if (options_.date) {
      reference_ = *options_.date;
      date_source_ = "--date";
    } else if (full_date) {
      reference_ = full_date;
    } else if (ubx_time_) {
      reference_ = ubx_time_;
      date_source_ = "UBX NAV-PVT in the stream";
    } else if (gps_week_mod_1024) {
      // GPS weeks modulo 1024 (1019): the cycle from the GLONASS day in the four-year interval
      // (1020 NT, N4 when given); else the cycle of 2019-04-07 to 2038 (said in a warning).
      std::optional<GpsTime> chosen;
      for (int cycle = 0; cycle < 4 && !chosen; ++cycle) {
        const GpsTime t = GpsTime::FromWeekTow(*gps_week_mod_1024 + 1024 * cycle, *gps_toe_s);
        if (glonass_nt && std::abs(GlonassDayInFourYears(t) - *glonass_nt) <= 1) {
          if (!glonass_n4 || CivilFromGpsTime(t).year / 4 == (1996 + 4 * (*glonass_n4 - 1)) / 4) {
            chosen = t;
          }
        }
      }
      if (chosen) {
        reference_ = chosen;
        date_source_ = "GPS ephemeris 1019 (week modulo 1024) and the GLONASS day of 1020";
      } else {
        reference_ = GpsTime::FromWeekTow(*gps_week_mod_1024 + 2048, *gps_toe_s);
        date_source_ = "GPS ephemeris 1019 (week modulo 1024)";
        sink_.Warn(0,
                   "week",
                   "only GPS weeks modulo 1024 (1019) date the stream: read as the cycle of "
                   "2019-04-07 to 2038-11-20; give --date for older streams");
      }
    }
  }

  void CollectMsmGlonassK(const Frame& f) {
    binary::BitCursor c(f.payload);
    if (!c.Has(169)) return;
    c.Skip(12 + 12 + 30 + 1 + 3 + 7 + 2 + 2 + 1 + 3);
    const std::uint64_t sat_mask = c.U(64);
    const int nsat = std::popcount(sat_mask);
    const std::uint64_t sig_mask = c.U(32);
    const int nsig = std::popcount(sig_mask);
    if (nsat * nsig > 64) return;
    c.Skip(nsat * nsig);  // cell mask
    if (!c.Has(static_cast<std::size_t>(nsat) * 12)) return;
    c.Skip(8 * nsat);  // DF397
    std::vector<int> slots;
    for (int i = 0; i < 64; ++i) {
      if ((sat_mask >> (63 - i)) & 1u) slots.push_back(i + 1);
    }
    for (int s = 0; s < nsat; ++s) {
      const int info = static_cast<int>(c.U(4));  // DF419: k + 7, 15 = unknown
      if (info <= 13 && slots[static_cast<std::size_t>(s)] <= 24) {
        glonass_k_.emplace(slots[static_cast<std::size_t>(s)], info - 7);
      }
    }
  }

  GpsTime Near() const { return last_time_ ? *last_time_ : *reference_; }

  void Count(const std::string& what) { ++log_.stats.messages[what]; }
  void Reject(const std::string& reason) { ++log_.stats.rejected[reason]; }
  void Bad(const Frame& f, const std::string& message) {
    diagnostics_.WarnAtByte("RTCM " + std::to_string(f.number) + " content",
                            static_cast<long long>(f.offset),
                            "RTCM " + std::to_string(f.number),
                            message);
  }

  void Decode(const Frame& f) {
    const std::size_t bits = f.payload.size() * 8;
    const std::string name = "RTCM " + std::to_string(f.number);
    if (const auto msm = MsmOf(f.number)) {
      if (msm->kind == MsmKind::kNone) {
        ++log_.stats.not_decoded[name + " (MSM1-3)"];
        return;
      }
      return DecodeMsm(f, *msm);
    }
    const auto need = [&](std::size_t n) {
      if (bits >= n) return true;
      Bad(f, "message of " + std::to_string(bits) + " bits, expected at least " +
                 std::to_string(n) + ": skipped");
      return false;
    };
    switch (f.number) {
      case 1019:
        if (need(488)) DecodeGpsEphemeris(f, Constellation::kGps);
        return;
      case 1044:
        if (need(485)) DecodeGpsEphemeris(f, Constellation::kQzss);
        return;
      case 1020:
        if (need(360)) DecodeGlonassEphemeris(f);
        return;
      case 1042:
        if (need(511)) DecodeBeidouEphemeris(f);
        return;
      case 1045:
        if (need(496)) DecodeGalileoEphemeris(f, false);
        return;
      case 1046:
        if (need(504)) DecodeGalileoEphemeris(f, true);
        return;
      case 1005:
      case 1006:
        if (need(f.number == 1005 ? 152 : 168)) DecodeStation(f);
        return;
      case 1033:
        if (need(72)) DecodeAntennaReceiver(f);
        return;
      case 1013:
        if (need(70)) Count(name);
        return;
      case 1230:
        if (need(32)) DecodeGlonassBiases(f);
        return;
      default:
        ++log_.stats.not_decoded[name];
        return;
    }
  }

  // ---- MSM (3.5.16) -------------------------------------------------------------------------

  // The MSM epoch field as GPST, nearest the stream's current time.
  GpsTime MsmTime(Constellation c, std::uint32_t epoch_field) const {
    const GpsTime near = Near();
    switch (c) {
      case Constellation::kGlonass: {
        // DF416 day of week (0 = Sunday, 7 = unknown), DF034 time of day (ms), GLONASS time =
        // UTC(SU) + 3 h.
        const int dow = static_cast<int>(epoch_field >> 27);
        const double tod_s = static_cast<double>(epoch_field & 0x7FFFFFFu) * 1e-3;
        const double to_glonass_s = 10800.0 - GpsMinusUtcSeconds(near);
        const GpsTime near_glonass = near + to_glonass_s;
        GpsTime t;
        if (dow <= 6) {
          t = NearestWithTow(near_glonass, dow * 86400.0 + tod_s);
        } else {
          t = NearestWithTimeOfDay(near_glonass, tod_s);
        }
        return t - to_glonass_s;
      }
      case Constellation::kBeidou:  // DF427 BDT time of week (ms); BDT = GPST - 14 s
        return NearestWithTow(near - 14.0, epoch_field * 1e-3) + 14.0;
      default:  // DF004 / DF248 / DF428: GPS, Galileo (GST), QZSS, SBAS time of week (ms)
        return NearestWithTow(near, epoch_field * 1e-3);
    }
  }

  // The loss-of-lock indicator from the lock-time indicators of consecutive observations:
  // continuous tracking makes the lock time at least the previous minimum plus the time
  // between them, so a current maximum below that is a loss of lock even when the indicator
  // did not decrease (RTCM 10403.3 DF402/DF407 notes).
  bool Slip(const SatId& sat, char band, char attribute, const GpsTime& t, LockTimeRange lock) {
    const auto key = std::make_tuple(sat, band, attribute);
    const auto it = locks_.find(key);
    // The same signal of the same epoch again (an MSM6 and an MSM7 of one epoch): its verdict.
    if (it != locks_.end() && it->second.time == t) return it->second.slip;
    // The first phase of a signal in the stream starts a new ambiguity: flagged, as in the UBX
    // decoder.
    bool slip = it == locks_.end();
    if (it != locks_.end()) {
      const double elapsed_ms = (t - it->second.time) * 1e3;
      if (lock.min_ms < it->second.lock.min_ms) slip = true;
      if (lock.max_ms >= 0.0 && lock.max_ms <= it->second.lock.min_ms + elapsed_ms - 1.0) {
        slip = true;
      }
    }
    locks_[key] = LockHistory{t, lock, slip};
    return slip;
  }

  void DecodeMsm(const Frame& f, const MsmType& type) {
    binary::BitCursor c(f.payload);
    if (!c.Has(169)) return Bad(f, "MSM shorter than its 169-bit header: skipped");
    c.Skip(12);
    c.Skip(12);  // DF003 station
    const auto epoch_field = static_cast<std::uint32_t>(c.U(30));
    const bool more = c.U(1) != 0;  // DF393 multiple message bit
    c.Skip(3 + 7 + 2 + 2 + 1 + 3);  // DF409, DF001, DF411, DF412, DF417, DF418
    const std::uint64_t sat_mask = c.U(64);
    const std::uint64_t sig_mask = c.U(32);
    const int nsat = std::popcount(sat_mask), nsig = std::popcount(sig_mask);
    if (nsat * nsig > 64) return Bad(f, "more than 64 cells (satellites x signals): skipped");
    std::vector<int> sat_ids, sig_ids;
    for (int i = 0; i < 64; ++i) {
      if ((sat_mask >> (63 - i)) & 1u) sat_ids.push_back(i + 1);
    }
    for (int i = 0; i < 32; ++i) {
      if ((sig_mask >> (31 - i)) & 1u) sig_ids.push_back(i + 1);
    }
    std::vector<std::pair<int, int>> cells;  // (satellite index, signal index)
    for (int s = 0; s < nsat; ++s) {
      for (int g = 0; g < nsig; ++g) {
        if (c.U(1)) cells.emplace_back(s, g);
      }
    }
    const bool full = type.kind == MsmKind::kMsm5 || type.kind == MsmKind::kMsm7;
    const bool extended = type.kind == MsmKind::kMsm6 || type.kind == MsmKind::kMsm7;
    const std::size_t ncell = cells.size();
    const std::size_t sat_bits = static_cast<std::size_t>(nsat) * (full ? 36 : 18);
    const std::size_t cell_bits = ncell * (extended ? (full ? 80 : 65) : (full ? 63 : 48));
    if (!c.Has(sat_bits + cell_bits)) {
      return Bad(f, "MSM of " + std::to_string(f.payload.size() * 8) + " bits is shorter than its " +
                        std::to_string(nsat) + " satellites and " + std::to_string(ncell) +
                        " cells need: skipped");
    }
    // Satellite data, field by field (table 3.5-79 / -80 / -81).
    std::vector<double> rough_ms(static_cast<std::size_t>(nsat), 0.0);
    std::vector<bool> rough_valid(static_cast<std::size_t>(nsat), true);
    std::vector<int> info(static_cast<std::size_t>(nsat), 15);
    std::vector<double> rough_rate(static_cast<std::size_t>(nsat), 0.0);
    std::vector<bool> rate_valid(static_cast<std::size_t>(nsat), full);
    for (int s = 0; s < nsat; ++s) {
      const auto ms = c.U(8);  // DF397, 255 = invalid
      rough_valid[s] = ms != 255;
      rough_ms[s] = static_cast<double>(ms);
    }
    if (full) {
      for (int s = 0; s < nsat; ++s) info[s] = static_cast<int>(c.U(4));  // DF419
    }
    for (int s = 0; s < nsat; ++s) rough_ms[s] += static_cast<double>(c.U(10)) * P2(-10);  // DF398
    if (full) {
      for (int s = 0; s < nsat; ++s) {
        const auto rate = c.S(14);  // DF399 (m/s), -8192 invalid
        rate_valid[s] = rate != -8192;
        rough_rate[s] = static_cast<double>(rate);
      }
    }
    // Signal data, field by field (table 3.5-84 / -85 / -86).
    const std::size_t n = ncell;
    std::vector<std::int64_t> fine_pr(n), fine_phase(n), rate(n, 0);
    std::vector<int> lock(n), half(n);
    std::vector<double> cnr(n);
    for (std::size_t i = 0; i < n; ++i) fine_pr[i] = c.S(extended ? 20 : 15);     // DF405 / DF400
    for (std::size_t i = 0; i < n; ++i) fine_phase[i] = c.S(extended ? 24 : 22);  // DF406 / DF401
    for (std::size_t i = 0; i < n; ++i) lock[i] = static_cast<int>(c.U(extended ? 10 : 4));  // DF407/402
    for (std::size_t i = 0; i < n; ++i) half[i] = static_cast<int>(c.U(1));  // DF420
    for (std::size_t i = 0; i < n; ++i) {
      cnr[i] = extended ? static_cast<double>(c.U(10)) * P2(-4) : static_cast<double>(c.U(6));
    }
    if (full) {
      for (std::size_t i = 0; i < n; ++i) rate[i] = c.S(15);  // DF404 (0.0001 m/s)
    }

    DecodedMsm d;
    d.offset = f.offset;
    d.number = f.number;
    d.system = type.system;
    d.more_follow = more;
    d.priority = static_cast<int>(type.kind);
    d.time = MsmTime(type.system, epoch_field);
    Count("RTCM " + std::to_string(f.number));
    const std::int64_t pr_invalid = extended ? -524288 : -16384;
    const std::int64_t phase_invalid = extended ? -8388608 : -2097152;
    const double pr_scale_ms = extended ? P2(-29) : P2(-24);
    const double phase_scale_ms = extended ? P2(-31) : P2(-29);
    for (std::size_t i = 0; i < n; ++i) {
      const auto [s, g] = cells[i];
      const auto sat = MsmSat(type.system, sat_ids[static_cast<std::size_t>(s)]);
      const std::string code = MsmSignal(type.system, sig_ids[static_cast<std::size_t>(g)]);
      if (!sat) {
        Reject("MSM satellite number outside the system's range");
        continue;
      }
      if (code.empty()) {
        Reject("MSM signal id without a RINEX code (" + std::string(ToString(type.system)) +
               " signal " + std::to_string(sig_ids[static_cast<std::size_t>(g)]) + ")");
        continue;
      }
      SignalMeasurement m;
      m.sat = *sat;
      m.band = code[0];
      m.attribute = code[1];
      m.priority = d.priority;
      if (!rough_valid[s]) {
        Reject("MSM satellite with an invalid rough range (DF397 = 255)");
        continue;
      }
      std::optional<int> k;
      if (type.system == Constellation::kGlonass) {
        if (full && info[s] <= 13) k = info[s] - 7;
        else if (const auto it = glonass_k_.find(sat->prn); it != glonass_k_.end()) k = it->second;
      }
      const auto freq = CarrierFrequency_hz(*sat, ObsCode{'L', m.band, m.attribute}, k);
      if (fine_pr[i] != pr_invalid) {
        m.pseudorange_m = (rough_ms[s] + static_cast<double>(fine_pr[i]) * pr_scale_ms) * kMsToM;
      }
      const LockTimeRange lock_range = MsmLockTime(lock[i], extended);
      if (fine_phase[i] != phase_invalid && freq) {
        const double phase_m =
            (rough_ms[s] + static_cast<double>(fine_phase[i]) * phase_scale_ms) * kMsToM;
        m.phase_cycles = phase_m * *freq / kSpeedOfLight_mps;
        const bool slip = Slip(*sat, m.band, m.attribute, d.time, lock_range);
        m.phase_lli = static_cast<std::uint8_t>((slip ? 1 : 0) | (half[i] ? 2 : 0));
      } else {
        if (fine_phase[i] != phase_invalid && !freq) {
          Reject("GLONASS phase without a frequency number (no 1020 or MSM5/7 gives it)");
        }
        locks_.erase(std::make_tuple(*sat, m.band, m.attribute));
      }
      if (full && rate_valid[s] && rate[i] != -16384 && freq) {
        const double range_rate_mps = rough_rate[s] + static_cast<double>(rate[i]) * 1e-4;
        m.doppler_hz = -range_rate_mps * *freq / kSpeedOfLight_mps;
      }
      if (cnr[i] > 0.0) m.cn0_dbhz = cnr[i];
      m.quality.lock_time_s = lock_range.min_ms * 1e-3;
      if (!m.pseudorange_m && !m.phase_cycles && !m.doppler_hz && !m.cn0_dbhz) continue;
      d.signals.push_back(std::move(m));
    }
    chain_.push_back(std::move(d));
    if (!more) FlushChain();
  }

  // One epoch's messages (up to the one with DF393 = 0): their times decided together, then
  // added. A BeiDou MSM whose time read as BDT (DF427) is 14 s after the chain's other MSMs
  // carries GPST instead: some receivers (the Trimble NetR9 of GMSD7_20121014.rtcm3) do this.
  void FlushChain() {
    if (chain_.empty()) return;
    std::optional<GpsTime> others;
    bool others_agree = true;
    for (const DecodedMsm& d : chain_) {
      if (d.system == Constellation::kBeidou) continue;
      if (!others) others = d.time;
      else if (*others != d.time) others_agree = false;
    }
    for (DecodedMsm& d : chain_) {
      if (d.system != Constellation::kBeidou || !others || !others_agree) continue;
      if (d.time - *others == 14.0) {
        ++beidou_gpst_chains_;
        if (beidou_gpst_chains_ == 1) {
          diagnostics_.WarnAtByte(
              "beidou time",
              static_cast<long long>(d.offset),
              "RTCM " + std::to_string(d.number),
              "BeiDou MSM epoch time (DF427) equals the GPS time of week of the MSMs of its "
              "epoch, i.e. it is GPST, not BDT (GPST - 14 s) as RTCM 10403.3 defines it: read "
              "as GPST, in the same epoch (every such message of the stream alike)");
        }
        d.time = *others;
      }
    }
    for (const DecodedMsm& d : chain_) {
      last_time_ = std::max(last_time_.value_or(d.time), d.time);
      for (SignalMeasurement m : d.signals) {
        // The lock history was keyed on the provisional time; only the epoch placement moves.
        builder_.Add(d.time, m);
      }
    }
    chain_.clear();
  }

  // ---- Ephemerides ---------------------------------------------------------------------------

  void AddKepler(KeplerEphemeris eph, const std::string& what) {
    auto& list = log_.nav.kepler[eph.sat];
    for (const KeplerEphemeris& e : list) {
      if (e.toe == eph.toe && e.iode == eph.iode && e.sqrt_a_sqrtm == eph.sqrt_a_sqrtm &&
          e.af0_s == eph.af0_s && e.codes_on_l2 == eph.codes_on_l2) {
        Count(what + " (repeated)");
        return;
      }
    }
    list.push_back(eph);
    Count(what);
  }

  // 1019 GPS (table 3.5-21) and 1044 QZSS (table 3.5-?): the LNAV fields in RTCM order.
  void DecodeGpsEphemeris(const Frame& f, Constellation system) {
    binary::BitCursor c(f.payload);
    c.Skip(12);
    KeplerEphemeris eph;
    double toc_s = 0.0;
    int week_mod_1024 = 0;
    if (system == Constellation::kGps) {
      const int prn = static_cast<int>(c.U(6));  // DF009
      eph.sat = SatId{Constellation::kGps, prn};
      week_mod_1024 = static_cast<int>(c.U(10));                   // DF076
      eph.accuracy_m = UraNominal_m(static_cast<int>(c.U(4)));        // DF077
      eph.codes_on_l2 = static_cast<double>(c.U(2));               // DF078
      eph.idot_rad_per_s = c.S(14) * P2(-43) * kIcdPi;             // DF079
      eph.iode = static_cast<double>(c.U(8));                      // DF071
      toc_s = static_cast<double>(c.U(16)) * 16.0;                 // DF081
      eph.af2_s_per_s2 = c.S(8) * P2(-55);                         // DF082
      eph.af1_s_per_s = c.S(16) * P2(-43);                         // DF083
      eph.af0_s = c.S(22) * P2(-31);                               // DF084
      eph.iodc = static_cast<double>(c.U(10));                     // DF085
      eph.crs_m = c.S(16) * P2(-5);                                // DF086
      eph.delta_n_rad_per_s = c.S(16) * P2(-43) * kIcdPi;          // DF087
      eph.m0_rad = c.S(32) * P2(-31) * kIcdPi;                     // DF088
      eph.cuc_rad = c.S(16) * P2(-29);                             // DF089
      eph.eccentricity = static_cast<double>(c.U(32)) * P2(-33);   // DF090
      eph.cus_rad = c.S(16) * P2(-29);                             // DF091
      eph.sqrt_a_sqrtm = static_cast<double>(c.U(32)) * P2(-19);   // DF092
      eph.toe_sow_s = static_cast<double>(c.U(16)) * 16.0;         // DF093
      eph.cic_rad = c.S(16) * P2(-29);                             // DF094
      eph.omega0_rad = c.S(32) * P2(-31) * kIcdPi;                 // DF095
      eph.cis_rad = c.S(16) * P2(-29);                             // DF096
      eph.i0_rad = c.S(32) * P2(-31) * kIcdPi;                     // DF097
      eph.crc_m = c.S(16) * P2(-5);                                // DF098
      eph.omega_rad = c.S(32) * P2(-31) * kIcdPi;                  // DF099
      eph.omega_dot_rad_per_s = c.S(24) * P2(-43) * kIcdPi;        // DF100
      eph.tgd_s = c.S(8) * P2(-31);                                // DF101
      eph.health = static_cast<double>(c.U(6));                    // DF102
      eph.l2p_data_flag = static_cast<double>(c.U(1));             // DF103
      eph.fit_interval_h = c.U(1) ? 6.0 : 4.0;                     // DF137
      if (prn < 1 || prn > 32) return Reject("1019 satellite number 0 or above 32");
    } else {
      const int id = static_cast<int>(c.U(4));  // DF429: 1-10 = PRN 193-202
      eph.sat = SatId{Constellation::kQzss, id};
      toc_s = static_cast<double>(c.U(16)) * 16.0;                 // DF430
      eph.af2_s_per_s2 = c.S(8) * P2(-55);                         // DF431
      eph.af1_s_per_s = c.S(16) * P2(-43);                         // DF432
      eph.af0_s = c.S(22) * P2(-31);                               // DF433
      eph.iode = static_cast<double>(c.U(8));                      // DF434
      eph.crs_m = c.S(16) * P2(-5);                                // DF435
      eph.delta_n_rad_per_s = c.S(16) * P2(-43) * kIcdPi;          // DF436
      eph.m0_rad = c.S(32) * P2(-31) * kIcdPi;                     // DF437
      eph.cuc_rad = c.S(16) * P2(-29);                             // DF438
      eph.eccentricity = static_cast<double>(c.U(32)) * P2(-33);   // DF439
      eph.cus_rad = c.S(16) * P2(-29);                             // DF440
      eph.sqrt_a_sqrtm = static_cast<double>(c.U(32)) * P2(-19);   // DF441
      eph.toe_sow_s = static_cast<double>(c.U(16)) * 16.0;         // DF442
      eph.cic_rad = c.S(16) * P2(-29);                             // DF443
      eph.omega0_rad = c.S(32) * P2(-31) * kIcdPi;                 // DF444
      eph.cis_rad = c.S(16) * P2(-29);                             // DF445
      eph.i0_rad = c.S(32) * P2(-31) * kIcdPi;                     // DF446
      eph.crc_m = c.S(16) * P2(-5);                                // DF447
      eph.omega_rad = c.S(32) * P2(-31) * kIcdPi;                  // DF448
      eph.omega_dot_rad_per_s = c.S(24) * P2(-43) * kIcdPi;        // DF449
      eph.idot_rad_per_s = c.S(14) * P2(-43) * kIcdPi;             // DF450
      eph.codes_on_l2 = static_cast<double>(c.U(2));               // DF451
      week_mod_1024 = static_cast<int>(c.U(10));                   // DF452
      eph.accuracy_m = UraNominal_m(static_cast<int>(c.U(4)));        // DF453
      eph.health = static_cast<double>(c.U(6));                    // DF454
      eph.tgd_s = c.S(8) * P2(-31);                                // DF455
      eph.iodc = static_cast<double>(c.U(10));                     // DF456
      eph.fit_interval_h = c.U(1) ? 6.0 : 2.0;                     // DF457 (QZSS: 2 h nominal)
      if (id < 1 || id > 10) return Reject("1044 satellite number 0 or above 10");
    }
    (void)week_mod_1024;  // the week is the one of the stream's time (weeks modulo 1024)
    const GpsTime near = Near();
    eph.toe = NearestWithTow(near, eph.toe_sow_s);
    eph.toc = NearestWithTow(eph.toe, toc_s);
    eph.week = eph.toe.Week();
    eph.transmission_time_sow_s = eph.toe_sow_s;  // not in the message; as RTKLIB, toe
    AddKepler(eph, system == Constellation::kGps ? "RTCM 1019" : "RTCM 1044");
  }

  // 1042 BeiDou (RTCM 10403.3 amendment, table 3.5-?; BDS-SIS-ICD-B1I scales).
  void DecodeBeidouEphemeris(const Frame& f) {
    binary::BitCursor c(f.payload);
    c.Skip(12);
    KeplerEphemeris eph;
    const int prn = static_cast<int>(c.U(6));                      // DF488
    eph.sat = SatId{Constellation::kBeidou, prn};
    const int week = static_cast<int>(c.U(13));                    // DF489 BDT week
    eph.accuracy_m = UraNominal_m(static_cast<int>(c.U(4)));          // DF490
    eph.idot_rad_per_s = c.S(14) * P2(-43) * kIcdPi;               // DF491
    eph.iode = static_cast<double>(c.U(5));                        // DF492 AODE
    const double toc_s = static_cast<double>(c.U(17)) * 8.0;       // DF493
    eph.af2_s_per_s2 = c.S(11) * P2(-66);                          // DF494
    eph.af1_s_per_s = c.S(22) * P2(-50);                           // DF495
    eph.af0_s = c.S(24) * P2(-33);                                 // DF496
    eph.iodc = static_cast<double>(c.U(5));                        // DF497 AODC
    eph.crs_m = c.S(18) * P2(-6);                                  // DF498
    eph.delta_n_rad_per_s = c.S(16) * P2(-43) * kIcdPi;            // DF499
    eph.m0_rad = c.S(32) * P2(-31) * kIcdPi;                       // DF500
    eph.cuc_rad = c.S(18) * P2(-31);                               // DF501
    eph.eccentricity = static_cast<double>(c.U(32)) * P2(-33);     // DF502
    eph.cus_rad = c.S(18) * P2(-31);                               // DF503
    eph.sqrt_a_sqrtm = static_cast<double>(c.U(32)) * P2(-19);     // DF504
    eph.toe_sow_s = static_cast<double>(c.U(17)) * 8.0;            // DF505
    eph.cic_rad = c.S(18) * P2(-31);                               // DF506
    eph.omega0_rad = c.S(32) * P2(-31) * kIcdPi;                   // DF507
    eph.cis_rad = c.S(18) * P2(-31);                               // DF508
    eph.i0_rad = c.S(32) * P2(-31) * kIcdPi;                       // DF509
    eph.crc_m = c.S(18) * P2(-6);                                  // DF510
    eph.omega_rad = c.S(32) * P2(-31) * kIcdPi;                    // DF511
    eph.omega_dot_rad_per_s = c.S(24) * P2(-43) * kIcdPi;          // DF512
    eph.tgd_s = c.S(10) * 0.1e-9;                                  // DF513 TGD1
    eph.tgd2_s = c.S(10) * 0.1e-9;                                 // DF514 TGD2
    eph.health = static_cast<double>(c.U(1));                      // DF515 SatH1
    if (prn < 1 || prn > 63) return Reject("1042 satellite number 0 or above 63");
    eph.week = week;
    eph.toe = GpsTimeFromBdsWeekSow(week, eph.toe_sow_s);
    eph.toc = NearestWithTow(eph.toe - 14.0, toc_s) + 14.0;
    eph.transmission_time_sow_s = eph.toe_sow_s;
    AddKepler(eph, "RTCM 1042");
  }

  // 1045 Galileo F/NAV, 1046 I/NAV (RTCM 10403.3 tables 3.5-?; Galileo OS SIS ICD scales).
  void DecodeGalileoEphemeris(const Frame& f, bool inav) {
    binary::BitCursor c(f.payload);
    c.Skip(12);
    KeplerEphemeris eph;
    const int prn = static_cast<int>(c.U(6));                      // DF252
    eph.sat = SatId{Constellation::kGalileo, prn};
    const int gst_week = static_cast<int>(c.U(12));                // DF289
    eph.iode = static_cast<double>(c.U(10));                       // DF290 IODnav
    eph.accuracy_m = SisaMeters(static_cast<int>(c.U(8)));         // DF291 SISA
    eph.idot_rad_per_s = c.S(14) * P2(-43) * kIcdPi;               // DF292
    const double toc_s = static_cast<double>(c.U(14)) * 60.0;      // DF293
    eph.af2_s_per_s2 = c.S(6) * P2(-59);                           // DF294
    eph.af1_s_per_s = c.S(21) * P2(-46);                           // DF295
    eph.af0_s = c.S(31) * P2(-34);                                 // DF296
    eph.crs_m = c.S(16) * P2(-5);                                  // DF297
    eph.delta_n_rad_per_s = c.S(16) * P2(-43) * kIcdPi;            // DF298
    eph.m0_rad = c.S(32) * P2(-31) * kIcdPi;                       // DF299
    eph.cuc_rad = c.S(16) * P2(-29);                               // DF300
    eph.eccentricity = static_cast<double>(c.U(32)) * P2(-33);     // DF301
    eph.cus_rad = c.S(16) * P2(-29);                               // DF302
    eph.sqrt_a_sqrtm = static_cast<double>(c.U(32)) * P2(-19);     // DF303
    eph.toe_sow_s = static_cast<double>(c.U(14)) * 60.0;           // DF304
    eph.cic_rad = c.S(16) * P2(-29);                               // DF305
    eph.omega0_rad = c.S(32) * P2(-31) * kIcdPi;                   // DF306
    eph.cis_rad = c.S(16) * P2(-29);                               // DF307
    eph.i0_rad = c.S(32) * P2(-31) * kIcdPi;                       // DF308
    eph.crc_m = c.S(16) * P2(-5);                                  // DF309
    eph.omega_rad = c.S(32) * P2(-31) * kIcdPi;                    // DF310
    eph.omega_dot_rad_per_s = c.S(24) * P2(-43) * kIcdPi;          // DF311
    eph.tgd_s = c.S(10) * P2(-32);                                 // DF312 BGD(E1, E5a)
    if (inav) {
      eph.tgd2_s = c.S(10) * P2(-32);                              // DF313 BGD(E1, E5b)
      const int e5b_hs = static_cast<int>(c.U(2));                 // DF316
      const int e5b_dvs = static_cast<int>(c.U(1));                // DF317
      const int e1b_hs = static_cast<int>(c.U(2));                 // DF287
      const int e1b_dvs = static_cast<int>(c.U(1));                // DF288
      eph.health = static_cast<double>(e1b_dvs | (e1b_hs << 1) | (e5b_dvs << 6) | (e5b_hs << 7));
      eph.codes_on_l2 = static_cast<double>(kGalileoInavE1B | kGalileoInavE5b | kGalileoClockE5b);
    } else {
      const int e5a_hs = static_cast<int>(c.U(2));                 // DF314
      const int e5a_dvs = static_cast<int>(c.U(1));                // DF315
      eph.health = static_cast<double>((e5a_dvs << 3) | (e5a_hs << 4));
      eph.codes_on_l2 = static_cast<double>(kGalileoFnavE5a | kGalileoClockE5a);
    }
    if (prn < 1 || prn > 36) return Reject("1045/1046 satellite number 0 or above 36");
    // GST week 0 is GPS week 1024; the week is resolved near the stream's time (4096 weeks).
    eph.toe = GpsTime::FromWeekTow(gst_week + 1024, eph.toe_sow_s);
    if (std::abs(eph.toe - Near()) > 0.5 * static_cast<double>(kSecondsPerWeek)) {
      eph.toe = NearestWithTow(Near(), eph.toe_sow_s);  // a GST week roll-over (4096 weeks)
    }
    eph.toc = NearestWithTow(eph.toe, toc_s);
    eph.week = eph.toe.Week();
    eph.transmission_time_sow_s = eph.toe_sow_s;
    AddKepler(eph, inav ? "RTCM 1046" : "RTCM 1045");
  }

  // 1020 GLONASS (RTCM 10403.3 table 3.5-?): the string 1-5 contents in RTCM order.
  void DecodeGlonassEphemeris(const Frame& f) {
    binary::BitCursor c(f.payload);
    c.Skip(12);
    GlonassEphemeris eph;
    const int slot = static_cast<int>(c.U(6));                     // DF038
    eph.sat = SatId{Constellation::kGlonass, slot};
    eph.frequency_number = static_cast<int>(c.U(5)) - 7;           // DF040
    c.Skip(1 + 1 + 2);                                             // DF104, DF105, DF106
    const int tk_h = static_cast<int>(c.U(5)), tk_m = static_cast<int>(c.U(6));
    const int tk_30 = static_cast<int>(c.U(1));                    // DF107
    const int bn_msb = static_cast<int>(c.U(1));                   // DF108
    c.Skip(1);                                                     // DF109 P2
    const double tb_s = static_cast<double>(c.U(7)) * 900.0;       // DF110
    eph.vel_ecef_mps.x() = c.SM(24) * P2(-20) * 1e3;               // DF111
    eph.pos_ecef_m.x() = c.SM(27) * P2(-11) * 1e3;                 // DF112
    eph.acc_ecef_mps2.x() = c.SM(5) * P2(-30) * 1e3;               // DF113
    eph.vel_ecef_mps.y() = c.SM(24) * P2(-20) * 1e3;               // DF114
    eph.pos_ecef_m.y() = c.SM(27) * P2(-11) * 1e3;                 // DF115
    eph.acc_ecef_mps2.y() = c.SM(5) * P2(-30) * 1e3;               // DF116
    eph.vel_ecef_mps.z() = c.SM(24) * P2(-20) * 1e3;               // DF117
    eph.pos_ecef_m.z() = c.SM(27) * P2(-11) * 1e3;                 // DF118
    eph.acc_ecef_mps2.z() = c.SM(5) * P2(-30) * 1e3;               // DF119
    c.Skip(1);                                                     // DF120 P3
    eph.gamma_n = c.SM(11) * P2(-40);                              // DF121
    c.Skip(2);                                                     // DF122 P
    c.Skip(1);                                                     // DF123 ln (see below)
    eph.clock_bias_s = -c.SM(22) * P2(-30);                        // DF124: -tau_n
    c.Skip(5);                                                     // DF125 delta tau
    eph.age_days = static_cast<double>(c.U(5));                    // DF126 En
    // RINEX 3.04 table A10 holds the MSB of Bn as the health; the ln flag of GLONASS-M
    // (DF123, DF136) has no place there and is not used.
    eph.health = static_cast<double>(bn_msb);
    if (slot < 1 || slot > 24) return Reject("1020 satellite number 0 or above 24");
    if (eph.frequency_number < -7 || eph.frequency_number > 6) {
      return Reject("1020 frequency channel outside -7..+6");
    }
    // tb: 15-minute index of the Moscow day, the day nearest the stream time.
    const GlonassReferenceTimes times =
        GlonassTimesNear(Near(), tb_s, tk_h * 3600.0 + tk_m * 60.0 + tk_30 * 30.0);
    eph.toe = times.toe;
    eph.message_frame_time_s = times.message_frame_time_s;
    auto& list = log_.nav.glonass[eph.sat];
    for (const GlonassEphemeris& e : list) {
      if (e.toe == eph.toe && e.pos_ecef_m == eph.pos_ecef_m) {
        Count("RTCM 1020 (repeated)");
        return;
      }
    }
    list.push_back(eph);
    Count("RTCM 1020");
  }

  // 1005 / 1006 (table 3.5-?): the antenna reference point in ECEF (0.1 mm), 1006 its height.
  void DecodeStation(const Frame& f) {
    binary::BitCursor c(f.payload);
    c.Skip(12);
    station_id_ = static_cast<int>(c.U(12));  // DF003
    c.Skip(6 + 1 + 1 + 1 + 1);                // DF021 ITRF year, DF022-024, DF141
    const double x = c.S(38) * 1e-4;          // DF025
    c.Skip(1 + 1);                            // DF142, DF001
    const double y = c.S(38) * 1e-4;          // DF026
    c.Skip(2);                                // DF364
    const double z = c.S(38) * 1e-4;          // DF027
    double height = 0.0;
    if (f.number == 1006) height = static_cast<double>(c.U(16)) * 1e-4;  // DF028
    arp_ecef_ = Eigen::Vector3d(x, y, z);
    antenna_height_m_ = height;
    Count("RTCM " + std::to_string(f.number));
  }

  // 1033 (table 3.5-?): antenna descriptor and serial, receiver type, firmware and serial.
  void DecodeAntennaReceiver(const Frame& f) {
    binary::BitCursor c(f.payload);
    c.Skip(12 + 12);
    const auto text = [&c]() {
      const int n = static_cast<int>(c.U(8));
      std::string s;
      for (int i = 0; i < n && c.Has(8); ++i) {
        const auto ch = static_cast<char>(c.U(8));
        s += (ch >= 0x20 && ch < 0x7F) ? ch : '?';
      }
      return s;
    };
    antenna_type_ = text();                   // DF029/DF030
    c.Skip(8);                                // DF031 setup id
    antenna_serial_ = text();                 // DF032/DF033
    receiver_type_ = text();                  // DF227/DF228
    receiver_version_ = text();               // DF229/DF230
    receiver_serial_ = text();                // DF231/DF232
    if (c.overrun()) return Bad(f, "the text lengths run past the message: partly read");
    Count("RTCM 1033");
  }

  // 1230 GLONASS code-phase biases (table 3.5-?): DF421, DF422 mask of L1 C/A, L1 P, L2 C/A,
  // L2 P, one 16-bit bias (0.02 m) per set bit. A mask of 0 (no biases, 4 bytes) is valid.
  void DecodeGlonassBiases(const Frame& f) {
    binary::BitCursor c(f.payload);
    c.Skip(12 + 12 + 1 + 3);
    const auto mask = static_cast<unsigned>(c.U(4));
    static constexpr const char* kCodes[] = {"C1C", "C1P", "C2C", "C2P"};
    std::vector<std::pair<ObsCode, double>> biases;
    for (int i = 0; i < 4; ++i) {
      if (((mask >> (3 - i)) & 1u) == 0) continue;
      if (!c.Has(16)) return Bad(f, "fewer biases than the mask announces: skipped");
      biases.emplace_back(*ObsCode::Parse(kCodes[i]), c.S(16) * 0.02);
    }
    glonass_biases_ = biases;
    Count("RTCM 1230");
  }

  void Finish() {
    ObsHeader header;
    header.program = "canyon";
    header.comments.push_back("format: RTCM 3");
    if (!date_source_.empty()) header.comments.push_back("week from: " + date_source_);
    header.marker_name = station_id_ ? "STATION " + std::to_string(*station_id_) : "";
    header.receiver_type = receiver_type_;
    header.receiver_version = receiver_version_;
    header.receiver_number = receiver_serial_;
    header.antenna_type = antenna_type_;
    header.antenna_number = antenna_serial_;
    if (arp_ecef_) {
      // The marker under the antenna reference point; the height is the ARP above the marker.
      const Geodetic g = GeodeticFromEcef(*arp_ecef_);
      const Eigen::Vector3d up(std::cos(g.lat_rad) * std::cos(g.lon_rad),
                               std::cos(g.lat_rad) * std::sin(g.lon_rad), std::sin(g.lat_rad));
      header.approx_pos_ecef = *arp_ecef_ - antenna_height_m_ * up;
      header.antenna_delta_hen_m = Eigen::Vector3d(antenna_height_m_, 0.0, 0.0);
    }
    header.glonass_code_phase_bias_m = glonass_biases_;
    for (const auto& [slot, k] : glonass_k_) builder_.SetGlonassFrequency(slot, k);
    log_.obs = builder_.Build(header, options_.keep_quality ? &log_.quality : nullptr, log_.stats);
    log_.nav.program = "canyon";
    log_.nav.comments.push_back("format: RTCM 3");
    log_.nav.Normalize();
    if (beidou_gpst_chains_ > 0) {
      log_.stats.messages["BeiDou MSM epochs read as GPST"] = beidou_gpst_chains_;
    }
    diagnostics_.Finish();
  }

  std::span<const std::uint8_t> bytes_;
  const ReceiverReadOptions& options_;
  DiagnosticSink sink_;
  scan::LimitedDiagnostics diagnostics_;
  ReceiverLog log_;
  scan::GapTracker gaps_;
  std::vector<Frame> frames_;
  std::optional<GpsTime> reference_, last_time_, ubx_time_;
  std::string date_source_;
  std::map<int, int> glonass_k_;
  std::vector<DecodedMsm> chain_;
  std::map<std::tuple<SatId, char, char>, LockHistory> locks_;
  ObsBuilder builder_;
  std::size_t beidou_gpst_chains_ = 0;
  std::optional<int> station_id_;
  std::optional<Eigen::Vector3d> arp_ecef_;
  double antenna_height_m_ = 0.0;
  std::string antenna_type_, antenna_serial_, receiver_type_, receiver_version_, receiver_serial_;
  std::vector<std::pair<ObsCode, double>> glonass_biases_;
};

}  // namespace

LockTimeRange MsmLockTime(int indicator, bool extended) {
  if (!extended) {
    // Table 3.5-74: 0 -> [0, 32) ms, i -> [2^(i+4), 2^(i+5)) ms, 15 -> >= 524288 ms.
    if (indicator <= 0) return {0.0, 32.0};
    if (indicator >= 15) return {524288.0, -1.0};
    return {std::ldexp(1.0, indicator + 4), std::ldexp(1.0, indicator + 5)};
  }
  // Table 3.5-75: 0-63 in 1 ms steps; then 32 values per doubling of the step, from 64 ms.
  const auto min_of = [](int i) -> double {
    if (i < 64) return i;
    if (i > 704) return -1.0;
    const int k = (i - 64) / 32;
    return std::ldexp(1.0, k + 1) * (i - 64 - 32 * k) + 64.0 * std::ldexp(1.0, k);
  };
  if (indicator >= 704) return {min_of(704), -1.0};
  return {min_of(indicator), min_of(indicator + 1)};
}

Parsed<ReceiverLog> DecodeRtcm3(std::span<const std::uint8_t> bytes,
                                const std::string& name,
                                const ReceiverReadOptions& options) {
  return Rtcm3Decoder(bytes, name, options).Run();
}

}  // namespace canyon::gnss
