// fgo on the two real car drives of ../shared/data, against canyon's wls-fde and RTKLIB's
// single-point solution (rnx2rtkp, RAIM on, run on the same files in the same test):
//  - Berlin Potsdamer Platz (smartLoc): u-blox L1 GPS + GLONASS at 5 Hz in a dense canyon, most
//    epochs with NLOS on several satellites;
//  - Kowloon (PolyU IPNL): u-blox F9P at 1 Hz, GPS/GLONASS/Galileo/BeiDou/QZSS L1.
// Horizontal errors against each drive's reference trajectory (NOTES.md: time link and
// provenance). The defaults of FgoOptions are used as they are; nothing here is tuned to these
// files. The table printed is the one of docs/validation.md.
#include <cstdio>
#include <map>

#include <gtest/gtest.h>

#include "canyon/fusion/gnss_graph.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/rinex_obs.h"
#include "canyon/gnss/spp.h"
#include "drive_truth.h"
#include "rtklib_peer.h"
#include "test_paths.h"

namespace canyon::fusion {
namespace {

using testing::ErrorStats;
using testing::SharedDataPath;
using testing::StatsOf;
using testing::Trajectory;

struct Drive {
  std::string obs_path;
  std::vector<std::string> nav_paths;
  gnss::ObsData obs;
  gnss::NavData nav;
  Trajectory truth;
};

Drive LoadDrive(const std::string& obs, const std::vector<std::string>& navs) {
  Drive d;
  d.obs_path = SharedDataPath(obs);
  for (const auto& n : navs) d.nav_paths.push_back(SharedDataPath(n));
  auto o = gnss::ReadRinexObsFile(d.obs_path);
  EXPECT_TRUE(o.ok()) << (o.errors.empty() ? "" : o.errors.front().ToString());
  auto n = gnss::ReadRinexNavFiles(d.nav_paths);
  EXPECT_TRUE(n.ok()) << (n.errors.empty() ? "" : n.errors.front().ToString());
  d.obs = std::move(o.value);
  d.nav = std::move(n.value);
  return d;
}

// Horizontal error (m) of every solution with a position and a truth, keyed by its time (ns).
std::map<std::int64_t, double> Errors(const std::vector<gnss::SppSolution>& sols,
                                      const Trajectory& truth) {
  std::map<std::int64_t, double> out;
  for (const auto& s : sols) {
    if (!gnss::HasPosition(s.status)) continue;
    if (const auto t = truth.At(s.time)) {
      out[s.time.ns()] = testing::HorizontalErrorM(*t, s.rx_pos_ecef);
    }
  }
  return out;
}

std::vector<double> Values(const std::map<std::int64_t, double>& m) {
  std::vector<double> v;
  for (const auto& [k, e] : m) v.push_back(e);
  return v;
}

// The errors of `m` at the epochs of `peer` (RTKLIB's solution times are the receiver's time
// tags less its clock offset: matched to the nearest epoch within 50 ms).
std::vector<double> AtPeerEpochs(const std::map<std::int64_t, double>& m,
                                 const std::vector<testing::PeerSolution>& peer) {
  std::vector<double> v;
  for (const auto& p : peer) {
    const std::int64_t ns = gnss::GpsTime::FromWeekTow(p.week, p.tow_s).ns();
    auto it = m.lower_bound(ns - 50'000'000);
    if (it != m.end() && std::llabs(it->first - ns) <= 50'000'000) v.push_back(it->second);
  }
  return v;
}

std::size_t EpochsWithTruth(const Drive& d) {
  std::size_t n = 0;
  for (const auto& e : d.obs.epochs) n += e.IsObservation() && e.has_time && d.truth.At(e.time);
  return n;
}

void Print(const char* name, const ErrorStats& s, std::size_t of) {
  std::printf("  %-22s %5zu/%zu epochs  median %6.2f m  p95 %6.2f m  max %7.2f m\n",
              name,
              s.n,
              of,
              s.median_m,
              s.p95_m,
              s.max_m);
}

std::vector<gnss::SppSolution> Solutions(const std::vector<FgoEpochResult>& r) {
  std::vector<gnss::SppSolution> out;
  for (const auto& e : r) out.push_back(e.solution);
  return out;
}

struct DriveFigures {
  std::size_t epochs = 0;  // with a truth
  ErrorStats wls, batch, window, rtklib;
  ErrorStats batch_on_rtklib, window_on_rtklib, wls_on_rtklib;
};

// wls-fde, fgo batch and window, and rnx2rtkp (single, RAIM, the constellations given) on
// one drive.
DriveFigures RunDrive(const Drive& d, int rtklib_navsys, const char* title) {
  DriveFigures f;
  f.epochs = EpochsWithTruth(d);
  FgoOptions options;
  options.covariance = false;  // not compared here: the run stays quick
  const gnss::SppSolver spp(options.spp);
  const auto prefs = gnss::SignalPreferences::SingleFrequencyDefaults();
  const auto wls = Errors(gnss::SolveObservations(spp, d.obs, d.nav, prefs), d.truth);
  options.mode = FgoMode::kBatch;
  const auto batch =
      Errors(Solutions(SolveObservationsFgo(options, d.obs, d.nav, prefs)), d.truth);
  options.mode = FgoMode::kWindow;
  const auto window =
      Errors(Solutions(SolveObservationsFgo(options, d.obs, d.nav, prefs)), d.truth);
  f.wls = StatsOf(Values(wls));
  f.batch = StatsOf(Values(batch));
  f.window = StatsOf(Values(window));

  std::printf("%s:\n", title);
  Print("wls-fde", f.wls, f.epochs);
  Print("fgo (batch)", f.batch, f.epochs);
  Print("fgo (window 30 s)", f.window, f.epochs);
  if (!testing::Rnx2rtkpAvailable()) {
    std::printf("  (rnx2rtkp not installed: no RTKLIB comparison)\n");
    return f;
  }
  const auto dir = testing::MakeTempDir("fgo-realdata");
  const auto conf = testing::WriteRtklibSingleConfig(dir, rtklib_navsys, /*raim=*/true);
  std::vector<std::string> files = {d.obs_path};
  files.insert(files.end(), d.nav_paths.begin(), d.nav_paths.end());
  const auto peer = testing::RunRnx2rtkp("-k '" + conf.string() + "'", files, dir / "spp.pos");
  EXPECT_TRUE(peer.has_value()) << "rnx2rtkp failed";
  if (!peer) return f;
  std::map<std::int64_t, double> peer_errors;
  for (const auto& p : *peer) {
    const gnss::GpsTime t = gnss::GpsTime::FromWeekTow(p.week, p.tow_s);
    if (const auto truth = d.truth.At(t)) {
      peer_errors[t.ns()] = testing::HorizontalErrorM(*truth, p.pos_ecef);
    }
  }
  f.rtklib = StatsOf(Values(peer_errors));
  f.wls_on_rtklib = StatsOf(AtPeerEpochs(wls, *peer));
  f.batch_on_rtklib = StatsOf(AtPeerEpochs(batch, *peer));
  f.window_on_rtklib = StatsOf(AtPeerEpochs(window, *peer));
  Print("RTKLIB single + RAIM", f.rtklib, f.epochs);
  Print("  wls-fde on its epochs", f.wls_on_rtklib, f.rtklib.n);
  Print("  fgo batch on them", f.batch_on_rtklib, f.rtklib.n);
  Print("  fgo window on them", f.window_on_rtklib, f.rtklib.n);
  return f;
}

// What the issue asks of fgo on every real drive: better than wls-fde in the median and the
// 95th percentile, in both modes, and better than RTKLIB's single-point solution on RTKLIB's
// own epochs.
void ExpectBetterThanThePeers(const DriveFigures& f) {
  EXPECT_LT(f.batch.median_m, f.wls.median_m);
  EXPECT_LT(f.batch.p95_m, f.wls.p95_m);
  EXPECT_LT(f.window.median_m, f.wls.median_m);
  EXPECT_LT(f.window.p95_m, f.wls.p95_m);
  // The peer's part is a skip when rnx2rtkp is absent, a failure when it ran and solved nothing.
  if (!testing::Rnx2rtkpAvailable()) {
    GTEST_SKIP() << "rnx2rtkp not installed (apt-get install rtklib): fgo against wls-fde only, "
                    "not against RTKLIB";
  }
  ASSERT_GT(f.rtklib.n, 0u) << "rnx2rtkp solved no epoch";
  ASSERT_EQ(f.batch_on_rtklib.n, f.rtklib.n);
  ASSERT_EQ(f.window_on_rtklib.n, f.rtklib.n);
  EXPECT_LT(f.batch_on_rtklib.median_m, f.rtklib.median_m);
  EXPECT_LT(f.batch_on_rtklib.p95_m, f.rtklib.p95_m);
  EXPECT_LT(f.window_on_rtklib.median_m, f.rtklib.median_m);
  EXPECT_LT(f.window_on_rtklib.p95_m, f.rtklib.p95_m);
}

TEST(FgoRealData, BerlinPotsdamerPlatzCanyonDrive) {
  CANYON_REQUIRE_SHARED_DATA(testing::kBerlinObs);
  Drive d = LoadDrive(testing::kBerlinObs, testing::kBerlinNavs);
  d.truth = testing::ReadBerlinTruth(SharedDataPath(testing::kBerlinTruth));
  ASSERT_EQ(d.truth.size(), 1372u);
  const DriveFigures f = RunDrive(d, /*GPS + GLONASS*/ 1 + 4, "Berlin Potsdamer Platz (u-blox L1, 5 Hz)");
  // Every epoch with a truth solved; a median within 10 m and a 95th percentile within 30 m
  // (the batch: every epoch of the drive in one graph).
  EXPECT_GE(static_cast<double>(f.batch.n), 0.99 * static_cast<double>(f.epochs));
  EXPECT_LE(f.batch.median_m, 10.0);
  EXPECT_LE(f.batch.p95_m, 30.0);
  ExpectBetterThanThePeers(f);
}

TEST(FgoRealData, KowloonF9pDrive) {
  CANYON_REQUIRE_SHARED_DATA(testing::kKowloonObs);
  Drive d = LoadDrive(testing::kKowloonObs, testing::kKowloonNavs);
  d.truth = testing::ReadKowloonTruth(SharedDataPath(testing::kKowloonTruth));
  const DriveFigures f =
      RunDrive(d, /*GPS, GLONASS, Galileo, QZSS, BeiDou*/ 1 + 4 + 8 + 16 + 32, "Kowloon (u-blox F9P, 1 Hz)");
  EXPECT_EQ(f.batch.n, f.epochs);
  EXPECT_EQ(f.window.n, f.epochs);
  ExpectBetterThanThePeers(f);
}

}  // namespace
}  // namespace canyon::fusion
