// u-blox UBX logs into ObsData, NavData and the receiver's fixes. The byte stream is cut into
// frames first (other protocols and bytes of no frame counted, bad and cut frames reported by
// byte offset), then the frames are decoded in order.
#include "canyon/gnss/ubx.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <vector>

#include "binary.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/nav_message.h"
#include "obs_builder.h"
#include "stream_scan.h"

namespace canyon::gnss {
namespace {

using binary::I1;
using binary::I2;
using binary::I4;
using binary::R4;
using binary::R8;
using binary::U1;
using binary::U2;
using binary::U4;

struct Frame {
  std::size_t offset = 0;
  std::uint8_t msg_class = 0, msg_id = 0;
  std::span<const std::uint8_t> payload;
};

constexpr std::uint8_t kNav = 0x01, kRxm = 0x02, kMon = 0x0A;

// ZED-F9P Interface Description, "Satellite numbering": gnssId and svId as a SatId.
std::optional<SatId> UbxSat(int gnss_id, int sv_id) {
  switch (gnss_id) {
    case 0:
      if (sv_id >= 1 && sv_id <= 32) return SatId{Constellation::kGps, sv_id};
      return std::nullopt;
    case 1:  // SBAS PRN 120-158; RINEX (and canyon) keep PRN - 100
      if (sv_id >= 120 && sv_id <= 158) return SatId{Constellation::kSbas, sv_id - 100};
      return std::nullopt;
    case 2:
      if (sv_id >= 1 && sv_id <= 36) return SatId{Constellation::kGalileo, sv_id};
      return std::nullopt;
    case 3:
      if (sv_id >= 1 && sv_id <= 63) return SatId{Constellation::kBeidou, sv_id};
      return std::nullopt;
    case 5:  // QZSS svId 1-10 are PRN 193-202, RINEX J01-J10
      if (sv_id >= 1 && sv_id <= 10) return SatId{Constellation::kQzss, sv_id};
      return std::nullopt;
    case 6:  // GLONASS slot 1-32; 255 = slot unknown
      if (sv_id >= 1 && sv_id <= 32) return SatId{Constellation::kGlonass, sv_id};
      return std::nullopt;
    case 7:
      if (sv_id >= 1 && sv_id <= 14) return SatId{Constellation::kIrnss, sv_id};
      return std::nullopt;
    default:  // 4 IMES
      return std::nullopt;
  }
}

// The legacy RXM-RAW / RXM-SFRB numbering (u-blox 6 Receiver Description): 1-32 GPS,
// 120-158 SBAS.
std::optional<SatId> LegacySat(int sv) {
  if (sv >= 1 && sv <= 32) return SatId{Constellation::kGps, sv};
  if (sv >= 120 && sv <= 158) return SatId{Constellation::kSbas, sv - 100};
  return std::nullopt;
}

// Per-signal carrier-lock history, for the loss-of-lock indicator.
struct LockState {
  GpsTime time;
  double lock_ms = 0.0;
  bool half_subtracted = false;
};

class UbxDecoder {
 public:
  UbxDecoder(std::span<const std::uint8_t> bytes, const std::string& name,
             const ReceiverReadOptions& options)
      : bytes_(bytes),
        options_(options),
        sink_(name, options.strict),
        diagnostics_(sink_, options.max_diagnostics_per_kind),
        gaps_(log_.stats, diagnostics_, "UBX") {}

  Parsed<ReceiverLog> Run() {
    log_.format = ReceiverFormat::kUbx;
    log_.stats.bytes = bytes_.size();
    Scan();
    FindReferenceTime();
    has_rawx_ = CountFrames(kRxm, 0x15) > 0;
    for (const Frame& f : frames_) Decode(f);
    Finish();
    return DecoderResult(std::move(log_), sink_);
  }

 private:
  std::size_t CountFrames(std::uint8_t c, std::uint8_t id) const {
    return static_cast<std::size_t>(std::count_if(frames_.begin(), frames_.end(), [&](const Frame& f) {
      return f.msg_class == c && f.msg_id == id;
    }));
  }

  // True when a whole UBX frame starts anywhere in [from, end): then a frame header whose end
  // lies beyond the input was no frame (its "length" was other bytes).
  bool WholeFrameAfter(std::size_t from) const {
    for (std::size_t i = from; i + 8 <= bytes_.size(); ++i) {
      if (scan::MatchUbx(bytes_, i).match == scan::Match::kFrame) return true;
    }
    return false;
  }

