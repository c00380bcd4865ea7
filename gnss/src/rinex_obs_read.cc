// RINEX observation reader: RINEX 2.00-2.11, 3.00-3.05 and 4.00-4.02 (docs/rinex.md).
//
// The file is read once into memory and walked line by line as string_views into it; numbers go
// through std::from_chars (text::ParseDouble / ParseInt), epoch seconds through integer digits.
// Every malformed record becomes a Diagnostic "file:line: field: message" and reading goes on
// where that is safe: after a malformed epoch record the reader skips to the next line that
// looks like an epoch record, so one broken epoch costs one error, not one per line.
//
// Layout references: RINEX 2.11 tables A1 (header) and A2 (data records); RINEX 3.04 tables A1
// (header) and A3 (data records); RINEX 4.00 keeps the 3.04 observation data layout.
#include <algorithm>
#include <cassert>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "canyon/gnss/rinex_obs.h"
#include "rinex_obs_common.h"
#include "rinex_text.h"
#include "text_fields.h"

namespace canyon::gnss {
namespace {

using text::Field;
using text::IsBlank;
using text::Quote;
using text::Trim;

constexpr std::size_t kNpos = std::string_view::npos;

bool IsDigit(char ch) { return ch >= '0' && ch <= '9'; }

char CharAt(std::string_view line, std::size_t col) { return col < line.size() ? line[col] : ' '; }

std::string_view TrimRight(std::string_view s) {
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  return s;
}

// A line quoted for a message, shortened to its first `max_chars` characters.
std::string Excerpt(std::string_view line, std::size_t max_chars = 40) {
  line = TrimRight(line);
  if (line.size() <= max_chars) return Quote(line);
  return Quote(line.substr(0, max_chars)) + "...";
}

// RINEX files are printable ASCII (RINEX 3.04 section 2). Header text may also carry UTF-8
// (bytes >= 0x80) in comments and names, which real files do; data records may not.
std::size_t FindNonPrintable(std::string_view line, bool allow_utf8) {
  for (std::size_t i = 0; i < line.size(); ++i) {
    const auto ch = static_cast<unsigned char>(line[i]);
    if (ch >= 0x20 && ch < 0x7f) continue;
    if (allow_utf8 && ch >= 0x80) continue;
    return i;
  }
  return kNpos;
}

std::string NonPrintableMessage(std::string_view line, std::size_t col) {
  return "non-printable byte " + Quote(line.substr(col, 1)) + " in column " +
         std::to_string(col + 1) + " (binary data in a text file?)";
}

// "1 satellite", "3 satellites".
std::string Count(long long n, std::string_view noun) {
  std::string out = std::to_string(n) + " " + std::string(noun);
  if (n != 1) out += 's';
  return out;
}

// "expected a number, got '2.1O54E+07'"; NaN and infinities are named as such.
std::string ExpectedNumber(std::string_view token) {
  token = Trim(token);
  std::string lower(token);
  for (char& ch : lower) ch = static_cast<char>(ch >= 'A' && ch <= 'Z' ? ch - 'A' + 'a' : ch);
  if (lower.find("nan") != std::string::npos || lower.find("inf") != std::string::npos) {
    return "expected a finite number, got " + Quote(token);
  }
  return "expected a number, got " + Quote(token);
}

// An observation value. F14.3 fields take Clinger's fast path (W. D. Clinger, "How to read
// floating point numbers accurately", PLDI 1990): a decimal of at most 15 significant digits with
// k fraction digits is exactly m / 10^k with m and 10^k both exact doubles, and one IEEE division
// rounds that quotient correctly, so the result is bit-identical to std::from_chars. Anything
// else (exponents, more digits, junk) goes through text::ParseDouble.
std::optional<double> ParseObsNumber(std::string_view field) {
  static constexpr double kPow10[] = {
      1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15};
  std::size_t i = 0;
  const std::size_t n = field.size();
  while (i < n && field[i] == ' ') ++i;
  const bool negative = i < n && field[i] == '-';
  if (negative) ++i;
  std::uint64_t mantissa = 0;
  int digits = 0;
  int fraction_digits = -1;
  for (; i < n; ++i) {
    const char ch = field[i];
    if (IsDigit(ch)) {
      mantissa = mantissa * 10 + static_cast<std::uint64_t>(ch - '0');
      ++digits;
      if (fraction_digits >= 0) ++fraction_digits;
    } else if (ch == '.' && fraction_digits < 0) {
      fraction_digits = 0;
    } else {
      break;
    }
  }
  while (i < n && field[i] == ' ') ++i;
  if (i != n || digits == 0 || digits > 15) return text::ParseDouble(field);
  const double magnitude =
      static_cast<double>(mantissa) / kPow10[fraction_digits < 0 ? 0 : fraction_digits];
  return negative ? -magnitude : magnitude;
}

// Seconds "ss.sssssss" as integer nanoseconds, digit by digit, so that 27.0040000 is exactly
// 27.004 s (a double on the way would give 27.00399999...). A 10th decimal rounds the 9th.
std::optional<std::int64_t> ParseSecondsNs(std::string_view token) {
  token = Trim(token);
  std::size_t i = 0;
  std::int64_t whole = 0;
  int whole_digits = 0;
  while (i < token.size() && IsDigit(token[i])) {
    if (++whole_digits > 4) return std::nullopt;
    whole = whole * 10 + (token[i] - '0');
    ++i;
  }
  std::int64_t frac_ns = 0;
  int frac_digits = 0;
  if (i < token.size() && token[i] == '.') {
    ++i;
    std::int64_t scale = kNsPerSecond / 10;
    bool round_up = false;
    while (i < token.size() && IsDigit(token[i])) {
      const int digit = token[i] - '0';
      if (frac_digits < 9) {
        frac_ns += digit * scale;
        scale /= 10;
      } else if (frac_digits == 9) {
        round_up = digit >= 5;
      }
      ++frac_digits;
      ++i;
    }
    if (round_up) ++frac_ns;
  }
  if (i != token.size() || whole_digits + frac_digits == 0) return std::nullopt;
  return whole * kNsPerSecond + frac_ns;
}

// The six fields of a calendar time as they sit in a record.
struct TimeFields {
  std::string_view year, month, day, hour, minute, second;
};
enum class TimeStatus { kOk, kMalformed, kInvalid };

// RINEX 2.11 section 6.5: two-digit years 80-99 are 19xx, 00-79 are 20xx.
TimeStatus ParseCivil(const TimeFields& f, bool two_digit_year, CivilTime& out) {
  const auto year = text::ParseInt(f.year);
  const auto month = text::ParseInt(f.month);
  const auto day = text::ParseInt(f.day);
  const auto hour = text::ParseInt(f.hour);
  const auto minute = text::ParseInt(f.minute);
  const auto second_ns = ParseSecondsNs(f.second);
  if (!year || !month || !day || !hour || !minute || !second_ns) return TimeStatus::kMalformed;
  long long y = *year;
  if (two_digit_year) {
    if (!(y >= 0 && y <= 99)) return TimeStatus::kMalformed;
    y += y >= 80 ? 1900 : 2000;
  }
  const auto in = [](long long v, long long lo, long long hi) { return v >= lo && v <= hi; };
  // GNSS data before the GPS epoch cannot exist; the bounds also keep the casts below exact.
  if (!in(y, 1980, 2200) || !in(*month, 1, 12) || !in(*day, 1, 31) || !in(*hour, 0, 23) ||
      !in(*minute, 0, 59)) {
    return TimeStatus::kInvalid;
  }
  out = CivilTime{static_cast<int>(y),
                  static_cast<int>(*month),
                  static_cast<int>(*day),
                  static_cast<int>(*hour),
                  static_cast<int>(*minute),
                  *second_ns};
  return IsValid(out) ? TimeStatus::kOk : TimeStatus::kInvalid;
}

// The lines of a text in memory, without their terminators ("\n" or "\r\n").
class LineCursor {
 public:
  explicit LineCursor(std::string_view text) : text_(text) {}

  bool AtEnd() const { return pos_ >= text_.size(); }
  std::string_view Next() {
    prev_pos_ = pos_;
    prev_line_ = line_;
    const std::size_t newline = text_.find('\n', pos_);
    const std::size_t end = newline == kNpos ? text_.size() : newline;
    std::string_view line = text_.substr(pos_, end - pos_);
    pos_ = newline == kNpos ? text_.size() : newline + 1;
    ++line_;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return line;
  }
  // Steps back over the line Next() returned last (once).
  void Unget() {
    pos_ = prev_pos_;
    line_ = prev_line_;
  }
  // 1-based number of the line Next() returned last.
  int line() const { return line_; }
  std::string_view Rest() const { return text_.substr(std::min(pos_, text_.size())); }

