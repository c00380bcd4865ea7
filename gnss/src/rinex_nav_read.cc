// RINEX navigation reader: 2.x (GPS ".n", GLONASS ".g", SBAS ".h"), 3.00-3.05 and 4.00.
//
// The file is read once into memory and walked as string_view lines. A record is a start line
// (a satellite id in column 1) followed by its continuation lines (indented by 3 columns in
// RINEX 2, 4 in RINEX 3; in RINEX 4 every record begins with a '>' line), so a damaged record
// never swallows the next one: the reader resynchronises on the next record start, reports
// every problem as `file:line: field: message`, and stores only records without errors.
//
// Layouts (RINEX 3.04, appendix): header A5; GPS A6, Galileo A8, GLONASS A10, QZSS A12,
// BeiDou A14, SBAS A16, IRNSS A18. RINEX 2.11: GPS header A3 and record A4, GLONASS record
// A11, GEO (SBAS) records of section 9.2. RINEX 4.00: the '>' records EPH (per message type),
// STO, EOP and ION of its navigation file description.
#include <algorithm>
#include <cassert>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "canyon/gnss/rinex_nav.h"
#include "rinex_text.h"
#include "text_fields.h"

namespace canyon::gnss {
namespace {

using text::Field;
using text::IsBlank;
using text::Trim;

constexpr double kHalfWeek_s = 0.5 * static_cast<double>(kSecondsPerWeek);
constexpr double kKmToM = 1e3;

// The longest record we decode: 8 lines = 3 + 7 * 4 numbers (GPS, Galileo, BeiDou, QZSS,
// IRNSS); GLONASS uses 5 lines (19 numbers) at most.
constexpr int kMaxRecordValues = 31;
using RecordValues = std::array<double, kMaxRecordValues>;

std::string_view TrimRight(std::string_view s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

// A token quoted for a message, cut after 40 characters so that binary garbage stays readable.
std::string QuoteShort(std::string_view s) {
  constexpr std::size_t kMax = 40;
  if (s.size() <= kMax) return text::Quote(s);
  return text::Quote(s.substr(0, kMax)) + "...";
}

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

// Why a token is not a number, for the message.
std::string BadNumberMessage(std::string_view token) {
  token = Trim(token);
  std::string lower;
  for (char c : token) lower += static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  if (lower.find("nan") != std::string::npos || lower.find("inf") != std::string::npos) {
    return "expected a finite number, got " + QuoteShort(token);
  }
  // Well-formed but beyond the range of a double (1.0D+999)?
  if (token.size() <= 40) {
    std::string copy;
    for (char c : token) copy += (c == 'D' || c == 'd') ? 'E' : c;
    const char* begin = copy.data() + (!copy.empty() && copy[0] == '+' ? 1 : 0);
    double value = 0.0;
    const auto [ptr, ec] = std::from_chars(begin, copy.data() + copy.size(), value);
    if (ec == std::errc::result_out_of_range && ptr == copy.data() + copy.size()) {
      return "expected a number within the range of a double, got " + QuoteShort(token);
    }
  }
  return "expected a number, got " + QuoteShort(token);
}

// How each system's records are laid out and named. Field names are the ICD quantities, in the
// order of the RINEX 3.04 tables (the first three are those of the epoch line).
struct RecordLayout {
  int min_lines = 8;
  int max_lines = 8;
  std::array<std::string_view, kMaxRecordValues> names{};
};

// One row per record line: the epoch line's three numbers, then the broadcast orbit lines.
// clang-format off
constexpr RecordLayout kGpsLayout = {  // RINEX 3.04 table A6; QZSS table A12 is the same
    8, 8,
    {"af0", "af1", "af2",
     "IODE", "Crs", "Delta n", "M0",
     "Cuc", "e", "Cus", "sqrt(A)",
     "toe", "Cic", "OMEGA0", "Cis",
     "i0", "Crc", "omega", "OMEGA DOT",
     "IDOT", "codes on L2", "GPS week", "L2 P data flag",
     "SV accuracy", "SV health", "TGD", "IODC",
     "transmission time", "fit interval", "spare", "spare"}};
constexpr RecordLayout kGalileoLayout = {  // RINEX 3.04 table A8
    8, 8,
    {"af0", "af1", "af2",
     "IODnav", "Crs", "Delta n", "M0",
     "Cuc", "e", "Cus", "sqrt(A)",
     "toe", "Cic", "OMEGA0", "Cis",
     "i0", "Crc", "omega", "OMEGA DOT",
     "IDOT", "data sources", "GAL week", "spare",
     "SISA", "SV health", "BGD E5a/E1", "BGD E5b/E1",
     "transmission time", "spare", "spare", "spare"}};
constexpr RecordLayout kBeidouLayout = {  // RINEX 3.04 table A14
    8, 8,
    {"af0", "af1", "af2",
     "AODE", "Crs", "Delta n", "M0",
     "Cuc", "e", "Cus", "sqrt(A)",
     "toe", "Cic", "OMEGA0", "Cis",
     "i0", "Crc", "omega", "OMEGA DOT",
     "IDOT", "spare", "BDT week", "spare",
     "SV accuracy", "SatH1", "TGD1 B1/B3", "TGD2 B2/B3",
     "transmission time", "AODC", "spare", "spare"}};
constexpr RecordLayout kIrnssLayout = {  // RINEX 3.04 table A18
    8, 8,
    {"af0", "af1", "af2",
     "IODEC", "Crs", "Delta n", "M0",
     "Cuc", "e", "Cus", "sqrt(A)",
     "toe", "Cic", "OMEGA0", "Cis",
     "i0", "Crc", "omega", "OMEGA DOT",
     "IDOT", "spare", "IRN week", "spare",
     "URA", "SV health", "TGD", "spare",
     "transmission time", "spare", "spare", "spare"}};
// RINEX 3.04 table A10; RINEX 3.05 and 4.00 add a fifth line (status flags, L1/L2 group delay
// difference, URAI, health flags), which is read, checked and not stored.
constexpr RecordLayout kGlonassLayout = {
    4, 5,
    {"-TauN", "GammaN", "tk",
     "X", "Xdot", "Xacc", "health",
     "Y", "Ydot", "Yacc", "frequency number",
     "Z", "Zdot", "Zacc", "age",
     "status flags", "L1/L2 delay difference", "URAI", "health flags"}};
constexpr RecordLayout kSbasLayout = {  // RINEX 3.04 table A16
    4, 4,
    {"aGf0", "aGf1", "transmission time",
     "X", "Xdot", "Xacc", "health",
     "Y", "Ydot", "Yacc", "URA",
     "Z", "Zdot", "Zacc", "IODN"}};
// clang-format on

const RecordLayout& LayoutOf(Constellation c) {
  switch (c) {
    case Constellation::kGps:
    case Constellation::kQzss:
      return kGpsLayout;
    case Constellation::kGalileo:
      return kGalileoLayout;
    case Constellation::kBeidou:
      return kBeidouLayout;
    case Constellation::kIrnss:
      return kIrnssLayout;
    case Constellation::kGlonass:
      return kGlonassLayout;
    case Constellation::kSbas:
      return kSbasLayout;
  }
  return kGpsLayout;
}

// Where the numbers of a record sit: RINEX 2 lines are "I2,1X,I2.2,4(1X,I2),F5.1,3D19.12" then
// "3X,4D19.12"; RINEX 3 and 4 lines are "A1,I2.2,1X,I4,5(1X,I2.2),3D19.12" then "4X,4D19.12".
struct ColumnLayout {
  std::size_t first_line_col;    // first number of the epoch line
  std::size_t continuation_col;  // first number of a continuation line
  std::size_t line_width;        // columns after which nothing may follow
};
constexpr ColumnLayout kColumnsV2 = {22, 3, 79};
constexpr ColumnLayout kColumnsV3 = {23, 4, 80};
constexpr std::size_t kNumberWidth = 19;

struct FileFormat {
  double version = 0.0;
  int major = 0;
  char file_type = 'N';
  char system = 'M';  // RINEX 3/4 column 41; RINEX 2: G (file type N), R (G), S (H)
};

// The UTF-8 encoding of U+FEFF, which some Windows editors and converters put before line 1.
constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";

// A deviation that repeats through a file: one warning at its first line, with the count.
struct RepeatedDeviation {
  std::ptrdiff_t first_index = 0;
  long count = 0;
  std::string field, message;

  void Note(std::ptrdiff_t index, std::string_view field_text, std::string message_text) {
    if (count++ == 0) {
      first_index = index;
      field = field_text;
      message = std::move(message_text);
    }
  }
};

class NavReader {
 public:
  NavReader(std::string_view text, const std::string& name, const RinexNavReadOptions& options)
      : sink_(name, options.strict), max_errors_(std::max(1, options.max_errors)) {
    if (text.starts_with(kUtf8Bom)) {
      // Not ASCII (RINEX 3.04 section 2), and nothing but an encoding mark: dropped.
      Warn(0, "text", "UTF-8 byte order mark (EF BB BF) before the first record ignored");
      text.remove_prefix(kUtf8Bom.size());
    }
    SplitLines(text);
  }

  Parsed<NavData> Run() {
    if (lines_.empty() ||
        std::all_of(lines_.begin(), lines_.end(), [](std::string_view l) { return IsBlank(l); })) {
      Error(-1, "", "empty file, expected a RINEX navigation header");
      return Finish();
    }
    const std::optional<std::size_t> first_record = ReadHeader();
    if (first_record) {
      if (format_.major == 4) {
        ReadRecordsV4(*first_record);
      } else {
        ReadRecordsV2V3(*first_record);
      }
    }
    return Finish();
  }


 private:
  // ---------------------------------------------------------------------------------------
  // Lines and diagnostics.

  // LF and CRLF files read the same; one that mixes them is read the same way and said once.
  void SplitLines(std::string_view text) {
    lines_.reserve(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1);
    std::size_t begin = 0;
    std::ptrdiff_t crlf_first = -1, lf_first = -1;
    bool mixed_reported = false;
    while (begin < text.size()) {
      std::size_t end = text.find('\n', begin);
      const bool terminated = end != std::string_view::npos;
      if (!terminated) end = text.size();
      std::string_view line = text.substr(begin, end - begin);
      const bool crlf = !line.empty() && line.back() == '\r';
      if (crlf) line.remove_suffix(1);
      const auto index = static_cast<std::ptrdiff_t>(lines_.size());
      if (terminated && !mixed_reported) {
        std::ptrdiff_t& first = crlf ? crlf_first : lf_first;
        if (first < 0) first = index;
        if (crlf_first >= 0 && lf_first >= 0) {
          Warn(index,
               "text",
               std::string("line ends mix CRLF and LF: this line ends in ") +
                   (crlf ? "CRLF" : "LF") + ", line " +
                   std::to_string((crlf ? lf_first : crlf_first) + 1) + " in " +
                   (crlf ? "LF" : "CRLF") + " (read the same)");
          mixed_reported = true;
        }
      }
      lines_.push_back(line);
      begin = end + 1;
    }
  }

  // A deviation repaired (docs/rinex.md, "Deviations"): a warning, an error when strict.
  // `index` as for Error.
  void Warn(std::ptrdiff_t index, std::string field, std::string message) {
    if (sink_.strict()) {
      Error(index, std::move(field), std::move(message));
    } else {
      sink_.Warn(static_cast<int>(index + 1), std::move(field), std::move(message));
    }
  }

  // `index` is the 0-based line index (-1: not tied to a line).
  void Error(std::ptrdiff_t index, std::string field, std::string message) {
    if (stopped_) return;
    sink_.Add(static_cast<int>(index + 1), std::move(field), std::move(message));
    if (static_cast<int>(sink_.size()) >= max_errors_) {
      stopped_ = true;
      sink_.Add(
          static_cast<int>(index + 1),
          "",
          "too many errors (max_errors = " + std::to_string(max_errors_) + "), stopped reading");
    }
  }

  Parsed<NavData> Finish() {
    for (const RepeatedDeviation* d : {&blank_record_lines_, &padded_prn_, &lower_case_system_}) {
      if (d->count == 0) continue;
      std::string message = d->message;
      if (d->count > 1) message += " (" + std::to_string(d->count) + " times, the first here)";
      Warn(d->first_index, d->field, std::move(message));
    }
    nav_.Normalize();
    Parsed<NavData> result;
    result.value = std::move(nav_);
    result.errors = sink_.Take();
    result.warnings = sink_.TakeWarnings();
    return result;
  }

  // A number of a fixed-width field; the field's name (`name` + `suffix`, e.g. "sqrt(A)" +
  // " of G05") is only built when there is something to report.
  std::optional<double> Number(std::ptrdiff_t index,
                               std::string_view token,
                               std::string_view name,
                               std::string_view suffix = {}) {
    const std::optional<double> value = text::ParseDouble(token);
    if (value) return value;
    if (IsBlank(token)) return 0.0;  // RINEX: blank fields are zero (HKSC BeiDou files)
    Error(index, std::string(name) + std::string(suffix), BadNumberMessage(token));
    return std::nullopt;
  }

  std::optional<int> WholeNumber(std::ptrdiff_t index,
                                 std::string_view token,
                                 const std::string& field) {
    if (IsBlank(token)) return 0;
    const std::optional<long long> value = text::ParseInt(token);
    if (!value || *value < -1000000000LL || *value > 1000000000LL) {
      Error(index, field, "expected a whole number, got " + QuoteShort(Trim(token)));
      return std::nullopt;
    }
    return static_cast<int>(*value);
  }

  // ---------------------------------------------------------------------------------------
  // Header (RINEX 2.11 table A3, RINEX 3.04 table A5 and its RINEX 4.00 counterpart).

  // Returns the index of the first line after the header, or nullopt when reading must stop.
  std::optional<std::size_t> ReadHeader() {
    std::size_t i = 0;
    while (i < lines_.size() && IsBlank(lines_[i])) ++i;
    if (!ReadVersionLine(i)) return std::nullopt;
    for (++i; i < lines_.size(); ++i) {
      if (stopped_) return std::nullopt;
      const std::string_view line = lines_[i];
      const std::string_view label = Trim(Field(line, 60, 20));
      if (label == "END OF HEADER") {
        FinishHeader(i);
        return i + 1;
      }
      if (label.empty() && Trim(line) == "END OF HEADER") {
        // The label alone, not in columns 61-80 (georinex finds it anywhere on the line).
        const std::size_t col = line.find("END OF HEADER");
        Warn(static_cast<std::ptrdiff_t>(i),
             "END OF HEADER",
             "in columns " + std::to_string(col + 1) + "-" + std::to_string(col + 13) +
                 " instead of 61-80; read as the end of the header");
        FinishHeader(i);
        return i + 1;
      }
      if (IsBlank(line)) {
        Warn(static_cast<std::ptrdiff_t>(i), "header", "blank line in the header skipped");
        continue;
      }
      // A known label first: a COMMENT may well begin like a record.
      if (IsKnownHeaderLabel(label)) {
        ReadHeaderLine(i, line, label);
        continue;
      }
      if (LooksLikeRecordStart(line)) {
        Error(static_cast<std::ptrdiff_t>(i), "END OF HEADER", "missing before the first record");
        FinishHeader(i);
        return i;
      }
      const bool printable = !label.empty() && std::all_of(label.begin(), label.end(), [](char c) {
        return c >= 0x20 && c < 0x7f;
      });
      if (!printable) {
        Error(static_cast<std::ptrdiff_t>(i),
              "header",
              "expected a header label in columns 61-80, got " + QuoteShort(TrimRight(line)));
        continue;
      }
      // A label this reader does not know (RINEX allows new ones): counted, not an error.
      ++nav_.skipped_records["header " + std::string(label)];
    }
    Error(static_cast<std::ptrdiff_t>(lines_.size()) - 1,
          "END OF HEADER",
          "missing: the file ends inside the header");
    return std::nullopt;
  }

  bool ReadVersionLine(std::size_t i) {
    const std::string_view line = lines_[i];
    const auto index = static_cast<std::ptrdiff_t>(i);
    if (Trim(Field(line, 60, 20)) != "RINEX VERSION / TYPE") {
      Error(index,
            "RINEX VERSION / TYPE",
            "expected on the first line of a RINEX file, got " + QuoteShort(TrimRight(line)));
      return false;
    }
    const std::string_view version_text = Field(line, 0, 9);
    const std::optional<double> version = text::ParseDouble(version_text);
    if (!version || !(*version >= 2.0 && *version < 5.0)) {
      Error(index,
            "RINEX VERSION / TYPE",
            "unknown version " + QuoteShort(Trim(version_text)) + ", expected 2.xx, 3.xx or 4.xx");
      return false;
    }
    format_.version = *version;
    format_.major = static_cast<int>(std::floor(*version + 1e-9));
    nav_.version = *version;
    const std::string_view type_field = Field(line, 20, 1);
    format_.file_type = type_field.empty() ? ' ' : type_field[0];
    if (format_.file_type == 'n' || format_.file_type == 'g' || format_.file_type == 'h') {
      const char upper = static_cast<char>(format_.file_type - 'a' + 'A');
      Warn(index,
           "RINEX VERSION / TYPE",
           "file type " + text::Quote(type_field) + " in lower case read as '" +
               std::string(1, upper) + "'");
      format_.file_type = upper;
    }
    const char type = format_.file_type;
    if (format_.major == 2 && (type == 'N' || type == 'G' || type == 'H')) {
      format_.system = type == 'N' ? 'G' : type == 'G' ? 'R' : 'S';
      return true;
    }
    if (type == 'N' || (format_.major == 3 && (type == 'G' || type == 'H'))) {
      const std::string_view system_field = Field(line, 40, 1);
      char system = system_field.empty() ? ' ' : system_field[0];
      if (type == 'G') system = 'R';
      if (type == 'H') system = 'S';
      if (system == ' ') system = 'G';  // RINEX 3.00: blank means GPS
      if (system != 'M' && !ConstellationFromRinexLetter(system)) {
        Error(index,
              "RINEX VERSION / TYPE",
              "unknown satellite system " + text::Quote(std::string_view(&system, 1)) +
                  ", expected G, R, E, C, J, S, I or M");
        system = 'M';
      }
      format_.system = system;
      return true;
    }
    std::string what = "type " + text::Quote(type_field);
    if (type == 'O') what = "an observation file (type 'O')";
    if (type == 'M') what = "a meteorological file (type 'M')";
    if (type == 'C') what = "a clock file (type 'C')";
    Error(index, "RINEX VERSION / TYPE", "expected a navigation file, got " + what);
    return false;
  }

  void ReadHeaderLine(std::size_t i, std::string_view line, std::string_view label) {
    const auto index = static_cast<std::ptrdiff_t>(i);
    if (label == "RINEX VERSION / TYPE") {
      Error(index, "RINEX VERSION / TYPE", "repeated inside the header");
    } else if (label == "PGM / RUN BY / DATE") {
      nav_.program = std::string(Trim(Field(line, 0, 20)));
      nav_.run_by = std::string(Trim(Field(line, 20, 20)));
      nav_.date = std::string(Trim(Field(line, 40, 20)));
    } else if (label == "COMMENT") {
      nav_.comments.emplace_back(TrimRight(Field(line, 0, 60)));
    } else if (label == "ION ALPHA" || label == "ION BETA") {
      // RINEX 2 (and 3.00): 2X,4D12.4, GPS alpha_0..3 or beta_0..3. RTKLIB reads them in any
      // version; in 3.01 and later they are IONOSPHERIC CORR GPSA / GPSB.
      if (format_.major >= 3 && format_.version > 3.0 + 1e-9) {
        Warn(index,
             std::string(label),
             std::string("a RINEX 2 / 3.00 record in a RINEX 3.01+ file, read as IONOSPHERIC "
                         "CORR ") +
                 (label == "ION ALPHA" ? "GPSA" : "GPSB"));
      }
      ReadKlobucharHalf(
          index, line, 2, std::string(label), nav_.gps_klobuchar, label == "ION ALPHA", gps_);
    } else if (label == "IONOSPHERIC CORR") {
      ReadIonosphericCorr(index, line);
    } else if (label == "DELTA-UTC: A0,A1,T,W") {
      // RINEX 2: 3X,2D19.12,2I9; GPS - UTC polynomial (IS-GPS-200 20.3.3.5.2.4).
      TimeSystemCorrection c;
      c.type = "GPUT";
      const std::string field(label);
      const auto a0 = Number(index, Field(line, 3, 19), field + " A0");
      const auto a1 = Number(index, Field(line, 22, 19), field + " A1");
      const auto t = WholeNumber(index, Field(line, 41, 9), field + " T");
      const auto w = WholeNumber(index, Field(line, 50, 9), field + " W");
      if (a0 && a1 && t && w) {
        c.a0_s = *a0;
        c.a1_s_per_s = *a1;
        c.reference_sow = *t;
        c.reference_week = *w;
        AddTimeCorrection(std::move(c));
      }
    } else if (label == "CORR TO SYSTEM TIME") {
      // RINEX 2 GLONASS: 3I6,3X,D19.12, reference date and -TauC (GLONASST -> UTC(SU)).
      const std::string field(label);
      const auto year = WholeNumber(index, Field(line, 0, 6), field + " year");
      const auto month = WholeNumber(index, Field(line, 6, 6), field + " month");
      const auto day = WholeNumber(index, Field(line, 12, 6), field + " day");
      const auto tau_c = Number(index, Field(line, 21, 19), field + " -TauC");
      if (year && month && day && tau_c) {
        TimeSystemCorrection c;
        c.type = "GLUT";
        c.a0_s = *tau_c;
        const CivilTime date{*year, *month, *day, 0, 0, 0};
        if (IsValid(date)) {
          const GpsTime t = GpsTimeFromCivil(date);
          c.reference_week = t.Week();
          c.reference_sow = static_cast<int>(t.TowNs() / kNsPerSecond);
        } else if (!(*year == 0 && *month == 0 && *day == 0)) {
          Error(index, field, "invalid reference date " + QuoteShort(Trim(Field(line, 0, 18))));
          return;
        }
        AddTimeCorrection(std::move(c));
      }
    } else if (label == "TIME SYSTEM CORR") {
      ReadTimeSystemCorr(index, line);
    } else if (label == "LEAP SECONDS") {
      ReadLeapSeconds(index, line);
    }
    // MERGED FILE, DOI, LICENSE OF USE, STATION INFORMATION (RINEX 4.00): metadata only.
  }

  static bool IsKnownHeaderLabel(std::string_view label) {
    static constexpr std::array<std::string_view, 14> kLabels = {"PGM / RUN BY / DATE",
                                                                 "COMMENT",
                                                                 "ION ALPHA",
                                                                 "ION BETA",
                                                                 "IONOSPHERIC CORR",
                                                                 "DELTA-UTC: A0,A1,T,W",
                                                                 "CORR TO SYSTEM TIME",
                                                                 "TIME SYSTEM CORR",
                                                                 "LEAP SECONDS",
                                                                 "MERGED FILE",
                                                                 "DOI",
                                                                 "LICENSE OF USE",
                                                                 "STATION INFORMATION",
                                                                 "RINEX VERSION / TYPE"};
    return std::find(kLabels.begin(), kLabels.end(), label) != kLabels.end();
  }

  struct KlobucharSeen {
    bool alpha = false;
    bool beta = false;
  };

  void ReadKlobucharHalf(std::ptrdiff_t index,
                         std::string_view line,
                         std::size_t col,
                         const std::string& field_name,
                         KlobucharParams& params,
                         bool alpha,
                         KlobucharSeen& seen) {
    bool& already = alpha ? seen.alpha : seen.beta;
    if (already) {
      // RINEX 3.04 allows one set per time mark / satellite for BeiDou; the first is kept.
      ++nav_.skipped_records["header " + field_name];
      return;
    }
    std::array<double, 4> values{};
    bool ok = true;
    for (std::size_t k = 0; k < 4; ++k) {
      const auto v = Number(index, Field(line, col + 12 * k, 12), field_name);
      ok = ok && v.has_value();
      if (v) values[k] = *v;
    }
    if (!ok) return;
    (alpha ? params.alpha : params.beta) = values;
    already = true;
    params.valid = seen.alpha && seen.beta;
  }

  void ReadIonosphericCorr(std::ptrdiff_t index, std::string_view line) {
    // RINEX 3.04 table A5: A4,1X,4D12.4[,1X,A1,1X,I2].
    const std::string_view type = Trim(Field(line, 0, 4));
    const std::string field = "IONOSPHERIC CORR " + std::string(type);
    if (type == "GAL") {
      if (nav_.galileo_nequick_ai) {
        ++nav_.skipped_records["header " + field];
        return;
      }
      std::array<double, 3> ai{};
      bool ok = true;
      for (std::size_t k = 0; k < 4; ++k) {
        const auto v = Number(index, Field(line, 5 + 12 * k, 12), field);
        ok = ok && v.has_value();
        if (v && k < 3) ai[k] = *v;
      }
      if (ok) nav_.galileo_nequick_ai = ai;
      return;
    }
    struct Target {
      std::string_view prefix;
      KlobucharParams* params;
      KlobucharSeen* seen;
    };
    const std::array<Target, 3> targets = {{{"GPS", &nav_.gps_klobuchar, &gps_},
                                            {"BDS", &nav_.bds_klobuchar, &bds_},
                                            {"QZS", &nav_.qzss_klobuchar, &qzss_}}};
    if (type.size() == 4 && (type[3] == 'A' || type[3] == 'B')) {
      for (const Target& target : targets) {
        if (type.substr(0, 3) == target.prefix) {
          ReadKlobucharHalf(index, line, 5, field, *target.params, type[3] == 'A', *target.seen);
          return;
        }
      }
      if (type.substr(0, 3) == "IRN") {  // IRNSS Klobuchar: no place in NavData, counted
        ++nav_.skipped_records["header " + field];
        return;
      }
    }
    Error(index,
          "IONOSPHERIC CORR",
          "unknown correction type " + QuoteShort(type) +
              ", expected GAL, GPSA, GPSB, BDSA, BDSB, QZSA, QZSB, IRNA or IRNB");
  }

  void ReadTimeSystemCorr(std::ptrdiff_t index, std::string_view line) {
    // RINEX 3.04 table A5: A4,1X,D17.10,D16.9,1X,I6,1X,I4,1X,A5,1X,I2.
    const std::string_view type = Trim(Field(line, 0, 4));
    const std::string field = "TIME SYSTEM CORR " + std::string(type);
    if (type.size() != 4 ||
        !std::all_of(type.begin(), type.end(), [](char c) { return c >= 'A' && c <= 'Z'; })) {
      Error(index,
            "TIME SYSTEM CORR",
            "expected a correction type such as 'GPUT', got " + QuoteShort(type));
      return;
    }
    const auto a0 = Number(index, Field(line, 5, 17), field + " a0");
    const auto a1 = Number(index, Field(line, 22, 16), field + " a1");
    const auto t = WholeNumber(index, Field(line, 38, 7), field + " T");
    const auto w = WholeNumber(index, Field(line, 45, 5), field + " W");
    if (!(a0 && a1 && t && w)) return;
    TimeSystemCorrection c;
    c.type = std::string(type);
    c.a0_s = *a0;
    c.a1_s_per_s = *a1;
    c.reference_sow = *t;
    c.reference_week = *w;
    AddTimeCorrection(std::move(c));
  }

  void AddTimeCorrection(TimeSystemCorrection c) {
    for (const TimeSystemCorrection& known : nav_.time_corrections) {
      if (known.type == c.type) {
        ++nav_.skipped_records["header TIME SYSTEM CORR " + c.type];
        return;
      }
    }
    nav_.time_corrections.push_back(std::move(c));
  }

  void ReadLeapSeconds(std::ptrdiff_t index, std::string_view line) {
    // RINEX 3.04 table A5: I6 (current), I6, I6, I6, A3 (time system: blank = GPS, "BDS").
    if (IsBlank(Field(line, 0, 6))) {
      Warn(index,
           "LEAP SECONDS",
           "blank: the number of leap seconds is unknown (an optional record), left out");
      return;
    }
    const auto leap = WholeNumber(index, Field(line, 0, 6), "LEAP SECONDS");
    if (!leap) return;
    int gps_minus_utc_s = *leap;
    const std::string_view system = Trim(Field(line, 24, 3));
    // BDT - UTC is GPST - UTC - 14 s. RINEX 3.04 flags it with "BDS"; a RINEX 3.02 BeiDou file
    // (HKSC's) gives it without the flag. A value below 14 s cannot be GPST - UTC after
    // 2006-01-01, when BDT began, so in a BeiDou-only file it is read as BDT - UTC.
    if (system == "BDS" || system == "BDT" ||
        (system.empty() && format_.system == 'C' && gps_minus_utc_s < 14)) {
      gps_minus_utc_s -= static_cast<int>(kBdtMinusGpst_s);
    }
    if (!nav_.leap_seconds) nav_.leap_seconds = gps_minus_utc_s;
  }

  void FinishHeader(std::size_t end_index) {
    const auto index = static_cast<std::ptrdiff_t>(end_index);
    const auto check = [&](const KlobucharSeen& seen, std::string_view a, std::string_view b) {
      if (seen.alpha != seen.beta) {
        Error(index,
              std::string(seen.alpha ? b : a),
              "missing from the header (" + std::string(seen.alpha ? a : b) + " is given)");
      }
    };
    if (format_.major == 2) {
      check(gps_, "ION ALPHA", "ION BETA");
    } else {
      check(gps_, "IONOSPHERIC CORR GPSA", "IONOSPHERIC CORR GPSB");
    }
    check(bds_, "IONOSPHERIC CORR BDSA", "IONOSPHERIC CORR BDSB");
    check(qzss_, "IONOSPHERIC CORR QZSA", "IONOSPHERIC CORR QZSB");
  }

  // ---------------------------------------------------------------------------------------
  // Records of RINEX 2 and 3: a start line with the satellite id, then continuation lines.

  bool LooksLikeRecordStart(std::string_view line) const {
    if (format_.major == 2) {
      // "I2,1X,I2.2": the satellite number ends in column 2, column 3 is blank.
      return line.size() >= 3 && IsDigit(line[1]) && (IsDigit(line[0]) || line[0] == ' ') &&
             line[2] == ' ';
    }
    if (format_.major == 4) return !line.empty() && line[0] == '>';
    // "A1,I2.2": a system letter then two digits (RINEX 3.00 allows "G 5"); a lower-case
    // letter is read too (with a warning).
    return line.size() >= 3 &&
           ((line[0] >= 'A' && line[0] <= 'Z') || (line[0] >= 'a' && line[0] <= 'z')) &&
           (IsDigit(line[1]) || line[1] == ' ') && IsDigit(line[2]);
  }

  bool IsContinuation(std::string_view line) const {
    const std::size_t indent = format_.major == 2 ? 3 : 4;
    const std::string_view head = line.substr(0, std::min(indent, line.size()));
    return std::all_of(head.begin(), head.end(), [](char c) { return c == ' '; });
  }

  void ReadRecordsV2V3(std::size_t i) {
    while (i < lines_.size() && !stopped_) {
      const std::string_view line = lines_[i];
      if (IsBlank(line)) {
        NoteBlankLine(i);
        ++i;
        continue;
      }
      if (!LooksLikeRecordStart(line)) {
        i = SkipGarbage(i);
        continue;
      }
      // The satellite and so the layout of the record.
      std::string_view id_text = format_.major == 2 ? Field(line, 0, 2) : Field(line, 0, 3);
      std::string upper_id;
      if (format_.major != 2 && id_text[0] >= 'a' && id_text[0] <= 'z') {
        upper_id = std::string(id_text);
        upper_id[0] = static_cast<char>(upper_id[0] - 'a' + 'A');
        if (const auto fixed = SatId::Parse(upper_id)) {
          lower_case_system_.Note(static_cast<std::ptrdiff_t>(i),
                                  "satellite id",
                                  "lower-case system letter: " + text::Quote(id_text) +
                                      " read as " + fixed->ToString());
        }
        id_text = upper_id;
      }
      if (format_.major == 3 && format_.version > 3.0 + 1e-9 && id_text[1] == ' ') {
        if (const auto padded = SatId::Parse(id_text)) {
          padded_prn_.Note(static_cast<std::ptrdiff_t>(i),
                           "satellite id",
                           text::Quote(id_text) + " read as " + padded->ToString() +
                               ": RINEX 3.01 and later write satellite numbers with two digits "
                               "(A1,I2.2)");
        }
      }
      std::optional<SatId> sat;
      if (format_.major == 2) {
        const char letter = format_.system;
        sat = SatId::Parse(std::string(1, letter) + std::string(id_text),
                           *ConstellationFromRinexLetter(letter));
      } else {
        sat = SatId::Parse(id_text);
      }
      const Constellation system =
          sat ? sat->constellation
              : ConstellationFromRinexLetter(format_.major == 2 ? format_.system : line[0])
                    .value_or(Constellation::kGps);
      RecordLayout layout = LayoutOf(system);
      if (format_.major == 2) layout.max_lines = layout.min_lines;  // no optional lines in 2.x
      const std::size_t end = RecordEnd(i, layout);
      if (!sat) {
        Error(static_cast<std::ptrdiff_t>(i), "satellite id", BadSatelliteMessage(id_text));
      } else {
        const int num_lines = static_cast<int>(end - i);
        if (num_lines < layout.min_lines) {
          ReportTruncated(i, end, *sat, num_lines, layout);
        } else {
          DecodeRecord(i, num_lines, *sat, format_.major == 2 ? kColumnsV2 : kColumnsV3);
        }
      }
      i = end;
    }
  }

  std::string BadSatelliteMessage(std::string_view id_text) const {
    const std::string got = QuoteShort(id_text);
    if (format_.major == 2) {
      return "expected a satellite number 1-" +
             std::to_string(MaxPrn(*ConstellationFromRinexLetter(format_.system))) + ", got " + got;
    }
    const auto c = ConstellationFromRinexLetter(id_text.empty() ? '?' : id_text[0]);
    if (!c) {
      return "expected a system letter G, R, E, C, J, S or I and a number, got " + got;
    }
    return "expected " + std::string(ToString(*c)) + " PRN 1-" + std::to_string(MaxPrn(*c)) +
           ", got " + got;
  }

  // One past the last line of the record starting at `start`: its continuation lines (blank
  // lines count while the record still needs lines), at most max_lines in all.
  std::size_t RecordEnd(std::size_t start, const RecordLayout& layout) const {
    std::size_t end = start + 1;
    int count = 1;
    while (end < lines_.size() && count < layout.max_lines) {
      const std::string_view line = lines_[end];
      if (IsBlank(line)) {
        if (count >= layout.min_lines) break;
      } else if (LooksLikeRecordStart(line) || !IsContinuation(line)) {
        break;
      }
      ++end;
      ++count;
    }
    return end;
  }

  void ReportTruncated(std::size_t start,
                       std::size_t end,
                       const SatId& sat,
                       int num_lines,
                       const RecordLayout& layout) {
    std::string message = "truncated record: " + std::to_string(num_lines) + " of the " +
                          std::to_string(layout.min_lines) + " lines of a " +
                          std::string(ToString(sat.constellation)) + " ephemeris";
    if (end >= lines_.size()) {
      message += ", the file ends at line " + std::to_string(lines_.size());
    } else if (LooksLikeRecordStart(lines_[end])) {
      message += ", line " + std::to_string(end + 1) + " starts another record";
    } else {
      message += ", line " + std::to_string(end + 1) + " is not a continuation line";
    }
    if (format_.major == 2 && layout.min_lines == 8 && num_lines == 4) {
      message += " (a GLONASS record in a GPS navigation file?)";
    }
    Error(static_cast<std::ptrdiff_t>(start), "ephemeris of " + sat.ToString(), message);
  }

  // Reports a run of lines that belong to no record and returns the next record start.
  std::size_t SkipGarbage(std::size_t i) {
    std::size_t end = i + 1;
    while (end < lines_.size() && !LooksLikeRecordStart(lines_[end])) ++end;
    std::size_t last = end;
    while (last > i + 1 && IsBlank(lines_[last - 1])) --last;
    std::string message =
        format_.major == 4
            ? "expected a record line starting with '>', got " + QuoteShort(TrimRight(lines_[i]))
            : "expected a record starting with a satellite id, got " +
                  QuoteShort(TrimRight(lines_[i]));
    if (last - i > 1) message += " (" + std::to_string(last - i) + " lines skipped)";
    // Four continuation lines right after a complete 4-line GLONASS record of a RINEX 2 file:
    // the second half of a GPS record.
    const bool four_continuations =
        last - i == 4 && std::all_of(lines_.begin() + static_cast<std::ptrdiff_t>(i),
                                     lines_.begin() + static_cast<std::ptrdiff_t>(last),
                                     [this](std::string_view l) { return IsContinuation(l); });
    if (format_.major == 2 && format_.system == 'R' && four_continuations) {
      message += " (a GPS record in a GLONASS navigation file?)";
    }
    Error(static_cast<std::ptrdiff_t>(i), "record", message);
    return end;
  }

  // ---------------------------------------------------------------------------------------
  // Epochs.

  // RINEX 3/4 "I4,5(1X,I2.2)" at column 4; RINEX 2 "I2.2,4(1X,I2),F5.1" at column 3.
  std::optional<CivilTime> ParseEpoch(std::size_t index,
                                      std::string_view line,
                                      const std::string& field,
                                      bool v2) {
    const std::string_view text = v2 ? Field(line, 3, 19) : Field(line, 4, 19);
    const auto fail = [&](std::string_view why, std::string_view got = {}) {
      Error(static_cast<std::ptrdiff_t>(index), field, std::string(why) + std::string(got));
      return std::optional<CivilTime>();
    };
    const std::string_view expected =
        v2 ? "expected 'yy mm dd hh mm ss.s'" : "expected 'yyyy mm dd hh mm ss'";
    const bool lead_ok = v2 || (line.size() > 3 && line[3] == ' ');
    if (text.size() < 19 || !lead_ok) return fail(expected, ", got " + QuoteShort(text));
    struct Part {
      std::size_t col, width;
    };
    const std::array<Part, 5> parts =
        v2 ? std::array<Part, 5>{{{0, 2}, {3, 2}, {6, 2}, {9, 2}, {12, 2}}}
           : std::array<Part, 5>{{{0, 4}, {5, 2}, {8, 2}, {11, 2}, {14, 2}}};
    std::array<int, 5> values{};
    for (std::size_t k = 0; k < parts.size(); ++k) {
      const std::size_t sep = parts[k].col + parts[k].width;
      const bool sep_ok = v2 ? (k == 4 || text[sep] == ' ') : text[sep] == ' ';
      const std::string_view token = Trim(text.substr(parts[k].col, parts[k].width));
      const std::optional<long long> v = text::ParseInt(token);
      if (!v || !sep_ok || (token.size() && token[0] == '-')) {
        return fail(expected, ", got " + QuoteShort(text));
      }
      values[k] = static_cast<int>(*v);
    }
    CivilTime civil;
    if (v2) {
      const std::optional<double> sec = text::ParseDouble(text.substr(14, 5));
      if (!sec || !(*sec >= 0.0 && *sec < 61.0)) return fail(expected, ", got " + QuoteShort(text));
      civil.second_ns = std::llround(*sec * 1e9);
      civil.year = values[0] < 80 ? 2000 + values[0] : 1900 + values[0];
    } else {
      const std::string_view token = Trim(text.substr(17, 2));
      const std::optional<long long> sec = text::ParseInt(token);
      if (!sec || token[0] == '-') return fail(expected, ", got " + QuoteShort(text));
      civil.second_ns = *sec * kNsPerSecond;
      civil.year = values[0];
    }
    civil.month = values[1];
    civil.day = values[2];
    civil.hour = values[3];
    civil.minute = values[4];
    if (!IsValid(civil) || civil.year < 1980 || civil.year > 2200) {
      char buf[80];
      std::snprintf(buf,
                    sizeof buf,
                    "invalid date and time %04d-%02d-%02d %02d:%02d:",
                    civil.year,
                    civil.month,
                    civil.day,
                    civil.hour,
                    civil.minute);
      char sec[16];
      if (civil.second_ns % kNsPerSecond == 0) {
        std::snprintf(
            sec, sizeof sec, "%02lld", static_cast<long long>(civil.second_ns / kNsPerSecond));
      } else {
        std::snprintf(sec, sizeof sec, "%04.1f", civil.Second());
      }
      return fail(buf, sec);
    }
    return civil;
  }

  // ---------------------------------------------------------------------------------------
  // Decoding one record into NavData.

  // Parses every number of the record; reports each bad one. The record is kept only if all
  // are good. Text past the last field is an error too.
  bool ParseNumbers(std::size_t start,
                    int num_lines,
                    const SatId& sat,
                    const ColumnLayout& columns,
                    const RecordLayout& layout,
                    RecordValues& values) {
    bool ok = true;
    int v = 0;
    const std::string suffix = " of " + sat.ToString();
    for (int k = 0; k < num_lines; ++k) {
      const std::size_t index = start + static_cast<std::size_t>(k);
      const std::string_view line = lines_[index];
      const std::size_t col0 = k == 0 ? columns.first_line_col : columns.continuation_col;
      const int count = k == 0 ? 3 : 4;
      for (int f = 0; f < count; ++f, ++v) {
        const std::size_t col = col0 + static_cast<std::size_t>(f) * kNumberWidth;
        const auto value = Number(static_cast<std::ptrdiff_t>(index),
                                  Field(line, col, kNumberWidth),
                                  layout.names[static_cast<std::size_t>(v)],
                                  suffix);
        ok = ok && value.has_value();
        values[static_cast<std::size_t>(v)] = value.value_or(0.0);
      }
      if (line.size() > columns.line_width && !IsBlank(line.substr(columns.line_width))) {
        Error(static_cast<std::ptrdiff_t>(index),
              "ephemeris of " + sat.ToString(),
              "unexpected text after column " + std::to_string(columns.line_width) + ": " +
                  QuoteShort(TrimRight(line.substr(columns.line_width))));
        ok = false;
      }
    }
    for (int rest = v; rest < kMaxRecordValues; ++rest)
      values[static_cast<std::size_t>(rest)] = 0.0;
    return ok;
  }

  bool CheckWeek(std::size_t index, double week, const std::string& field) {
    if (!(week >= 0.0 && week < 100000.0 && week == std::floor(week))) {
      Error(static_cast<std::ptrdiff_t>(index),
            field,
            "expected a whole week number, got " + Format(week));
      return false;
    }
    return true;
  }

  static std::string Format(double x) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.12G", x);
    return buf;
  }

  // Decodes a record whose lines were found complete (RINEX 2, 3, or the body of a RINEX 4
  // EPH record) and stores it when every field is good.
  void DecodeRecord(std::size_t start,
                    int num_lines,
                    const SatId& sat,
                    const ColumnLayout& columns) {
    const RecordLayout& layout = LayoutOf(sat.constellation);
    const std::string suffix = " of " + sat.ToString();
    const bool v2 = format_.major == 2;
    const std::optional<CivilTime> label = ParseEpoch(start, lines_[start], "epoch" + suffix, v2);
    RecordValues v{};
    const bool numbers_ok = ParseNumbers(start, num_lines, sat, columns, layout, v);
    if (!label || !numbers_ok) return;
    const GpsTime epoch = GpsTimeFromCivil(*label, rinex::NavEpochScale(sat.constellation));
    const auto source_line = static_cast<int>(start + 1);
    switch (sat.constellation) {
      case Constellation::kGlonass:
        DecodeGlonass(start, sat, *label, epoch, v, source_line);
        return;
      case Constellation::kSbas:
        // RINEX 3.04 table A16: an SBAS state vector in km (GPST). NavData has no place for
        // it; counted so that nothing disappears silently.
        ++nav_.skipped_records["EPH S SBAS"];
        return;
      default:
        DecodeKepler(start, sat, epoch, v, source_line);
        return;
    }
  }

  void DecodeKepler(std::size_t start,
                    const SatId& sat,
                    const GpsTime& toc,
                    const RecordValues& v,
                    int source_line) {
    const RecordLayout& layout = LayoutOf(sat.constellation);
    const std::string suffix = " of " + sat.ToString();
    KeplerEphemeris eph;
    eph.sat = sat;
    eph.toc = toc;
    eph.af0_s = v[0];
    eph.af1_s_per_s = v[1];
    eph.af2_s_per_s2 = v[2];
    eph.iode = v[3];  // IODE, IODnav, AODE or IODEC
    eph.crs_m = v[4];
    eph.delta_n_rad_per_s = v[5];
    eph.m0_rad = v[6];
    eph.cuc_rad = v[7];
    eph.eccentricity = v[8];
    eph.cus_rad = v[9];
    eph.sqrt_a_sqrtm = v[10];
    eph.toe_sow_s = v[11];
    eph.cic_rad = v[12];
    eph.omega0_rad = v[13];
    eph.cis_rad = v[14];
    eph.i0_rad = v[15];
    eph.crc_m = v[16];
    eph.omega_rad = v[17];
    eph.omega_dot_rad_per_s = v[18];
    eph.idot_rad_per_s = v[19];
    eph.codes_on_l2 = v[20];  // codes on L2, Galileo data sources, spare for BeiDou/IRNSS
    eph.week = v[21];
    eph.accuracy_m = v[23];
    eph.health = v[24];
    eph.tgd_s = v[25];
    eph.transmission_time_sow_s = v[27];
    switch (sat.constellation) {
      case Constellation::kGps:
      case Constellation::kQzss:  // tables A6 and A12
        eph.l2p_data_flag = v[22];
        eph.iodc = v[26];
        eph.fit_interval_h = v[28];
        break;
      case Constellation::kGalileo:  // table A8: BGD(E5a,E1), BGD(E5b,E1)
        eph.tgd2_s = v[26];
        break;
      case Constellation::kBeidou:  // table A14: TGD1, TGD2, AODC
        eph.tgd2_s = v[26];
        eph.iodc = v[28];
        break;
      default:  // IRNSS, table A18
        break;
    }

    // The row index of the week and toe fields, for the line number of their diagnostics.
    const std::size_t orbit3_line = start + 3;  // toe
    const std::size_t orbit5_line = start + 5;  // week
    bool ok = CheckWeek(orbit5_line, eph.week, std::string(layout.names[21]) + suffix);
    if (!(eph.toe_sow_s >= 0.0 && eph.toe_sow_s < static_cast<double>(kSecondsPerWeek))) {
      Error(static_cast<std::ptrdiff_t>(orbit3_line),
            "toe" + suffix,
            "expected seconds of week in [0, 604800), got " + Format(eph.toe_sow_s));
      ok = false;
    }
    if (!ok) return;

    // toe from the week of the record, in the system's own scale. GPS, QZSS, Galileo and IRNSS
    // weeks in RINEX are GPS-aligned; BeiDou's are BDT weeks (BDS-SIS-ICD-B1I 5.2.4.6).
    // Old RINEX 2 files give the GPS week modulo 1024 (and some writers the Galileo week of
    // GST): a toe more than half a week from toc is replaced by the one nearest toc.
    const int week = static_cast<int>(eph.week);
    if (sat.constellation == Constellation::kBeidou) {
      eph.toe = GpsTimeFromBdsWeekSow(week, eph.toe_sow_s);
      if (std::abs(eph.toe - toc) > kHalfWeek_s) {
        const std::int64_t bdt_shift_ns = kBdtMinusGpst_s * kNsPerSecond;
        eph.toe = NearestWithTow(toc.PlusNs(bdt_shift_ns), eph.toe_sow_s).PlusNs(-bdt_shift_ns);
      }
    } else {
      eph.toe = GpsTime::FromWeekTow(week, eph.toe_sow_s);
      if (std::abs(eph.toe - toc) > kHalfWeek_s) eph.toe = NearestWithTow(toc, eph.toe_sow_s);
    }
    eph.source_line = source_line;
    nav_.kepler[sat].push_back(eph);
  }

  void DecodeGlonass(std::size_t start,
                     const SatId& sat,
                     const CivilTime& utc_label,
                     const GpsTime& toe,
                     const RecordValues& v,
                     int source_line) {
    const std::string suffix = " of " + sat.ToString();
    // Frequency number k: RINEX 2.11 and 3.04 allow -7..+13 (GLONASS ICD 5.1 table 3.1 uses
    // -7..+6 since 2005).
    const double k = v[10];
    if (!(k >= -7.0 && k <= 13.0 && k == std::floor(k))) {
      Error(static_cast<std::ptrdiff_t>(start + 2),
            "frequency number" + suffix,
            "expected a whole number in [-7, 13], got " + Format(k));
      return;
    }
    GlonassEphemeris eph;
    eph.sat = sat;
    eph.toe = toe;            // tb: the record epoch, UTC(SU) in the file (RINEX 3.04 table A10)
    eph.clock_bias_s = v[0];  // -TauN
    eph.gamma_n = v[1];
    eph.message_frame_time_s = v[2];
    if (format_.major == 2) {
      // RINEX 2.11 table A11 gives tk in seconds of the UTC day; RINEX 3 in seconds of the
      // UTC week. Convert to the week, taking the day nearest the epoch (tk precedes tb by
      // minutes, so it can fall on the previous day just after midnight).
      const CivilTime midnight{utc_label.year, utc_label.month, utc_label.day, 0, 0, 0};
      const std::int64_t days = GpsTimeFromCivil(midnight).ns() / (86400 * kNsPerSecond);
      const double day_start_s = static_cast<double>(((days % 7) + 7) % 7) * 86400.0;
      const double tod_s = utc_label.hour * 3600.0 + utc_label.minute * 60.0 + utc_label.Second();
      double tk_s = v[2];
      if (tk_s - tod_s > 43200.0) tk_s -= 86400.0;
      if (tod_s - tk_s > 43200.0) tk_s += 86400.0;
      eph.message_frame_time_s = day_start_s + tk_s;
    }
    eph.pos_ecef_m = Eigen::Vector3d(v[3], v[7], v[11]) * kKmToM;
    eph.vel_ecef_mps = Eigen::Vector3d(v[4], v[8], v[12]) * kKmToM;
    eph.acc_ecef_mps2 = Eigen::Vector3d(v[5], v[9], v[13]) * kKmToM;
    eph.health = v[6];
    eph.frequency_number = static_cast<int>(k);
    eph.age_days = v[14];
    eph.source_line = source_line;
    nav_.glonass[sat].push_back(eph);
  }

  // ---------------------------------------------------------------------------------------
  // RINEX 4.00 records: "> EPH G01 LNAV" (A1,1X,A3,1X,A3,1X,A4) and the lines up to the next
  // '>' line.

  // A blank line between records carries nothing (RTKLIB skips it too); blank lines at the end
  // of the file are not worth a word.
  void NoteBlankLine(std::size_t i) {
    if (last_nonblank_ == kNoLine) {
      last_nonblank_ = lines_.size();
      while (last_nonblank_ > 0 && IsBlank(lines_[last_nonblank_ - 1])) --last_nonblank_;
    }
    if (i < last_nonblank_) {
      blank_record_lines_.Note(
          static_cast<std::ptrdiff_t>(i), "record", "blank line between records skipped");
    }
  }

  void ReadRecordsV4(std::size_t i) {
    while (i < lines_.size() && !stopped_) {
      const std::string_view line = lines_[i];
      if (IsBlank(line)) {
        NoteBlankLine(i);
        ++i;
        continue;
      }
      if (line[0] != '>') {
        i = SkipGarbage(i);
        continue;
      }
      std::size_t end = i + 1;
      while (end < lines_.size() && !(lines_[end].size() && lines_[end][0] == '>')) ++end;
      std::size_t body_end = end;
      while (body_end > i + 1 && IsBlank(lines_[body_end - 1])) --body_end;
      ReadRecordV4(i, body_end);
      i = end;
    }
  }

  // Message types that RINEX 4.00 (table A3) defines for ephemerides, per system.
  static bool KnownEphemerisType(Constellation c, std::string_view type) {
    switch (c) {
      case Constellation::kGps:
      case Constellation::kQzss:
        return type == "LNAV" || type == "CNAV" || type == "CNV2";
      case Constellation::kGalileo:
        return type == "INAV" || type == "FNAV";
      case Constellation::kGlonass:
        return type == "FDMA" || type == "L1OC" || type == "L3OC";
      case Constellation::kBeidou:
        return type == "D1" || type == "D2" || type == "CNV1" || type == "CNV2" || type == "CNV3";
      case Constellation::kSbas:
        return type == "SBAS";
      case Constellation::kIrnss:
        return type == "LNAV" || type == "L1NV";
    }
    return false;
  }

  // The message types decoded into ephemerides; the others are counted.
  static bool DecodedEphemerisType(Constellation c, std::string_view type) {
    switch (c) {
      case Constellation::kGps:
      case Constellation::kQzss:
      case Constellation::kIrnss:
        return type == "LNAV";
      case Constellation::kGalileo:
        return type == "INAV" || type == "FNAV";
      case Constellation::kGlonass:
        return type == "FDMA";
      case Constellation::kBeidou:
        return type == "D1" || type == "D2";
      case Constellation::kSbas:
        return false;
    }
    return false;
  }

  void ReadRecordV4(std::size_t start, std::size_t body_end) {
    const std::string_view line = lines_[start];
    const auto index = static_cast<std::ptrdiff_t>(start);
    const std::string_view kind = Trim(Field(line, 2, 3));
    const std::string_view id_text = Field(line, 6, 3);
    const std::string_view type = Trim(Field(line, 10, 4));
    if (kind != "EPH" && kind != "STO" && kind != "EOP" && kind != "ION") {
      Error(index,
            "record type",
            "expected EPH, STO, EOP or ION after '>', got " + QuoteShort(TrimRight(line)));
      return;
    }
    const std::optional<SatId> sat = SatId::Parse(id_text);
    if (!sat) {
      Error(index, "satellite id", BadSatelliteMessage(id_text));
      return;
    }
    const std::string key =
        std::string(kind) + " " + ToRinexLetter(sat->constellation) + " " + std::string(type);
    if (type.empty()) {
      Error(index, "message type of " + sat->ToString(), "missing after the satellite id");
      return;
    }
    if (kind == "EPH") {
      if (!KnownEphemerisType(sat->constellation, type)) {
        Error(index,
              "message type of " + sat->ToString(),
              "unknown " + std::string(ToString(sat->constellation)) + " ephemeris message type " +
                  QuoteShort(type));
        return;
      }
      if (!DecodedEphemerisType(sat->constellation, type)) {
        ++nav_.skipped_records[key];
        return;
      }
      ReadEphemerisV4(start, body_end, *sat, type);
      return;
    }
    if (kind == "ION") {
      ReadIonosphereV4(start, body_end, *sat, type, key);
      return;
    }
    ++nav_.skipped_records[key];  // STO and EOP: no place in NavData
  }

  void ReadEphemerisV4(std::size_t start,
                       std::size_t body_end,
                       const SatId& sat,
                       std::string_view type) {
    const RecordLayout& layout = LayoutOf(sat.constellation);
    const std::size_t first = start + 1;
    const int num_lines = static_cast<int>(body_end - first);
    const std::string what =
        std::string(ToString(sat.constellation)) + " " + std::string(type) + " ephemeris";
    if (num_lines < layout.min_lines) {
      Error(static_cast<std::ptrdiff_t>(start),
            "ephemeris of " + sat.ToString(),
            "truncated record: " + std::to_string(num_lines) + " of the " +
                std::to_string(layout.min_lines) + " lines of a " + what);
      return;
    }
    if (num_lines > layout.max_lines) {
      Error(static_cast<std::ptrdiff_t>(first + static_cast<std::size_t>(layout.max_lines)),
            "ephemeris of " + sat.ToString(),
            "unexpected line after the " + std::to_string(layout.max_lines) + " lines of a " +
                what + ": " + QuoteShort(TrimRight(lines_[first + layout.max_lines])));
      return;
    }
    const std::string_view id_text = Field(lines_[first], 0, 3);
    if (SatId::Parse(id_text) != sat) {
      Error(static_cast<std::ptrdiff_t>(first),
            "satellite id",
            "expected " + sat.ToString() + " as in the '>' line, got " + QuoteShort(id_text));
      return;
    }
    for (std::size_t k = first + 1; k < body_end; ++k) {
      if (!IsContinuation(lines_[k])) {
        Error(static_cast<std::ptrdiff_t>(k),
              "ephemeris of " + sat.ToString(),
              "expected a continuation line indented by 4 columns, got " +
                  QuoteShort(TrimRight(lines_[k])));
        return;
      }
    }
    DecodeRecord(first, num_lines, sat, kColumnsV3);
  }

  // RINEX 4.00 ION records. Klobuchar (GPS/QZSS LNAV, BeiDou D1D2): epoch line with alpha0-2,
  // then alpha3, beta0-2, then beta3 (and a region code). Galileo IFNV (NeQuick-G): epoch line
  // with ai0-2, then the disturbance flags.
  void ReadIonosphereV4(std::size_t start,
                        std::size_t body_end,
                        const SatId& sat,
                        std::string_view type,
                        const std::string& key) {
    const Constellation c = sat.constellation;
    KlobucharParams* klobuchar = nullptr;
    if ((c == Constellation::kGps || c == Constellation::kQzss) && type == "LNAV") {
      klobuchar = c == Constellation::kGps ? &nav_.gps_klobuchar : &nav_.qzss_klobuchar;
    } else if (c == Constellation::kBeidou && type == "D1D2") {
      klobuchar = &nav_.bds_klobuchar;
    }
    const bool nequick = c == Constellation::kGalileo && type == "IFNV";
    if (!klobuchar && !nequick) {
      ++nav_.skipped_records[key];
      return;
    }
    const std::size_t first = start + 1;
    const int needed = klobuchar ? 3 : 2;
    const int num_lines = static_cast<int>(body_end - first);
    const std::string field = "ionosphere of " + sat.ToString();
    if (num_lines < needed) {
      Error(static_cast<std::ptrdiff_t>(start),
            field,
            "truncated record: " + std::to_string(num_lines) + " of the " + std::to_string(needed) +
                " lines of an ION " + std::string(type) + " record");
      return;
    }
    if (num_lines > needed) {
      Error(static_cast<std::ptrdiff_t>(first + static_cast<std::size_t>(needed)),
            field,
            "unexpected line after the " + std::to_string(needed) + " lines of an ION " +
                std::string(type) + " record: " +
                QuoteShort(TrimRight(lines_[first + static_cast<std::size_t>(needed)])));
      return;
    }
    const std::optional<CivilTime> label =
        ParseEpoch(first, lines_[first], "epoch of ION " + sat.ToString(), false);
    std::array<double, 12> v{};
    bool ok = label.has_value();
    int n = 0;
    for (int k = 0; k < num_lines; ++k) {
      const std::size_t index = first + static_cast<std::size_t>(k);
      const std::size_t col0 = k == 0 ? 23 : 4;
      for (int f = 0; f < (k == 0 ? 3 : 4); ++f, ++n) {
        const auto value = Number(static_cast<std::ptrdiff_t>(index),
                                  Field(lines_[index], col0 + static_cast<std::size_t>(f) * 19, 19),
                                  field);
        ok = ok && value.has_value();
        v[static_cast<std::size_t>(n)] = value.value_or(0.0);
      }
    }
    if (!ok) return;
    if (nequick) {
      if (nav_.galileo_nequick_ai) {
        ++nav_.skipped_records[key];
      } else {
        nav_.galileo_nequick_ai = std::array<double, 3>{v[0], v[1], v[2]};
      }
      return;
    }
    if (klobuchar->valid) {  // the first set is kept, later ones are counted
      ++nav_.skipped_records[key];
      return;
    }
    klobuchar->alpha = {v[0], v[1], v[2], v[3]};
    klobuchar->beta = {v[4], v[5], v[6], v[7]};
    klobuchar->valid = true;
  }

  std::vector<std::string_view> lines_;
  DiagnosticSink sink_;
  int max_errors_;
  bool stopped_ = false;
  FileFormat format_;
  NavData nav_;
  KlobucharSeen gps_, bds_, qzss_;
  RepeatedDeviation blank_record_lines_, padded_prn_, lower_case_system_;
  static constexpr std::size_t kNoLine = static_cast<std::size_t>(-1);
  std::size_t last_nonblank_ = kNoLine;  // one past the last non-blank line, once known
};

}  // namespace

std::string RinexNavReadOptions::Validate() const {
  if (!(max_errors >= 1)) {
    return "RinexNavReadOptions::max_errors = " + std::to_string(max_errors) + ", must be >= 1";
  }
  return "";
}

Parsed<NavData> ReadRinexNav(std::string_view text,
                             const std::string& name,
                             const RinexNavReadOptions& options) {
  assert(options.Validate().empty());
  return NavReader(text, name, options).Run();
}

Parsed<NavData> ReadRinexNavFile(const std::string& path, const RinexNavReadOptions& options) {
  const rinex::FileText file = rinex::ReadWholeFile(path);
  if (!file.error.empty()) {
    Parsed<NavData> result;
    result.errors.push_back(Diagnostic{path, 0, "", file.error});
    return result;
  }
  return ReadRinexNav(file.text, path, options);
}

Parsed<NavData> ReadRinexNavFiles(const std::vector<std::string>& paths,
                                  const RinexNavReadOptions& options) {
  Parsed<NavData> merged;
  bool first = true;
  for (const std::string& path : paths) {
    Parsed<NavData> one = ReadRinexNavFile(path, options);
    merged.errors.insert(merged.errors.end(),
                         std::make_move_iterator(one.errors.begin()),
                         std::make_move_iterator(one.errors.end()));
    merged.warnings.insert(merged.warnings.end(),
                           std::make_move_iterator(one.warnings.begin()),
                           std::make_move_iterator(one.warnings.end()));
    if (first) {
      merged.value = std::move(one.value);
      first = false;
    } else {
      merged.value.Merge(std::move(one.value));
    }
  }
  return merged;
}

}  // namespace canyon::gnss