  // Cuts the stream into UBX frames; other protocols and bytes of no frame are counted.
  void Scan() {
    std::size_t pos = 0;
    while (pos < bytes_.size()) {
      const scan::Found ubx = scan::MatchUbx(bytes_, pos);
      if (ubx.match == scan::Match::kFrame) {
        gaps_.Flush();
        Frame f;
        f.offset = pos;
        f.msg_class = bytes_[pos + 2];
        f.msg_id = bytes_[pos + 3];
        f.payload = bytes_.subspan(pos + 6, ubx.length - 8);
        frames_.push_back(f);
        ++log_.stats.frames;
        pos += ubx.length;
        continue;
      }
      if (ubx.match == scan::Match::kBadCheck) {
        gaps_.Flush();
        ++log_.stats.bad_frames;
        diagnostics_.WarnAtByte("checksum",
                                static_cast<long long>(pos),
                                UbxMessageName(bytes_[pos + 2], bytes_[pos + 3]),
                                "UBX checksum does not match (" +
                                    std::to_string(ubx.length - 8) +
                                    "-byte payload): frame skipped");
        // The length may be the corrupted field: resynchronise after the sync characters
        // (the rest of a corrupted frame is then counted as bytes in no frame).
        log_.stats.skipped_bytes += 2;
        pos += 2;
        continue;
      }
      if (ubx.match == scan::Match::kTruncated && !WholeFrameAfter(pos + 1)) {
        gaps_.Flush();
        const std::size_t n = bytes_.size() - pos;
        log_.stats.truncated_bytes += n;
        diagnostics_.WarnAtByte("cut frame",
                                static_cast<long long>(pos),
                                n >= 4 ? UbxMessageName(bytes_[pos + 2], bytes_[pos + 3]) : "UBX",
                                "the input ends inside this frame (" + std::to_string(n) +
                                    " of its bytes present): read to the last whole frame");
        return;
      }
      // Other protocols a u-blox receiver interleaves: RTCM 3 output, NMEA, text headers.
      const scan::Found rtcm = scan::MatchRtcm3(bytes_, pos);
      if (rtcm.match == scan::Match::kFrame) {
        gaps_.Flush();
        gaps_.OtherProtocol(rtcm.length);
        ++log_.stats.not_decoded["RTCM 3 frame"];
        pos += rtcm.length;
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

  // The receiver time before the first epoch: for subframes that precede it.
  void FindReferenceTime() {
    for (const Frame& f : frames_) {
      if (f.msg_class == kRxm && f.msg_id == 0x15 && f.payload.size() >= 16) {
        const int week = U2(f.payload, 8);
        if (week > 0 && week <= kMaxLogWeek && U1(f.payload, 11) > 0) {
          reference_ = GpsTime::FromWeekTow(week, R8(f.payload, 0));
          return;
        }
      }
      if (f.msg_class == kRxm && f.msg_id == 0x10 && f.payload.size() >= 8) {
        const int week = I2(f.payload, 4);
        if (week > 0 && week <= kMaxLogWeek) {
          reference_ = GpsTime::FromWeekTow(week, I4(f.payload, 0) * 1e-3);
          return;
        }
      }
      if (f.msg_class == kNav && f.msg_id == 0x07) {
        if (const auto fix = DecodeUbxNavPvt(f.payload)) {
          reference_ = fix->time;
          return;
        }
      }
    }
  }

  void Count(const Frame& f) { ++log_.stats.messages[UbxMessageName(f.msg_class, f.msg_id)]; }

  void Reject(const std::string& reason) { ++log_.stats.rejected[reason]; }

  void Decode(const Frame& f) {
    if (f.msg_class == kRxm && f.msg_id == 0x15) return DecodeRawx(f);
    if (f.msg_class == kRxm && f.msg_id == 0x13) return DecodeSfrbx(f);
    if (f.msg_class == kRxm && f.msg_id == 0x10) return DecodeLegacyRaw(f);
    if (f.msg_class == kRxm && f.msg_id == 0x11) return DecodeLegacySfrb(f);
    if (f.msg_class == kNav && f.msg_id == 0x07) return DecodePvt(f);
    if (f.msg_class == kMon && f.msg_id == 0x04) return DecodeMonVer(f);
    ++log_.stats.not_decoded[UbxMessageName(f.msg_class, f.msg_id)];
  }

  void Bad(const Frame& f, const std::string& message) {
    diagnostics_.WarnAtByte(UbxMessageName(f.msg_class, f.msg_id) + " content",
                            static_cast<long long>(f.offset),
                            UbxMessageName(f.msg_class, f.msg_id),
                            message);
  }

  // The loss-of-lock indicator of a carrier phase (RINEX 3.04 5.3, bit 0) from the lock-time
  // counter: continuous tracking since the previous observation of the signal makes the
  // counter grow by at least the time between them (to 1 ms, until it saturates). Less means
  // the phase was re-acquired in between, even when the counter did not decrease.
  bool Slip(const SatId& sat, char band, char attribute, const GpsTime& t, double lock_ms,
            double saturation_ms, bool half_subtracted) {
    const auto key = std::make_tuple(sat, band, attribute);
    const auto it = locks_.find(key);
    // The first phase of a signal in the log starts a new ambiguity: flagged (RINEX 3.04 5.3
    // allows it; RTKLIB does the same), as is a lock time of 0.
    bool slip = lock_ms <= 0.0 || it == locks_.end();
    if (it != locks_.end()) {
      const LockState& prev = it->second;
      const double elapsed_ms = (t - prev.time) * 1e3;
      const double expected_ms = std::min(prev.lock_ms + elapsed_ms, saturation_ms);
      if (lock_ms + 1.0 < expected_ms) slip = true;
      // u-blox: subHalfCyc set means half a cycle was subtracted from the phase: when it
      // changes, the phase jumps by half a cycle.
      if (half_subtracted != prev.half_subtracted) slip = true;
    }
    locks_[key] = LockState{t, lock_ms, half_subtracted};
    return slip;
  }

  // UBX-RXM-RAWX (0x02 0x15), ZED-F9P Interface Description 5.15.3.
  void DecodeRawx(const Frame& f) {
    const auto p = f.payload;
    if (p.size() < 16) return Bad(f, "payload of " + std::to_string(p.size()) +
                                         " bytes, expected at least 16: frame skipped");
    const double rcv_tow_s = R8(p, 0);
    const int week = U2(p, 8);
    const int num_meas = U1(p, 11);
    if (p.size() != 16u + 32u * static_cast<unsigned>(num_meas)) {
      return Bad(f, "payload of " + std::to_string(p.size()) + " bytes for numMeas " +
                        std::to_string(num_meas) + ", expected " +
                        std::to_string(16 + 32 * num_meas) + ": frame skipped");
    }
    Count(f);
    if (num_meas == 0) return Reject("RXM-RAWX without measurements");
    if (week == 0 || week > kMaxLogWeek || !(rcv_tow_s >= 0.0 && rcv_tow_s < 604800.0)) {
      return Reject("RXM-RAWX without a valid week / time of week");
    }
    const GpsTime t = GpsTime::FromWeekTow(week, rcv_tow_s);
    last_time_ = t;
    for (int i = 0; i < num_meas; ++i) {
      const std::size_t m = 16 + 32 * static_cast<std::size_t>(i);
      const int gnss_id = U1(p, m + 20), sv_id = U1(p, m + 21), sig_id = U1(p, m + 22);
      const auto sat = UbxSat(gnss_id, sv_id);
      if (!sat) {
        Reject("RXM-RAWX measurement of an unknown satellite (gnssId " + std::to_string(gnss_id) +
               ")");
        continue;
      }
      const auto signal = UbxSignalToRinex(gnss_id, sig_id);
      if (!signal) {
        Reject("RXM-RAWX signal without a RINEX code (gnssId " + std::to_string(gnss_id) +
               ", sigId " + std::to_string(sig_id) + ")");
        continue;
      }
      const unsigned trk = U1(p, m + 30);
      const bool pr_valid = (trk & 0x1u) != 0;
      const bool cp_valid = (trk & 0x2u) != 0;
      const bool half_valid = (trk & 0x4u) != 0;
      const bool half_subtracted = (trk & 0x8u) != 0;
      const double lock_ms = U2(p, m + 24);
      SignalMeasurement s;
      s.sat = *sat;
      s.band = signal->band;
      s.attribute = signal->attribute;
      if (sat->constellation == Constellation::kGlonass) {
        const int freq_id = U1(p, m + 23);
        if (freq_id <= 13) log_builder_.SetGlonassFrequency(sat->prn, freq_id - 7);
      }
      const double pr_m = R8(p, m + 0), cp_cycles = R8(p, m + 8);
      const double doppler_hz = static_cast<double>(R4(p, m + 16));
      if (pr_valid && std::isfinite(pr_m) && pr_m > 0.0) s.pseudorange_m = pr_m;
      if (cp_valid && std::isfinite(cp_cycles) && cp_cycles != 0.0) {
        s.phase_cycles = cp_cycles;
        const bool slip = Slip(*sat, s.band, s.attribute, t, lock_ms, 64500.0, half_subtracted);
        s.phase_lli = static_cast<std::uint8_t>((slip ? 1 : 0) | (half_valid ? 0 : 2));
      } else {
        locks_.erase(std::make_tuple(*sat, s.band, s.attribute));
      }
      if (std::isfinite(doppler_hz)) s.doppler_hz = doppler_hz;
      const int cno = U1(p, m + 26);
      if (cno > 0) s.cn0_dbhz = cno;
      // The standard deviations (scalings of the message table).
      const unsigned pr_std = U1(p, m + 27) & 0x0Fu, cp_std = U1(p, m + 28) & 0x0Fu,
                     do_std = U1(p, m + 29) & 0x0Fu;
      s.quality.lock_time_s = lock_ms * 1e-3;
      s.quality.pseudorange_std_m = 0.01 * std::ldexp(1.0, static_cast<int>(pr_std));
      s.quality.phase_std_cycles = cp_std == 0x0F ? -1.0 : 0.004 * cp_std;
      s.quality.doppler_std_hz = 0.002 * std::ldexp(1.0, static_cast<int>(do_std));
      if (!s.pseudorange_m && !s.phase_cycles && !s.doppler_hz && !s.cn0_dbhz) continue;
      log_builder_.Add(t, s);
    }
  }

  // Legacy UBX-RXM-RAW (0x02 0x10), u-blox 6: GPS and SBAS L1 C/A. Read only when the log has
  // no RXM-RAWX.
  void DecodeLegacyRaw(const Frame& f) {
    const auto p = f.payload;
    if (p.size() < 8) return Bad(f, "payload shorter than 8 bytes: frame skipped");
    const int num_sv = U1(p, 6);
    if (p.size() != 8u + 24u * static_cast<unsigned>(num_sv)) {
      return Bad(f, "payload of " + std::to_string(p.size()) + " bytes for numSV " +
                        std::to_string(num_sv) + ": frame skipped");
    }
    Count(f);
    if (has_rawx_) return Reject("RXM-RAW in a log with RXM-RAWX");
    const int week = I2(p, 4);
    const double tow_s = I4(p, 0) * 1e-3;
    if (num_sv == 0) return Reject("RXM-RAW without measurements");
    if (week <= 0 || week > kMaxLogWeek || !(tow_s >= 0.0 && tow_s < 604800.0)) {
      return Reject("RXM-RAW without a valid week / time of week");
    }
    const GpsTime t = GpsTime::FromWeekTow(week, tow_s);
    last_time_ = t;
    legacy_previous_phase_ = std::move(legacy_current_phase_);
    legacy_current_phase_.clear();
    for (int i = 0; i < num_sv; ++i) {
      const std::size_t m = 8 + 24 * static_cast<std::size_t>(i);
      const auto sat = LegacySat(U1(p, m + 20));
      if (!sat) {
        Reject("RXM-RAW measurement of an unknown satellite");
        continue;
      }
      SignalMeasurement s;
      s.sat = *sat;
      const double cp = R8(p, m + 0), pr = R8(p, m + 8);
      const double doppler = static_cast<double>(R4(p, m + 16));
      const int mes_qi = I1(p, m + 21);
      const int cno = I1(p, m + 22);
      const int lli = U1(p, m + 23);
      // mesQI (u-blox 6 Receiver Description, RXM-RAW): >= 4 code and Doppler usable,
      // >= 5 carrier phase usable too; < 6 carrier lock possibly lost in the last interval.
      if (mes_qi >= 4 && pr > 0.0 && std::isfinite(pr)) s.pseudorange_m = pr;
      if (mes_qi >= 4 && std::isfinite(doppler)) s.doppler_hz = doppler;
      if (mes_qi >= 5 && cp != 0.0 && std::isfinite(cp)) {
        s.phase_cycles = cp;
        // The RINEX LLI the receiver gives; a phase after an epoch without one (or the first)
        // starts a new ambiguity, flagged as in RAWX.
        const bool new_phase = !legacy_previous_phase_.count(*sat);
        legacy_current_phase_.insert(*sat);
        s.phase_lli = static_cast<std::uint8_t>((lli & 0x3) | (new_phase ? 1 : 0));
      }
      if (cno > 0) s.cn0_dbhz = cno;
      if (!s.pseudorange_m && !s.phase_cycles && !s.doppler_hz) {
        Reject("RXM-RAW measurement with mesQI below 4");
        continue;
      }
      log_builder_.Add(t, s);
    }
  }

  GpsTime NearTime() const { return last_time_ ? *last_time_ : *reference_; }

  void CountNav(const Frame& f, const std::string& system, NavMessageStatus status) {
    switch (status) {
      case NavMessageStatus::kParityError:
        ++log_.stats.rejected[system + " subframe: parity / CRC failed"];
        diagnostics_.WarnAtByte(system + " parity",
                                static_cast<long long>(f.offset),
                                UbxMessageName(f.msg_class, f.msg_id),
                                system + " navigation data: parity / CRC check failed: skipped");
        return;
      case NavMessageStatus::kMalformed:
        ++log_.stats.rejected[system + " subframe: malformed"];
        diagnostics_.WarnAtByte(system + " malformed",
                                static_cast<long long>(f.offset),
                                UbxMessageName(f.msg_class, f.msg_id),
                                system + " navigation data: no preamble / bad page: skipped");
        return;
      case NavMessageStatus::kEphemeris:
        ++log_.stats.messages[system + " ephemeris"];
        return;
      default:
        return;
    }
  }

  // UBX-RXM-SFRBX (0x02 0x13): the words of one subframe / page / string as the receiver got
  // them (M8 Receiver Description, "Broadcast navigation data").
  void DecodeSfrbx(const Frame& f) {
    const auto p = f.payload;
    if (p.size() < 8) return Bad(f, "payload shorter than 8 bytes: frame skipped");
    const int gnss_id = U1(p, 0), sv_id = U1(p, 1), sig_id = U1(p, 2), freq_id = U1(p, 3);
    const int num_words = U1(p, 4);
    if (p.size() != 8u + 4u * static_cast<unsigned>(num_words)) {
      return Bad(f, "payload of " + std::to_string(p.size()) + " bytes for numWords " +
                        std::to_string(num_words) + ": frame skipped");
    }
    Count(f);
    const auto sat = UbxSat(gnss_id, sv_id);
    if (!sat) return Reject("RXM-SFRBX of an unknown satellite");
    if (!reference_) return Reject("RXM-SFRBX before any receiver time");
    std::array<std::uint32_t, 10> w{};
    for (int i = 0; i < std::min(num_words, 10); ++i) w[i] = U4(p, 8 + 4 * static_cast<std::size_t>(i));
    const GpsTime near = NearTime();
    switch (sat->constellation) {
      case Constellation::kGps:
      case Constellation::kQzss:
        // L1 C/A LNAV: 10 words of 30 bits in bits 29..0, D29*/D30* in bits 31..30. Other
        // signals (L2C CNAV, L5) are not decoded.
        if (sig_id != 0 || num_words != 10) return Reject("RXM-SFRBX GPS/QZSS other than L1 C/A LNAV");
        return CountNav(f, sat->constellation == Constellation::kGps ? "GPS LNAV" : "QZSS LNAV",
                        nav_.AddLnavSubframe(*sat, std::span<const std::uint32_t, 10>(w), near,
                                             log_.nav));
      case Constellation::kGalileo: {
        // I/NAV on E1-B (sigId 1) or E5b-I (sigId 5): 8 words, even then odd page part, 120 bits
        // each in the first 120 bits of words 0-3 and 4-7. F/NAV (E5a) is not decoded.
        if ((sig_id != 1 && sig_id != 5) || num_words != 8) {
          return Reject("RXM-SFRBX Galileo other than I/NAV");
        }
        binary::BitWriter<30> pages;
        for (int part = 0; part < 2; ++part) {
          binary::BitWriter<16> raw;
          for (int i = 0; i < 4; ++i) raw.Put(w[static_cast<std::size_t>(4 * part + i)], 32);
          const binary::BitReader r(raw.bytes());
          pages.Put(r.Unsigned(0, 60), 60);
          pages.Put(r.Unsigned(60, 60), 60);
        }
        return CountNav(f, "Galileo I/NAV",
                        nav_.AddInavPagePair(*sat, std::span<const std::uint8_t, 30>(pages.bytes()),
                                             sig_id == 5, near, log_.nav));
      }
      case Constellation::kBeidou:
        // B1I D1/D2 (sigId 0, 1): 10 words of 30 bits, de-interleaved, BCH parity in place.
        if (sig_id > 1 || num_words != 10) return Reject("RXM-SFRBX BeiDou other than B1I D1/D2");
        return CountNav(f, "BeiDou D1/D2",
                        nav_.AddBeidouSubframe(*sat, std::span<const std::uint32_t, 10>(w), near,
                                               log_.nav));
      case Constellation::kGlonass: {
        // L1OF/L2OF strings: 85 bits from bit 31 of word 0, words 0-2; word 3 holds the
        // superframe (bits 31-16) and frame (15-0) numbers.
        if (num_words != 4) return Reject("RXM-SFRBX GLONASS of other than 4 words");
        if (freq_id > 13) return Reject("RXM-SFRBX GLONASS without a frequency number");
        binary::BitWriter<12> raw;
        for (int i = 0; i < 3; ++i) raw.Put(w[static_cast<std::size_t>(i)], 32);
        const binary::BitReader r(raw.bytes());
        binary::BitWriter<11> string85;
        string85.Put(r.Unsigned(0, 45), 45);
        string85.Put(r.Unsigned(45, 40), 40);
        std::array<std::uint8_t, 11> s{};
        std::copy(string85.bytes().begin(), string85.bytes().end(), s.begin());
        log_builder_.SetGlonassFrequency(sat->prn, freq_id - 7);
        return CountNav(f, "GLONASS",
                        nav_.AddGlonassString(*sat, s, freq_id - 7, w[3], near, log_.nav));
      }
      default:
        return Reject("RXM-SFRBX of SBAS / NavIC (not decoded)");
    }
  }

  // Legacy UBX-RXM-SFRB (0x02 0x11), u-blox 6: GPS subframes already parity-checked, 24 data
  // bits per word in bits 23..0. The parity is put back (D29* = D30* = 0) for the LNAV decoder.
  void DecodeLegacySfrb(const Frame& f) {
    const auto p = f.payload;
    if (p.size() != 42) return Bad(f, "payload of " + std::to_string(p.size()) +
                                          " bytes, expected 42: frame skipped");
    Count(f);
    const auto sat = LegacySat(U1(p, 1));
    if (!sat) return Reject("RXM-SFRB of an unknown satellite");
    if (sat->constellation != Constellation::kGps) return Reject("RXM-SFRB SBAS (not decoded)");
    if (!reference_) return Reject("RXM-SFRB before any receiver time");
    std::array<std::uint32_t, 10> w{};
    for (std::size_t i = 0; i < 10; ++i) {
      const std::uint32_t data = U4(p, 2 + 4 * i) & 0xFFFFFFu;
      w[i] = GpsWordWithParity(data);
    }
    CountNav(f, "GPS LNAV",
             nav_.AddLnavSubframe(*sat, std::span<const std::uint32_t, 10>(w), NearTime(), log_.nav));
  }

  void DecodePvt(const Frame& f) {
    if (f.payload.size() < 84) return Bad(f, "payload shorter than 84 bytes: frame skipped");
    Count(f);
    const auto fix = DecodeUbxNavPvt(f.payload);
    if (!fix) return Reject("NAV-PVT without a valid date and time");
    log_.fixes.push_back(*fix);
  }

  // UBX-MON-VER (0x0A 0x04): software and hardware versions, extensions such as "MOD=ZED-F9P".
  void DecodeMonVer(const Frame& f) {
    const auto p = f.payload;
    if (p.size() < 40) return Bad(f, "payload shorter than 40 bytes: frame skipped");
    Count(f);
    const auto text = [&p](std::size_t at, std::size_t n) {
      std::string s;
      for (std::size_t i = at; i < at + n && i < p.size() && p[i] != 0; ++i) {
        s += static_cast<char>(p[i] >= 0x20 && p[i] < 0x7F ? p[i] : '?');
      }
      return s;
    };
    receiver_version_ = text(0, 30);
    for (std::size_t at = 40; at + 30 <= p.size(); at += 30) {
      const std::string ext = text(at, 30);
      if (ext.rfind("MOD=", 0) == 0) receiver_type_ = ext.substr(4);
      if (ext.rfind("FWVER=", 0) == 0) receiver_version_ = ext.substr(6);
    }
  }

  void Finish() {
    ObsHeader header;
    header.program = "canyon";
    header.comments.push_back("format: u-blox UBX");
    header.receiver_type = receiver_type_.empty() ? "u-blox" : "u-blox " + receiver_type_;
    header.receiver_version = receiver_version_;
    for (const ReceiverFix& fix : log_.fixes) {
      if (fix.valid && fix.fix_type >= 3) {
        header.approx_pos_ecef = fix.pos_ecef;
        break;
      }
    }
    log_.obs = log_builder_.Build(header, options_.keep_quality ? &log_.quality : nullptr,
                                  log_.stats);
    log_.nav.program = "canyon";
    log_.nav.comments.push_back("format: u-blox UBX (RXM-SFRBX)");
    log_.nav.Normalize();
    diagnostics_.Finish();
  }

  std::span<const std::uint8_t> bytes_;
  const ReceiverReadOptions& options_;
  DiagnosticSink sink_;
  scan::LimitedDiagnostics diagnostics_;
  ReceiverLog log_;
  scan::GapTracker gaps_;
  std::vector<Frame> frames_;
  std::optional<GpsTime> reference_, last_time_;
  bool has_rawx_ = false;
  ObsBuilder log_builder_;
  BroadcastNavDecoder nav_;
  std::map<std::tuple<SatId, char, char>, LockState> locks_;
  std::set<SatId> legacy_previous_phase_, legacy_current_phase_;
  std::string receiver_type_, receiver_version_;
};

}  // namespace

std::string UbxMessageName(std::uint8_t msg_class, std::uint8_t msg_id) {
  struct Name {
    std::uint8_t c, id;
    const char* name;
  };
  static constexpr Name kNames[] = {
      {0x01, 0x01, "NAV-POSECEF"}, {0x01, 0x02, "NAV-POSLLH"},   {0x01, 0x03, "NAV-STATUS"},
      {0x01, 0x04, "NAV-DOP"},     {0x01, 0x07, "NAV-PVT"},      {0x01, 0x09, "NAV-ODO"},
      {0x01, 0x11, "NAV-VELECEF"}, {0x01, 0x12, "NAV-VELNED"},   {0x01, 0x13, "NAV-HPPOSECEF"},
      {0x01, 0x14, "NAV-HPPOSLLH"}, {0x01, 0x20, "NAV-TIMEGPS"}, {0x01, 0x21, "NAV-TIMEUTC"},
      {0x01, 0x22, "NAV-CLOCK"},   {0x01, 0x23, "NAV-TIMEGLO"},  {0x01, 0x24, "NAV-TIMEBDS"},
      {0x01, 0x25, "NAV-TIMEGAL"}, {0x01, 0x26, "NAV-TIMELS"},   {0x01, 0x30, "NAV-SVINFO"},
      {0x01, 0x32, "NAV-SBAS"},    {0x01, 0x34, "NAV-ORB"},      {0x01, 0x35, "NAV-SAT"},
      {0x01, 0x36, "NAV-COV"},     {0x01, 0x39, "NAV-GEOFENCE"}, {0x01, 0x3B, "NAV-SVIN"},
      {0x01, 0x3C, "NAV-RELPOSNED"}, {0x01, 0x43, "NAV-SIG"},    {0x01, 0x61, "NAV-EOE"},
      {0x02, 0x10, "RXM-RAW"},     {0x02, 0x11, "RXM-SFRB"},     {0x02, 0x13, "RXM-SFRBX"},
      {0x02, 0x14, "RXM-MEASX"},   {0x02, 0x15, "RXM-RAWX"},     {0x02, 0x20, "RXM-SVSI"},
      {0x02, 0x32, "RXM-RTCM"},    {0x02, 0x59, "RXM-RLM"},      {0x02, 0x72, "RXM-COR"},
      {0x05, 0x00, "ACK-NAK"},     {0x05, 0x01, "ACK-ACK"},      {0x06, 0x8A, "CFG-VALSET"},
      {0x06, 0x8B, "CFG-VALGET"},  {0x0A, 0x02, "MON-IO"},       {0x0A, 0x04, "MON-VER"},
      {0x0A, 0x06, "MON-MSGPP"},   {0x0A, 0x07, "MON-RXBUF"},    {0x0A, 0x08, "MON-TXBUF"},
      {0x0A, 0x09, "MON-HW"},      {0x0A, 0x0B, "MON-HW2"},      {0x0A, 0x28, "MON-GNSS"},
      {0x0A, 0x31, "MON-SPAN"},    {0x0A, 0x36, "MON-COMMS"},    {0x0A, 0x37, "MON-HW3"},
      {0x0A, 0x38, "MON-RF"},      {0x0D, 0x01, "TIM-TP"},       {0x0D, 0x03, "TIM-TM2"},
      {0x10, 0x02, "ESF-MEAS"},    {0x10, 0x10, "ESF-STATUS"},   {0x27, 0x03, "SEC-UNIQID"},
  };
  for (const Name& n : kNames) {
    if (n.c == msg_class && n.id == msg_id) return n.name;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "UBX 0x%02X-0x%02X", msg_class, msg_id);
  return buf;
}

std::optional<RinexSignal> UbxSignalToRinex(int gnss_id, int sig_id) {
  switch (gnss_id) {
    case 0:  // GPS: L1C/A, L2 CL, L2 CM, L5 I, L5 Q
      switch (sig_id) {
        case 0: return RinexSignal{'1', 'C'};
        case 3: return RinexSignal{'2', 'L'};
        case 4: return RinexSignal{'2', 'S'};
        case 6: return RinexSignal{'5', 'I'};
        case 7: return RinexSignal{'5', 'Q'};
        default: return std::nullopt;
      }
    case 1:  // SBAS L1C/A
      return sig_id == 0 ? std::optional<RinexSignal>(RinexSignal{'1', 'C'}) : std::nullopt;
    case 2:  // Galileo: E1 C, E1 B, E5 aI, E5 aQ, E5 bI, E5 bQ, E6 B, E6 C, E6 A
      switch (sig_id) {
        case 0: return RinexSignal{'1', 'C'};
        case 1: return RinexSignal{'1', 'B'};
        case 3: return RinexSignal{'5', 'I'};
        case 4: return RinexSignal{'5', 'Q'};
        case 5: return RinexSignal{'7', 'I'};
        case 6: return RinexSignal{'7', 'Q'};
        case 8: return RinexSignal{'6', 'B'};
        case 9: return RinexSignal{'6', 'C'};
        case 10: return RinexSignal{'6', 'A'};
        default: return std::nullopt;
      }
    case 3:  // BeiDou: B1I D1/D2 (RINEX 3.04 band 2), B2I D1/D2 (7), B3I (6), B1C, B2a
      switch (sig_id) {
        case 0:
        case 1: return RinexSignal{'2', 'I'};
        case 2:
        case 3: return RinexSignal{'7', 'I'};
        case 4:
        case 10: return RinexSignal{'6', 'I'};
        case 5: return RinexSignal{'1', 'P'};
        case 6: return RinexSignal{'1', 'D'};
        case 7: return RinexSignal{'5', 'P'};
        case 8: return RinexSignal{'5', 'D'};
        default: return std::nullopt;
      }
    case 5:  // QZSS: L1C/A, L1S, L2 CM, L2 CL, L5 I, L5 Q
      switch (sig_id) {
        case 0: return RinexSignal{'1', 'C'};
        case 1: return RinexSignal{'1', 'Z'};
        case 4: return RinexSignal{'2', 'S'};
        case 5: return RinexSignal{'2', 'L'};
        case 8: return RinexSignal{'5', 'I'};
        case 9: return RinexSignal{'5', 'Q'};
        default: return std::nullopt;
      }
    case 6:  // GLONASS: L1 OF, L2 OF
      if (sig_id == 0) return RinexSignal{'1', 'C'};
      if (sig_id == 2) return RinexSignal{'2', 'C'};
      return std::nullopt;
    case 7:  // NavIC L5 A
      return sig_id == 0 ? std::optional<RinexSignal>(RinexSignal{'5', 'A'}) : std::nullopt;
    default:
      return std::nullopt;
  }
}

std::optional<ReceiverFix> DecodeUbxNavPvt(std::span<const std::uint8_t> p) {
  // UBX-NAV-PVT (0x01 0x07): iTOW U4 ms, year U2, month, day, hour, min, sec U1, valid X1,
  // tAcc U4, nano I4, fixType U1, flags X1, flags2 X1, numSV U1, lon, lat I4 1e-7 deg, height,
  // hMSL I4 mm, hAcc, vAcc U4 mm, ...
  if (p.size() < 84) return std::nullopt;
  const unsigned valid = U1(p, 11);
  if ((valid & 0x3u) != 0x3u) return std::nullopt;  // validDate and validTime
  CivilTime utc;
  utc.year = U2(p, 4);
  if (utc.year < 1980 || utc.year > 2150) return std::nullopt;  // a corrupted date: no time
  utc.month = U1(p, 6);
  utc.day = U1(p, 7);
  utc.hour = U1(p, 8);
  utc.minute = U1(p, 9);
  const int sec = U1(p, 10);
  if (sec > 60) return std::nullopt;
  utc.second_ns = static_cast<std::int64_t>(sec) * kNsPerSecond;
  if (!IsValid(utc)) return std::nullopt;
  ReceiverFix fix;
  // The UTC date gives the week; iTOW the GPS time of week of the solution.
  const GpsTime approx = GpsTimeFromCivil(utc, TimeSystem::kUtc);
  fix.time = NearestWithTow(approx, U4(p, 0) * 1e-3);
  fix.fix_type = U1(p, 20);
  const bool fix_ok = (U1(p, 21) & 0x1u) != 0;
  fix.valid = fix_ok && fix.fix_type >= 2 && fix.fix_type <= 4;
  fix.num_sats = U1(p, 23);
  fix.lon_deg = I4(p, 24) * 1e-7;
  fix.lat_deg = I4(p, 28) * 1e-7;
  fix.height_m = I4(p, 32) * 1e-3;
  fix.horizontal_accuracy_m = U4(p, 40) * 1e-3;
  fix.vertical_accuracy_m = U4(p, 44) * 1e-3;
  fix.pos_ecef = EcefFromGeodetic(Geodetic{fix.lat_deg * kDegToRad, fix.lon_deg * kDegToRad,
                                           fix.height_m});
  fix.source = "UBX-NAV-PVT";
  return fix;
}

Parsed<ReceiverLog> DecodeUbx(std::span<const std::uint8_t> bytes,
                              const std::string& name,
                              const ReceiverReadOptions& options) {
  return UbxDecoder(bytes, name, options).Run();
}

}  // namespace canyon::gnss