 private:
  std::string_view text_;
  std::size_t pos_ = 0, prev_pos_ = 0;
  int line_ = 0, prev_line_ = 0;
};

// RINEX 2.11 table A2: " yy mm dd hh mm ss.sssssss  f nnn", or blank time fields for an event.
bool LooksLikeV2Epoch(std::string_view line) {
  if (line.size() < 29 || line[0] != ' ' || line[26] != ' ' || line[27] != ' ' ||
      !IsDigit(line[28])) {
    return false;
  }
  if (IsBlank(line.substr(1, 25))) return true;
  return line[3] == ' ' && line[6] == ' ' && line[9] == ' ' && line[12] == ' ' && line[18] == '.' &&
         IsDigit(line[2]) && IsDigit(line[5]) && IsDigit(line[8]) && IsDigit(line[11]) &&
         IsDigit(line[14]);
}

bool IsRinex2Type(std::string_view type) {
  if (type.size() != 2) return false;
  const char t = type[0], band = type[1];
  if (t == 'P') return band == '1' || band == '2';
  const bool type_ok = t == 'C' || t == 'L' || t == 'D' || t == 'S';
  const bool band_ok =
      band == '1' || band == '2' || band == '5' || band == '6' || band == '7' || band == '8';
  return type_ok && band_ok;
}

// RINEX 3.04 table A1 "TIME OF FIRST OBS": the default time system of a single-system file is
// that system's; GPS for mixed files (where the field is compulsory) and SBAS files.
TimeSystem DefaultTimeSystem(char file_system) {
  switch (file_system) {
    case 'R':
      return TimeSystem::kGlonasst;
    case 'E':
      return TimeSystem::kGst;
    case 'C':
      return TimeSystem::kBdt;
    case 'J':
      return TimeSystem::kQzsst;
    case 'I':
      return TimeSystem::kIrnsst;
    default:
      return TimeSystem::kGpst;
  }
}

// How the value columns of a satellite record map into ObsHeader::codes of its system.
struct ColumnLayout {
  std::vector<int> index;          // column -> index in ObsHeader::codes[c]; -1: dropped
  std::vector<double> scale;       // column -> SYS / SCALE FACTOR (1 without one)
  std::vector<std::string> names;  // column -> name in diagnostics ("C1C", or RINEX 2 "C1")
};

struct ScaleFactor {
  Constellation system = Constellation::kGps;
  int factor = 1;
  std::vector<ObsCode> codes;  // empty: every code of the system
};

// A header record whose list goes on in continuation lines.
enum class ListKind { kNone, kObsTypesV3, kObsTypesV2, kGlonassSlots, kPhaseShiftSats, kScale };
struct PendingList {
  ListKind kind = ListKind::kNone;
  std::string_view label;
  int line = 0;      // line of the record that announced the list
  int expected = 0;  // items announced
  int read = 0;      // items read so far
  Constellation system = Constellation::kGps;
  std::size_t index = 0;  // into phase_shifts / scale_factors_
};

// A deviation that repeats through the data (a blank-padded satellite number on every record):
// one warning at its first occurrence, with the count.
struct RepeatedDeviation {
  int first_line = 0;
  long count = 0;
  std::string field, message;  // of the first occurrence

  void Note(int line, std::string_view field_text, std::string_view message_text) {
    if (count++ == 0) {
      first_line = line;
      field = field_text;
      message = message_text;
    }
  }
};

// The UTF-8 encoding of U+FEFF, which some Windows editors and converters put before line 1.
constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";

class ObsReader {
 public:
  ObsReader(std::string_view text, const std::string& name, const RinexObsReadOptions& options)
      : text_(text),
        cursor_(text),
        sink_(name, options.strict),
        max_errors_(std::max(options.max_errors, 0)) {}

  Parsed<ObsData> Run() {
    if (text_.starts_with(kUtf8Bom)) {
      // Not ASCII (RINEX 3.04 section 2), and nothing but an encoding mark: dropped.
      Warn(1, "text", "UTF-8 byte order mark (EF BB BF) before the first record ignored");
      text_.remove_prefix(kUtf8Bom.size());
      cursor_ = LineCursor(text_);
    }
    CheckLineEnds();
    if (ReadHeader()) ReadData();
    Finish();
    for (const RepeatedDeviation* d : {&padded_prn_, &lower_case_system_, &blank_data_lines_}) {
      if (d->count == 0) continue;
      std::string message = d->message;
      if (d->count > 1) message += " (" + std::to_string(d->count) + " times, the first here)";
      Warn(d->first_line, d->field, std::move(message));
    }
    if (suppressed_ > 0) {
      sink_.Add(0,
                "",
                std::to_string(suppressed_) +
                    " more errors not listed (RinexObsReadOptions::max_errors = " +
                    std::to_string(max_errors_) + ")");
    }
    Parsed<ObsData> result;
    result.value = std::move(data_);
    result.errors = sink_.Take();
    result.warnings = sink_.TakeWarnings();
    return result;
  }

 private:
  ObsHeader& header() { return data_.header; }
  bool v2() const { return version_major_ == 2; }

  void Error(int line, std::string field, std::string message) {
    if (static_cast<int>(sink_.size()) < max_errors_) {
      sink_.Add(line, std::move(field), std::move(message));
    } else {
      ++suppressed_;
    }
  }

  // A deviation repaired (docs/rinex.md, "Deviations"): a warning, an error when strict.
  void Warn(int line, std::string field, std::string message) {
    if (sink_.strict()) {
      Error(line, std::move(field), std::move(message));
    } else {
      sink_.Warn(line, std::move(field), std::move(message));
    }
  }

  // LF and CRLF files read the same; a file that mixes them (pieces joined by different tools)
  // is read the same way too, and said once.
  void CheckLineEnds() {
    int line = 1;
    int crlf_first = 0, lf_first = 0;
    for (std::size_t p = text_.find('\n'); p != kNpos; p = text_.find('\n', p + 1), ++line) {
      const bool crlf = p > 0 && text_[p - 1] == '\r';
      int& first = crlf ? crlf_first : lf_first;
      if (first == 0) first = line;
      if (crlf_first > 0 && lf_first > 0) {
        Warn(line,
             "text",
             std::string("line ends mix CRLF and LF: this line ends in ") +
                 (crlf ? "CRLF" : "LF") + ", line " + std::to_string(crlf ? lf_first : crlf_first) +
                 " in " + (crlf ? "LF" : "CRLF") + " (read the same)");
        return;
      }
    }
  }

  // ---------------------------------------------------------------- header

  bool ReadHeader() {
    if (IsBlank(text_)) {
      Error(0, "RINEX VERSION / TYPE", "the file is empty, expected a RINEX observation file");
      return false;
    }
    const std::string_view first = cursor_.Next();
    if (const std::size_t bad = FindNonPrintable(first, false); bad != kNpos) {
      Error(1, "RINEX VERSION / TYPE", NonPrintableMessage(first, bad));
      return false;
    }
    if (Trim(Field(first, 60, 20)) != "RINEX VERSION / TYPE") {
      Error(1,
            "RINEX VERSION / TYPE",
            "expected the RINEX VERSION / TYPE record on line 1, got " + Excerpt(first));
      return false;
    }
    if (!ReadVersionRecord(first)) return false;

    bool end_found = false;
    while (!cursor_.AtEnd()) {
      const std::string_view line = cursor_.Next();
      const int line_no = cursor_.line();
      if (const std::size_t bad = FindNonPrintable(line, true); bad != kNpos) {
        Error(line_no, "text", NonPrintableMessage(line, bad));
        continue;
      }
      const std::string_view label = Trim(Field(line, 60, 20));
      if (label == "END OF HEADER") {
        FinishPending();
        end_found = true;
        break;
      }
      if (label.empty() && Trim(line) == "END OF HEADER") {
        // The label alone, not in columns 61-80 (georinex finds it anywhere on the line).
        const std::size_t col = line.find("END OF HEADER");
        Warn(line_no,
             "END OF HEADER",
             "in columns " + std::to_string(col + 1) + "-" + std::to_string(col + 13) +
                 " instead of 61-80; read as the end of the header");
        FinishPending();
        end_found = true;
        break;
      }
      if (IsBlank(line)) {
        // RTKLIB skips header lines without a label; a blank one carries nothing.
        Warn(line_no, "header record", "blank line in the header skipped");
        continue;
      }
      if (!rinex_obs::IsKnownHeaderLabel(label) && LooksLikeEpoch(line)) {
        FinishPending();
        Error(line_no,
              "END OF HEADER",
              "missing: the header runs into an epoch record without END OF HEADER");
        cursor_.Unget();
        end_found = true;
        break;
      }
      ReadHeaderRecord(line, label, line_no, /*in_event=*/false);
    }
    if (!end_found) {
      FinishPending();
      Error(cursor_.line(), "END OF HEADER", "missing: the file ends inside the header");
      return false;
    }
    return FinishHeader();
  }

