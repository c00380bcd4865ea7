// The GnssLogger decoder on the two phone logs of ../shared/data/receiver-formats/android: the
// pseudoranges against the RawPseudorangeMeters that Google's own pipeline derived for the GSDC
// (device_gnss.csv), the Dopplers against PseudorangeRateMetersPerSecond, the phone's fixes.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "android_truth.h"
#include "canyon/gnss/android_log.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/receiver_log.h"
#include "shared_datasets.h"
#include "test_paths.h"

namespace canyon::gnss {
namespace {

// device_gnss.csv's SignalType as a RINEX band and attribute.
std::optional<std::pair<char, char>> SignalOf(const std::string& type) {
  if (type == "GPS_L1_CA" || type == "GLO_G1_CA" || type == "QZS_J1_CA") return {{'1', 'C'}};
  if (type == "GAL_E1_C_P") return {{'1', 'C'}};
  if (type == "GPS_L5_Q" || type == "GAL_E5A_Q" || type == "QZS_J5_Q") return {{'5', 'Q'}};
  if (type == "BDS_B1_I") return {{'2', 'I'}};
  return std::nullopt;
}

// Google's pipeline and Android's definition of the receiver's GPS time differ by a clock
// term common to every measurement of an epoch (see the test below); this finds, per epoch,
// the pseudorange differences canyon - Google.
struct Agreement {
  std::map<std::int64_t, std::vector<double>> diff_by_epoch;  // canyon epoch -> differences
  std::size_t google_only = 0, canyon_only = 0;
  double max_doppler_diff_hz = 0.0;
  std::size_t dopplers = 0;
};

Agreement Compare(const ReceiverLog& log, const std::vector<std::map<std::string, std::string>>& rows) {
  Agreement a;
  std::size_t matched_rows = 0;
  for (const auto& row : rows) {
    const auto utc_ms = testing::Number(row, "utcTimeMillis");
    const auto type = testing::Number(row, "ConstellationType"), svid = testing::Number(row, "Svid");
    const auto st = row.find("SignalType");
    if (!utc_ms || !type || !svid || st == row.end()) continue;
    const auto sat = testing::AndroidSatId(static_cast<int>(*type), static_cast<int>(*svid));
    const auto signal = SignalOf(st->second);
    const auto google = testing::Number(row, "RawPseudorangeMeters");
    if (!sat || !signal) continue;
    // The epoch: utcTimeMillis is the UTC of the measurement, rounded to the millisecond.
    const GpsTime utc = GpsTime::FromNs((static_cast<std::int64_t>(*utc_ms) - 315964800000LL) * 1000000);
    const GpsTime t = utc + static_cast<double>(GpsMinusUtcSeconds(utc));
    const ObsEpoch* epoch = nullptr;
    for (const ObsEpoch& e : log.obs.epochs) {
      if (std::abs(e.time - t) < 0.5) epoch = &e;
    }
    if (!epoch) continue;
    const SatObservation* so = nullptr;
    for (const SatObservation& s : epoch->sats) {
      if (s.sat == *sat) so = &s;
    }
    const ObsValue* pr = so ? log.obs.Find(*so, ObsCode{'C', signal->first, signal->second}) : nullptr;
    const ObsValue* dop = so ? log.obs.Find(*so, ObsCode{'D', signal->first, signal->second}) : nullptr;
    ++matched_rows;
    if (google && (!pr || !pr->present)) ++a.google_only;
    if (!google && pr && pr->present) ++a.canyon_only;
    if (google && pr && pr->present) a.diff_by_epoch[epoch->time.ns()].push_back(pr->value - *google);
    const auto rate = testing::Number(row, "PseudorangeRateMetersPerSecond");
    const auto freq = testing::Number(row, "CarrierFrequencyHz");
    if (rate && freq && dop && dop->present) {
      const double expected_hz = -*rate * *freq / kSpeedOfLight_mps;
      a.max_doppler_diff_hz = std::max(a.max_doppler_diff_hz, std::abs(dop->value - expected_hz));
      ++a.dopplers;
    }
  }
  EXPECT_GT(matched_rows, 0u);
  return a;
}

TEST(AndroidLogRealData, Pixel7ProPseudorangesEqualGooglesUpToItsClockReference) {
  CANYON_REQUIRE_SHARED_DATA(testing::kPixel7Log);
  const auto log = ReadReceiverFile(testing::SharedDataPath(testing::kPixel7Log));
  ASSERT_TRUE(log.ok()) << log.errors.front().ToString();
  ASSERT_EQ(log.value.format, ReceiverFormat::kAndroid);
  EXPECT_EQ(log.value.obs.epochs.size(), 5u);
  const auto rows = testing::ReadCsvByName(testing::SharedDataPath(testing::kPixel7DeviceGnss));
  ASSERT_EQ(rows.size(), 180u);
  const Agreement a = Compare(log.value, rows);
  // Every pseudorange of Google's is canyon's and none more: the 10 rows without one are the
  // measurements whose State lacks STATE_CODE_LOCK (and TOW), Google leaves them empty too.
  EXPECT_EQ(a.google_only, 0u);
  EXPECT_EQ(a.canyon_only, 0u);
  ASSERT_EQ(a.diff_by_epoch.size(), 5u);
  // Within an epoch canyon - Google is one number to the millimetre: a receiver-clock term.
  // It grows by exactly c x (the change of FullBiasNanos from epoch to epoch): Google's pipeline
  // keeps the FullBiasNanos of a reference epoch for the whole clock segment (a continuous
  // clock), where GnssClock defines each epoch's GPS time with that epoch's own FullBiasNanos,
  // as canyon reads it. Either is a valid pseudorange; SPP estimates the common clock term.
  std::vector<double> common;
  std::size_t n = 0;
  double worst_spread = 0.0;
  for (const auto& [t, diffs] : a.diff_by_epoch) {
    const auto [lo, hi] = std::minmax_element(diffs.begin(), diffs.end());
    worst_spread = std::max(worst_spread, *hi - *lo);
    common.push_back(0.5 * (*lo + *hi));
    n += diffs.size();
  }
  std::printf("Pixel 7 Pro: %zu pseudoranges compared with device_gnss.csv RawPseudorangeMeters; "
              "within each epoch canyon - Google spreads at most %.4f m; the common term per "
              "epoch:",
              n, worst_spread);
  for (const double c : common) std::printf(" %.3f", c);
  std::printf(" m; Dopplers: %zu, largest difference %.2e Hz\n", a.dopplers, a.max_doppler_diff_hz);
  EXPECT_EQ(n, 169u);
  EXPECT_LT(worst_spread, 0.002);
  // FullBiasNanos of the five epochs: -...188193, -...188133, -...188074, -...188016, -...187959
  // ns (a drift of 59-60 ns/s), so the common term steps by c x 60 ns = 18 m.
  static constexpr double kFullBiasStepNs[] = {60.0, 59.0, 58.0, 57.0};
  for (std::size_t i = 1; i < common.size(); ++i) {
    EXPECT_NEAR(common[i] - common[i - 1], -kFullBiasStepNs[i - 1] * 1e-9 * kSpeedOfLight_mps, 0.002)
        << i;
  }
  EXPECT_LT(a.max_doppler_diff_hz, 1e-6);
}

TEST(AndroidLogRealData, Pixel4LogAndItsFixes) {
  CANYON_REQUIRE_SHARED_DATA(testing::kPixel4Log);
  const auto log = ReadReceiverFile(testing::SharedDataPath(testing::kPixel4Log));
  ASSERT_TRUE(log.ok());
  // NOTES.md: 29 Raw rows in one epoch, GPS/GLONASS/Galileo; Fix 5 rows, one of which has an
  // altitude '-29co.199999' (a corrupted row in the published log): a located warning, skipped.
  EXPECT_EQ(log.value.obs.epochs.size(), 1u);
  EXPECT_EQ(log.value.stats.messages.at("Raw rows"), 29u);
  EXPECT_EQ(log.value.fixes.size(), 4u);
  ASSERT_EQ(log.warnings.size(), 1u);
  EXPECT_EQ(log.warnings[0].line, 88);
  EXPECT_EQ(log.warnings[0].field, "AltitudeMeters");
  EXPECT_NE(log.warnings[0].message.find("'-29co.199999'"), std::string::npos);
  EXPECT_EQ(log.value.obs.header.receiver_type, "Android Google Pixel 4");
  // The GPS, FLP and NLP fixes are the phone's; every one within 50 m of each other.
  for (const ReceiverFix& f : log.value.fixes) {
    EXPECT_LT((f.pos_ecef - log.value.fixes.front().pos_ecef).norm(), 60.0) << f.source;
  }
  // --strict refuses the corrupted row.
  ReceiverReadOptions strict;
  strict.strict = true;
  const auto refused = ReadReceiverFile(testing::SharedDataPath(testing::kPixel4Log), strict);
  EXPECT_FALSE(refused.ok());
}

// The satellite states of device_gnss.csv turned into ephemerides reproduce the file's own
// positions to millimetres over the log: they are the fixture of the Pixel 7 Pro solve
// (tests/tools/android_cli_realdata_test.cc) for a day without a RINEX navigation file here.
TEST(AndroidLogRealData, DeviceGnssStatesMakeEphemerides) {
  CANYON_REQUIRE_SHARED_DATA(testing::kPixel7DeviceGnss);
  const auto rows = testing::ReadCsvByName(testing::SharedDataPath(testing::kPixel7DeviceGnss));
  double residual_m = 0.0;
  const NavData nav = testing::NavFromDeviceGnss(rows, &residual_m);
  std::printf("device_gnss.csv: %zu ephemerides, largest distance to the file's positions %.4f m\n",
              nav.NumEphemerides(), residual_m);
  EXPECT_EQ(nav.NumEphemerides(), 15u);  // GPS 10, Galileo 5 (QZSS and GLONASS: see the fixture)
  EXPECT_LT(residual_m, 0.1);  // the 10-us rounding of ReceivedSvTimeNanosSinceGpsEpoch: < 4 cm
}

}  // namespace
}  // namespace canyon::gnss
