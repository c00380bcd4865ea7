// canyon convert and canyon solve on the receiver logs of ../shared/data/receiver-formats, with
// RTKLIB's convbin and rnx2rtkp run in the same test: solving a UBX log directly gives the
// solution of solving its convbin RINEX; rnx2rtkp reads canyon's RINEX and positions as it does
// on convbin's (and on GMSD7, where convbin's file holds BeiDou only, where it cannot); the two
// phone logs are positioned against their ground truth.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "android_truth.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/receiver_log.h"
#include "canyon/gnss/rinex_nav.h"
#include "convbin_peer.h"
#include "rtklib_peer.h"
#include "run_command.h"
#include "shared_datasets.h"
#include "test_paths.h"

namespace canyon {
namespace {

using testing::Canyon;
using testing::Quoted;
using testing::RunCommand;
namespace fs = std::filesystem;

// Solutions of a canyon CSV by GPST (ns): ECEF position of the solved epochs.
std::map<std::int64_t, Eigen::Vector3d> CsvPositions(const fs::path& csv) {
  std::map<std::int64_t, Eigen::Vector3d> out;
  const auto rows = testing::CsvRows(csv);
  if (rows.empty()) return out;
  const auto& h = rows[0];
  const auto col = [&h](const std::string& n) {
    return static_cast<std::size_t>(std::find(h.begin(), h.end(), n) - h.begin());
  };
  const std::size_t week = col("gpst_week"), tow = col("gpst_tow_s"), status = col("status"),
                    x = col("x_ecef_m"), y = col("y_ecef_m"), z = col("z_ecef_m");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto& r = rows[i];
    if (r.size() <= z || r[x].empty() || r[status] == "too-few-satellites") continue;
    const auto t = gnss::GpsTime::FromWeekTow(std::stoi(r[week]), std::stod(r[tow]));
    out[t.ns()] = Eigen::Vector3d(std::stod(r[x]), std::stod(r[y]), std::stod(r[z]));
  }
  return out;
}

// The UBX logs with subframes, i.e. with their own ephemerides.
const std::vector<std::string> kUbxWithNav = {"pygpsdata_testobsnavdata",
                                              "16dBatt_no_interference_coldstart", "ubx_20080526"};

TEST(FormatsCliRealData, SolvingAUbxLogEqualsSolvingItsConvbinRinex) {
  if (!testing::ConvbinAvailable()) GTEST_SKIP() << "convbin not installed";
  for (const testing::ReceiverSample& sample : testing::UbxSamples()) {
    if (std::find(kUbxWithNav.begin(), kUbxWithNav.end(), sample.stem) == kUbxWithNav.end()) {
      continue;
    }
    SCOPED_TRACE(sample.stem);
    if (!testing::SharedDataPresent(sample.rel)) GTEST_SKIP() << "real data not found";
    const auto dir = testing::MakeTempDir("cli-ubx-" + sample.stem);
    const std::string input = testing::SampleInput(sample, dir);
    // The same navigation data on both sides: the log's own ephemerides and ionosphere (convbin
    // writes no Galileo ephemeris and no ionosphere record of these logs), as canyon convert
    // writes them.
    const auto converted = RunCommand(Canyon("convert -q " + Quoted(input) + " --to rinex --out " +
                                             Quoted(dir.string()) + " --nav-out --name canyon"));
    ASSERT_EQ(converted.exit_code, 0) << converted.err;
    const auto run = testing::RunConvbin("ubx", input, dir, "convbin");
    ASSERT_TRUE(run);
    const auto direct = RunCommand(Canyon("solve -q --obs " + Quoted(input) + " --csv " +
                                          Quoted((dir / "direct.csv").string()) + " --out " +
                                          Quoted((dir / "direct.pos").string())));
    ASSERT_EQ(direct.exit_code, 0) << direct.err;
    const auto via = RunCommand(Canyon(
        "solve -q --obs " + Quoted(run->obs.string()) + " --nav " +
        Quoted((dir / "canyon.nav").string()) + " --csv " + Quoted((dir / "via.csv").string()) +
        " --out " + Quoted((dir / "via.pos").string())));
    ASSERT_EQ(via.exit_code, 0) << via.err;
    const auto a = CsvPositions(dir / "direct.csv");
    const auto b = CsvPositions(dir / "via.csv");
    ASSERT_FALSE(b.empty());
    double worst = 0.0;
    std::size_t common = 0;
    for (const auto& [t, p] : b) {
      const auto it = a.find(t);
      ASSERT_NE(it, a.end()) << "an epoch convbin's file solves and the log does not";
      worst = std::max(worst, (it->second - p).norm());
      ++common;
    }
    std::printf("%s: canyon solve on the log %zu epochs, on convbin's RINEX %zu; on the %zu "
                "common ones the positions differ by at most %.4f m\n",
                sample.stem.c_str(), a.size(), b.size(), common, worst);
    // The pseudoranges are the same to RINEX's 1 mm rounding.
    EXPECT_LT(worst, 0.01);
    // ubx_20080526: convbin's file starts five epochs later.
    EXPECT_EQ(a.size(), b.size() + (sample.stem == "ubx_20080526" ? 5u : 0u));
  }
}

// rnx2rtkp -p 0 (single) on canyon convert's RINEX and on convbin's: the same positions where
// both solve.
TEST(FormatsCliRealData, RtklibReadsCanyonsRinex) {
  if (!testing::ConvbinAvailable() || !testing::Rnx2rtkpAvailable()) {
    GTEST_SKIP() << "convbin / rnx2rtkp not installed";
  }
  std::vector<testing::ReceiverSample> samples;
  for (const auto& s : testing::UbxSamples()) {
    if (std::find(kUbxWithNav.begin(), kUbxWithNav.end(), s.stem) != kUbxWithNav.end()) {
      samples.push_back(s);
    }
  }
  for (const auto& s : testing::RtcmSamples()) samples.push_back(s);
  for (const testing::ReceiverSample& sample : samples) {
    SCOPED_TRACE(sample.stem);
    if (!testing::SharedDataPresent(sample.rel)) GTEST_SKIP() << "real data not found";
    const auto dir = testing::MakeTempDir("cli-rtklib-" + sample.stem);
    const std::string input = testing::SampleInput(sample, dir);
    const auto converted = RunCommand(Canyon("convert -q " + Quoted(input) + " --to rinex --out " +
                                             Quoted(dir.string()) + " --nav-out --name canyon"));
    ASSERT_EQ(converted.exit_code, 0) << converted.err;
    const auto run =
        testing::RunConvbin(sample.convbin_format, input, dir, "convbin", sample.convbin_tr);
    ASSERT_TRUE(run);
    const auto ours = testing::RunRnx2rtkp(
        "-p 0", {(dir / "canyon.obs").string(), (dir / "canyon.nav").string()}, dir / "ours.pos");
    ASSERT_TRUE(ours);
    std::vector<testing::PeerSolution> theirs;
    if (run->has_nav) {
      const auto t = testing::RunRnx2rtkp("-p 0", {run->obs.string(), run->nav.string()},
                                          dir / "theirs.pos");
      if (t) theirs = *t;
    }
    std::map<std::int64_t, Eigen::Vector3d> by_time;
    for (const auto& p : *ours) {
      by_time[std::llround(gnss::GpsTime::FromWeekTow(p.week, p.tow_s).ns() * 1e-7)] = p.pos_ecef;
    }
    double worst = 0.0;
    std::size_t common = 0;
    for (const auto& p : theirs) {
      const auto it = by_time.find(std::llround(gnss::GpsTime::FromWeekTow(p.week, p.tow_s).ns() * 1e-7));
      if (it == by_time.end()) continue;
      worst = std::max(worst, (it->second - p.pos_ecef).norm());
      ++common;
    }
    std::printf("%s: rnx2rtkp -p 0 solves %zu epochs of canyon's RINEX, %zu of convbin's; %zu "
                "common, positions differ by at most %.3f m\n",
                sample.stem.c_str(), ours->size(), theirs.size(), common, worst);
    if (sample.stem == "GMSD7_20121014") {
      // convbin's file: BeiDou only, without a BeiDou ephemeris: nothing to solve.
      EXPECT_TRUE(theirs.empty());
      EXPECT_GE(ours->size(), 240u);
      continue;
    }
    if (sample.stem == "pygpsdata-rtcm3" || theirs.empty()) continue;  // no ephemerides
    EXPECT_GE(ours->size(), theirs.size());
    EXPECT_GE(common, theirs.size() * 9 / 10);
    // The observations are equal (canyon's navigation files add Galileo from SFRBX, which
    // rnx2rtkp -p 0 leaves out by default): the same positions.
    EXPECT_LT(worst, 0.01);
  }
}

double HorizontalError(const Eigen::Vector3d& truth_ecef, const Eigen::Vector3d& p) {
  const auto frame = gnss::LocalEnuFrame::AtEcef(truth_ecef);
  const Eigen::Vector3d e = frame.EnuFromEcef(p);
  return std::hypot(e.x(), e.y());
}

// The Pixel 7 Pro static log (GSDC 2023, 37.692231 N, 122.0884199 W, 20.97 m ellipsoidal): no
// broadcast file of 2023-09-07 is here, so the ephemerides are the satellite states of Google's
// device_gnss.csv as Keplerian orbits (tests/common/android_truth.h; GPS and Galileo).
TEST(FormatsCliRealData, Pixel7ProStaticSolvesWithinAPhonesAccuracy) {
  CANYON_REQUIRE_SHARED_DATA(testing::kPixel7Log);
  const auto dir = testing::MakeTempDir("cli-pixel7");
  const auto rows = testing::ReadCsvByName(testing::SharedDataPath(testing::kPixel7DeviceGnss));
  const gnss::NavData nav = testing::NavFromDeviceGnss(rows);
  ASSERT_EQ(gnss::WriteRinexNavFile(nav, (dir / "device.nav").string()), "");
  const auto r = RunCommand(Canyon("solve --obs " + Quoted(testing::SharedDataPath(testing::kPixel7Log)) +
                                   " --nav " + Quoted((dir / "device.nav").string()) +
                                   " --systems GE --csv " + Quoted((dir / "p7.csv").string()) +
                                   " --out " + Quoted((dir / "p7.pos").string())));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("read as android"), std::string::npos) << r.err;
  const Eigen::Vector3d truth = gnss::EcefFromGeodetic(
      gnss::Geodetic{37.692231 * gnss::kDegToRad, -122.0884199 * gnss::kDegToRad, 20.9736});
  const auto sols = CsvPositions(dir / "p7.csv");
  ASSERT_EQ(sols.size(), 5u);
  // Google's own WLS fix of each epoch (device_gnss.csv, with its ionosphere and troposphere
  // corrections), as the phone-grade reference.
  std::map<std::string, double> google_by_epoch;
  for (const auto& row : rows) {
    const auto x = testing::Number(row, "WlsPositionXEcefMeters");
    if (!x) continue;
    google_by_epoch[row.at("utcTimeMillis")] = HorizontalError(
        truth, Eigen::Vector3d(*x, *testing::Number(row, "WlsPositionYEcefMeters"),
                               *testing::Number(row, "WlsPositionZEcefMeters")));
  }
  std::vector<double> google_errors;
  for (const auto& [t, e] : google_by_epoch) google_errors.push_back(e);
  std::sort(google_errors.begin(), google_errors.end());
  ASSERT_FALSE(google_errors.empty());
  const double google = google_errors[google_errors.size() / 2];
  std::vector<double> errors;
  for (const auto& [t, p] : sols) errors.push_back(HorizontalError(truth, p));
  std::sort(errors.begin(), errors.end());
  std::printf("Pixel 7 Pro: canyon solve (wls-fde, GPS + Galileo L1/E1, no ionosphere model: no "
              "broadcast parameters of that day here) 5 of 5 epochs, horizontal error against "
              "ground_truth.csv median %.2f m, max %.2f m; Google's WLS (device_gnss.csv, with "
              "its ionosphere and troposphere corrections) median %.2f m over %zu epochs\n",
              errors[2], errors.back(), google, google_errors.size());
  // A phone's single-frequency code fix: metres (the GSDC's smartphone WLS baseline is 3-5 m
  // horizontal; Google's own WLS here is 4-5 m).
  EXPECT_LT(errors[2], 8.0);
  EXPECT_LT(errors.back(), 12.0);
}