  bool ReadVersionRecord(std::string_view line) {
    constexpr std::string_view kLabel = "RINEX VERSION / TYPE";
    const std::string_view version_text = Trim(Field(line, 0, 9));
    const auto version = text::ParseDouble(version_text);
    if (!version) {
      Error(1,
            std::string(kLabel),
            "expected a format version in columns 1-9, got " + Quote(version_text));
      return false;
    }
    // RINEX 2.12 was a draft with other meanings of C1/C2 and is deliberately not accepted.
    static constexpr int kSupported[] = {
        200, 201, 210, 211, 300, 301, 302, 303, 304, 305, 400, 401, 402};
    const long hundredths = std::lround(*version * 100.0);
    if (std::find(std::begin(kSupported), std::end(kSupported), hundredths) ==
            std::end(kSupported) ||
        std::fabs(*version * 100.0 - static_cast<double>(hundredths)) > 1e-6) {
      Error(1,
            std::string(kLabel),
            "unsupported RINEX version " + std::string(version_text) +
                " (canyon reads 2.00-2.11, 3.00-3.05 and 4.00-4.02)");
      return false;
    }
    version_major_ = static_cast<int>(hundredths / 100);
    version_hundredths_ = static_cast<int>(hundredths);
    header().version = static_cast<double>(hundredths) / 100.0;

    const char type = CharAt(line, 20);
    if (type != 'O') {
      Error(1,
            std::string(kLabel),
            "expected an observation file ('O'), got " + Quote(std::string_view(&type, 1)));
      return false;
    }
    char system = CharAt(line, 40);
    if (v2() && system == ' ') system = 'G';  // RINEX 2.11 table A1: blank = GPS
    if (system != 'M' && !ConstellationFromRinexLetter(system)) {
      Error(1,
            std::string(kLabel),
            "expected a satellite system (G, R, E, C, J, S, I or M) in column 41, got " +
                Quote(std::string_view(&system, 1)));
      system = 'M';
    }
    header().file_system = system;
    const auto single = ConstellationFromRinexLetter(system);
    default_system_ = single ? *single : Constellation::kGps;
    return true;
  }

  bool LooksLikeEpoch(std::string_view line) const {
    return v2() ? LooksLikeV2Epoch(line) : (!line.empty() && line[0] == '>');
  }

  // One header record, in the header or among the header lines of an event epoch (flags 2-5),
  // where only the records that change how the data are read are applied.
  void ReadHeaderRecord(std::string_view line, std::string_view label, int line_no, bool in_event) {
    if (pending_.kind != ListKind::kNone) {
      if (label == pending_.label && IsContinuation(line)) {
        ReadListItems(line, line_no);
        return;
      }
      FinishPending();
    }
    if (label.empty()) {
      Error(line_no,
            "header record",
            "no header label in columns 61-80 (the line has " + std::to_string(line.size()) +
                " characters)");
      return;
    }
    const std::string lbl(label);
    // Records that define how data records are laid out: applied in events as well.
    if (label == "SYS / # / OBS TYPES" || label == "# / TYPES OF OBSERV") {
      if ((label == "# / TYPES OF OBSERV") != v2()) {
        Error(line_no,
              lbl,
              "not a record of RINEX " + VersionText() + " observation files (use " +
                  (v2() ? "# / TYPES OF OBSERV" : "SYS / # / OBS TYPES") + ")");
        return;
      }
      if (v2()) {
        ReadObsTypesV2(line, line_no, label);
      } else {
        ReadObsTypesV3(line, line_no, label);
      }
      return;
    }
    if (label == "SYS / SCALE FACTOR") {
      ReadScaleFactor(line, line_no, label);
      return;
    }
    if (label == "WAVELENGTH FACT L1/2") {
      ReadWavelengthFactor(line, line_no);
      return;
    }
    if (!rinex_obs::IsKnownHeaderLabel(label)) {
      Error(line_no, "header label", "unknown header label " + Quote(label));
      return;
    }
    if (in_event) return;  // other records in events are kept verbatim only

    ObsHeader& h = header();
    if (label == "COMMENT") {
      h.comments.emplace_back(TrimRight(Field(line, 0, 60)));
    } else if (label == "PGM / RUN BY / DATE") {
      h.program = Trim(Field(line, 0, 20));
      h.run_by = Trim(Field(line, 20, 20));
      h.date = Trim(Field(line, 40, 20));
    } else if (label == "MARKER NAME") {
      h.marker_name = Trim(Field(line, 0, 60));
    } else if (label == "MARKER NUMBER") {
      h.marker_number = Trim(Field(line, 0, 20));
    } else if (label == "MARKER TYPE") {
      h.marker_type = Trim(Field(line, 0, 20));
    } else if (label == "OBSERVER / AGENCY") {
      h.observer = Trim(Field(line, 0, 20));
      h.agency = Trim(Field(line, 20, 40));
    } else if (label == "REC # / TYPE / VERS") {
      h.receiver_number = Trim(Field(line, 0, 20));
      h.receiver_type = Trim(Field(line, 20, 20));
      h.receiver_version = Trim(Field(line, 40, 20));
    } else if (label == "ANT # / TYPE") {
      h.antenna_number = Trim(Field(line, 0, 20));
      h.antenna_type = Trim(Field(line, 20, 20));
    } else if (label == "APPROX POSITION XYZ") {
      Eigen::Vector3d xyz;
      if (IsBlank(Field(line, 0, 42))) {
        // Moving receivers' files often leave it blank; RTKLIB reads 0, 0, 0 (unknown).
        Warn(line_no, lbl, "blank: the approximate position is unknown, left out");
      } else if (ReadVector3(line, line_no, lbl, xyz)) {
        h.approx_pos_ecef = xyz;
      }
    } else if (label == "ANTENNA: DELTA H/E/N") {
      Eigen::Vector3d hen;
      if (IsBlank(Field(line, 0, 42))) {
        Warn(line_no, lbl, "blank: read as 0 m (height, east, north), as RTKLIB reads it");
        h.antenna_delta_hen_m = Eigen::Vector3d::Zero();
      } else if (ReadVector3(line, line_no, lbl, hen)) {
        h.antenna_delta_hen_m = hen;
      }
    } else if (label == "SIGNAL STRENGTH UNIT") {
      h.signal_strength_unit = Trim(Field(line, 0, 20));
    } else if (label == "INTERVAL") {
      const std::string_view field = Field(line, 0, 10);
      const auto interval = text::ParseDouble(field);
      if (IsBlank(field)) {
        Warn(line_no, lbl, "blank: the interval is unknown (an optional record), left out");
      } else if (!interval || !(*interval >= 0.0)) {
        Error(
            line_no, lbl, "expected an interval >= 0 s in columns 1-10, got " + Quote(Trim(field)));
      } else {
        h.interval_s = *interval;
      }
    } else if (label == "TIME OF FIRST OBS" || label == "TIME OF LAST OBS") {
      ReadTimeOfObs(line, line_no, label);
    } else if (label == "RCV CLOCK OFFS APPL") {
      const std::string_view field = Field(line, 0, 6);
      const auto applied = text::ParseInt(field);
      if (IsBlank(field)) {
        h.rx_clock_offset_applied = false;
      } else if (!applied || (*applied != 0 && *applied != 1)) {
        Error(line_no, lbl, "expected 0 or 1 in columns 1-6, got " + Quote(Trim(field)));
      } else {
        h.rx_clock_offset_applied = *applied == 1;
      }
    } else if (label == "SYS / PHASE SHIFT" || label == "SYS / PHASE SHIFTS") {
      ReadPhaseShift(line, line_no, label);
    } else if (label == "GLONASS SLOT / FRQ #") {
      ReadGlonassSlots(line, line_no, label);
    } else if (label == "GLONASS COD/PHS/BIS") {
      ReadGlonassBiases(line, line_no);
    } else if (label == "LEAP SECONDS") {
      if (IsBlank(Field(line, 0, 6))) {
        Warn(line_no, lbl, "blank: the number of leap seconds is unknown (an optional record), "
                           "left out");
      } else if (const auto n =
                     ReadCount(line, line_no, lbl, 0, 6, "a number of leap seconds")) {
        h.leap_seconds = *n;
      }
    } else if (label == "# OF SATELLITES") {
      if (IsBlank(Field(line, 0, 6))) {
        Warn(line_no, lbl, "blank: the number of satellites is unknown (an optional record), "
                           "left out");
      } else if (const auto n = ReadCount(line, line_no, lbl, 0, 6, "a number of satellites")) {
        h.num_satellites = *n;
      }
    }
    // PRN / # OF OBS, SYS / DCBS APPLIED, SYS / PCVS APPLIED, ANTENNA: DELTA X/Y/Z, B.SIGHT,
    // ZERODIR, PHASECENTER, CENTER OF MASS, MARKER / receiver records of moving platforms, DOI,
    // LICENSE OF USE, STATION INFORMATION and navigation/meteorological labels: read, not
    // modelled (docs/rinex.md lists them).
  }

  std::string VersionText() const {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%d.%02d", version_hundredths_ / 100, version_hundredths_ % 100);
    return buf;
  }

