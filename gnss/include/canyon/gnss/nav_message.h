// Broadcast navigation messages as receivers pass them on (u-blox RXM-SFRBX, RXM-SFRB): GPS and
// QZSS LNAV subframes, Galileo I/NAV page pairs, BeiDou D1/D2 subframes and GLONASS strings,
// each checked (parity, CRC-24Q, BCH, Hamming) and assembled per satellite into the ephemerides,
// ionosphere and time parameters of NavData (ephemeris.h), the same values a RINEX navigation
// file of the same day carries.
//
// References, per message:
//   GPS LNAV        IS-GPS-200N 20.3.2 (subframes), 20.3.3 (contents), 20.3.5 (parity, table 20-XIV)
//   QZSS LNAV       IS-QZSS-PNT-005 (the GPS layout)
//   Galileo I/NAV   Galileo OS SIS ICD 2.0 4.3.2 (page layout, CRC), 4.3.5 (word types 0-6)
//   BeiDou D1, D2   BDS-SIS-ICD-B1I 3.0 5.1.3 (BCH(15,11)), 5.2 (D1), 5.3 (D2)
//   GLONASS         GLONASS ICD 5.1 4.4 (strings 1-5), 4.7 (Hamming code)
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "canyon/gnss/ephemeris.h"
#include "canyon/gnss/sat_id.h"
#include "canyon/gnss/time.h"

namespace canyon::gnss {

// What became of one message piece.
enum class NavMessageStatus {
  kStored,          // checked and kept until its set is complete
  kEphemeris,       // completed an ephemeris that was added to the NavData
  kDuplicate,       // completed an ephemeris the NavData already holds
  kParameters,      // ionosphere / time-system parameters updated
  kIgnored,         // checked, but a kind of page this decoder does not use (almanac, ...)
  kParityError,     // parity / CRC / BCH / Hamming check failed: dropped
  kMalformed,       // wrong preamble, subframe id, page type or length: dropped
  kInconsistent,    // a set whose pieces do not belong together (issue of data differs): waits
};
const char* ToString(NavMessageStatus status);

// The nominal URA (m) of a URA index (IS-GPS-200N 20.3.3.3.1.3, the value RINEX files hold;
// BeiDou's URAI uses the same table, BDS-SIS-ICD-B1I 5.2.4.5).
double UraNominal_m(int index);
// Galileo SISA index to metres (OS SIS ICD 2.0 5.1.12); -1 for "no accuracy prediction".
double SisaMeters(int index);

// IS-GPS-200N table 20-XIV: the six parity bits of a 30-bit word (bits 29..0, D1 first) given
// D29* and D30* of the previous word; true when they match bits 5..0.
bool GpsWordParityOk(std::uint32_t word30, unsigned d29_star, unsigned d30_star);
// The 30-bit word (data in bits 29..6, parity in 5..0) of 24 source data bits with the parity of
// table 20-XIV for D29* = D30* = 0: for receivers that pass on parity-checked data bits only.
std::uint32_t GpsWordWithParity(std::uint32_t data24);
// BDS-SIS-ICD-B1I 5.1.3: BCH(15,11,1), generator x^4 + x + 1, of a 15-bit code word.
bool BeidouBch15Ok(std::uint32_t code15);
// The BCH check of one BeiDou 30-bit word, de-interleaved (word 1: 15 plain bits, then 11
// information + 4 parity bits; words 2-10: 11 + 11 information, 4 + 4 parity bits).
bool BeidouWordOk(std::uint32_t word30, bool first_word);
// GLONASS ICD 5.1 4.7: the Hamming code of a string (85 bits, bit 85 first, MSB of byte 0).
bool GlonassStringOk(std::span<const std::uint8_t, 11> string85);

// The instant whose time of day (s, on the count of `near`'s scale) is tod_s, nearest `near`:
// for fields that carry only a time of day (GLONASS tb, tk, MSM epochs).
GpsTime NearestWithTimeOfDay(const GpsTime& near, double tod_s);

// A GLONASS ephemeris's times from tb and tk (seconds of the Moscow day, UTC(SU) + 3 h) received
// near `near` (GPST): toe in GPST, tk as seconds of the UTC week as RINEX 3.04 holds it.
struct GlonassReferenceTimes {
  GpsTime toe;
  double message_frame_time_s = 0.0;
};
GlonassReferenceTimes GlonassTimesNear(const GpsTime& near, double tb_s, double tk_s);

// Per-satellite assembly of the broadcast messages into `nav`. `near` is a GPST instant within
// a few days of the message (the receiver's time): it resolves the week of fields that carry a
// week modulo 1024 (GPS) or only a time of day (GLONASS).
class BroadcastNavDecoder {
 public:
  // GPS or QZSS LNAV: one subframe of ten 30-bit words, each in bits 29..0 (D1 in bit 29) with
  // D29* and D30* of the previous word in bits 31 and 30 (the u-blox RXM-SFRBX layout, u-blox ZED-
  // F9P Interface Description UBX-RXM-SFRBX; M8 Receiver Description "Broadcast navigation data").
  NavMessageStatus AddLnavSubframe(const SatId& sat,
                                   std::span<const std::uint32_t, 10> words,
                                   const GpsTime& near,
                                   NavData& nav);
  // Galileo I/NAV: a nominal page pair, the even and the odd part of 120 bits each, MSB first
  // (bytes 0-14 even, 15-29 odd). `e5b` says the pair came on E5b-I rather than E1-B.
  NavMessageStatus AddInavPagePair(const SatId& sat,
                                   std::span<const std::uint8_t, 30> pages,
                                   bool e5b,
                                   const GpsTime& near,
                                   NavData& nav);
  // BeiDou D1 (PRN 6-58) or D2 (GEO, PRN 1-5 and 59-63): one subframe of ten 30-bit words in
  // bits 29..0, de-interleaved with their BCH parity (the u-blox layout).
  NavMessageStatus AddBeidouSubframe(const SatId& sat,
                                     std::span<const std::uint32_t, 10> words,
                                     const GpsTime& near,
                                     NavData& nav);
  // GLONASS: one string of 85 bits (bit 85 first), the frequency number k (-7..+6) of the
  // satellite and a key that is equal for the strings of one frame (u-blox: superframe and
  // frame number).
  NavMessageStatus AddGlonassString(const SatId& sat,
                                    std::span<const std::uint8_t, 11> string85,
                                    int frequency_number,
                                    std::uint32_t frame_key,
                                    const GpsTime& near,
                                    NavData& nav);

