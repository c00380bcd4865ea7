// Format detection, and damaged copies of the repository's samples (tests/data/formats: a u-blox
// RXM-RAWX log and an NTRIP caster's RTCM 3 epoch, README.md there) and of a GnssLogger log
// written here: truncated (between and inside frames), bit-flipped (seeded) and spliced copies
// are read to the last whole frame, every skip counted and located, what precedes the damage
// decoded as in the clean copy (corrupted_inputs.h). The same on ../shared/data's logs:
// receiver_log_realdata_test.cc.
#include "canyon/gnss/receiver_log.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/rinex_obs.h"
#include "convbin_peer.h"
#include "corrupted_inputs.h"
#include "frame_builder.h"
#include "test_paths.h"

namespace canyon::gnss {
namespace {

using testing::Bytes;
using testing::BytesOf;

const std::string kUbxSample = "formats/pygpsdata-RXMRAWX.log";
const std::string kRtcmSample = "formats/pygpsdata-NTRIP-USCL00CHL0.log";

// A GnssLogger log of `epochs` epochs of four GPS satellites (values need only be plausible).
std::string SyntheticGnssLog(int epochs, long long tow_offset_s) {
  std::string s = testing::kGnssLoggerHeader;
  const long long week_ns = 604800LL * 1'000'000'000LL;
  const long long tow_ns = (223'793LL + tow_offset_s) * 1'000'000'000LL;
  const long long time_nanos0 = 5'000'000'000'000LL;
  const long long full_bias = time_nanos0 - (2327 * week_ns + tow_ns);
  for (int e = 0; e < epochs; ++e) {
    for (int sv = 1; sv <= 4; ++sv) {
      char row[400];
      std::snprintf(row,
                    sizeof row,
                    "Raw,0,%lld,18,%lld,0.25,0,%d,0.0,16399,%lld,12,%.1f,%.3f,0.05,1,%.3f,0.002,"
                    "1575420000.0,1,C\n",
                    time_nanos0 + e * 1'000'000'000LL,
                    full_bias,
                    3 * sv,
                    tow_ns + e * 1'000'000'000LL - 70'000'000LL - 1'000'000LL * sv,
                    30.0 + sv,
                    -100.0 * sv,
                    1000.0 + 50.0 * e * sv);
      s += row;
    }
  }
  return s;
}

TEST(DetectReceiverFormat, FromTheContent) {
  const Bytes ubx = testing::ReadBytes(testing::TestDataPath(kUbxSample));
  const Bytes rtcm = testing::ReadBytes(testing::TestDataPath(kRtcmSample));
  ASSERT_FALSE(ubx.empty());
  ASSERT_FALSE(rtcm.empty());
  EXPECT_EQ(DetectReceiverFormat(ubx), ReceiverFormat::kUbx);
  EXPECT_EQ(DetectReceiverFormat(rtcm), ReceiverFormat::kRtcm3);
  EXPECT_EQ(DetectReceiverFormat(BytesOf(SyntheticGnssLog(2, 0))), ReceiverFormat::kAndroid);
  const std::string rinex =
      "     3.04           OBSERVATION DATA    M                   RINEX VERSION / TYPE\n";
  EXPECT_EQ(DetectReceiverFormat(BytesOf(rinex)), ReceiverFormat::kRinex);
  EXPECT_EQ(DetectReceiverFormat(BytesOf("hello, world\n")), ReceiverFormat::kUnknown);
  // RTCM frames inside a UBX log (and a text line before them) do not make it RTCM.
  const Bytes mixed =
      testing::Concat({BytesOf("# gpsd log\n"), ubx, Bytes(rtcm.begin(), rtcm.begin() + 300)});
  EXPECT_EQ(DetectReceiverFormat(mixed), ReceiverFormat::kUbx);
}

// The repository's samples against the RINEX RTKLIB 2.4.3's convbin made of them (README.md
// there): the default run's peer comparison, without the shared data and without convbin.
TEST(ReceiverLogSamples, EqualConvbinsRinexValueForValue) {
  for (const bool rtcm : {false, true}) {
    const std::string log = rtcm ? kRtcmSample : kUbxSample;
    const std::string stem = log.substr(0, log.size() - 4);
    ReceiverReadOptions options;
    if (rtcm) options.date = ParseCivilTime("2024-03-13 16:35:00");
    const auto decoded = ReadReceiverFile(testing::TestDataPath(log), options);
    ASSERT_TRUE(decoded.ok()) << log;
    EXPECT_TRUE(decoded.warnings.empty()) << decoded.warnings.front().ToString();
    const auto convbin = ReadRinexObsFile(testing::TestDataPath(stem + ".convbin.obs"));
    ASSERT_TRUE(convbin.ok()) << stem;
    testing::ObsCompareOptions compare;
    compare.convbin_lli_sum = rtcm;
    const auto c = testing::CompareObs(decoded.value.obs, convbin.value, compare);
    std::printf("%s", c.Summary(stem).c_str());
    EXPECT_EQ(c.common_epochs, c.convbin_epochs) << stem;
    EXPECT_TRUE(c.canyon_only_epochs.empty()) << stem;
    EXPECT_TRUE(c.over_tolerance.empty())
        << stem << ": " << c.over_tolerance.size() << " values differ by more than 0.001";
    EXPECT_GT(c.compared.at('C'), 100u) << stem;
    // The values only convbin has: RTCM G31, which only the legacy 1002/1004 carry (canyon
    // reads the MSMs, docs/formats.md); nothing for the UBX log.
    for (const auto& o : c.convbin_only) {
      EXPECT_TRUE(rtcm && o.sat == (SatId{Constellation::kGps, 31})) << stem << ": " << o.code;
    }
    // The values only canyon has: UBX phases whose cpStdev is above 5 (0.020 cycles), which
    // RTKLIB 2.4.3 drops and the interface description calls valid (docs/formats.md).
    std::size_t explained = 0;
    for (const auto& o : c.canyon_only) {
      bool above = false;
      for (const SignalQuality& q : decoded.value.quality) {
        if (decoded.value.obs.epochs[q.epoch].time == o.time && q.sat == o.sat &&
            q.band == o.code[1] && q.attribute == o.code[2]) {
          above = q.phase_std_cycles > 0.020 + 1e-9;
        }
      }
      EXPECT_TRUE(!rtcm && o.code[0] == 'L' && above) << stem << ": only canyon has " << o.code;
      explained += above ? 1 : 0;
    }
    if (!rtcm) {
      EXPECT_EQ(explained, 71u);
    }
    if (rtcm) {
      const auto nav = ReadRinexNavFile(testing::TestDataPath(stem + ".convbin.nav"));
      ASSERT_TRUE(nav.ok());
      const auto n = testing::CompareNav(decoded.value.nav, nav.value);
      EXPECT_EQ(n.matched, n.convbin_records);
      EXPECT_LT(n.max_position_diff_m, 0.01);
    }
  }
}

TEST(ReceiverLogDamaged, UbxSample) {
  const Bytes ubx = testing::ReadBytes(testing::TestDataPath(kUbxSample));
  const Bytes rtcm = testing::ReadBytes(testing::TestDataPath(kRtcmSample));
  ReceiverReadOptions options;
  options.format = ReceiverFormat::kUbx;
  const auto n = testing::CheckDamagedCopies(ubx, rtcm, "pygpsdata-RXMRAWX.log", options);
  EXPECT_EQ(n.truncations, 8);
  EXPECT_EQ(n.flips, 9);
  EXPECT_EQ(n.splices, 4);
}

TEST(ReceiverLogDamaged, Rtcm3Sample) {
  const Bytes ubx = testing::ReadBytes(testing::TestDataPath(kUbxSample));
  const Bytes rtcm = testing::ReadBytes(testing::TestDataPath(kRtcmSample));
  ReceiverReadOptions options;
  options.format = ReceiverFormat::kRtcm3;
  options.date = ParseCivilTime("2024-03-13 16:35:00");
  const auto n = testing::CheckDamagedCopies(rtcm, ubx, "pygpsdata-NTRIP-USCL00CHL0.log", options);
  EXPECT_EQ(n.truncations, 8);
}

TEST(ReceiverLogDamaged, GnssLoggerLog) {
  const Bytes log = BytesOf(SyntheticGnssLog(40, 0));
  const Bytes other = BytesOf(SyntheticGnssLog(10, 3600));
  ReceiverReadOptions options;
  options.format = ReceiverFormat::kAndroid;
  const auto n = testing::CheckDamagedCopies(log, other, "gnss_log.txt", options);
  EXPECT_EQ(n.truncations, 8);
}

// A stream cut mid-frame, at every byte of its last frame: read to the last whole frame.
TEST(ReceiverLogDamaged, StreamCutAtEveryByteOfItsLastFrame) {
  for (const auto& [path, format] : {std::pair{kUbxSample, ReceiverFormat::kUbx},
                                     std::pair{kRtcmSample, ReceiverFormat::kRtcm3}}) {
    const Bytes b = testing::ReadBytes(testing::TestDataPath(path));
    const auto frames = testing::ScanFrames(b, format);
    ASSERT_GT(frames.size(), 2u);
    const testing::FrameSpan last = frames.back();
    ReceiverReadOptions options;
    options.format = format;
    options.date = ParseCivilTime("2024-03-13 16:35:00");
    const Bytes whole(b.begin(), b.begin() + static_cast<long>(last.start));
    const auto reference = ReadReceiverLog(whole, path, options);
    for (std::size_t cut = last.start + 1; cut < last.start + last.length; ++cut) {
      const Bytes c(b.begin(), b.begin() + static_cast<long>(cut));
      const auto r = ReadReceiverLog(c, path, options);
      ASSERT_TRUE(r.ok()) << path << " cut at " << cut;
      EXPECT_EQ(r.value.stats.frames, reference.value.stats.frames) << path << " cut at " << cut;
      EXPECT_EQ(r.value.stats.truncated_bytes, cut - last.start) << path << " cut at " << cut;
      ASSERT_EQ(r.warnings.size(), reference.warnings.size() + 1) << path << " cut at " << cut;
      EXPECT_EQ(r.warnings.back().byte, static_cast<long long>(last.start));
      EXPECT_EQ(r.value.obs.epochs.size(), reference.value.obs.epochs.size());
    }
  }
}

}  // namespace
}  // namespace canyon::gnss
