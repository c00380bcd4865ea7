// scenarios/files/open-sky.yaml end to end: the scenario runs, RTKLIB's rnx2rtkp solves its
// RINEX output, and canyon's own SPP on the same files agrees with RTKLIB.
//
// `rnx2rtkp -p 0` alone is single-point positioning with RTKLIB's defaults: GPS + GLONASS,
// 15 deg mask, its elevation error model, and neither ionosphere nor troposphere correction
// (prcopt_default: ionoopt = tropopt = off; pntpos applies brdc/saas only outside single mode).
// canyon is compared with the same choices, then both with Klobuchar + Saastamoinen on every
// simulated constellation (the configuration file of rtklib_peer.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/gnss/frames.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/rinex_obs.h"
#include "canyon/gnss/spp.h"
#include "canyon/gnss/statistics.h"
#include "canyon/scenarios/runner.h"
#include "canyon/scenarios/scenario.h"
#include "rtklib_peer.h"
#include "scenario_files.h"

namespace canyon::scenarios {
namespace {

using gnss::Constellation;

double Horizontal(const gnss::LocalEnuFrame& truth, const Eigen::Vector3d& pos_ecef) {
  const Eigen::Vector3d e = truth.EnuFromEcef(pos_ecef);
  return std::hypot(e.x(), e.y());
}

struct Row {
  std::string name;
  std::size_t solved = 0;
  double median_m = NAN;
};

Row Canyon(const std::string& name,
           const gnss::ObsData& obs,
           const gnss::NavData& nav,
           const gnss::LocalEnuFrame& truth,
           const gnss::SppOptions& options) {
  const auto sols = gnss::SolveObservations(
      gnss::SppSolver(options), obs, nav, gnss::SignalPreferences::SingleFrequencyDefaults());
  Row row{name};
  std::vector<double> errors;
  for (const gnss::SppSolution& s : sols) {
    if (gnss::HasPosition(s.status)) errors.push_back(Horizontal(truth, s.rx_pos_ecef));
  }
  row.solved = errors.size();
  row.median_m = gnss::Median(errors);
  return row;
}

Row Rtklib(const std::string& name,
           const std::vector<canyon::testing::PeerSolution>& sols,
           const gnss::LocalEnuFrame& truth) {
  Row row{name};
  std::vector<double> errors;
  for (const auto& s : sols) errors.push_back(Horizontal(truth, s.pos_ecef));
  row.solved = errors.size();
  row.median_m = gnss::Median(errors);
  return row;
}

std::array<bool, gnss::kNumConstellations> Systems(std::initializer_list<Constellation> list) {
  std::array<bool, gnss::kNumConstellations> s{};
  for (Constellation c : list) s[gnss::Index(c)] = true;
  return s;
}

TEST(OpenSkyScenario, RtklibAndCanyonSolveTheSimulatedFiles) {
  const auto scenario = LoadScenarioFile(canyon::testing::ScenarioFile("open-sky.yaml"));
  ASSERT_TRUE(scenario.ok()) << scenario.errors.front().ToString();
  ASSERT_EQ(scenario.value.receivers.size(), 1u);
  ASSERT_EQ(scenario.value.city.source, CitySpec::Source::kNone);
  const auto dir = canyon::testing::MakeTempDir("open-sky");
  RunOptions options;
  options.threads = 2;
  const auto run = RunScenario(scenario.value, dir.string(), options);  // the whole 600 s
  ASSERT_TRUE(run.ok()) << run.errors.front().ToString();
  EXPECT_TRUE(run.value.warnings.empty());
  const sim::ReceiverRun& rx = run.value.simulation.receivers.at(0);
  const std::size_t epochs = scenario.value.time.NumEpochs();
  ASSERT_EQ(rx.truth.size(), epochs);
  // A static receiver: the truth is the scenario's position at every epoch.
  const Eigen::Vector3d truth_ecef = gnss::EcefFromGeodetic(*scenario.value.receivers[0].position);
  for (const sim::ReceiverTruth& t : rx.truth) ASSERT_LT((t.pos_ecef - truth_ecef).norm(), 1e-6);
  const gnss::LocalEnuFrame truth = gnss::LocalEnuFrame::AtEcef(truth_ecef);

  const std::string obs_path = run.value.files.observation_paths.at(0);
  const std::string nav_path = run.value.files.navigation_path;
  auto obs = gnss::ReadRinexObsFile(obs_path);
  ASSERT_TRUE(obs.ok()) << obs.errors.front().ToString();
  auto nav = gnss::ReadRinexNavFiles({nav_path});
  ASSERT_TRUE(nav.ok()) << nav.errors.front().ToString();
  ASSERT_EQ(obs.value.epochs.size(), epochs);

  std::vector<Row> rows;
  // canyon as `rnx2rtkp -p 0`: WLS with the RTKLIB-style elevation weighting, GPS + GLONASS,
  // 15 deg, no atmosphere corrections.
  gnss::SppOptions as_p0;
  as_p0.method = gnss::SppMethod::kWls;
  as_p0.systems = Systems({Constellation::kGps, Constellation::kGlonass});
  as_p0.ionosphere_correction = false;
  as_p0.troposphere_correction = false;
  const Row canyon_p0 = Canyon("canyon wls, GR, no iono/tropo", obs.value, nav.value, truth, as_p0);
  // Both with Klobuchar + Saastamoinen on the four simulated constellations.
  gnss::SppOptions corrected;
  corrected.method = gnss::SppMethod::kWls;
  corrected.systems = Systems({Constellation::kGps,
                               Constellation::kGlonass,
                               Constellation::kGalileo,
                               Constellation::kBeidou});
  const Row canyon_corrected =
      Canyon("canyon wls, GREC, klobuchar+saas", obs.value, nav.value, truth, corrected);
  const Row canyon_default =
      Canyon("canyon solve defaults (wls-fde)", obs.value, nav.value, truth, gnss::SppOptions{});

  if (!canyon::testing::Rnx2rtkpAvailable()) {
    GTEST_SKIP() << "rnx2rtkp not installed (apt-get install rtklib; scripts/packages.txt lists "
                    "it): canyon alone solved "
                 << canyon_p0.solved << "/" << epochs << ", median " << canyon_p0.median_m << " m";
  }
  const auto p0 = canyon::testing::RunRnx2rtkp("-p 0", {obs_path, nav_path}, dir / "p0.pos");
  ASSERT_TRUE(p0) << "rnx2rtkp -p 0 failed";
  const Row rtklib_p0 = Rtklib("RTKLIB rnx2rtkp -p 0", *p0, truth);
  const auto conf = canyon::testing::WriteRtklibSingleConfig(dir, 1 + 4 + 8 + 32, false);
  const auto single = canyon::testing::RunRnx2rtkp(
      "-k '" + conf.string() + "'", {obs_path, nav_path}, dir / "single.pos");
  ASSERT_TRUE(single) << "rnx2rtkp -k single.conf failed";
  const Row rtklib_corrected = Rtklib("RTKLIB single, GREC, brdc+saas", *single, truth);

  rows = {rtklib_p0, canyon_p0, rtklib_corrected, canyon_corrected, canyon_default};
  std::printf("open-sky.yaml, %zu epochs: horizontal error against the truth\n", epochs);
  std::printf("  %-34s %9s %10s\n", "solver", "solved", "median");
  for (const Row& r : rows) {
    std::printf("  %-34s %5zu/%-3zu %8.2f m\n", r.name.c_str(), r.solved, epochs, r.median_m);
  }

  EXPECT_EQ(rtklib_p0.solved, epochs) << "RTKLIB must solve every epoch";
  EXPECT_GE(rtklib_p0.median_m, 1.0);
  EXPECT_LE(rtklib_p0.median_m, 5.0);
  EXPECT_EQ(canyon_p0.solved, epochs);
  EXPECT_LE(std::abs(canyon_p0.median_m - rtklib_p0.median_m), 0.10 * rtklib_p0.median_m);
  EXPECT_EQ(rtklib_corrected.solved, epochs);
  EXPECT_EQ(canyon_corrected.solved, epochs);
  EXPECT_LE(std::abs(canyon_corrected.median_m - rtklib_corrected.median_m),
            0.10 * rtklib_corrected.median_m);
  EXPECT_EQ(canyon_default.solved, epochs);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace canyon::scenarios
