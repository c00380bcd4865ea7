// Format detection and the dispatch to the decoders (ubx.cc, rtcm3.cc, android_log.cc) and to
// the RINEX observation reader.
#include "canyon/gnss/receiver_log.h"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <sstream>

#include "canyon/gnss/android_log.h"
#include "canyon/gnss/rinex_obs.h"
#include "canyon/gnss/rtcm3.h"
#include "canyon/gnss/ubx.h"
#include "stream_scan.h"

namespace canyon::gnss {
namespace {

constexpr std::size_t kDetectBytes = 65536;

std::string_view AsText(std::span<const std::uint8_t> bytes) {
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

// RINEX 3.04 table A1 / RINEX 2.11 table A1: the first record, label in columns 61-80, the
// file type ('O' observation) in column 21.
bool LooksLikeRinexObs(std::string_view text) {
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  const std::size_t end = std::min(text.find('\n'), std::size_t{200});
  const std::string_view line = text.substr(0, std::min(end, text.size()));
  if (line.size() < 73 || line.substr(60).find("RINEX VERSION / TYPE") == std::string_view::npos) {
    return false;
  }
  return line[20] == 'O' || line[20] == 'o';
}

// GnssLogger writes "# " header lines (one "# Raw,utcTimeMillis,..." per row type) and rows
// that start with their type.
bool LooksLikeGnssLogger(std::string_view text) {
  std::size_t pos = 0;
  int lines = 0;
  while (pos < text.size() && lines < 400) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    const std::string_view line = text.substr(pos, end - pos);
    if (line.starts_with("# Raw,") || line.starts_with("Raw,") || line.starts_with("# Version: v") ||
        line.starts_with("# Fix,") || line.starts_with("# Status,")) {
      return true;
    }
    pos = end + 1;
    ++lines;
  }
  return false;
}

}  // namespace

std::string_view ToString(ReceiverFormat format) {
  switch (format) {
    case ReceiverFormat::kUnknown:
      return "unknown";
    case ReceiverFormat::kRinex:
      return "rinex";
    case ReceiverFormat::kUbx:
      return "ubx";
    case ReceiverFormat::kRtcm3:
      return "rtcm3";
    case ReceiverFormat::kAndroid:
      return "android";
  }
  return "unknown";
}

std::optional<ReceiverFormat> ReceiverFormatFromString(std::string_view name) {
  for (const ReceiverFormat f : {ReceiverFormat::kUnknown, ReceiverFormat::kRinex,
                                 ReceiverFormat::kUbx, ReceiverFormat::kRtcm3,
                                 ReceiverFormat::kAndroid}) {
    if (name == ToString(f)) return f;
  }
  if (name == "auto") return ReceiverFormat::kUnknown;
  return std::nullopt;
}

ReceiverFormat DetectReceiverFormat(std::span<const std::uint8_t> head) {
  head = head.first(std::min(head.size(), kDetectBytes));
  const std::string_view text = AsText(head);
  if (LooksLikeRinexObs(text)) return ReceiverFormat::kRinex;
  if (LooksLikeGnssLogger(text)) return ReceiverFormat::kAndroid;
  // Binary: the protocol with the most bytes in valid frames.
  std::size_t ubx = 0, rtcm = 0;
  for (std::size_t pos = 0; pos < head.size();) {
    const scan::Found u = scan::MatchUbx(head, pos);
    if (u.match == scan::Match::kFrame) {
      ubx += u.length;
      pos += u.length;
      continue;
    }
    const scan::Found r = scan::MatchRtcm3(head, pos);
    if (r.match == scan::Match::kFrame) {
      rtcm += r.length;
      pos += r.length;
      continue;
    }
    ++pos;
  }
  if (ubx == 0 && rtcm == 0) return ReceiverFormat::kUnknown;
  return ubx >= rtcm ? ReceiverFormat::kUbx : ReceiverFormat::kRtcm3;
}

std::string DecodeStats::Summary() const {
  std::ostringstream s;
  s << frames << " frame(s)";
  if (!messages.empty()) {
    s << " (";
    bool first = true;
    for (const auto& [name, n] : messages) {
      s << (first ? "" : ", ") << name << ' ' << n;
      first = false;
    }
    s << ')';
  }
  s << "; " << epochs << " epoch(s), " << observations << " signal observation(s)";
  if (bad_frames > 0) s << "; " << bad_frames << " bad frame(s) skipped";
  if (skipped_bytes > 0) s << "; " << skipped_bytes << " byte(s) in no frame";
  if (truncated_bytes > 0) s << "; " << truncated_bytes << " byte(s) of a cut frame";
  if (other_protocol_bytes > 0) s << "; " << other_protocol_bytes << " byte(s) of other protocols";
  std::size_t rejected_total = 0;
  for (const auto& [reason, n] : rejected) rejected_total += n;
  if (rejected_total > 0) s << "; " << rejected_total << " content(s) dropped";
  return s.str();
}

std::string ReceiverReadOptions::Validate() const {
  if (!(max_diagnostics_per_kind >= 1)) {
    return "ReceiverReadOptions::max_diagnostics_per_kind = " +
           std::to_string(max_diagnostics_per_kind) + ", must be at least 1";
  }
  return "";
}

Parsed<ReceiverLog> ReadReceiverLog(std::span<const std::uint8_t> bytes,
                                    const std::string& name,
                                    const ReceiverReadOptions& options) {
  Parsed<ReceiverLog> out;
  if (const std::string invalid = options.Validate(); !invalid.empty()) {
    out.errors.push_back(Diagnostic{name, 0, "options", invalid});
    return out;
  }
  const ReceiverFormat format =
      options.format == ReceiverFormat::kUnknown ? DetectReceiverFormat(bytes) : options.format;
  switch (format) {
    case ReceiverFormat::kRinex: {
      RinexObsReadOptions rinex;
      rinex.strict = options.strict;
      auto obs = ReadRinexObs(AsText(bytes), name, rinex);
      out.value.format = ReceiverFormat::kRinex;
      out.value.obs = std::move(obs.value);
      out.value.stats.bytes = bytes.size();
      out.value.stats.epochs = out.value.obs.epochs.size();
      out.errors = std::move(obs.errors);
      out.warnings = std::move(obs.warnings);
      return out;
    }
    case ReceiverFormat::kUbx:
      return DecodeUbx(bytes, name, options);
    case ReceiverFormat::kRtcm3:
      return DecodeRtcm3(bytes, name, options);
    case ReceiverFormat::kAndroid:
      return DecodeAndroidGnssLog(AsText(bytes), name, options);
    case ReceiverFormat::kUnknown:
      break;
  }
  out.errors.push_back(Diagnostic{
      name,
      0,
      "format",
      "not a RINEX observation file, u-blox UBX, RTCM 3 or Android GnssLogger log (no RINEX "
      "header, GnssLogger row, or valid UBX / RTCM 3 frame in the first 64 KiB)"});
  return out;
}

Parsed<ReceiverLog> ReadReceiverFile(const std::string& path, const ReceiverReadOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    Parsed<ReceiverLog> out;
    out.errors.push_back(Diagnostic{path, 0, "", "cannot open the file"});
    return out;
  }
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  return ReadReceiverLog(bytes, path, options);
}

}  // namespace canyon::gnss