  bool ReadVector3(std::string_view line,
                   int line_no,
                   const std::string& label,
                   Eigen::Vector3d& out) {
    for (int i = 0; i < 3; ++i) {
      const std::string_view field = Field(line, 14 * static_cast<std::size_t>(i), 14);
      const auto v = text::ParseDouble(field);
      if (!v) {
        Error(line_no,
              label,
              ExpectedNumber(field) + " in columns " + std::to_string(14 * i + 1) + "-" +
                  std::to_string(14 * i + 14));
        return false;
      }
      out[i] = *v;
    }
    return true;
  }

  std::optional<int> ReadCount(std::string_view line,
                               int line_no,
                               const std::string& label,
                               std::size_t col,
                               std::size_t width,
                               const char* what) {
    const std::string_view field = Field(line, col, width);
    const auto n = text::ParseInt(field);
    if (!n || *n < -999999 || *n > 999999) {
      Error(line_no,
            label,
            std::string("expected ") + what + " in columns " + std::to_string(col + 1) + "-" +
                std::to_string(col + width) + ", got " + Quote(Trim(field)));
      return std::nullopt;
    }
    return static_cast<int>(*n);
  }

  // RINEX 3.04 table A1: "TIME OF FIRST OBS" 5I6,F13.7,5X,A3 (time system).
  void ReadTimeOfObs(std::string_view line, int line_no, std::string_view label) {
    const std::string lbl(label);
    const TimeFields f{Field(line, 0, 6),
                       Field(line, 6, 6),
                       Field(line, 12, 6),
                       Field(line, 18, 6),
                       Field(line, 24, 6),
                       Field(line, 30, 13)};
    CivilTime civil;
    const TimeStatus status = ParseCivil(f, /*two_digit_year=*/false, civil);
    if (status != TimeStatus::kOk) {
      Error(line_no,
            lbl,
            status == TimeStatus::kMalformed
                ? "expected 'yyyy mm dd hh mm ss.sssssss' (5I6,F13.7), got " +
                      Excerpt(Trim(Field(line, 0, 43)), 43)
                : "not a valid date and time: " + Excerpt(Trim(Field(line, 0, 43)), 43));
      return;
    }
    const std::string_view system_text = Trim(Field(line, 48, 3));
    std::optional<TimeSystem> system;
    if (!system_text.empty()) {
      system = TimeSystemFromRinex(system_text);
      if (!system) {
        Error(line_no,
              lbl,
              "expected a time system (GPS, GLO, GAL, BDT, QZS, IRN) in columns 49-51, got " +
                  Quote(system_text));
        return;
      }
    }
    if (label == "TIME OF FIRST OBS" && !system && header().file_system == 'M') {
      // RINEX 2.11 and 3.04 table A1: compulsory in mixed files; both give GPS as the default
      // of files where it may be left out, and RTKLIB and georinex assume it.
      Warn(line_no,
           lbl,
           "blank time system in columns 49-51 of a mixed file (compulsory there): GPS assumed");
    }
    if (label == "TIME OF FIRST OBS") {
      first_obs_civil_ = civil;
      first_obs_system_ = system;
    } else {
      last_obs_civil_ = civil;
      last_obs_system_ = system;
    }
  }

  // RINEX 3.04 table A1 "SYS / # / OBS TYPES": A1,2X,I3,13(1X,A3); continuation 6X,13(1X,A3).
  void ReadObsTypesV3(std::string_view line, int line_no, std::string_view label) {
    const std::string lbl(label);
    const char letter = CharAt(line, 0);
    if (letter == ' ') {
      Error(line_no, lbl, "continuation line without a record to continue");
      return;
    }
    const auto system = ConstellationFromRinexLetter(letter);
    if (!system) {
      Error(line_no,
            lbl,
            "expected a satellite system letter in column 1, got " +
                Quote(std::string_view(&letter, 1)));
      return;
    }
    const auto count = ReadCount(line, line_no, lbl, 3, 3, "the number of observation types");
    if (!count) return;
    if (*count < 0) {
      Error(line_no, lbl, "negative number of observation types");
      return;
    }
    file_codes_[Index(*system)].clear();
    file_codes_[Index(*system)].reserve(static_cast<std::size_t>(*count));
    obs_types_seen_ = true;
    layout_dirty_ = true;
    pending_ = PendingList{ListKind::kObsTypesV3, label, line_no, *count, 0, *system, 0};
    ReadListItems(line, line_no);
  }

  // RINEX 2.11 table A1 "# / TYPES OF OBSERV": I6,9(4X,A2); continuation 6X,9(4X,A2).
  void ReadObsTypesV2(std::string_view line, int line_no, std::string_view label) {
    const std::string lbl(label);
    if (IsBlank(Field(line, 0, 6))) {
      Error(line_no, lbl, "continuation line without a record to continue");
      return;
    }
    const auto count = ReadCount(line, line_no, lbl, 0, 6, "the number of observation types");
    if (!count) return;
    if (*count < 0) {
      Error(line_no, lbl, "negative number of observation types");
      return;
    }
    v2_types_.clear();
    v2_types_.reserve(static_cast<std::size_t>(*count));
    obs_types_seen_ = true;
    layout_dirty_ = true;
    pending_ = PendingList{ListKind::kObsTypesV2, label, line_no, *count, 0, default_system_, 0};
    ReadListItems(line, line_no);
  }

  // RINEX 3.04 table A1 "SYS / SCALE FACTOR": A1,1X,I4,2X,I2,12(1X,A3); continuation
  // 10X,12(1X,A3). Values in the file are the observation times the factor (section 5.5).
  void ReadScaleFactor(std::string_view line, int line_no, std::string_view label) {
    const std::string lbl(label);
    const char letter = CharAt(line, 0);
    const auto system = ConstellationFromRinexLetter(letter);
    if (!system) {
      Error(line_no,
            lbl,
            letter == ' ' ? "continuation line without a record to continue"
                          : "expected a satellite system letter in column 1, got " +
                                Quote(std::string_view(&letter, 1)));
      return;
    }
    const auto factor = ReadCount(line, line_no, lbl, 2, 4, "a factor 1, 10, 100 or 1000");
    if (!factor) return;
    if (*factor != 1 && *factor != 10 && *factor != 100 && *factor != 1000) {
      Error(line_no, lbl, "expected a factor 1, 10, 100 or 1000, got " + std::to_string(*factor));
      return;
    }
    int count = 0;
    if (!IsBlank(Field(line, 8, 2))) {
      const auto n = ReadCount(line, line_no, lbl, 8, 2, "the number of observation types");
      if (!n || *n < 0) return;
      count = *n;
    }
    scale_factors_.push_back(ScaleFactor{*system, *factor, {}});
    layout_dirty_ = true;
    pending_ =
        PendingList{ListKind::kScale, label, line_no, count, 0, *system, scale_factors_.size() - 1};
    ReadListItems(line, line_no);
  }

  // RINEX 3.04 table A1 "SYS / PHASE SHIFT": A1,1X,A3,1X,F8.5,2X,I2.2,10(1X,A3); continuation
  // 18X,10(1X,A3). A record with only the system letter says nothing about phase shifts.
  void ReadPhaseShift(std::string_view line, int line_no, std::string_view label) {
    const std::string lbl(label);
    const char letter = CharAt(line, 0);
    const auto system = ConstellationFromRinexLetter(letter);
    if (!system) {
      Error(line_no,
            lbl,
            letter == ' ' ? "continuation line without a record to continue"
                          : "expected a satellite system letter in column 1, got " +
                                Quote(std::string_view(&letter, 1)));
      return;
    }
    const std::string_view code_text = Field(line, 2, 3);
    if (IsBlank(code_text)) {
      header().phase_shift_unspecified.push_back(*system);
      return;
    }
    auto code = ObsCode::Parse(code_text);
    if (!code || code->type != 'L') {
      Error(line_no,
            lbl,
            "expected a carrier-phase code such as 'L2S' in columns 3-5, got " + Quote(code_text));
      return;
    }
    if (*system == Constellation::kBeidou && version_hundredths_ < 303) {
      code = rinex_obs::NormalizeBeidou302(*code);
    }
    const std::string_view correction_text = Field(line, 6, 8);
    auto correction = text::ParseDouble(correction_text);
    if (IsBlank(correction_text)) {
      // The code with no correction: RTKCONV writes the reference signal of a band so (the
      // HKSC CORS files). The phases are as the receiver gave them either way, and RTKLIB
      // reads the record without using the value.
      Warn(line_no,
           lbl,
           std::string(1, ToRinexLetter(*system)) + " " + code->ToString() +
               ": blank correction (columns 7-14) read as 0.00000 cycles");
      correction = 0.0;
    } else if (!correction) {
      Error(
          line_no, lbl, ExpectedNumber(correction_text) + " (correction in cycles, columns 7-14)");
      return;
    }
    int count = 0;
    if (!IsBlank(Field(line, 16, 2))) {
      const auto n = ReadCount(line, line_no, lbl, 16, 2, "the number of satellites");
      if (!n || *n < 0) return;
      count = *n;
    }
    header().phase_shifts.push_back(PhaseShift{*system, *code, *correction, {}});
    pending_ = PendingList{ListKind::kPhaseShiftSats,
                           label,
                           line_no,
                           count,
                           0,
                           *system,
                           header().phase_shifts.size() - 1};
    ReadListItems(line, line_no);
  }

