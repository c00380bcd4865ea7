#include "canyon/gnss/sat_id.h"

#include <charconv>
#include <cstdio>

namespace canyon::gnss {

char ToRinexLetter(Constellation c) {
  switch (c) {
    case Constellation::kGps:
      return 'G';
    case Constellation::kGlonass:
      return 'R';
    case Constellation::kGalileo:
      return 'E';
    case Constellation::kBeidou:
      return 'C';
    case Constellation::kQzss:
      return 'J';
    case Constellation::kSbas:
      return 'S';
    case Constellation::kIrnss:
      return 'I';
  }
  return '?';
}

std::optional<Constellation> ConstellationFromRinexLetter(char letter) {
  switch (letter) {
    case 'G':
      return Constellation::kGps;
    case 'R':
      return Constellation::kGlonass;
    case 'E':
      return Constellation::kGalileo;
    case 'C':
      return Constellation::kBeidou;
    case 'J':
      return Constellation::kQzss;
    case 'S':
      return Constellation::kSbas;
    case 'I':
      return Constellation::kIrnss;
    default:
      return std::nullopt;
  }
}

std::string_view ToString(Constellation c) {
  switch (c) {
    case Constellation::kGps:
      return "GPS";
    case Constellation::kGlonass:
      return "GLONASS";
    case Constellation::kGalileo:
      return "Galileo";
    case Constellation::kBeidou:
      return "BeiDou";
    case Constellation::kQzss:
      return "QZSS";
    case Constellation::kSbas:
      return "SBAS";
    case Constellation::kIrnss:
      return "NavIC";
  }
  return "?";
}

std::optional<std::array<bool, kNumConstellations>> ParseConstellationSet(
    std::string_view letters) {
  std::array<bool, kNumConstellations> set{};
  for (char ch : letters) {
    const auto c = ConstellationFromRinexLetter(ch);
    if (!c) return std::nullopt;
    set[Index(*c)] = true;
  }
  return set;
}

std::string FormatConstellationSet(const std::array<bool, kNumConstellations>& set) {
  std::string letters;
  for (const Constellation c : kAllConstellations) {
    if (set[Index(c)]) letters += ToRinexLetter(c);
  }
  return letters;
}

int MaxPrn(Constellation c) {
  switch (c) {
    case Constellation::kGps:
      return 32;
    case Constellation::kGlonass:
      return 27;  // slots 1-24 plus spares reported by receivers
    case Constellation::kGalileo:
      return 36;
    case Constellation::kBeidou:
      return 63;
    case Constellation::kQzss:
      return 10;  // RINEX J01-J10 (PRN 193-202)
    case Constellation::kSbas:
      return 58;  // RINEX S20-S58 (PRN 120-158)
    case Constellation::kIrnss:
      return 14;
  }
  return 0;
}

std::string SatId::ToString() const {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%c%02d", ToRinexLetter(constellation), prn);
  return buf;
}

std::optional<SatId> SatId::Parse(std::string_view text, Constellation default_system) {
  if (text.size() != 3) return std::nullopt;
  Constellation c = default_system;
  if (text[0] != ' ') {
    const auto parsed = ConstellationFromRinexLetter(text[0]);
    if (!parsed) return std::nullopt;
    c = *parsed;
  }
  std::string_view digits = text.substr(1);
  if (digits[0] == ' ') digits.remove_prefix(1);
  int prn = 0;
  const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), prn);
  if (ec != std::errc() || ptr != digits.data() + digits.size()) return std::nullopt;
  if (!(prn >= 1 && prn <= MaxPrn(c))) return std::nullopt;
  return SatId{c, prn};
}

}  // namespace canyon::gnss
