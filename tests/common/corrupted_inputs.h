// Damaged copies of receiver logs and what a decoder must do with them (issue 17: "truncated,
// bit-flipped and spliced copies of every sample file: counted skips and located warnings,
// never a crash; the same for a stream cut mid-frame"). The frame boundaries come from the
// test's own scan (frame_builder.h checksums), not from the decoders.
#pragma once

#include <algorithm>
#include <cstdint>
#include <exception>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/gnss/receiver_log.h"
#include "frame_builder.h"

namespace canyon::testing {

inline Bytes ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

struct FrameSpan {
  std::size_t start = 0, length = 0;
};

// Whole frames with a good checksum: UBX (sync 0xB5 0x62, Fletcher-8 over class..payload) or
// RTCM 3 (0xD3, 10-bit length, CRC-24Q); other bytes are stepped over one by one.
inline std::vector<FrameSpan> ScanFrames(const Bytes& b, gnss::ReceiverFormat format) {
  std::vector<FrameSpan> out;
  std::size_t pos = 0;
  while (pos < b.size()) {
    if (format == gnss::ReceiverFormat::kUbx && pos + 8 <= b.size() && b[pos] == 0xB5 &&
        b[pos + 1] == 0x62) {
      const std::size_t n = b[pos + 4] | (static_cast<std::size_t>(b[pos + 5]) << 8);
      if (pos + 8 + n <= b.size()) {
        std::uint8_t ck_a = 0, ck_b = 0;
        for (std::size_t i = pos + 2; i < pos + 6 + n; ++i) {
          ck_a = static_cast<std::uint8_t>(ck_a + b[i]);
          ck_b = static_cast<std::uint8_t>(ck_b + ck_a);
        }
        if (ck_a == b[pos + 6 + n] && ck_b == b[pos + 7 + n]) {
          out.push_back({pos, n + 8});
          pos += n + 8;
          continue;
        }
      }
    }
    if (format == gnss::ReceiverFormat::kRtcm3 && pos + 6 <= b.size() && b[pos] == 0xD3 &&
        (b[pos + 1] & 0xFC) == 0) {
      const std::size_t n = ((b[pos + 1] & 0x03u) << 8) | b[pos + 2];
      if (pos + 6 + n <= b.size()) {
        const Bytes head(b.begin() + static_cast<long>(pos),
                         b.begin() + static_cast<long>(pos + 3 + n));
        const std::uint32_t crc = TestCrc24q(head);
        if (b[pos + 3 + n] == ((crc >> 16) & 0xFF) && b[pos + 4 + n] == ((crc >> 8) & 0xFF) &&
            b[pos + 5 + n] == (crc & 0xFF)) {
          out.push_back({pos, n + 6});
          pos += n + 6;
          continue;
        }
      }
    }
    ++pos;
  }
  return out;
}

// Every value of a log, keyed by (epoch time, satellite, RINEX code): for comparing decodes
// whose header code lists differ.
using FlatKey = std::tuple<std::int64_t, gnss::SatId, std::string>;
struct FlatValue {
  double value = 0.0;
  int lli = 0;
  friend bool operator==(const FlatValue&, const FlatValue&) = default;
};
inline std::map<FlatKey, FlatValue> Flatten(const gnss::ObsData& obs) {
  std::map<FlatKey, FlatValue> out;
  for (const gnss::ObsEpoch& e : obs.epochs) {
    for (const gnss::SatObservation& s : e.sats) {
      const auto& codes =
          obs.header.codes[static_cast<std::size_t>(gnss::Index(s.sat.constellation))];
      for (std::size_t i = 0; i < s.values.size() && i < codes.size(); ++i) {
        if (!s.values[i].present) continue;
        out[{e.time.ns(), s.sat, codes[i].ToString()}] = {s.values[i].value, s.values[i].lli};
      }
    }
  }
  return out;
}

struct DecodeOutcome {
  bool threw = false;
  std::string what;
  gnss::Parsed<gnss::ReceiverLog> parsed;
};

inline DecodeOutcome DecodeBytes(const Bytes& b,
                                 const std::string& name,
                                 const gnss::ReceiverReadOptions& options) {
  DecodeOutcome o;
  try {
    o.parsed = gnss::ReadReceiverLog(b, name, options);
  } catch (const std::exception& e) {
    o.threw = true;
    o.what = e.what();
  } catch (...) {
    o.threw = true;
    o.what = "non-standard exception";
  }
  return o;
}

// The damaged decode keeps what came before the damage: every value of `clean` at an epoch
// before `before_ns` is in `damaged` with the same value and LLI, except carrier phases, which
// may be absent (an RTCM stream's GLONASS frequency numbers come from the whole stream, the
// damaged copy may have lost the 1020 that gave one) but equal when present.
inline void ExpectSameBefore(const gnss::ObsData& clean,
                             const gnss::ObsData& damaged,
                             std::int64_t before_ns,
                             const std::string& what) {
  const auto a = Flatten(clean), b = Flatten(damaged);
  std::size_t compared = 0, differing = 0;
  std::string first_difference;
  for (const auto& [key, value] : a) {
    const auto& [time_ns, sat, code] = key;
    if (time_ns >= before_ns) continue;
    ++compared;
    const auto it = b.find(key);
    if (it == b.end() && code[0] == 'L') continue;  // a phase may be absent
    if (it != b.end() && it->second == value) continue;
    if (differing++ == 0) {
      first_difference = code + " of " + std::string(1, gnss::ToRinexLetter(sat.constellation)) +
                         std::to_string(sat.prn) + " at ns " + std::to_string(time_ns) +
                         (it == b.end() ? " (absent)" : "");
    }
  }
  EXPECT_EQ(differing, 0u) << what << ": " << differing << " of " << compared
                           << " values before the damage differ; first: " << first_difference;
}

// Every warning located: binary logs by byte, text logs by line.
inline void ExpectLocated(const gnss::Parsed<gnss::ReceiverLog>& r,
                          bool text,
                          const std::string& what) {
  for (const gnss::Diagnostic& d : r.warnings) {
    if (d.message.find("more of this kind") != std::string::npos) continue;  // the summaries
    if (text) {
      EXPECT_GT(d.line, 0) << what << ": " << d.ToString();
    } else {
      EXPECT_GE(d.byte, 0) << what << ": " << d.ToString();
    }
  }
}

struct CorruptionCounts {
  int truncations = 0, flips = 0, splices = 0;
};

// All the damaged copies of one sample (already read into `clean_bytes`): truncations at frame
// boundaries and inside frames (lines, for text logs), seeded bit flips, concatenation with
// `other` and a chunk of `other` inside. `options` carries the format and the date.
inline CorruptionCounts CheckDamagedCopies(const Bytes& clean_bytes,
                                           const Bytes& other,
                                           const std::string& name,
                                           gnss::ReceiverReadOptions options) {
  CorruptionCounts counts;
  options.max_diagnostics_per_kind = 1 << 20;
  options.keep_quality = false;
  const bool text = options.format == gnss::ReceiverFormat::kAndroid;
  const auto clean = DecodeBytes(clean_bytes, name, options);
  EXPECT_FALSE(clean.threw) << name << ": " << clean.what;
  EXPECT_TRUE(clean.parsed.ok()) << name << ": " << clean.parsed.errors.front().ToString();
  const std::size_t clean_damage = clean.parsed.value.stats.bad_frames +
                                   clean.parsed.value.stats.skipped_bytes +
                                   clean.parsed.value.stats.truncated_bytes;

  // Damage sites: frames (binary) or the start of rows (text).
  std::vector<FrameSpan> sites;
  if (text) {
    std::size_t start = 0;
    for (std::size_t i = 0; i < clean_bytes.size(); ++i) {
      if (clean_bytes[i] != '\n') continue;
      const bool raw = i - start > 20 && clean_bytes[start] == 'R' &&
                       clean_bytes[start + 1] == 'a' && clean_bytes[start + 2] == 'w' &&
                       clean_bytes[start + 3] == ',';
      if (raw) sites.push_back({start, i + 1 - start});
      start = i + 1;
    }
  } else {
    sites = ScanFrames(clean_bytes, options.format);
  }
  EXPECT_GT(sites.size(), 2u) << name;
  if (sites.size() <= 2) return counts;

  // The epochs before byte `offset`: those of the clean prefix but its last (possibly partial).
  const auto epochs_before = [&](std::size_t offset) -> std::int64_t {
    const Bytes prefix(clean_bytes.begin(), clean_bytes.begin() + static_cast<long>(offset));
    const auto p = DecodeBytes(prefix, name, options);
    if (p.parsed.value.obs.epochs.empty()) return INT64_MIN;
    return p.parsed.value.obs.epochs.back().time.ns();
  };

  // Truncations inside a frame (row) at 1/8 .. 7/8 of the file, and one at a frame boundary.
  for (int k = 1; k <= 7; ++k) {
    const FrameSpan& f = sites[sites.size() * static_cast<std::size_t>(k) / 8];
    if (f.length < 4) continue;
    const std::size_t cut = f.start + f.length / 2;
    const Bytes cut_bytes(clean_bytes.begin(), clean_bytes.begin() + static_cast<long>(cut));
    const std::string what = name + " cut at byte " + std::to_string(cut);
    const auto r = DecodeBytes(cut_bytes, name, options);
    ++counts.truncations;
    EXPECT_FALSE(r.threw) << what << ": " << r.what;
    EXPECT_TRUE(r.parsed.ok()) << what;
    ExpectLocated(r.parsed, text, what);
    if (text) {
      // The cut row: fewer fields than its header announces, located by its line.
      const int line = 1 + static_cast<int>(std::count(cut_bytes.begin(), cut_bytes.end(), '\n'));
      bool found = false;
      for (const auto& w : r.parsed.warnings) found |= w.line == line;
      EXPECT_TRUE(found) << what << ": no warning at line " << line;
    } else {
      // The cut frame: its bytes counted as truncated, the warning at its first byte.
      EXPECT_EQ(r.parsed.value.stats.truncated_bytes, cut - f.start) << what;
      bool found = false;
      for (const auto& w : r.parsed.warnings) found |= w.byte == static_cast<long long>(f.start);
      EXPECT_TRUE(found) << what << ": no warning at byte " << f.start;
    }
    ExpectSameBefore(clean.parsed.value.obs, r.parsed.value.obs, epochs_before(f.start), what);
  }
  {
    const FrameSpan& f = sites[sites.size() / 2];
    const Bytes cut_bytes(clean_bytes.begin(), clean_bytes.begin() + static_cast<long>(f.start));
    const auto r = DecodeBytes(cut_bytes, name, options);
    ++counts.truncations;
    EXPECT_FALSE(r.threw) << name << ": " << r.what;
    EXPECT_EQ(r.parsed.value.stats.truncated_bytes, 0u) << name << " cut between frames";
  }

  // Bit flips, seeded: one bit in a frame (the frame lost, a located warning at or after its
  // start, what precedes it intact), then bursts of many bits anywhere.
  std::mt19937 rng(17);
  for (int k = 0; k < 6; ++k) {
    const FrameSpan& f =
        sites[std::uniform_int_distribution<std::size_t>(1, sites.size() - 2)(rng)];
    const std::size_t at =
        f.start + std::uniform_int_distribution<std::size_t>(0, f.length - 2)(rng);
    Bytes damaged = clean_bytes;
    const int bit = std::uniform_int_distribution<int>(0, 7)(rng);
    damaged[at] ^= static_cast<std::uint8_t>(1u << bit);
    const std::string what =
        name + " bit " + std::to_string(bit) + " of byte " + std::to_string(at);
    const auto r = DecodeBytes(damaged, name, options);
    ++counts.flips;
    EXPECT_FALSE(r.threw) << what << ": " << r.what;
    EXPECT_TRUE(r.parsed.ok()) << what;
    ExpectLocated(r.parsed, text, what);
    if (!text) {
      const auto& s = r.parsed.value.stats;
      EXPECT_GT(s.bad_frames + s.skipped_bytes + s.truncated_bytes, clean_damage) << what;
      bool found = false;
      for (const auto& w : r.parsed.warnings) {
        found |= w.byte >= static_cast<long long>(f.start) &&
                 w.byte < static_cast<long long>(f.start + f.length);
      }
      EXPECT_TRUE(found) << what << ": no warning inside the frame at " << f.start;
      ExpectSameBefore(clean.parsed.value.obs, r.parsed.value.obs, epochs_before(f.start), what);
    }
  }
  for (const int nbits : {16, 256, 4096}) {
    Bytes damaged = clean_bytes;
    for (int i = 0; i < nbits; ++i) {
      const std::size_t at = std::uniform_int_distribution<std::size_t>(0, damaged.size() - 1)(rng);
      damaged[at] ^= static_cast<std::uint8_t>(1u << std::uniform_int_distribution<int>(0, 7)(rng));
    }
    const std::string what = name + " with " + std::to_string(nbits) + " flipped bits";
    const auto r = DecodeBytes(damaged, name, options);
    ++counts.flips;
    EXPECT_FALSE(r.threw) << what << ": " << r.what;
    ExpectLocated(r.parsed, text, what);
    if (!text) {
      EXPECT_GT(r.parsed.value.stats.bad_frames + r.parsed.value.stats.skipped_bytes, clean_damage)
          << what;
    }
  }

  // Splices: `other` appended; a chunk of `other` (from inside a frame) put inside a frame.
  {
    const Bytes both = Concat({clean_bytes, other});
    const auto r = DecodeBytes(both, name, options);
    ++counts.splices;
    EXPECT_FALSE(r.threw) << name << " + other: " << r.what;
    ExpectLocated(r.parsed, text, name + " + other");
    EXPECT_GE(r.parsed.value.stats.frames, clean.parsed.value.stats.frames) << name << " + other";
  }
  for (int k = 0; k < 3; ++k) {
    const FrameSpan& f = sites[sites.size() * static_cast<std::size_t>(k + 1) / 4];
    const std::size_t at = f.start + f.length / 2;
    const std::size_t from = other.size() / 3 + 7 * static_cast<std::size_t>(k);
    const std::size_t n = std::min<std::size_t>(1500, other.size() - from);
    Bytes spliced(clean_bytes.begin(), clean_bytes.begin() + static_cast<long>(at));
    spliced.insert(spliced.end(),
                   other.begin() + static_cast<long>(from),
                   other.begin() + static_cast<long>(from + n));
    spliced.insert(spliced.end(), clean_bytes.begin() + static_cast<long>(at), clean_bytes.end());
    const std::string what =
        name + " with " + std::to_string(n) + " bytes of another log at " + std::to_string(at);
    const auto r = DecodeBytes(spliced, name, options);
    ++counts.splices;
    EXPECT_FALSE(r.threw) << what << ": " << r.what;
    EXPECT_TRUE(r.parsed.ok()) << what;
    ExpectLocated(r.parsed, text, what);
    // The frame cut by the chunk is reported where it starts. (A text row cut by a chunk of
    // another log's rows may still have the fields of a row: nothing to warn about there.)
    if (!text) {
      bool found = false;
      for (const auto& w : r.parsed.warnings) found |= w.byte == static_cast<long long>(f.start);
      EXPECT_TRUE(found) << what << ": no warning at the cut frame (" << f.start << ")";
    }
    ExpectSameBefore(clean.parsed.value.obs, r.parsed.value.obs, epochs_before(f.start), what);
  }
  return counts;
}

// The first `max_bytes` of a binary log, ending with its last whole frame there (a text log: at
// its last whole line).
inline Bytes Window(const Bytes& b, gnss::ReceiverFormat format, std::size_t max_bytes) {
  if (b.size() <= max_bytes) return b;
  std::size_t end = 0;
  if (format == gnss::ReceiverFormat::kAndroid) {
    for (std::size_t i = 0; i < max_bytes; ++i) {
      if (b[i] == '\n') end = i + 1;
    }
  } else {
    const Bytes head(b.begin(), b.begin() + static_cast<long>(max_bytes));
    for (const FrameSpan& f : ScanFrames(head, format)) end = f.start + f.length;
  }
  return Bytes(b.begin(), b.begin() + static_cast<long>(end));
}

}  // namespace canyon::testing