  // RINEX 3.04 table A1 "GLONASS SLOT / FRQ #": I3,1X,8(A3,1X,I2,1X); continuation
  // 4X,8(A3,1X,I2,1X).
  void ReadGlonassSlots(std::string_view line, int line_no, std::string_view label) {
    const std::string lbl(label);
    if (IsBlank(Field(line, 0, 3))) {
      Error(line_no, lbl, "continuation line without a record to continue");
      return;
    }
    const auto count = ReadCount(line, line_no, lbl, 0, 3, "the number of satellites");
    if (!count || *count < 0) return;
    header().glonass_slots.clear();
    pending_ =
        PendingList{ListKind::kGlonassSlots, label, line_no, *count, 0, Constellation::kGlonass, 0};
    ReadListItems(line, line_no);
  }

  // RINEX 3.04 table A1 "GLONASS COD/PHS/BIS": 4(1X,A3,1X,F8.3); a blank value is unknown.
  void ReadGlonassBiases(std::string_view line, int line_no) {
    const std::string lbl = "GLONASS COD/PHS/BIS";
    for (std::size_t k = 0; k < 4; ++k) {
      const std::string_view code_text = Field(line, 1 + 13 * k, 3);
      const std::string_view value_text = Field(line, 5 + 13 * k, 8);
      if (IsBlank(code_text)) continue;
      const auto code = ObsCode::Parse(code_text);
      if (!code) {
        Error(line_no, lbl, "expected an observation code such as 'C1C', got " + Quote(code_text));
        continue;
      }
      if (IsBlank(value_text)) continue;
      const auto bias_m = text::ParseDouble(value_text);
      if (!bias_m) {
        Error(line_no, lbl, ExpectedNumber(value_text) + " (bias of " + code->ToString() + ")");
        continue;
      }
      header().glonass_code_phase_bias_m.emplace_back(*code, *bias_m);
    }
  }

  // RINEX 2.11 table A1: L1 factor 1 or 2, L2 factor 0 (single frequency), 1 or 2. Validated
  // only: RINEX 3 replaced it by LLI bit 1 and the phases themselves are unchanged.
  void ReadWavelengthFactor(std::string_view line, int line_no) {
    const std::string lbl = "WAVELENGTH FACT L1/2";
    const auto l1 = text::ParseInt(Field(line, 0, 6));
    const std::string_view l2_text = Field(line, 6, 6);
    const auto l2 = text::ParseInt(l2_text);
    if (!l1 || (*l1 != 1 && *l1 != 2)) {
      Error(line_no,
            lbl,
            "expected an L1 factor 1 or 2 in columns 1-6, got " + Quote(Trim(Field(line, 0, 6))));
    } else if (!IsBlank(l2_text) && (!l2 || *l2 < 0 || *l2 > 2)) {
      Error(line_no,
            lbl,
            "expected an L2 factor 0, 1 or 2 in columns 7-12, got " + Quote(Trim(l2_text)));
    }
  }

  bool IsContinuation(std::string_view line) const {
    switch (pending_.kind) {
      case ListKind::kObsTypesV3:
        return CharAt(line, 0) == ' ';
      case ListKind::kObsTypesV2:
        return IsBlank(Field(line, 0, 6));
      case ListKind::kGlonassSlots:
        return IsBlank(Field(line, 0, 3));
      case ListKind::kPhaseShiftSats:
        return IsBlank(Field(line, 0, 18));
      case ListKind::kScale:
        return IsBlank(Field(line, 0, 10));
      case ListKind::kNone:
        return false;
    }
    return false;
  }

  // Reads the list items of the pending record on one of its lines (first or continuation).
  void ReadListItems(std::string_view line, int line_no) {
    std::size_t first = 0, step = 4, width = 3, per_line = 0;
    switch (pending_.kind) {
      case ListKind::kObsTypesV3:
        first = 7, per_line = 13;
        break;
      case ListKind::kObsTypesV2:
        first = 10, step = 6, width = 2, per_line = 9;
        break;
      case ListKind::kGlonassSlots:
        first = 4, step = 7, per_line = 8;
        break;
      case ListKind::kPhaseShiftSats:
        first = 19, per_line = 10;
        break;
      case ListKind::kScale:
        first = 11, per_line = 12;
        break;
      case ListKind::kNone:
        return;
    }
    const std::string lbl(pending_.label);
    for (std::size_t k = 0; k < per_line; ++k) {
      const std::size_t col = first + step * k;
      const std::string_view item = Field(line, col, width);
      if (IsBlank(item)) continue;
      if (pending_.read >= pending_.expected) {
        Error(line_no, lbl, CountText() + ", more are listed");
        pending_.read = pending_.expected + 1;  // reported; FinishPending stays quiet
        break;
      }
      ++pending_.read;
      ReadListItem(item, line, col, line_no, lbl);
    }
    if (!lower_case_codes_.empty()) {
      Warn(line_no, lbl, "observation codes in lower case read in upper case: " + lower_case_codes_);
      lower_case_codes_.clear();
    }
  }

  void ReadListItem(std::string_view item,
                    std::string_view line,
                    std::size_t col,
                    int line_no,
                    const std::string& lbl) {
    const Constellation c = pending_.system;
    switch (pending_.kind) {
      case ListKind::kObsTypesV3: {
        auto code = ObsCode::Parse(item);
        if (!code) {
          // RINEX 3.04 section 5.1 codes are upper case; 'c1c' can only mean C1C.
          std::string upper(item);
          for (char& ch : upper) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
          code = ObsCode::Parse(upper);
          if (code) {
            if (!lower_case_codes_.empty()) lower_case_codes_ += ", ";
            lower_case_codes_ += Quote(item) + " as " + code->ToString();
          }
        }
        auto& list = file_codes_[Index(c)];
        if (!code) {
          Error(line_no, lbl, "expected an observation code such as 'C1C', got " + Quote(item));
          list.push_back(std::nullopt);  // keeps the columns of the data records in place
          return;
        }
        if (c == Constellation::kBeidou && version_hundredths_ < 303) {
          code = rinex_obs::NormalizeBeidou302(*code);
        }
        if (std::find(list.begin(), list.end(), code) != list.end()) {
          Error(line_no,
                lbl,
                "observation code " + code->ToString() + " listed twice for " +
                    std::string(ToString(c)));
          list.push_back(std::nullopt);
          return;
        }
        list.push_back(*code);
        return;
      }
      case ListKind::kObsTypesV2: {
        if (!IsRinex2Type(item)) {
          Error(
              line_no, lbl, "expected a RINEX 2 observation type such as 'C1', got " + Quote(item));
        } else if (std::find(v2_types_.begin(), v2_types_.end(), item) != v2_types_.end()) {
          Error(line_no, lbl, "observation type " + std::string(item) + " listed twice");
          v2_types_.emplace_back("");  // an unknown type keeps its column, dropped
          return;
        }
        v2_types_.emplace_back(IsRinex2Type(item) ? item : std::string_view());
        return;
      }
      case ListKind::kGlonassSlots: {
        const auto sat = SatId::Parse(item, Constellation::kGlonass);
        const std::string_view k_text = Field(line, col + 4, 2);
        const auto k = text::ParseInt(k_text);
        if (!sat || sat->constellation != Constellation::kGlonass) {
          Error(line_no, lbl, "expected a GLONASS satellite such as 'R07', got " + Quote(item));
        } else if (!k || *k < -7 || *k > 6) {
          Error(line_no,
                lbl,
                "expected a frequency number -7..6 for " + sat->ToString() + ", got " +
                    Quote(Trim(k_text)));
        } else {
          header().glonass_slots.emplace_back(*sat, static_cast<int>(*k));
        }
        return;
      }
      case ListKind::kPhaseShiftSats: {
        const auto sat = SatId::Parse(item, c);
        if (!sat || sat->constellation != c) {
          Error(line_no,
                lbl,
                "expected a " + std::string(ToString(c)) + " satellite, got " + Quote(item));
        } else {
          header().phase_shifts[pending_.index].sats.push_back(*sat);
        }
        return;
      }
      case ListKind::kScale: {
        auto code = ObsCode::Parse(item);
        if (!code) {
          Error(line_no, lbl, "expected an observation code such as 'L1C', got " + Quote(item));
          return;
        }
        if (c == Constellation::kBeidou && version_hundredths_ < 303) {
          code = rinex_obs::NormalizeBeidou302(*code);
        }
        scale_factors_[pending_.index].codes.push_back(*code);
        return;
      }
      case ListKind::kNone:
        return;
    }
  }

