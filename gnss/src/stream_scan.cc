#include "stream_scan.h"

#include "binary.h"

namespace canyon::gnss::scan {

Found MatchUbx(std::span<const std::uint8_t> bytes, std::size_t pos) {
  const std::size_t left = bytes.size() - pos;
  // A stream cut right after the first sync character is a cut frame too.
  if (left == 1 && bytes[pos] == 0xB5) return {Match::kTruncated, 1};
  if (left < 2 || bytes[pos] != 0xB5 || bytes[pos + 1] != 0x62) return {};
  if (left < 6) return {Match::kTruncated, left};
  const std::size_t length = binary::U2(bytes, pos + 4);
  if (length > kUbxMaxPayload) return {};
  const std::size_t total = length + 8;
  if (left < total) return {Match::kTruncated, left};
  const auto check = binary::UbxChecksum(bytes.subspan(pos + 2, length + 4));
  if (check[0] != bytes[pos + 6 + length] || check[1] != bytes[pos + 7 + length]) {
    return {Match::kBadCheck, total};
  }
  return {Match::kFrame, total};
}

Found MatchRtcm3(std::span<const std::uint8_t> bytes, std::size_t pos) {
  const std::size_t left = bytes.size() - pos;
  if (left < 1 || bytes[pos] != 0xD3) return {};
  if (left < 3) return {(left < 2 || (bytes[pos + 1] & 0xFC) == 0) ? Match::kTruncated : Match::kNone, left};
  if ((bytes[pos + 1] & 0xFC) != 0) return {};  // the 6 reserved bits are 0 (table 4-1)
  const std::size_t length = (static_cast<std::size_t>(bytes[pos + 1] & 0x03) << 8) | bytes[pos + 2];
  const std::size_t total = length + 6;
  if (left < total) return {Match::kTruncated, left};
  const std::uint32_t crc = (static_cast<std::uint32_t>(bytes[pos + 3 + length]) << 16) |
                            (static_cast<std::uint32_t>(bytes[pos + 4 + length]) << 8) |
                            bytes[pos + 5 + length];
  if (binary::Crc24q(bytes.subspan(pos, length + 3)) != crc) return {Match::kBadCheck, total};
  return {Match::kFrame, total};
}

namespace {

int HexDigit(std::uint8_t c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool Printable(std::uint8_t c) { return (c >= 0x20 && c < 0x7F) || c == '\t'; }

}  // namespace

Found MatchNmea(std::span<const std::uint8_t> bytes, std::size_t pos) {
  if (pos >= bytes.size() || (bytes[pos] != '$' && bytes[pos] != '!')) return {};
  constexpr std::size_t kMaxLength = 128;  // NMEA 0183 allows 82; some receivers write more
  std::uint8_t sum = 0;
  for (std::size_t i = pos + 1; i < bytes.size() && i < pos + kMaxLength; ++i) {
    const std::uint8_t c = bytes[i];
    if (c == '*') {
      if (i + 2 >= bytes.size()) return {Match::kTruncated, bytes.size() - pos};
      const int hi = HexDigit(bytes[i + 1]), lo = HexDigit(bytes[i + 2]);
      if (hi < 0 || lo < 0) return {};
      std::size_t end = i + 3;
      if (end < bytes.size() && bytes[end] == '\r') ++end;
      if (end < bytes.size() && bytes[end] == '\n') ++end;
      return {(hi * 16 + lo) == sum ? Match::kFrame : Match::kBadCheck, end - pos};
    }
    if (!Printable(c)) return {};
    sum ^= c;
  }
  return {};
}

Found MatchTextLine(std::span<const std::uint8_t> bytes, std::size_t pos) {
  constexpr std::size_t kMaxLength = 1024;
  for (std::size_t i = pos; i < bytes.size() && i < pos + kMaxLength; ++i) {
    const std::uint8_t c = bytes[i];
    if (c == '\n') return i - pos >= 2 ? Found{Match::kFrame, i + 1 - pos} : Found{};
    if (c == '\r' && i + 1 < bytes.size() && bytes[i + 1] == '\n') continue;
    if (!Printable(c)) return {};
  }
  return {};
}

void LimitedDiagnostics::WarnAtByte(const std::string& kind,
                                    long long byte,
                                    std::string field,
                                    std::string message) {
  auto& [count, first_field] = counts_[kind];
  if (count == 0) first_field = field;
  if (count++ < limit_) sink_.WarnAtByte(byte, std::move(field), std::move(message));
}

void LimitedDiagnostics::Finish() {
  for (const auto& [kind, entry] : counts_) {
    const auto& [count, field] = entry;
    if (count > limit_) {
      sink_.WarnAtByte(-1,
                       field,
                       std::to_string(count - limit_) + " more of this kind (" + kind +
                           ") not listed; " + std::to_string(count) + " in all");
    }
  }
  counts_.clear();
}

void GapTracker::Skipped(std::size_t pos, std::size_t n) {
  if (run_length_ > 0 && run_start_ + run_length_ != pos) Flush();
  if (run_length_ == 0) run_start_ = pos;
  run_length_ += n;
  stats_.skipped_bytes += n;
}

std::size_t GapTracker::NmeaOrTextLine(std::span<const std::uint8_t> bytes, std::size_t pos) {
  for (const auto& [match, name] : {std::pair{&MatchNmea, "NMEA sentence"},
                                    std::pair{&MatchTextLine, "text line"}}) {
    const Found found = match(bytes, pos);
    if (found.match != Match::kFrame) continue;
    Flush();
    OtherProtocol(found.length);
    ++stats_.not_decoded[name];
    return found.length;
  }
  return 0;
}

void GapTracker::Flush() {
  if (run_length_ == 0) return;
  diagnostics_.WarnAtByte("bytes in no frame",
                          static_cast<long long>(run_start_),
                          "stream",
                          std::to_string(run_length_) + " byte(s) that are no " + expected_ +
                              " frame, NMEA sentence or text line: skipped");
  run_length_ = 0;
}

}  // namespace canyon::gnss::scan
