// Satellite identity: a constellation and a PRN (slot number for GLONASS), never a flat index.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace canyon::gnss {

enum class Constellation : std::uint8_t {
  kGps,
  kGlonass,
  kGalileo,
  kBeidou,
  kQzss,
  kSbas,
  kIrnss,
};
inline constexpr int kNumConstellations = 7;
inline constexpr std::array<Constellation, kNumConstellations> kAllConstellations = {
    Constellation::kGps,
    Constellation::kGlonass,
    Constellation::kGalileo,
    Constellation::kBeidou,
    Constellation::kQzss,
    Constellation::kSbas,
    Constellation::kIrnss,
};

constexpr int Index(Constellation c) { return static_cast<int>(c); }

// RINEX system letter: G R E C J S I.
char ToRinexLetter(Constellation c);
std::optional<Constellation> ConstellationFromRinexLetter(char letter);
// "GPS", "GLONASS", ...
std::string_view ToString(Constellation c);
// Parses a set such as "GRECJ" (RINEX letters); nullopt on an unknown letter.
std::optional<std::array<bool, kNumConstellations>> ParseConstellationSet(std::string_view letters);
// The letters of a set, in Constellation order ("GR"); ParseConstellationSet reads them back.
std::string FormatConstellationSet(const std::array<bool, kNumConstellations>& set);

// Highest PRN/slot a constellation uses in RINEX (SBAS PRNs are stored minus 100, as RINEX does).
int MaxPrn(Constellation c);

struct SatId {
  Constellation constellation = Constellation::kGps;
  int prn = 0;

  // "G07", "R24", "C30".
  std::string ToString() const;
  // Parses "G07", "G 7" and RINEX 2's blank-system form " 7" (as GPS when default_system is GPS).
  static std::optional<SatId> Parse(std::string_view text,
                                    Constellation default_system = Constellation::kGps);

  friend constexpr bool operator==(const SatId&, const SatId&) = default;
  friend constexpr auto operator<=>(const SatId&, const SatId&) = default;
};

// True for BeiDou geostationary satellites, whose broadcast orbit needs the extra rotation of
// BDS-SIS-ICD-B1I 3.0 section 5.2.4.12: PRN 1-5 and 59-63.
constexpr bool IsBeidouGeo(const SatId& sat) {
  return sat.constellation == Constellation::kBeidou &&
         (sat.prn <= 5 || (sat.prn >= 59 && sat.prn <= 63));
}

}  // namespace canyon::gnss

template <>
struct std::hash<canyon::gnss::SatId> {
  std::size_t operator()(const canyon::gnss::SatId& s) const noexcept {
    return static_cast<std::size_t>(canyon::gnss::Index(s.constellation)) * 256u +
           static_cast<std::size_t>(s.prn);
  }
};