  std::string CountText() const {
    const std::string n = std::to_string(pending_.expected);
    switch (pending_.kind) {
      case ListKind::kObsTypesV3:
      case ListKind::kScale:
        return std::string(1, ToRinexLetter(pending_.system)) + " announces " + n +
               " observation types";
      case ListKind::kObsTypesV2:
        return "the record announces " + n + " observation types";
      case ListKind::kGlonassSlots:
      case ListKind::kPhaseShiftSats:
        return "the record announces " + n + " satellites";
      case ListKind::kNone:
        return "";
    }
    return "";
  }

  // Ends the pending list; an announced count that was not reached is an error of the record
  // that announced it.
  void FinishPending() {
    if (pending_.kind == ListKind::kNone) return;
    if (pending_.read < pending_.expected) {
      Error(pending_.line,
            std::string(pending_.label),
            CountText() + ", " + std::to_string(pending_.read) + " listed");
      if (pending_.kind == ListKind::kObsTypesV2) {
        // The data records are laid out for the announced count.
        v2_types_.resize(static_cast<std::size_t>(pending_.expected));
      } else if (pending_.kind == ListKind::kObsTypesV3) {
        file_codes_[Index(pending_.system)].resize(static_cast<std::size_t>(pending_.expected));
      }
    }
    pending_ = PendingList{};
  }

  bool FinishHeader() {
    ObsHeader& h = header();
    const TimeSystem default_system =
        v2() && h.file_system != 'R' ? TimeSystem::kGpst : DefaultTimeSystem(h.file_system);
    h.time_system = first_obs_system_.value_or(default_system);
    tag_scale_ = rinex_obs::TagScale(h.time_system);
    if (first_obs_civil_) h.first_obs = GpsTimeFromCivil(*first_obs_civil_, tag_scale_);
    if (last_obs_civil_) {
      h.last_obs = GpsTimeFromCivil(*last_obs_civil_,
                                    rinex_obs::TagScale(last_obs_system_.value_or(h.time_system)));
    }
    if (!obs_types_seen_) {
      Error(cursor_.line(),
            v2() ? "# / TYPES OF OBSERV" : "SYS / # / OBS TYPES",
            "missing: the header lists no observation types");
      return false;
    }
    if (v2()) h.rinex2_types = v2_types_;
    // Until data say otherwise, a system's codes are the header's list; RINEX 2 lists are mapped
    // for every system (those without satellites are dropped again in Finish()).
    for (const Constellation c : kAllConstellations) h.codes[Index(c)].clear();
    BuildLayouts();
    return true;
  }

  // Recomputes how data columns map to ObsHeader::codes after the observation types or scale
  // factors changed (end of header, or header records after an event flag 3/4). Codes new to a
  // system are appended, so that values read earlier keep their indices.
  void BuildLayouts() {
    layout_dirty_ = false;
    for (const Constellation c : kAllConstellations) {
      ColumnLayout& layout = layout_[Index(c)];
      auto& codes = header().codes[Index(c)];
      const std::size_t codes_before = codes.size();
      const std::size_t columns = v2() ? v2_types_.size() : file_codes_[Index(c)].size();
      layout.index.assign(columns, -1);
      layout.scale.assign(columns, 1.0);
      layout.names.assign(columns, std::string());
      for (std::size_t j = 0; j < columns; ++j) {
        std::optional<ObsCode> code;
        if (v2()) {
          layout.names[j] = v2_types_[j];
          if (!v2_types_[j].empty()) code = ObsCodeFromRinex2(c, v2_types_[j]);
        } else {
          code = file_codes_[Index(c)][j];
          layout.names[j] = code ? code->ToString() : "column " + std::to_string(j + 1);
        }
        if (!code) continue;
        int index = header().IndexOf(c, *code);
        if (index < 0) {
          index = static_cast<int>(codes.size());
          codes.push_back(*code);
        }
        layout.index[j] = index;
        layout.scale[j] = ScaleOf(c, *code);
      }
      if (codes_before > 0 && codes.size() != codes_before) codes_grew_ = true;
    }
  }

  double ScaleOf(Constellation c, ObsCode code) const {
    double factor = 1.0;
    for (const ScaleFactor& s : scale_factors_) {
      if (s.system != c) continue;
      if (s.codes.empty() || std::find(s.codes.begin(), s.codes.end(), code) != s.codes.end()) {
        factor = s.factor;
      }
    }
    return factor;
  }

  // ---------------------------------------------------------------- data

  void ReadData() {
    if (!v2()) {
      // One '>' per epoch: a cheap exact reservation.
      std::size_t epochs = 0;
      for (std::size_t p = cursor_.Rest().find("\n>"); p != kNpos;
           p = cursor_.Rest().find("\n>", p + 2)) {
        ++epochs;
      }
      data_.epochs.reserve(epochs + 1);
    }
    bool resync = false;
    while (!cursor_.AtEnd()) {
      const std::string_view line = cursor_.Next();
      const int line_no = cursor_.line();
      if (resync) {
        if (!LooksLikeEpoch(line)) continue;
        resync = false;
      }
      if (IsBlank(line)) {
        if (IsBlank(cursor_.Rest())) break;  // blank lines at the end of the file
        // Between epochs a blank line carries nothing (RTKLIB skips it too).
        blank_data_lines_.Note(line_no, "epoch record", "blank line between epochs skipped");
        continue;
      }
      if (const std::size_t bad = FindNonPrintable(line, false); bad != kNpos) {
        Error(line_no, "text", NonPrintableMessage(line, bad));
        resync = true;
        continue;
      }
      const bool in_sync = v2() ? ReadEpochV2(line, line_no) : ReadEpochV3(line, line_no);
      resync = !in_sync;
    }
  }

  // The epoch flag, or nullopt after reporting it.
  std::optional<EpochFlag> ReadFlag(std::string_view line, std::size_t col, int line_no) {
    const char flag = CharAt(line, col);
    if (!(flag >= '0' && flag <= '6')) {
      Error(line_no,
            "epoch flag",
            "expected 0-6 in column " + std::to_string(col + 1) + ", got " +
                Quote(std::string_view(&flag, 1)));
      return std::nullopt;
    }
    return static_cast<EpochFlag>(flag - '0');
  }

  // The epoch flag at flag_col and the I3 count of satellites (or of header records) right
  // after it (RINEX 3.04 table A3, RINEX 2.11 table A2).
  bool ReadFlagAndCount(
      std::string_view line, std::size_t flag_col, int line_no, ObsEpoch& epoch, long long& count) {
    const auto flag = ReadFlag(line, flag_col, line_no);
    if (!flag) return false;
    epoch.flag = *flag;
    const std::string_view count_text = Field(line, flag_col + 1, 3);
    const auto parsed = text::ParseInt(count_text);
    if (!parsed || *parsed < 0) {
      Error(line_no,
            "number of satellites",
            "expected a count in columns " + std::to_string(flag_col + 2) + "-" +
                std::to_string(flag_col + 4) + ", got " + Quote(Trim(count_text)));
      return false;
    }
    count = *parsed;
    return true;
  }

  static bool IsEvent(EpochFlag flag) {
    return flag == EpochFlag::kStartMoving || flag == EpochFlag::kNewSite ||
           flag == EpochFlag::kHeaderInfo || flag == EpochFlag::kExternalEvent;
  }

  // Fills epoch.time from the time fields, or reports them. `time_text` is the whole time part.
  bool ReadEpochTime(const TimeFields& f,
                     std::string_view time_text,
                     bool two_digit_year,
                     int line_no,
                     ObsEpoch& epoch) {
    CivilTime civil;
    const TimeStatus status = ParseCivil(f, two_digit_year, civil);
    if (status == TimeStatus::kMalformed) {
      Error(line_no,
            "epoch time",
            std::string("expected '") + (two_digit_year ? "yy" : "yyyy") +
                " mm dd hh mm ss.sssssss', got " + Excerpt(Trim(time_text), 40));
      return false;
    }
    if (status == TimeStatus::kInvalid) {
      Error(line_no, "epoch time", "not a valid date and time: " + Excerpt(Trim(time_text), 40));
      return false;
    }
    epoch.time = GpsTimeFromCivil(civil, tag_scale_);
    return true;
  }

  void ReadClockOffset(std::string_view field, int line_no, ObsEpoch& epoch) {
    if (IsBlank(field)) return;
    const auto offset_s = text::ParseDouble(field);
    if (!offset_s) {
      Error(line_no, "receiver clock offset", ExpectedNumber(field));
      return;
    }
    epoch.rx_clock_offset_s = *offset_s;
  }

