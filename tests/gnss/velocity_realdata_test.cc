// Doppler velocity on the real car drives of ../shared/data, against the reference trajectories
// and RTKLIB's estvel (rnx2rtkp with out-outvel=on, on the same files in the same test).
//  - Kowloon: the truth's forward speed (its column 8, NOTES.md) against the horizontal speed.
//  - Berlin: the truth has positions only; its velocity is their central difference over
//    +-0.2 s (5 Hz rows).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>

#include "canyon/gnss/frames.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/rinex_obs.h"
#include "canyon/gnss/solution_io.h"
#include "canyon/gnss/spp.h"
#include "drive_truth.h"
#include "rtklib_peer.h"
#include "test_paths.h"

namespace canyon::gnss {
namespace {

using canyon::testing::SharedDataPath;
using canyon::testing::StatsOf;

struct Files {
  std::string obs;
  std::vector<std::string> navs;
};

// Horizontal velocity (east, north; m/s) of every epoch with a velocity, keyed by time (ns).
std::map<std::int64_t, Eigen::Vector2d> CanyonVelocities(const Files& f) {
  const auto obs = ReadRinexObsFile(f.obs);
  const auto nav = ReadRinexNavFiles(f.navs);
  EXPECT_TRUE(obs.ok() && nav.ok());
  const SppSolver solver{SppOptions{}};
  std::map<std::int64_t, Eigen::Vector2d> out;
  for (const SppSolution& s : SolveObservations(
           solver, obs.value, nav.value, SignalPreferences::SingleFrequencyDefaults())) {
    if (!HasPosition(s.status) || !HasVelocity(s.velocity.status)) continue;
    const Geodetic g = GeodeticFromEcef(s.rx_pos_ecef);
    out[s.time.ns()] = (EnuFromEcefRotation(g.lat_rad, g.lon_rad) * s.velocity.rx_vel_ecef).head<2>();
  }
  return out;
}

// RTKLIB's single-point velocities (out-outvel=on), keyed by solution time (ns).
std::map<std::int64_t, Eigen::Vector2d> RtklibVelocities(const Files& f, int navsys) {
  std::map<std::int64_t, Eigen::Vector2d> out;
  if (!canyon::testing::Rnx2rtkpAvailable()) return out;
  const auto dir = canyon::testing::MakeTempDir("velocity-realdata");
  const auto conf = dir / "vel.conf";
  std::ofstream(conf) << "pos1-posmode=single\npos1-frequency=l1\npos1-elmask=15\n"
                      << "pos1-ionoopt=brdc\npos1-tropopt=saas\npos1-posopt5=on\n"
                      << "pos1-navsys=" << navsys << "\nout-solformat=llh\nout-outvel=on\n";
  std::string cmd = std::string(canyon::testing::kRnx2rtkp) + " -k '" + conf.string() + "' -o '" +
                    (dir / "vel.pos").string() + "' '" + f.obs + "'";
  for (const auto& n : f.navs) cmd += " '" + n + "'";
  cmd += " 2>/dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  const auto pos = ReadPosFile((dir / "vel.pos").string());
  EXPECT_TRUE(pos.ok()) << (pos.errors.empty() ? "" : pos.errors.front().ToString());
  for (const PosRecord& r : pos.value.records) {
    if (r.vel_enu_mps) out[r.time.ns()] = r.vel_enu_mps->head<2>();
  }
  return out;
}

// The entry of `m` nearest ns within 50 ms (RTKLIB tags its solutions with the receiver time
// less the clock offset).
const Eigen::Vector2d* Nearest(const std::map<std::int64_t, Eigen::Vector2d>& m, std::int64_t ns) {
  auto it = m.lower_bound(ns - 50'000'000);
  if (it == m.end() || std::llabs(it->first - ns) > 50'000'000) return nullptr;
  return &it->second;
}

TEST(VelocityRealData, KowloonSpeedAgainstTheTruthAndRtklib) {
  CANYON_REQUIRE_SHARED_DATA(canyon::testing::kKowloonObs);
  Files f{SharedDataPath(canyon::testing::kKowloonObs), {}};
  for (const auto& n : canyon::testing::kKowloonNavs) f.navs.push_back(SharedDataPath(n));
  // The truth's forward speed (column 8) per whole GPST second.
  std::map<std::int64_t, double> speed;
  std::ifstream in(SharedDataPath(canyon::testing::kKowloonTruth));
  for (std::string line; std::getline(in, line);) {
    std::istringstream ss(line);
    double c[8];
    bool ok = true;
    for (double& v : c) ok = ok && static_cast<bool>(ss >> v);
    if (ok) speed[GpsTime::FromWeekTow(static_cast<int>(c[1]), c[2]).ns()] = std::abs(c[7]);
  }
  const auto canyon_v = CanyonVelocities(f);
  const auto rtklib_v = RtklibVelocities(f, 1 + 4 + 8 + 16 + 32);
  std::vector<double> canyon_err, rtklib_err, difference;
  for (const auto& [ns, v] : canyon_v) {
    const std::int64_t second = std::llround(static_cast<double>(ns) * 1e-9) * 1'000'000'000LL;
    const auto t = speed.find(second);
    if (t == speed.end()) continue;
    canyon_err.push_back(std::abs(v.norm() - t->second));
    if (const Eigen::Vector2d* r = Nearest(rtklib_v, ns)) {
      rtklib_err.push_back(std::abs(r->norm() - t->second));
      difference.push_back((v - *r).norm());
    }
  }
  const auto c = StatsOf(canyon_err), r = StatsOf(rtklib_err), d = StatsOf(difference);
  std::printf("Kowloon speed error: canyon %zu epochs median %.3f p95 %.3f m/s; RTKLIB %zu "
              "epochs median %.3f p95 %.3f m/s; canyon - RTKLIB horizontal velocity median %.3f "
              "p95 %.3f m/s\n",
              c.n, c.median_m, c.p95_m, r.n, r.median_m, r.p95_m, d.median_m, d.p95_m);
  EXPECT_GE(c.n, 200u);
  EXPECT_LT(c.median_m, 0.1);
  EXPECT_LT(c.p95_m, 0.5);
  // RTKLIB 2.4.3's estvel weights every Doppler alike and excludes none: canyon's is at least
  // as good on the same epochs.
  if (!canyon::testing::Rnx2rtkpAvailable()) {
    GTEST_SKIP() << "rnx2rtkp not installed (apt-get install rtklib): no RTKLIB comparison";
  }
  ASSERT_GT(r.n, 0u) << "rnx2rtkp gave no velocity";
  EXPECT_LE(c.median_m, r.median_m * 1.1);
  EXPECT_LE(c.p95_m, r.p95_m * 1.1);
}

TEST(VelocityRealData, BerlinVelocityAgainstTheTruthAndRtklib) {
  CANYON_REQUIRE_SHARED_DATA(canyon::testing::kBerlinObs);
  Files f{SharedDataPath(canyon::testing::kBerlinObs), {}};
  for (const auto& n : canyon::testing::kBerlinNavs) f.navs.push_back(SharedDataPath(n));
  const auto truth =
      canyon::testing::ReadBerlinTruth(SharedDataPath(canyon::testing::kBerlinTruth));
  const auto truth_velocity = [&](std::int64_t ns) -> std::optional<Eigen::Vector2d> {
    const GpsTime t = GpsTime::FromNs(ns);
    const auto a = truth.At(t - 0.2, 0.35), b = truth.At(t + 0.2, 0.35), c = truth.At(t);
    if (!a || !b || !c) return std::nullopt;
    const LocalEnuFrame frame(GeodeticFromEcef(*c));
    return Eigen::Vector2d((frame.EnuFromEcef(*b) - frame.EnuFromEcef(*a)).head<2>() / 0.4);
  };
  const auto canyon_v = CanyonVelocities(f);
  const auto rtklib_v = RtklibVelocities(f, 1 + 4);
  std::vector<double> canyon_err, canyon_on_rtklib, rtklib_err;
  for (const auto& [ns, v] : canyon_v) {
    const auto t = truth_velocity(ns);
    if (!t) continue;
    canyon_err.push_back((v - *t).norm());
  }
  for (const auto& [ns, v] : rtklib_v) {
    const auto t = truth_velocity(ns);
    const Eigen::Vector2d* c = Nearest(canyon_v, ns);
    if (!t || c == nullptr) continue;
    rtklib_err.push_back((v - *t).norm());
    canyon_on_rtklib.push_back((*c - *t).norm());
  }
  const auto c = StatsOf(canyon_err), r = StatsOf(rtklib_err), cr = StatsOf(canyon_on_rtklib);
  std::printf("Berlin horizontal velocity error: canyon %zu epochs median %.3f p95 %.3f m/s; "
              "RTKLIB (RAIM) %zu epochs median %.3f p95 %.3f m/s, canyon on them median %.3f "
              "p95 %.3f m/s\n",
              c.n, c.median_m, c.p95_m, r.n, r.median_m, r.p95_m, cr.median_m, cr.p95_m);
  // A deep canyon at 5 Hz: multipath and NLOS Dopplers (and the truth's own differences)
  // leave about a metre per second in the median.
  EXPECT_GE(c.n, 1300u);
  EXPECT_LT(c.median_m, 1.5);
  if (!canyon::testing::Rnx2rtkpAvailable()) {
    GTEST_SKIP() << "rnx2rtkp not installed (apt-get install rtklib): no RTKLIB comparison";
  }
  ASSERT_GT(r.n, 0u) << "rnx2rtkp gave no velocity";
  EXPECT_LE(cr.median_m, r.median_m * 1.1);
  EXPECT_LE(cr.p95_m, r.p95_m * 1.1);
}

}  // namespace
}  // namespace canyon::gnss
