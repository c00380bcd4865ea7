// Broadcast navigation messages into NavData. Every field is read at the bit numbers of its
// interface document, counted from 1 at the first transmitted bit of the subframe (GPS, BeiDou:
// 300 bits with the parity bits in place), of the data word (Galileo I/NAV, 128 bits) or from
// 85 down to 1 (GLONASS strings), so that each line can be checked against the ICD's figure.
#include "canyon/gnss/nav_message.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>

#include "binary.h"

namespace canyon::gnss {
namespace {

// Semicircles to radians with the value of pi that IS-GPS-200 20.3.3.4.3 (and the Galileo and
// BeiDou ICDs) prescribe; RINEX files hold the products, so the same value reproduces them.
constexpr double kIcdPi = 3.1415926535898;

constexpr double P2(int n) { return std::ldexp(1.0, n); }

// A field of up to three parts, each (first bit, length) in 1-based ICD numbering, read MSB
// part first, as unsigned or two's complement.
struct Part {
  int first_bit;  // 1-based
  int length;
};

std::uint64_t GetU(const binary::BitReader& r, std::initializer_list<Part> parts) {
  std::uint64_t v = 0;
  for (const Part& p : parts) {
    v = (v << p.length) | r.Unsigned(static_cast<std::size_t>(p.first_bit - 1), p.length);
  }
  return v;
}
std::int64_t GetS(const binary::BitReader& r, std::initializer_list<Part> parts) {
  int total = 0;
  for (const Part& p : parts) total += p.length;
  const std::uint64_t u = GetU(r, parts);
  const std::uint64_t sign = std::uint64_t{1} << (total - 1);
  return static_cast<std::int64_t>(u ^ sign) - static_cast<std::int64_t>(sign);
}
// A signed field assembled from two parts kept in different pages (BeiDou D2).
std::int64_t SignExtend(std::uint64_t u, int total) {
  const std::uint64_t sign = std::uint64_t{1} << (total - 1);
  return static_cast<std::int64_t>(u ^ sign) - static_cast<std::int64_t>(sign);
}

// The 30-bit words of a subframe packed into 300 bits (38 bytes), MSB first.
std::array<std::uint8_t, 38> PackWords30(std::span<const std::uint32_t, 10> words30) {
  binary::BitWriter<38> w;
  for (const std::uint32_t word : words30) w.Put(word & 0x3FFFFFFFu, 30);
  return w.bytes();
}

// The instant with seconds of week `sow_s` nearest `near`, in the scale whose week starts
// `offset_s` seconds after the GPS week (BeiDou: +14 s, the BDT week starts at 00:00:14 GPST).
GpsTime NearestSow(const GpsTime& near, double sow_s, double offset_s = 0.0) {
  return NearestWithTow(near - offset_s, sow_s) + offset_s;
}


// A BeiDou ephemeris's reference times from its BDT week and seconds (BDT = GPST - 14 s,
// time.h): toe on the week the message gives unless that is more than half a week from the
// reception (a week number not yet rolled over), toc nearest toe, the transmission time of
// subframe 1 as the SOW it carries.
void SetBeidouTimes(int week, double toc_s, unsigned sow1, const GpsTime& near,
                    KeplerEphemeris& eph) {
  const double bdt_offset_s = -static_cast<double>(kBdtMinusGpst_s);
  eph.week = week;
  eph.toe = GpsTimeFromBdsWeekSow(week, eph.toe_sow_s);
  if (std::abs(eph.toe - near) > 0.5 * kSecondsPerWeek) {
    eph.toe = NearestSow(near, eph.toe_sow_s, bdt_offset_s);
    eph.week = BdsWeek(eph.toe);
  }
  eph.toc = NearestSow(eph.toe, toc_s, bdt_offset_s);
  eph.transmission_time_sow_s = static_cast<double>(sow1);
}

}  // namespace

double UraNominal_m(int index) {
  // IS-GPS-200N 20.3.3.3.1.3: X = 2^(1 + N/2) for N <= 6, 2^(N - 2) for 6 < N < 15; N = 15
  // (no accuracy prediction) as 2^13.
  index = std::clamp(index, 0, 15);
  if (index <= 6) return std::pow(2.0, 1.0 + 0.5 * index);
  return std::ldexp(1.0, index - 2);
}

double SisaMeters(int index) {
  // Galileo OS SIS ICD 2.0 5.1.12: 0-49 in 1 cm steps, 50-74 in 2 cm from 0.5 m, 75-99 in 4 cm
  // from 1 m, 100-125 in 16 cm from 2 m; 126-254 spare and 255 (no accuracy prediction) as -1.
  if (index <= 49) return index * 0.01;
  if (index <= 74) return 0.5 + (index - 50) * 0.02;
  if (index <= 99) return 1.0 + (index - 75) * 0.04;
  if (index <= 125) return 2.0 + (index - 100) * 0.16;
  return -1.0;
}

const char* ToString(NavMessageStatus status) {
  switch (status) {
    case NavMessageStatus::kStored:
      return "stored";
    case NavMessageStatus::kEphemeris:
      return "ephemeris";
    case NavMessageStatus::kDuplicate:
      return "duplicate";
    case NavMessageStatus::kParameters:
      return "parameters";
    case NavMessageStatus::kIgnored:
      return "ignored";
    case NavMessageStatus::kParityError:
      return "parity error";
    case NavMessageStatus::kMalformed:
      return "malformed";
    case NavMessageStatus::kInconsistent:
      return "inconsistent";
  }
  return "?";
}

namespace {

// IS-GPS-200N table 20-XIV: the six parity bits D25..D30 of 24 transmitted data bits.
unsigned GpsParity(std::uint32_t transmitted24, unsigned d29_star, unsigned d30_star) {
  // IS-GPS-200N table 20-XIV: the source bits d1..d24 are the transmitted D1..D24 exclusive-ored
  // with D30*; each parity bit is D29* or D30* plus the listed source bits.
  static constexpr std::array<std::array<int, 16>, 6> kTerms = {{
      {1, 2, 3, 5, 6, 10, 11, 12, 13, 14, 17, 18, 20, 23, 0, 0},
      {2, 3, 4, 6, 7, 11, 12, 13, 14, 15, 18, 19, 21, 24, 0, 0},
      {1, 3, 4, 5, 7, 8, 12, 13, 14, 15, 16, 19, 20, 22, 0, 0},
      {2, 4, 5, 6, 8, 9, 13, 14, 15, 16, 17, 20, 21, 23, 0, 0},
      {1, 3, 5, 6, 7, 9, 10, 14, 15, 16, 17, 18, 21, 22, 24, 0},
      {3, 5, 6, 8, 9, 10, 11, 13, 15, 19, 22, 23, 24, 0, 0, 0},
  }};
  static constexpr std::array<bool, 6> kUsesD29 = {true, false, true, false, false, true};
  const std::uint32_t data = (transmitted24 & 0xFFFFFFu) ^ (d30_star ? 0xFFFFFFu : 0u);
  unsigned parity = 0;
  for (int k = 0; k < 6; ++k) {
    unsigned p = kUsesD29[k] ? d29_star : d30_star;
    for (const int bit : kTerms[k]) {
      if (bit == 0) break;
      p ^= (data >> (24 - bit)) & 1u;  // d1 is the MSB of the 24 data bits
    }
    parity = (parity << 1) | (p & 1u);
  }
  return parity;
}

}  // namespace

bool GpsWordParityOk(std::uint32_t word30, unsigned d29_star, unsigned d30_star) {
  return GpsParity(word30 >> 6, d29_star, d30_star) == (word30 & 0x3Fu);
}

std::uint32_t GpsWordWithParity(std::uint32_t data24) {
  data24 &= 0xFFFFFFu;
  return (data24 << 6) | GpsParity(data24, 0, 0);
}

bool BeidouBch15Ok(std::uint32_t code15) {
  std::uint32_t r = code15 & 0x7FFFu;
  for (int i = 14; i >= 4; --i) {
    if ((r >> i) & 1u) r ^= 0x13u << (i - 4);  // g(x) = x^4 + x + 1
  }
  return r == 0;
}

bool BeidouWordOk(std::uint32_t word30, bool first_word) {
  word30 &= 0x3FFFFFFFu;
  if (first_word) return BeidouBch15Ok(word30 & 0x7FFFu);
  const std::uint32_t info = word30 >> 8;  // 22 information bits: 11 of each code word
  const std::uint32_t code1 = ((info >> 11) << 4) | ((word30 >> 4) & 0xFu);
  const std::uint32_t code2 = ((info & 0x7FFu) << 4) | (word30 & 0xFu);
  return BeidouBch15Ok(code1) && BeidouBch15Ok(code2);
}

bool GlonassStringOk(std::span<const std::uint8_t, 11> string85) {
  // GLONASS ICD 5.1 4.7: check bits beta_1..beta_7 (string bits 1..7) each cover the data bits
  // 9..85 whose position in the Hamming numbering (3, 5, 6, 7, 9, ... skipping powers of two)
  // has bit k set; beta_8 (bit 8) makes the whole string 1..85 of even parity.
  const binary::BitReader r(string85);
  const auto bit = [&r](int n) { return r.Bit(static_cast<std::size_t>(85 - n)); };
  std::array<unsigned, 7> syndrome{};
  for (int k = 0; k < 7; ++k) syndrome[k] = bit(k + 1);
  unsigned total = 0;
  for (int n = 1; n <= 85; ++n) total ^= bit(n);
  int position = 3;
  for (int n = 9; n <= 85; ++n, ++position) {
    while ((position & (position - 1)) == 0) ++position;  // skip powers of two
    for (int k = 0; k < 7; ++k) {
      if ((position >> k) & 1) syndrome[k] ^= bit(n);
    }
  }
  // ICD 4.7: correct when every C_k is 0 and C_sigma is 0, or when a single C_k and C_sigma are
  // 1 (the error is in a check bit, the data are good). Anything else is rejected here (the ICD
  // allows correcting a single data-bit error; a receiver that checked parity already has).
  int set = 0;
  for (const unsigned s : syndrome) set += static_cast<int>(s);
  return (set == 0 && total == 0) || (set == 1 && total == 1);
}

NavMessageStatus BroadcastNavDecoder::AddKepler(KeplerEphemeris eph, NavData& nav) {
  std::vector<KeplerEphemeris>& list = nav.kepler[eph.sat];
  for (const KeplerEphemeris& e : list) {
    if (e.toe == eph.toe && e.iode == eph.iode && e.codes_on_l2 == eph.codes_on_l2 &&
        e.sqrt_a_sqrtm == eph.sqrt_a_sqrtm && e.m0_rad == eph.m0_rad && e.af0_s == eph.af0_s) {
      return NavMessageStatus::kDuplicate;
    }
  }
  list.push_back(eph);
  std::stable_sort(list.begin(), list.end(), [](const auto& a, const auto& b) {
    return a.toe < b.toe;
  });
  return NavMessageStatus::kEphemeris;
}

// ---------------------------------------------------------------------------------------------
// GPS / QZSS LNAV (IS-GPS-200N 20.3.2, 20.3.3, figure 20-1).

NavMessageStatus BroadcastNavDecoder::AddLnavSubframe(const SatId& sat,
                                                      std::span<const std::uint32_t, 10> words,
                                                      const GpsTime& near,
                                                      NavData& nav) {
  std::array<std::uint32_t, 10> source{};
  for (std::size_t i = 0; i < 10; ++i) {
    const unsigned d29 = (words[i] >> 31) & 1u, d30 = (words[i] >> 30) & 1u;
    if (!GpsWordParityOk(words[i] & 0x3FFFFFFFu, d29, d30)) return NavMessageStatus::kParityError;
    // Source data bits (polarity undone), parity bits as transmitted.
    const std::uint32_t data = ((words[i] >> 6) & 0xFFFFFFu) ^ (d30 ? 0xFFFFFFu : 0u);
    source[i] = (data << 6) | (words[i] & 0x3Fu);
  }
  const auto bits = PackWords30(source);
  const binary::BitReader r(bits);
  if (GetU(r, {{1, 8}}) != 0x8B) return NavMessageStatus::kMalformed;  // TLM preamble
  const int id = static_cast<int>(GetU(r, {{50, 3}}));                 // HOW subframe ID
  if (id < 1 || id > 5) return NavMessageStatus::kMalformed;
  if (id <= 3) {
    LnavSet& set = lnav_[sat];
    set.subframes[id - 1] = bits;
    set.have[id - 1] = true;
    if (!(set.have[0] && set.have[1] && set.have[2])) return NavMessageStatus::kStored;
    return FinishLnav(sat, set, near, nav);
  }
  // Subframe 4 page 18 (SV ID 56, IS-GPS-200N 20.3.3.5.1.7 and .1.6): Klobuchar and UTC.
  const int data_id = static_cast<int>(GetU(r, {{61, 2}}));
  const int page_sv = static_cast<int>(GetU(r, {{63, 6}}));
  if (id != 4 || page_sv != 56 || data_id != 1) return NavMessageStatus::kIgnored;
  KlobucharParams k;
  k.alpha = {GetS(r, {{69, 8}}) * P2(-30),
             GetS(r, {{77, 8}}) * P2(-27),
             GetS(r, {{91, 8}}) * P2(-24),
             GetS(r, {{99, 8}}) * P2(-24)};
  k.beta = {GetS(r, {{107, 8}}) * P2(11),
            GetS(r, {{121, 8}}) * P2(14),
            GetS(r, {{129, 8}}) * P2(16),
            GetS(r, {{137, 8}}) * P2(16)};
  k.valid = true;
  KlobucharParams& target = sat.constellation == Constellation::kQzss ? nav.qzss_klobuchar
                                                                       : nav.gps_klobuchar;
  target = k;
  if (sat.constellation == Constellation::kGps) {
    TimeSystemCorrection utc;
    utc.type = "GPUT";
    utc.a1_s_per_s = GetS(r, {{151, 24}}) * P2(-50);
    utc.a0_s = GetS(r, {{181, 24}, {211, 8}}) * P2(-30);
    utc.reference_sow = static_cast<int>(GetU(r, {{219, 8}}) * 4096);
    const int wnt = static_cast<int>(GetU(r, {{227, 8}}));  // week modulo 256
    utc.reference_week = near.Week() - ((near.Week() - wnt) % 256 + 256) % 256;
    if (near.Week() - utc.reference_week > 127) utc.reference_week += 256;
    std::erase_if(nav.time_corrections, [](const auto& c) { return c.type == "GPUT"; });
    nav.time_corrections.push_back(utc);
    nav.leap_seconds = static_cast<int>(GetS(r, {{241, 8}}));  // delta t_LS
  }
  return NavMessageStatus::kParameters;
}

NavMessageStatus BroadcastNavDecoder::FinishLnav(const SatId& sat,
                                                 LnavSet& set,
                                                 const GpsTime& near,
                                                 NavData& nav) {
  const binary::BitReader s1(set.subframes[0]), s2(set.subframes[1]), s3(set.subframes[2]);
  const int iodc = static_cast<int>(GetU(s1, {{83, 2}, {211, 8}}));
  const int iode2 = static_cast<int>(GetU(s2, {{61, 8}}));
  const int iode3 = static_cast<int>(GetU(s3, {{271, 8}}));
  // IS-GPS-200N 20.3.4.4: a new data set is recognised when IODE of subframes 2 and 3 and the
  // 8 LSBs of IODC agree; until then the subframes wait for their partners.
  if (iode2 != iode3 || (iodc & 0xFF) != iode2) return NavMessageStatus::kInconsistent;

  KeplerEphemeris eph;
  eph.sat = sat;
  // Subframe 1 (20.3.3.3, figure 20-1 sheet 1).
  const int wn10 = static_cast<int>(GetU(s1, {{61, 10}}));
  eph.codes_on_l2 = static_cast<double>(GetU(s1, {{71, 2}}));
  eph.accuracy_m = UraNominal_m(static_cast<int>(GetU(s1, {{73, 4}})));
  eph.health = static_cast<double>(GetU(s1, {{77, 6}}));
  eph.l2p_data_flag = static_cast<double>(GetU(s1, {{91, 1}}));
  eph.tgd_s = GetS(s1, {{197, 8}}) * P2(-31);
  eph.iodc = iodc;
  const double toc_s = static_cast<double>(GetU(s1, {{219, 16}})) * 16.0;
  eph.af2_s_per_s2 = GetS(s1, {{241, 8}}) * P2(-55);
  eph.af1_s_per_s = GetS(s1, {{249, 16}}) * P2(-43);
  eph.af0_s = GetS(s1, {{271, 22}}) * P2(-31);
  // Subframe 2 (20.3.3.4, figure 20-1 sheet 2).
  eph.iode = iode2;
  eph.crs_m = GetS(s2, {{69, 16}}) * P2(-5);
  eph.delta_n_rad_per_s = GetS(s2, {{91, 16}}) * P2(-43) * kIcdPi;
  eph.m0_rad = GetS(s2, {{107, 8}, {121, 24}}) * P2(-31) * kIcdPi;
  eph.cuc_rad = GetS(s2, {{151, 16}}) * P2(-29);
  eph.eccentricity = static_cast<double>(GetU(s2, {{167, 8}, {181, 24}})) * P2(-33);
  eph.cus_rad = GetS(s2, {{211, 16}}) * P2(-29);
  eph.sqrt_a_sqrtm = static_cast<double>(GetU(s2, {{227, 8}, {241, 24}})) * P2(-19);
  eph.toe_sow_s = static_cast<double>(GetU(s2, {{271, 16}})) * 16.0;
  const bool fit_flag = GetU(s2, {{287, 1}}) != 0;
  // Subframe 3 (figure 20-1 sheet 3).
  eph.cic_rad = GetS(s3, {{61, 16}}) * P2(-29);
  eph.omega0_rad = GetS(s3, {{77, 8}, {91, 24}}) * P2(-31) * kIcdPi;
  eph.cis_rad = GetS(s3, {{121, 16}}) * P2(-29);
  eph.i0_rad = GetS(s3, {{137, 8}, {151, 24}}) * P2(-31) * kIcdPi;
  eph.crc_m = GetS(s3, {{181, 16}}) * P2(-5);
  eph.omega_rad = GetS(s3, {{197, 8}, {211, 24}}) * P2(-31) * kIcdPi;
  eph.omega_dot_rad_per_s = GetS(s3, {{241, 24}}) * P2(-43) * kIcdPi;
  eph.idot_rad_per_s = GetS(s3, {{279, 14}}) * P2(-43) * kIcdPi;
  // 20.3.4.4: fit interval 4 h when the flag is 0, more otherwise (6 h for the IODC of normal
  // operations beyond the first upload).
  eph.fit_interval_h = fit_flag ? 6.0 : 4.0;

  // Times: the 10-bit week is the one nearest the receiver's (20.3.3.3.1.1); toe and toc are
  // seconds of a week near the reception (they may lie across the week boundary).
  (void)wn10;
  eph.toe = NearestSow(near, eph.toe_sow_s);
  eph.toc = NearestSow(near, toc_s);
  eph.week = eph.toe.Week();
  // Transmission time: the HOW of subframe 1 gives the TOW of the next subframe (x 6 s).
  const double how_tow_s = static_cast<double>(GetU(s1, {{31, 17}})) * 6.0;
  const GpsTime tx = NearestSow(near, how_tow_s - 6.0);
  eph.transmission_time_sow_s = tx - GpsTime::FromWeekTow(eph.week, 0.0);
  set.have = {};
  return AddKepler(eph, nav);
}

// ---------------------------------------------------------------------------------------------
// Galileo I/NAV (OS SIS ICD 2.0 4.3.2.2 table 39, 4.3.5 tables 40-45).

NavMessageStatus BroadcastNavDecoder::AddInavPagePair(const SatId& sat,
                                                      std::span<const std::uint8_t, 30> pages,
                                                      bool e5b,
                                                      const GpsTime& near,
                                                      NavData& nav) {
  const binary::BitReader r(pages);
  // Even part: even/odd 0, page type, data k (112 bits), tail; odd part (from bit 120): even/odd
  // 1, page type, data j (16), reserved 1 (40), SAR (22), spare (2), CRC (24), reserved 2, tail.
  if (r.Bit(0) != 0 || r.Bit(120) != 1) return NavMessageStatus::kMalformed;
  if (r.Bit(1) != 0 || r.Bit(121) != 0) return NavMessageStatus::kIgnored;  // alert page
  // The CRC covers the even part's first 114 bits and the odd part's first 82 bits.
  binary::BitWriter<25> crc_input;
  crc_input.Put(0, 4);  // leading zeros leave a CRC with initial value 0 unchanged
  crc_input.Put(r.Unsigned(0, 58), 58);
  crc_input.Put(r.Unsigned(58, 56), 56);
  crc_input.Put(r.Unsigned(120, 58), 58);
  crc_input.Put(r.Unsigned(178, 24), 24);
  const std::uint32_t crc = static_cast<std::uint32_t>(r.Unsigned(202, 24));
  if (binary::Crc24q(crc_input.bytes()) != crc) return NavMessageStatus::kParityError;
  // The 128-bit data word: data k then data j.
  binary::BitWriter<16> word;
  word.Put(r.Unsigned(2, 56), 56);
  word.Put(r.Unsigned(58, 56), 56);
  word.Put(r.Unsigned(122, 16), 16);
  const binary::BitReader w(word.bytes());
  const int type = static_cast<int>(w.Unsigned(0, 6));
  if (type == 6) {  // GST-UTC conversion (4.3.5 table 44)
    TimeSystemCorrection utc;
    utc.type = "GAUT";
    utc.a0_s = w.Signed(6, 32) * P2(-30);
    utc.a1_s_per_s = w.Signed(38, 24) * P2(-50);
    utc.reference_sow = static_cast<int>(w.Unsigned(70, 8) * 3600);
    const int wnot = static_cast<int>(w.Unsigned(78, 8));  // GST week modulo 256
    const int gst_week = near.Week() - 1024;
    utc.reference_week = gst_week - ((gst_week - wnot) % 256 + 256) % 256;
    if (gst_week - utc.reference_week > 127) utc.reference_week += 256;
    utc.reference_week += 1024;  // as a GPS week, as RINEX 3.04 writes it
    std::erase_if(nav.time_corrections, [](const auto& c) { return c.type == "GAUT"; });
    nav.time_corrections.push_back(utc);
    return NavMessageStatus::kParameters;
  }
  if (type < 1 || type > 5) return NavMessageStatus::kIgnored;  // almanacs, spare, dummy
  InavSet& set = inav_[sat];
  set.words[type] = word.bytes();
  set.have[type] = true;
  if (type == 5) {
    nav.galileo_nequick_ai = std::array<double, 3>{static_cast<double>(w.Unsigned(6, 11)) * P2(-2),
                                                   w.Signed(17, 11) * P2(-8),
                                                   w.Signed(28, 14) * P2(-15)};
  }
  for (int t = 1; t <= 5; ++t) {
    if (!set.have[t]) return NavMessageStatus::kStored;
  }
  return FinishInav(sat, set, e5b, near, nav);
}

NavMessageStatus BroadcastNavDecoder::FinishInav(const SatId& sat,
                                                 InavSet& set,
                                                 bool e5b,
                                                 const GpsTime& near,
                                                 NavData& nav) {
  const binary::BitReader w1(set.words[1]), w2(set.words[2]), w3(set.words[3]), w4(set.words[4]),
      w5(set.words[5]);
  const auto iod = w1.Unsigned(6, 10);
  // 4.3.5: words 1-4 carry the issue of data; a set is complete when all four agree.
  if (w2.Unsigned(6, 10) != iod || w3.Unsigned(6, 10) != iod || w4.Unsigned(6, 10) != iod) {
    return NavMessageStatus::kInconsistent;
  }
  if (static_cast<int>(w4.Unsigned(16, 6)) != sat.prn) return NavMessageStatus::kMalformed;
  KeplerEphemeris eph;
  eph.sat = sat;
  eph.iode = static_cast<double>(iod);
  // Word 1 (table 40).
  eph.toe_sow_s = static_cast<double>(w1.Unsigned(16, 14)) * 60.0;
  eph.m0_rad = w1.Signed(30, 32) * P2(-31) * kIcdPi;
  eph.eccentricity = static_cast<double>(w1.Unsigned(62, 32)) * P2(-33);
  eph.sqrt_a_sqrtm = static_cast<double>(w1.Unsigned(94, 32)) * P2(-19);
  // Word 2.
  eph.omega0_rad = w2.Signed(16, 32) * P2(-31) * kIcdPi;
  eph.i0_rad = w2.Signed(48, 32) * P2(-31) * kIcdPi;
  eph.omega_rad = w2.Signed(80, 32) * P2(-31) * kIcdPi;
  eph.idot_rad_per_s = w2.Signed(112, 14) * P2(-43) * kIcdPi;
  // Word 3.
  eph.omega_dot_rad_per_s = w3.Signed(16, 24) * P2(-43) * kIcdPi;
  eph.delta_n_rad_per_s = w3.Signed(40, 16) * P2(-43) * kIcdPi;
  eph.cuc_rad = w3.Signed(56, 16) * P2(-29);
  eph.cus_rad = w3.Signed(72, 16) * P2(-29);
  eph.crc_m = w3.Signed(88, 16) * P2(-5);
  eph.crs_m = w3.Signed(104, 16) * P2(-5);
  eph.accuracy_m = SisaMeters(static_cast<int>(w3.Unsigned(120, 8)));
  // Word 4 (table 41, clock correction of the E1/E5b pair that I/NAV carries).
  eph.cic_rad = w4.Signed(22, 16) * P2(-29);
  eph.cis_rad = w4.Signed(38, 16) * P2(-29);
  const double toc_s = static_cast<double>(w4.Unsigned(54, 14)) * 60.0;
  eph.af0_s = w4.Signed(68, 31) * P2(-34);
  eph.af1_s_per_s = w4.Signed(99, 21) * P2(-46);
  eph.af2_s_per_s2 = w4.Signed(120, 6) * P2(-59);
  // Word 5 (table 43): group delays and signal health.
  eph.tgd_s = w5.Signed(47, 10) * P2(-32);   // BGD(E1, E5a)
  eph.tgd2_s = w5.Signed(57, 10) * P2(-32);  // BGD(E1, E5b)
  const int e5b_hs = static_cast<int>(w5.Unsigned(67, 2));
  const int e1b_hs = static_cast<int>(w5.Unsigned(69, 2));
  const int e5b_dvs = static_cast<int>(w5.Unsigned(71, 1));
  const int e1b_dvs = static_cast<int>(w5.Unsigned(72, 1));
  // RINEX 3.04 table A8: bit 0 E1-B DVS, bits 1-2 E1-B HS, bits 6 E5b DVS, 7-8 E5b HS.
  eph.health = static_cast<double>(e1b_dvs | (e1b_hs << 1) | (e5b_dvs << 6) | (e5b_hs << 7));
  // Data sources (table A8): I/NAV from E1-B (bit 0) or E5b (bit 2), clock of E5b/E1 (bit 9).
  eph.codes_on_l2 = static_cast<double>((e5b ? kGalileoInavE5b : kGalileoInavE1B) |
                                        kGalileoClockE5b);
  // GST weeks and times of week run with GPS's (GST week 0 = GPS week 1024; GGTO ignored as in
  // time.h); toe and toc are resolved near the reception.
  eph.toe = NearestSow(near, eph.toe_sow_s);
  eph.toc = NearestSow(near, toc_s);
  eph.week = eph.toe.Week();
  const double tow5_s = static_cast<double>(w5.Unsigned(85, 20));
  eph.transmission_time_sow_s = NearestSow(near, tow5_s) - GpsTime::FromWeekTow(eph.week, 0.0);
  set.have = {};
  return AddKepler(eph, nav);
}

// ---------------------------------------------------------------------------------------------
// BeiDou D1 and D2 (BDS-SIS-ICD-B1I 3.0 5.2.3 figures 5-4..5-6; 5.3.3 figures 5-9, 5-10).

NavMessageStatus BroadcastNavDecoder::AddBeidouSubframe(const SatId& sat,
                                                        std::span<const std::uint32_t, 10> words,
                                                        const GpsTime& near,
                                                        NavData& nav) {
  for (std::size_t i = 0; i < 10; ++i) {
    if (!BeidouWordOk(words[i], i == 0)) return NavMessageStatus::kParityError;
  }
  const auto bits = PackWords30(words);
  const binary::BitReader r(bits);
  if (GetU(r, {{1, 11}}) != 0x712) return NavMessageStatus::kMalformed;  // preamble 11100010010
  const int id = static_cast<int>(GetU(r, {{16, 3}}));
  if (id < 1 || id > 5) return NavMessageStatus::kMalformed;
  BeidouSet& set = beidou_[sat];
  if (IsBeidouGeo(sat)) {
    if (id != 1) return NavMessageStatus::kIgnored;  // D2 subframes 2-5: integrity, almanac
    const int page = static_cast<int>(GetU(r, {{43, 4}}));
    if (page < 1 || page > 10) return NavMessageStatus::kMalformed;
    set.d2[page - 1] = bits;
    set.have_d2[page - 1] = true;
    for (const bool h : set.have_d2) {
      if (!h) return NavMessageStatus::kStored;
    }
    return FinishBeidouD2(sat, set, near, nav);
  }
  if (id > 3) return NavMessageStatus::kIgnored;  // D1 subframes 4-5: almanac
  set.d1[id - 1] = bits;
  set.have_d1[id - 1] = true;
  if (!(set.have_d1[0] && set.have_d1[1] && set.have_d1[2])) return NavMessageStatus::kStored;
  return FinishBeidouD1(sat, set, near, nav);
}

namespace {

// Seconds of the BDT week in a D1/D2 subframe (bits 19-26 and 31-42).
std::uint64_t BeidouSow(const binary::BitReader& r) { return GetU(r, {{19, 8}, {31, 12}}); }

}  // namespace

NavMessageStatus BroadcastNavDecoder::FinishBeidouD1(const SatId& sat,
                                                     BeidouSet& set,
                                                     const GpsTime& near,
                                                     NavData& nav) {
  const binary::BitReader s1(set.d1[0]), s2(set.d1[1]), s3(set.d1[2]);
  // Subframes 1-3 of one frame are 6 s apart (5.2.2); pieces of different frames wait.
  const auto sow1 = BeidouSow(s1);
  if (BeidouSow(s2) != sow1 + 6 || BeidouSow(s3) != sow1 + 12) {
    return NavMessageStatus::kInconsistent;
  }
  KeplerEphemeris eph;
  eph.sat = sat;
  // Subframe 1 (figure 5-4).
  eph.health = static_cast<double>(GetU(s1, {{43, 1}}));  // SatH1
  eph.iodc = static_cast<double>(GetU(s1, {{44, 5}}));    // AODC
  eph.accuracy_m = UraNominal_m(static_cast<int>(GetU(s1, {{49, 4}})));
  const int week = static_cast<int>(GetU(s1, {{61, 13}}));
  const double toc_s = static_cast<double>(GetU(s1, {{74, 9}, {91, 8}})) * 8.0;
  eph.tgd_s = GetS(s1, {{99, 10}}) * 0.1e-9;
  eph.tgd2_s = GetS(s1, {{109, 4}, {121, 6}}) * 0.1e-9;
  KlobucharParams k;
  k.alpha = {GetS(s1, {{127, 8}}) * P2(-30),
             GetS(s1, {{135, 8}}) * P2(-27),
             GetS(s1, {{151, 8}}) * P2(-24),
             GetS(s1, {{159, 8}}) * P2(-24)};
  k.beta = {GetS(s1, {{167, 6}, {181, 2}}) * P2(11),
            GetS(s1, {{183, 8}}) * P2(14),
            GetS(s1, {{191, 8}}) * P2(16),
            GetS(s1, {{199, 4}, {211, 4}}) * P2(16)};
  k.valid = true;
  nav.bds_klobuchar = k;
  eph.af2_s_per_s2 = GetS(s1, {{215, 11}}) * P2(-66);
  eph.af0_s = GetS(s1, {{226, 7}, {241, 17}}) * P2(-33);
  eph.af1_s_per_s = GetS(s1, {{258, 5}, {271, 17}}) * P2(-50);
  eph.iode = static_cast<double>(GetU(s1, {{288, 5}}));  // AODE
  // Subframe 2 (figure 5-5).
  eph.delta_n_rad_per_s = GetS(s2, {{43, 10}, {61, 6}}) * P2(-43) * kIcdPi;
  eph.cuc_rad = GetS(s2, {{67, 16}, {91, 2}}) * P2(-31);
  eph.m0_rad = GetS(s2, {{93, 20}, {121, 12}}) * P2(-31) * kIcdPi;
  eph.eccentricity = static_cast<double>(GetU(s2, {{133, 10}, {151, 22}})) * P2(-33);
  eph.cus_rad = GetS(s2, {{181, 18}}) * P2(-31);
  eph.crc_m = GetS(s2, {{199, 4}, {211, 14}}) * P2(-6);
  eph.crs_m = GetS(s2, {{225, 8}, {241, 10}}) * P2(-6);
  eph.sqrt_a_sqrtm = static_cast<double>(GetU(s2, {{251, 12}, {271, 20}})) * P2(-19);
  const std::uint64_t toe_msb = GetU(s2, {{291, 2}});
  // Subframe 3 (figure 5-6).
  const std::uint64_t toe_lsb = GetU(s3, {{43, 10}, {61, 5}});
  eph.toe_sow_s = static_cast<double>((toe_msb << 15) | toe_lsb) * 8.0;
  eph.i0_rad = GetS(s3, {{66, 17}, {91, 15}}) * P2(-31) * kIcdPi;
  eph.cic_rad = GetS(s3, {{106, 7}, {121, 11}}) * P2(-31);
  eph.omega_dot_rad_per_s = GetS(s3, {{132, 11}, {151, 13}}) * P2(-43) * kIcdPi;
  eph.cis_rad = GetS(s3, {{164, 9}, {181, 9}}) * P2(-31);
  eph.idot_rad_per_s = GetS(s3, {{190, 13}, {211, 1}}) * P2(-43) * kIcdPi;
  eph.omega0_rad = GetS(s3, {{212, 21}, {241, 11}}) * P2(-31) * kIcdPi;
  eph.omega_rad = GetS(s3, {{252, 11}, {271, 21}}) * P2(-31) * kIcdPi;
  SetBeidouTimes(week, toc_s, sow1, near, eph);
  set.have_d1 = {};
  return AddKepler(eph, nav);
}

NavMessageStatus BroadcastNavDecoder::FinishBeidouD2(const SatId& sat,
                                                     BeidouSet& set,
                                                     const GpsTime& near,
                                                     NavData& nav) {
  std::array<binary::BitReader, 10> p{
      binary::BitReader(set.d2[0]), binary::BitReader(set.d2[1]), binary::BitReader(set.d2[2]),
      binary::BitReader(set.d2[3]), binary::BitReader(set.d2[4]), binary::BitReader(set.d2[5]),
      binary::BitReader(set.d2[6]), binary::BitReader(set.d2[7]), binary::BitReader(set.d2[8]),
      binary::BitReader(set.d2[9])};
  // The ten pages of subframe 1 come 3 s apart in one 30-s cycle (5.3.2).
  const auto sow1 = BeidouSow(p[0]);
  for (int i = 1; i < 10; ++i) {
    if (BeidouSow(p[i]) != sow1 + 3u * static_cast<unsigned>(i)) {
      return NavMessageStatus::kInconsistent;
    }
  }
  KeplerEphemeris eph;
  eph.sat = sat;
  // Page 1 (figure 5-10 sheet 1).
  eph.health = static_cast<double>(GetU(p[0], {{47, 1}}));
  eph.iodc = static_cast<double>(GetU(p[0], {{48, 5}}));
  eph.accuracy_m = UraNominal_m(static_cast<int>(GetU(p[0], {{61, 4}})));
  const int week = static_cast<int>(GetU(p[0], {{65, 13}}));
  const double toc_s = static_cast<double>(GetU(p[0], {{78, 5}, {91, 12}})) * 8.0;
  eph.tgd_s = GetS(p[0], {{103, 10}}) * 0.1e-9;
  eph.tgd2_s = GetS(p[0], {{121, 10}}) * 0.1e-9;
  // Page 3: a0, the 4 MSBs of a1. Page 4: the rest of a1, a2, AODE, delta n, 14 MSBs of Cuc.
  eph.af0_s = GetS(p[2], {{101, 12}, {121, 12}}) * P2(-33);
  eph.af1_s_per_s =
      SignExtend((GetU(p[2], {{133, 4}}) << 18) | GetU(p[3], {{47, 6}, {61, 12}}), 22) * P2(-50);
  eph.af2_s_per_s2 = GetS(p[3], {{73, 10}, {91, 1}}) * P2(-66);
  eph.iode = static_cast<double>(GetU(p[3], {{92, 5}}));
  eph.delta_n_rad_per_s = GetS(p[3], {{97, 16}}) * P2(-43) * kIcdPi;
  eph.cuc_rad = SignExtend((GetU(p[3], {{121, 14}}) << 4) | GetU(p[4], {{47, 4}}), 18) * P2(-31);
  // Page 5: M0, Cus, 10 MSBs of e. Page 6: the rest of e, sqrt(A), 10 MSBs of Cic.
  eph.m0_rad = GetS(p[4], {{51, 2}, {61, 22}, {91, 8}}) * P2(-31) * kIcdPi;
  eph.cus_rad = GetS(p[4], {{99, 14}, {121, 4}}) * P2(-31);
  eph.eccentricity =
      static_cast<double>((GetU(p[4], {{125, 10}}) << 22) | GetU(p[5], {{47, 6}, {61, 16}})) *
      P2(-33);
  eph.sqrt_a_sqrtm = static_cast<double>(GetU(p[5], {{77, 6}, {91, 22}, {121, 4}})) * P2(-19);
  eph.cic_rad =
      SignExtend((GetU(p[5], {{125, 10}}) << 8) | GetU(p[6], {{47, 6}, {61, 2}}), 18) * P2(-31);
  // Page 7: Cis, toe, 21 MSBs of i0. Page 8: the rest of i0, Crc, Crs, 19 MSBs of OMEGA dot.
  eph.cis_rad = GetS(p[6], {{63, 18}}) * P2(-31);
  eph.toe_sow_s = static_cast<double>(GetU(p[6], {{81, 2}, {91, 15}})) * 8.0;
  eph.i0_rad = SignExtend((GetU(p[6], {{106, 7}, {121, 14}}) << 11) | GetU(p[7], {{47, 6}, {61, 5}}),
                          32) *
               P2(-31) * kIcdPi;
  eph.crc_m = GetS(p[7], {{66, 17}, {91, 1}}) * P2(-6);
  eph.crs_m = GetS(p[7], {{92, 18}}) * P2(-6);
  // Page 9: the rest of OMEGA dot, OMEGA0, 27 MSBs of omega. Page 10: the rest of omega, IDOT.
  eph.omega_dot_rad_per_s =
      SignExtend((GetU(p[7], {{110, 3}, {121, 16}}) << 5) | GetU(p[8], {{47, 5}}), 24) * P2(-43) *
      kIcdPi;
  eph.omega0_rad = GetS(p[8], {{52, 1}, {61, 22}, {91, 9}}) * P2(-31) * kIcdPi;
  eph.omega_rad =
      SignExtend((GetU(p[8], {{100, 13}, {121, 14}}) << 5) | GetU(p[9], {{47, 5}}), 32) * P2(-31) *
      kIcdPi;
  eph.idot_rad_per_s = GetS(p[9], {{52, 1}, {61, 13}}) * P2(-43) * kIcdPi;
  SetBeidouTimes(week, toc_s, sow1, near, eph);
  set.have_d2 = {};
  return AddKepler(eph, nav);
}

// ---------------------------------------------------------------------------------------------
// GLONASS (ICD 5.1 4.4, table 4.5: strings 1-5 of a frame).

NavMessageStatus BroadcastNavDecoder::AddGlonassString(const SatId& sat,
                                                       std::span<const std::uint8_t, 11> string85,
                                                       int frequency_number,
                                                       std::uint32_t frame_key,
                                                       const GpsTime& near,
                                                       NavData& nav) {
  if (!GlonassStringOk(string85)) return NavMessageStatus::kParityError;
  const binary::BitReader r(string85);
  if (r.Bit(0) != 0) return NavMessageStatus::kMalformed;  // bit 85 is the idle 0
  const int m = static_cast<int>(r.Unsigned(1, 4));       // string number, bits 84-81
  if (m < 1) return NavMessageStatus::kMalformed;
  if (m > 5) return NavMessageStatus::kIgnored;  // almanac strings 6-15
  GlonassSet& set = glonass_[sat];
  if (set.frame_key != frame_key) {
    set.have = {};
    set.frame_key = frame_key;
  }
  std::copy(string85.begin(), string85.end(), set.strings[m - 1].begin());
  set.have[m - 1] = true;
  if (m == 5) {
    // String 5, bits 69-38: tau_c (GLONASS - UTC(SU)); RINEX 3.04 GLUT holds -tau_c.
    TimeSystemCorrection glut;
    glut.type = "GLUT";
    glut.a0_s = -static_cast<double>(r.SignMagnitude(85 - 69, 32)) * P2(-31);
    std::erase_if(nav.time_corrections, [](const auto& c) { return c.type == "GLUT"; });
    nav.time_corrections.push_back(glut);
  }
  for (int i = 0; i < 4; ++i) {
    if (!set.have[i]) return NavMessageStatus::kStored;
  }
  return FinishGlonass(sat, set, frequency_number, near, nav);
}

NavMessageStatus BroadcastNavDecoder::FinishGlonass(const SatId& sat,
                                                    GlonassSet& set,
                                                    int frequency_number,
                                                    const GpsTime& near,
                                                    NavData& nav) {
  const binary::BitReader s1(set.strings[0]), s2(set.strings[1]), s3(set.strings[2]),
      s4(set.strings[3]);
  // Bits numbered 85 (first) to 1: the field of bits hi..lo starts at position 85 - hi.
  const auto u = [](const binary::BitReader& s, int hi, int lo) {
    return s.Unsigned(static_cast<std::size_t>(85 - hi), hi - lo + 1);
  };
  const auto sm = [](const binary::BitReader& s, int hi, int lo) {
    return static_cast<double>(s.SignMagnitude(static_cast<std::size_t>(85 - hi), hi - lo + 1));
  };
  GlonassEphemeris eph;
  eph.sat = sat;
  eph.frequency_number = frequency_number;
  // String 1: tk (hours, minutes, 30-s flag), x', x'', x (km, km/s, km/s^2).
  const double tk_s = static_cast<double>(u(s1, 76, 72)) * 3600.0 +
                      static_cast<double>(u(s1, 71, 66)) * 60.0 +
                      static_cast<double>(u(s1, 65, 65)) * 30.0;
  eph.vel_ecef_mps.x() = sm(s1, 64, 41) * P2(-20) * 1e3;
  eph.acc_ecef_mps2.x() = sm(s1, 40, 36) * P2(-30) * 1e3;
  eph.pos_ecef_m.x() = sm(s1, 35, 9) * P2(-11) * 1e3;
  // String 2: Bn, tb (15-min units of the Moscow day), y', y'', y.
  const int bn = static_cast<int>(u(s2, 80, 78));
  const double tb_s = static_cast<double>(u(s2, 76, 70)) * 900.0;
  eph.vel_ecef_mps.y() = sm(s2, 64, 41) * P2(-20) * 1e3;
  eph.acc_ecef_mps2.y() = sm(s2, 40, 36) * P2(-30) * 1e3;
  eph.pos_ecef_m.y() = sm(s2, 35, 9) * P2(-11) * 1e3;
  // String 3: gamma_n, z', z'', z (ln, bit 65, see the health below).
  eph.gamma_n = sm(s3, 79, 69) * P2(-40);
  eph.vel_ecef_mps.z() = sm(s3, 64, 41) * P2(-20) * 1e3;
  eph.acc_ecef_mps2.z() = sm(s3, 40, 36) * P2(-30) * 1e3;
  eph.pos_ecef_m.z() = sm(s3, 35, 9) * P2(-11) * 1e3;
  // String 4: tau_n, E_n.
  eph.clock_bias_s = -sm(s4, 80, 59) * P2(-30);  // RINEX stores -tau_n
  eph.age_days = static_cast<double>(u(s4, 53, 49));
  // ICD 4.4: only the MSB of Bn flags a malfunction; RINEX 3.04 table A10 holds it as the
  // health (0 good, 1 not). The ln flag of GLONASS-M (strings 3 and 5) has no place there and
  // is not used.
  eph.health = static_cast<double>((bn >> 2) & 1);

  const GlonassReferenceTimes times = GlonassTimesNear(near, tb_s, tk_s);
  eph.toe = times.toe;
  eph.message_frame_time_s = times.message_frame_time_s;
  set.have = {};

  std::vector<GlonassEphemeris>& list = nav.glonass[sat];
  for (const GlonassEphemeris& e : list) {
    if (e.toe == eph.toe && e.pos_ecef_m == eph.pos_ecef_m) return NavMessageStatus::kDuplicate;
  }
  list.push_back(eph);
  std::stable_sort(list.begin(), list.end(), [](const auto& a, const auto& b) {
    return a.toe < b.toe;
  });
  return NavMessageStatus::kEphemeris;
}

GpsTime NearestWithTimeOfDay(const GpsTime& near, double tod_s) {
  constexpr std::int64_t kDayNs = 86400 * kNsPerSecond;
  const std::int64_t day_start_ns = near.ns() - ((near.ns() % kDayNs) + kDayNs) % kDayNs;
  GpsTime t = GpsTime::FromNs(day_start_ns) + tod_s;
  if (t - near > 43200.0) t = t - 86400.0;
  if (near - t > 43200.0) t = t + 86400.0;
  return t;
}

GlonassReferenceTimes GlonassTimesNear(const GpsTime& near, double tb_s, double tk_s) {
  // tb and tk are Moscow times (UTC(SU) + 3 h) of the day (GLONASS ICD 5.1 4.4); the day is
  // the one that puts tb nearest the reception, tk at most half a day from tb.
  constexpr double kMoscowMinusUtc_s = 10800.0;
  const double to_moscow_s = kMoscowMinusUtc_s - GpsMinusUtcSeconds(near);  // GPST -> Moscow
  const GpsTime tb_moscow = NearestWithTimeOfDay(near + to_moscow_s, tb_s);
  const GpsTime tk_moscow = NearestWithTimeOfDay(tb_moscow, tk_s);
  GlonassReferenceTimes out;
  out.toe = tb_moscow - to_moscow_s;
  // tk as seconds of the UTC week (RINEX 3.04 table A10): a UTC label on the GPS count.
  out.message_frame_time_s = static_cast<double>((tk_moscow - kMoscowMinusUtc_s).TowNs()) * 1e-9;
  return out;
}

}  // namespace canyon::gnss