// The Pixel 4 log (GSDC 2021, Mountain View): one epoch, with the day's GPS broadcast file.
TEST(FormatsCliRealData, Pixel4EpochSolvesWithBroadcastGps) {
  CANYON_REQUIRE_SHARED_DATA(testing::kPixel4Log);
  const auto dir = testing::MakeTempDir("cli-pixel4");
  const auto r =
      RunCommand(Canyon("solve --obs " + Quoted(testing::SharedDataPath(testing::kPixel4Log)) +
                        " --nav " + Quoted(testing::SharedDataPath(testing::kPixel4Nav)) +
                        " --csv " + Quoted((dir / "p4.csv").string()) + " --out -"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The corrupted Fix row of the log is a warning, counted in the summary.
  EXPECT_NE(r.err.find("warning: "), std::string::npos);
  EXPECT_NE(r.err.find("1 input warning(s)"), std::string::npos) << r.err;
  const auto sols = CsvPositions(dir / "p4.csv");
  ASSERT_EQ(sols.size(), 1u);
  // Ground truth: the row nearest the epoch (millisSinceGpsEpoch).
  const auto truth_rows = testing::ReadCsvByName(testing::SharedDataPath(testing::kPixel4Truth));
  const std::int64_t t_ns = sols.begin()->first;
  const std::map<std::string, std::string>* best = nullptr;
  double best_dt = 1e9;
  for (const auto& row : truth_rows) {
    const auto ms = testing::Number(row, "millisSinceGpsEpoch");
    if (!ms) continue;
    const double dt = std::abs(*ms * 1e-3 - t_ns * 1e-9);
    if (dt < best_dt) {
      best_dt = dt;
      best = &row;
    }
  }
  ASSERT_TRUE(best);
  ASSERT_LT(best_dt, 1.0);
  const Eigen::Vector3d truth = gnss::EcefFromGeodetic(gnss::Geodetic{
      *testing::Number(*best, "latDeg") * gnss::kDegToRad,
      *testing::Number(*best, "lngDeg") * gnss::kDegToRad,
      *testing::Number(*best, "heightAboveWgs84EllipsoidM")});
  const double error = HorizontalError(truth, sols.begin()->second);
  // The phone's own fixes of the log (GPS, FLP fused, NLP network), against the same truth.
  const auto log = gnss::ReadReceiverFile(testing::SharedDataPath(testing::kPixel4Log));
  std::string phone;
  for (const gnss::ReceiverFix& f : log.value.fixes) {
    char buf[96];
    std::snprintf(buf, sizeof buf, " %s %.1f m;", f.source.c_str(), HorizontalError(truth, f.pos_ecef));
    phone += buf;
  }
  std::printf("Pixel 4: canyon solve (one epoch, GPS only: the broadcast file is GPS; 7 "
              "satellites) horizontal error %.2f m against Pixel4_ground_truth.csv (truth row "
              "%.2f s away); the phone's own fixes of the log:%s\n",
              error, best_dt, phone.c_str());
  // One single-frequency epoch of 7 GPS satellites from a phone: metres to ten metres (the
  // phone's own fixes are filtered over time and use every constellation).
  EXPECT_LT(error, 15.0);
}

}  // namespace
}  // namespace canyon