  // RINEX 3.04 table A3 epoch record: '>',1X,I4,4(1X,I2.2),F11.7,2X,I1,I3,6X,F15.12.
  bool ReadEpochV3(std::string_view line, int line_no) {
    if (line[0] != '>') {
      if (last_epoch_line_ > 0 && last_epoch_was_obs_ && SatId::Parse(Field(line, 0, 3))) {
        Error(line_no,
              "number of satellites",
              "the epoch at line " + std::to_string(last_epoch_line_) + " announces " +
                  Count(last_epoch_count_, "satellite") + ", but more satellite records follow");
      } else {
        Error(line_no,
              "epoch record",
              "expected an epoch record starting with '>', got " + Excerpt(line));
      }
      return false;
    }
    ObsEpoch epoch;
    epoch.source_line = line_no;
    long long count = 0;
    if (!ReadFlagAndCount(line, 31, line_no, epoch, count)) return false;
    const std::string_view time_text = Field(line, 1, 28);
    if (IsEvent(epoch.flag) && IsBlank(time_text)) {
      epoch.has_time = false;
    } else {
      const bool separators_blank = CharAt(line, 1) == ' ' && CharAt(line, 6) == ' ' &&
                                    CharAt(line, 9) == ' ' && CharAt(line, 12) == ' ' &&
                                    CharAt(line, 15) == ' ';
      const TimeFields f{Field(line, 2, 4),
                         Field(line, 7, 2),
                         Field(line, 10, 2),
                         Field(line, 13, 2),
                         Field(line, 16, 2),
                         Field(line, 18, 11)};
      if (!separators_blank) {
        Error(line_no,
              "epoch time",
              "expected 'yyyy mm dd hh mm ss.sssssss', got " + Excerpt(Trim(time_text), 40));
        return false;
      }
      if (!ReadEpochTime(f, time_text, /*two_digit_year=*/false, line_no, epoch)) return false;
    }
    ReadClockOffset(Field(line, 41, 15), line_no, epoch);
    const int n = static_cast<int>(std::min<long long>(count, 999));
    last_epoch_line_ = line_no;
    last_epoch_count_ = n;
    last_epoch_was_obs_ = !IsEvent(epoch.flag);
    if (IsEvent(epoch.flag)) return ReadEventRecords(std::move(epoch), n);

    epoch.sats.reserve(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      if (cursor_.AtEnd()) {
        Error(line_no,
              "number of satellites",
              "the epoch announces " + Count(n, "satellite") + ", the file ends after " +
                  std::to_string(i));
        break;
      }
      const std::string_view sat_line = cursor_.Next();
      const int sat_line_no = cursor_.line();
      if (!sat_line.empty() && sat_line[0] == '>') {
        Error(line_no,
              "number of satellites",
              "the epoch announces " + Count(n, "satellite") + ", only " +
                  Count(i, "satellite record") + " follow");
        cursor_.Unget();
        break;
      }
      if (const std::size_t bad = FindNonPrintable(sat_line, false); bad != kNpos) {
        Error(sat_line_no, "text", NonPrintableMessage(sat_line, bad));
        PushEpoch(std::move(epoch));
        return false;
      }
      ReadSatRecordV3(sat_line, sat_line_no, epoch);
    }
    PushEpoch(std::move(epoch));
    return true;
  }

  // RINEX 3.04 table A3 observation record: A1,I2.2,m(F14.3,I1,I1).
  void ReadSatRecordV3(std::string_view line, int line_no, ObsEpoch& epoch) {
    std::string_view id = Field(line, 0, 3);
    char upper_id[3];
    if (id.size() == 3 && id[0] >= 'a' && id[0] <= 'z') {
      upper_id[0] = static_cast<char>(id[0] - 'a' + 'A');
      upper_id[1] = id[1];
      upper_id[2] = id[2];
      const std::string_view fixed(upper_id, 3);
      if (SatId::Parse(fixed, default_system_)) {
        lower_case_system_.Note(line_no,
                                "satellite",
                                "lower-case system letter: " + Quote(id) + " read as " +
                                    SatId::Parse(fixed, default_system_)->ToString());
        id = fixed;
      }
    }
    if (id.size() == 3 && id[0] != ' ' && id[1] == ' ' && IsDigit(id[2])) {
      if (const auto padded = SatId::Parse(id, default_system_)) {
        // RINEX 3.04 table A3 "A1,I2.2"; RTKLIB and RTKCONV's own files use 'G 7' too.
        padded_prn_.Note(line_no,
                         "satellite",
                         Quote(id) + " read as " + padded->ToString() +
                             ": RINEX 3 writes satellite numbers with two digits (A1,I2.2)");
      }
    }
    const auto sat = SatId::Parse(id, default_system_);
    if (!sat) {
      Error(line_no, "satellite", "expected a satellite such as 'G07', got " + Quote(id));
      return;
    }
    const ColumnLayout& layout = layout_[Index(sat->constellation)];
    const std::size_t columns = layout.index.size();
    if (columns == 0) {
      Error(line_no,
            "satellite",
            sat->ToString() + ": the header has no SYS / # / OBS TYPES record for " +
                std::string(ToString(sat->constellation)));
      return;
    }
    const std::size_t end = 3 + 16 * columns;
    if (line.size() > end && !IsBlank(line.substr(end))) {
      const std::size_t used = TrimRight(line).size() - 3;
      Error(line_no,
            "observations of " + sat->ToString(),
            std::to_string((used + 15) / 16) + " values on the line, SYS / # / OBS TYPES lists " +
                std::to_string(columns) + " for " + ToRinexLetter(sat->constellation));
    }
    SatObservation obs;
    obs.sat = *sat;
    obs.values.resize(header().codes[Index(sat->constellation)].size());
    for (std::size_t k = 0; k < columns; ++k) {
      if (3 + 16 * k >= line.size()) break;  // trailing values left blank
      ReadValue(line, 3 + 16 * k, layout, k, line_no, obs);
    }
    epoch.sats.push_back(std::move(obs));
  }

  // One F14.3 value with its loss-of-lock (LLI) and signal-strength (SSI) digits.
  void ReadValue(std::string_view line,
                 std::size_t col,
                 const ColumnLayout& layout,
                 std::size_t k,
                 int line_no,
                 SatObservation& obs) {
    const std::string_view field = Field(line, col, 14);
    const char lli = CharAt(line, col + 14);
    const char ssi = CharAt(line, col + 15);
    const bool blank_value = IsBlank(field);
    if (blank_value && lli == ' ' && ssi == ' ') return;  // absent
    ObsValue value;
    if (!blank_value) {
      const auto v = ParseObsNumber(field);
      if (!v) {
        Error(line_no, layout.names[k] + " of " + obs.sat.ToString(), ExpectedNumber(field));
        return;
      }
      // RINEX 3.04 section 5.5: the file holds the observation times the scale factor.
      value.value = layout.scale[k] == 1.0 ? *v : *v / layout.scale[k];
      value.present = true;
    }
    if (lli != ' ') {
      if (lli >= '0' && lli <= '7') {
        value.lli = static_cast<std::uint8_t>(lli - '0');
      } else {
        Error(line_no,
              layout.names[k] + " of " + obs.sat.ToString(),
              "expected a loss-of-lock indicator 0-7 in column " + std::to_string(col + 15) +
                  ", got " + Quote(std::string_view(&lli, 1)));
      }
    }
    if (ssi != ' ') {
      if (IsDigit(ssi)) {
        value.ssi = static_cast<std::uint8_t>(ssi - '0');
      } else {
        Error(line_no,
              layout.names[k] + " of " + obs.sat.ToString(),
              "expected a signal strength indicator 0-9 in column " + std::to_string(col + 16) +
                  ", got " + Quote(std::string_view(&ssi, 1)));
      }
    }
    const int index = layout.index[k];
    if (index >= 0) obs.values[static_cast<std::size_t>(index)] = value;
  }

