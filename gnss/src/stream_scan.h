// Recognising the frames of the protocols receivers interleave in one byte stream (UBX, RTCM 3,
// NMEA 0183, text lines), and the bookkeeping of the bytes that belong to none. Internal to
// the gnss library: used by the UBX and RTCM decoders and by format detection.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <string>

#include "canyon/gnss/diagnostic.h"
#include "canyon/gnss/receiver_log.h"

namespace canyon::gnss::scan {

enum class Match {
  kNone,       // no frame of this protocol starts here
  kFrame,      // a whole frame with a good checksum
  kBadCheck,   // a frame of plausible length whose checksum fails
  kTruncated,  // the header of a frame whose end lies beyond the input
};
struct Found {
  Match match = Match::kNone;
  std::size_t length = 0;  // bytes of the frame (kFrame, kBadCheck) or to the input end
};

// UBX: 0xB5 0x62, class, id, little-endian length, payload, two Fletcher bytes (u-blox ZED-F9P
// Interface Description 5.2, 5.4). Lengths above 16 KiB are not taken for frames.
inline constexpr std::size_t kUbxMaxPayload = 16384;
Found MatchUbx(std::span<const std::uint8_t> bytes, std::size_t pos);
// RTCM 3: 0xD3, 6 reserved zero bits, a 10-bit length, the message, CRC-24Q (RTCM 10403.3
// section 4, table 4-1).
Found MatchRtcm3(std::span<const std::uint8_t> bytes, std::size_t pos);
// NMEA 0183: '$' or '!', printable characters, '*', two hex digits of the XOR checksum, CR LF.
Found MatchNmea(std::span<const std::uint8_t> bytes, std::size_t pos);
// A line of printable ASCII (tabs allowed, CR optional) of 2 to 1024 characters ending in LF:
// text headers such as gpsd's JSON lines.
Found MatchTextLine(std::span<const std::uint8_t> bytes, std::size_t pos);

// Warnings of one kind are listed up to a limit, then counted in one last warning.
class LimitedDiagnostics {
 public:
  LimitedDiagnostics(DiagnosticSink& sink, int limit) : sink_(sink), limit_(limit) {}
  void WarnAtByte(const std::string& kind, long long byte, std::string field, std::string message);
  // Appends the "... more" warnings.
  void Finish();

 private:
  DiagnosticSink& sink_;
  int limit_;
  std::map<std::string, std::pair<int, std::string>> counts_;  // kind -> (count, field)
};

// The bytes between frames: runs of bytes in no frame are reported as one warning each
// (`what` names the expected frames), runs of other protocols counted.
class GapTracker {
 public:
  GapTracker(DecodeStats& stats, LimitedDiagnostics& diagnostics, std::string expected)
      : stats_(stats), diagnostics_(diagnostics), expected_(std::move(expected)) {}
  void Skipped(std::size_t pos, std::size_t n);       // bytes of no protocol
  void OtherProtocol(std::size_t n) { stats_.other_protocol_bytes += n; }
  // An NMEA sentence or a text line at `pos` (what receivers interleave on purpose): ends the
  // run of skipped bytes, counts it as another protocol's (`not_decoded` "NMEA sentence" /
  // "text line"); its length, or 0 when neither starts there.
  std::size_t NmeaOrTextLine(std::span<const std::uint8_t> bytes, std::size_t pos);
  void Flush();  // ends the current run of skipped bytes

 private:
  DecodeStats& stats_;
  LimitedDiagnostics& diagnostics_;
  std::string expected_;
  std::size_t run_start_ = 0, run_length_ = 0;
};

}  // namespace canyon::gnss::scan