 private:
  struct LnavSet {
    std::array<std::array<std::uint8_t, 38>, 3> subframes{};  // 300 bits each, parity kept
    std::array<bool, 3> have{};
  };
  struct InavSet {
    std::array<std::array<std::uint8_t, 16>, 6> words{};  // 128-bit data words of types 0-5
    std::array<bool, 6> have{};
  };
  struct BeidouSet {
    std::array<std::array<std::uint8_t, 38>, 3> d1{};   // D1 subframes 1-3
    std::array<bool, 3> have_d1{};
    std::array<std::array<std::uint8_t, 38>, 10> d2{};  // D2 subframe 1, pages 1-10
    std::array<bool, 10> have_d2{};
  };
  struct GlonassSet {
    std::uint32_t frame_key = 0;
    std::array<std::array<std::uint8_t, 11>, 5> strings{};
    std::array<bool, 5> have{};
  };

  NavMessageStatus AddKepler(KeplerEphemeris eph, NavData& nav);
  NavMessageStatus FinishLnav(const SatId& sat, LnavSet& set, const GpsTime& near, NavData& nav);
  NavMessageStatus FinishInav(const SatId& sat, InavSet& set, bool e5b, const GpsTime& near,
                              NavData& nav);
  NavMessageStatus FinishBeidouD1(const SatId& sat, BeidouSet& set, const GpsTime& near,
                                  NavData& nav);
  NavMessageStatus FinishBeidouD2(const SatId& sat, BeidouSet& set, const GpsTime& near,
                                  NavData& nav);
  NavMessageStatus FinishGlonass(const SatId& sat, GlonassSet& set, int frequency_number,
                                 const GpsTime& near, NavData& nav);

  std::map<SatId, LnavSet> lnav_;
  std::map<SatId, InavSet> inav_;
  std::map<SatId, BeidouSet> beidou_;
  std::map<SatId, GlonassSet> glonass_;
};

}  // namespace canyon::gnss