  // RINEX 2.11 table A2 epoch record: 1X,I2.2,4(1X,I2),F11.7,2X,I1,I3,12(A1,I2),F12.9, the
  // satellite list continued on lines 32X,12(A1,I2); then per satellite ceil(types/5) lines of
  // 5(F14.3,I1,I1).
  bool ReadEpochV2(std::string_view line, int line_no) {
    if (!LooksLikeV2Epoch(line)) {
      Error(line_no,
            "epoch record",
            "expected an epoch record ' yy mm dd hh mm ss.sssssss  f nnn', got " + Excerpt(line));
      return false;
    }
    ObsEpoch epoch;
    epoch.source_line = line_no;
    long long count = 0;
    if (!ReadFlagAndCount(line, 28, line_no, epoch, count)) return false;
    const int n = static_cast<int>(std::min<long long>(count, 999));
    const std::string_view time_text = Field(line, 1, 25);
    if (IsEvent(epoch.flag) && IsBlank(time_text)) {
      epoch.has_time = false;
    } else {
      const TimeFields f{Field(line, 1, 2),
                         Field(line, 4, 2),
                         Field(line, 7, 2),
                         Field(line, 10, 2),
                         Field(line, 13, 2),
                         Field(line, 15, 11)};
      if (!ReadEpochTime(f, time_text, /*two_digit_year=*/true, line_no, epoch)) return false;
    }
    if (IsEvent(epoch.flag)) return ReadEventRecords(std::move(epoch), n);
    ReadClockOffset(Field(line, 68, 12), line_no, epoch);

    // The satellite list, 12 per line.
    sat_list_.assign(static_cast<std::size_t>(n), std::nullopt);
    std::string_view list_line = line;
    int list_line_no = line_no;
    for (int i = 0; i < n; ++i) {
      if (i > 0 && i % 12 == 0) {
        if (cursor_.AtEnd()) {
          Error(line_no,
                "satellite list",
                "the epoch announces " + Count(n, "satellite") +
                    ", the file ends in the satellite list");
          return true;
        }
        list_line = cursor_.Next();
        list_line_no = cursor_.line();
        if (!IsBlank(Field(list_line, 0, 32)) || FindNonPrintable(list_line, false) != kNpos) {
          Error(list_line_no,
                "satellite list",
                "the epoch at line " + std::to_string(line_no) + " announces " +
                    Count(n, "satellite") + "; expected a continuation line with " +
                    std::to_string(n - i) + " more, got " + Excerpt(list_line));
          cursor_.Unget();
          return false;
        }
      }
      const std::string_view id = Field(list_line, 32 + 3 * static_cast<std::size_t>(i % 12), 3);
      sat_list_[static_cast<std::size_t>(i)] = SatId::Parse(id, default_system_);
      if (!sat_list_[static_cast<std::size_t>(i)]) {
        Error(
            list_line_no, "satellite list", "expected a satellite such as 'G07', got " + Quote(id));
      }
    }
    const std::size_t list_end = 32 + 3 * static_cast<std::size_t>(n == 0 ? 0 : (n - 1) % 12 + 1);
    if (!IsBlank(Field(list_line, list_end, 68 - std::min<std::size_t>(list_end, 68)))) {
      Error(list_line_no,
            "number of satellites",
            "the epoch announces " + Count(n, "satellite") + ", more are listed");
      return false;
    }

    const std::size_t types = v2_types_.size();
    const std::size_t lines_per_sat = std::max<std::size_t>(1, (types + 4) / 5);
    epoch.sats.reserve(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const std::optional<SatId>& sat = sat_list_[static_cast<std::size_t>(i)];
      SatObservation obs;
      if (sat) {
        obs.sat = *sat;
        obs.values.resize(header().codes[Index(sat->constellation)].size());
      }
      for (std::size_t j = 0; j < lines_per_sat; ++j) {
        if (cursor_.AtEnd()) {
          Error(line_no,
                "number of satellites",
                "the epoch announces " + Count(n, "satellite") +
                    ", the file ends in the observations of satellite " + std::to_string(i + 1));
          PushEpoch(std::move(epoch));
          return true;
        }
        const std::string_view obs_line = cursor_.Next();
        const int obs_line_no = cursor_.line();
        if (LooksLikeV2Epoch(obs_line)) {
          Error(line_no,
                "number of satellites",
                "the epoch announces " + Count(n, "satellite") + " with " +
                    Count(static_cast<long long>(types), "observation type") +
                    ", an epoch record follows after " + std::to_string(i) +
                    (j > 0 ? " and a part" : ""));
          cursor_.Unget();
          PushEpoch(std::move(epoch));
          return true;
        }
        if (const std::size_t bad = FindNonPrintable(obs_line, false); bad != kNpos) {
          Error(obs_line_no, "text", NonPrintableMessage(obs_line, bad));
          PushEpoch(std::move(epoch));
          return false;
        }
        if (!sat) continue;
        const std::size_t first_column = 5 * j;
        const std::size_t on_line = std::min<std::size_t>(5, types - first_column);
        const ColumnLayout& layout = layout_[Index(sat->constellation)];
        if (obs_line.size() > 16 * on_line && !IsBlank(obs_line.substr(16 * on_line))) {
          Error(obs_line_no,
                "observations of " + sat->ToString(),
                "values beyond the " + std::to_string(types) +
                    " types of # / TYPES OF OBSERV (5 per line)");
        }
        for (std::size_t m = 0; m < on_line; ++m) {
          if (16 * m >= obs_line.size()) break;
          ReadValue(obs_line, 16 * m, layout, first_column + m, obs_line_no, obs);
        }
      }
      // A satellite whose system has none of the RINEX 2 types mapped has nothing to keep.
      if (sat && !obs.values.empty()) epoch.sats.push_back(std::move(obs));
    }
    PushEpoch(std::move(epoch));
    return true;
  }

  // The header records that follow an event epoch (flags 2-5), kept verbatim (trailing blanks
  // removed) and, when they redefine observation types or scale factors, applied.
  bool ReadEventRecords(ObsEpoch epoch, int n) {
    epoch.event_records.reserve(static_cast<std::size_t>(n));
    bool in_sync = true;
    for (int i = 0; i < n; ++i) {
      if (cursor_.AtEnd()) {
        Error(epoch.source_line,
              "number of records",
              "the event announces " + Count(n, "header record") + ", the file ends after " +
                  std::to_string(i));
        break;
      }
      const std::string_view line = cursor_.Next();
      const int line_no = cursor_.line();
      const std::string_view label = Trim(Field(line, 60, 20));
      if (!rinex_obs::IsKnownHeaderLabel(label) && LooksLikeEpoch(line)) {
        Error(epoch.source_line,
              "number of records",
              "the event announces " + Count(n, "header record") + ", only " + std::to_string(i) +
                  " follow");
        cursor_.Unget();
        break;
      }
      if (const std::size_t bad = FindNonPrintable(line, true); bad != kNpos) {
        Error(line_no, "text", NonPrintableMessage(line, bad));
        in_sync = false;
        break;
      }
      epoch.event_records.emplace_back(TrimRight(line));
      ReadHeaderRecord(line, label, line_no, /*in_event=*/true);
    }
    FinishPending();
    if (layout_dirty_) BuildLayouts();
    PushEpoch(std::move(epoch));
    return in_sync;
  }

  void PushEpoch(ObsEpoch&& epoch) {
    for (const SatObservation& s : epoch.sats) seen_[Index(s.sat.constellation)] = true;
    data_.epochs.push_back(std::move(epoch));
  }

  // ---------------------------------------------------------------- end

  void Finish() {
    ObsHeader& h = header();
    if (v2()) {
      // RINEX 2 lists one set of types for every system: keep the mapped codes of the systems
      // that have satellites in the file (and of the file's own system).
      const auto own = ConstellationFromRinexLetter(h.file_system);
      for (const Constellation c : kAllConstellations) {
        if (!seen_[Index(c)] && !(own && *own == c)) h.codes[Index(c)].clear();
      }
    }
    if (codes_grew_) {
      for (ObsEpoch& epoch : data_.epochs) {
        for (SatObservation& s : epoch.sats) {
          s.values.resize(h.codes[Index(s.sat.constellation)].size());
        }
      }
    }
  }

  std::string_view text_;
  LineCursor cursor_;
  DiagnosticSink sink_;
  int max_errors_ = 100;
  long suppressed_ = 0;
  ObsData data_;

  int version_major_ = 3;
  int version_hundredths_ = 304;
  Constellation default_system_ = Constellation::kGps;  // for a blank satellite system letter
  TimeSystem tag_scale_ = TimeSystem::kGpst;
  std::optional<CivilTime> first_obs_civil_, last_obs_civil_;
  std::optional<TimeSystem> first_obs_system_, last_obs_system_;

  // Observation types as the file lists them now (RINEX 3: per system; RINEX 2: for all).
  std::array<std::vector<std::optional<ObsCode>>, kNumConstellations> file_codes_;
  std::vector<std::string> v2_types_;  // "" for a malformed type (its column is dropped)
  std::vector<ScaleFactor> scale_factors_;
  bool obs_types_seen_ = false;
  bool layout_dirty_ = false;
  bool codes_grew_ = false;
  std::array<ColumnLayout, kNumConstellations> layout_;
  PendingList pending_;
  std::array<bool, kNumConstellations> seen_{};

  std::vector<std::optional<SatId>> sat_list_;  // reused RINEX 2 satellite list
  std::string lower_case_codes_;  // of the header line being read, for its warning
  RepeatedDeviation padded_prn_, lower_case_system_, blank_data_lines_;
  int last_epoch_line_ = 0;
  int last_epoch_count_ = 0;
  bool last_epoch_was_obs_ = false;
};

}  // namespace

std::string RinexObsReadOptions::Validate() const {
  if (!(max_errors >= 1)) {
    return "RinexObsReadOptions::max_errors = " + std::to_string(max_errors) + ", must be >= 1";
  }
  return "";
}

Parsed<ObsData> ReadRinexObs(std::string_view text,
                             const std::string& name,
                             const RinexObsReadOptions& options) {
  assert(options.Validate().empty());
  return ObsReader(text, name, options).Run();
}

Parsed<ObsData> ReadRinexObsFile(const std::string& path, const RinexObsReadOptions& options) {
  const rinex::FileText file = rinex::ReadWholeFile(path);
  if (!file.error.empty()) {
    Parsed<ObsData> result;
    result.errors.push_back(Diagnostic{path, 0, "", file.error});
    return result;
  }
  return ReadRinexObs(file.text, path, options);
}

}  // namespace canyon::gnss
