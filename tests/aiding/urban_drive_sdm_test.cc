// Shadow matching on a moving receiver: scenarios/files/urban-drive.yaml (a u-blox F9P driving
// 1.2 km of street canyons of the generated Hong Kong city, noise, atmosphere residuals,
// reflections and diffraction on) is simulated, and every epoch is solved with wls-fde, sdm and
// sdm-ne-wls against the same city. Errors are split along and across the street, the street
// direction being the car's true velocity (Wang, Groves & Ziebart 2015 judge shadow matching
// by its cross-street error: buildings on either side tell where across the street a receiver
// is, not where along it). Epochs at the corners (the heading turns) have no single street and
// are left out. The table printed is the one of docs/validation.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/aiding/aided_solver.h"
#include "canyon/aiding/street.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "canyon/scenarios/runner.h"
#include "canyon/sim/generator.h"
#include "../scenarios/scenario_files.h"

namespace canyon::aiding {
namespace {

struct Summary {
  std::size_t epochs = 0;
  double median_m = NAN, p95_m = NAN, mean_m = NAN;
};

Summary Summarise(std::vector<double> v) {
  Summary s;
  s.epochs = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  s.median_m = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  s.p95_m = v[static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(n))) - 1];
  double sum = 0.0;
  for (const double x : v) sum += x;
  s.mean_m = sum / static_cast<double>(n);
  return s;
}

// |along|, |cross| and horizontal errors of one method over the straight-street epochs.
struct MethodErrors {
  std::vector<double> along_m, cross_m, horizontal_m;
};

TEST(UrbanDriveShadowMatching, CrossStreetMedianWithinThreeMetresAndBetterThanWlsFde) {
  const auto scenario = canyon::testing::LoadRepositoryScenario("urban-drive.yaml");
  ASSERT_TRUE(scenario.ok()) << scenario.errors.front().ToString();
  scenarios::RunOptions run;
  run.threads = 2;
  auto prepared = scenarios::PrepareScenario(scenario.value, run);
  ASSERT_TRUE(prepared.ok()) << prepared.errors.front().ToString();
  const scenarios::PreparedScenario& p = prepared.value;
  ASSERT_NE(p.scene, nullptr);
  // The car CAR (the scenario's first; the others drive other loops): simulated alone, which
  // gives it the observations it has beside them (the simulator's streams are keyed by id).
  std::vector<sim::ReceiverSetup> car_only;
  for (const sim::ReceiverSetup& r : p.receivers) {
    if (r.id == "CAR") car_only.push_back(r);
  }
  ASSERT_EQ(car_only.size(), 1u);
  const sim::SimulationResult result = sim::Simulate(car_only, p.nav, p.city(), p.options);
  ASSERT_EQ(result.receivers.size(), 1u);
  const sim::ReceiverRun& car = result.receivers[0];

  // canyon solve's defaults (wls-fde initial fix, 40 m radius, 2 m lattice, candidates 1.5 m
  // above the model's ground), the scenario's constellations.
  AidedOptions o;
  o.method = AidedMethod::kSdmNeWls;
  o.spp.systems = p.options.systems;
  o.sdm.grid.threads = 2;
  AidedSolver solver(*p.scene, o);
  const std::vector<AidedEpoch> epochs = SolveObservationsAided(
      solver, car.obs, p.nav, gnss::SignalPreferences::SingleFrequencyDefaults());
  ASSERT_EQ(epochs.size(), car.truth.size());

  MethodErrors wls, sdm, ne;
  std::size_t corners = 0, matched = 0;
  for (std::size_t i = 0; i < epochs.size(); ++i) {
    const sim::ReceiverTruth& t = car.truth[i];
    if (t.vel_enu.head<2>().norm() < 1.0) continue;  // standing: no street direction
    const auto heading = [&](std::size_t k) {
      return std::atan2(car.truth[k].vel_enu.x(), car.truth[k].vel_enu.y());
    };
    const std::size_t before = i == 0 ? 0 : i - 1, after = std::min(i + 1, epochs.size() - 1);
    if (std::abs(std::remainder(heading(after) - heading(before), 2 * gnss::kPi)) > 10.0 * gnss::kDegToRad) {
      ++corners;
      continue;
    }
    const AidedEpoch& e = epochs[i];
    if (!gnss::HasPosition(e.initial.status)) continue;
    matched += e.matched() ? 1 : 0;
    const gnss::LocalEnuFrame truth(gnss::GeodeticFromEcef(t.pos_ecef));
    const double street_az_rad = heading(i);
    const auto add = [&](MethodErrors& m, const Eigen::Vector3d& pos_ecef) {
      const Eigen::Vector3d d = truth.EnuFromEcef(pos_ecef);
      const StreetErrors s = AlongCrossStreetErrors(d.head<2>(), street_az_rad);
      m.along_m.push_back(std::abs(s.along_m));
      m.cross_m.push_back(std::abs(s.cross_m));
      m.horizontal_m.push_back(d.head<2>().norm());
    };
    add(wls, e.initial.rx_pos_ecef);
    add(sdm, e.matched() ? e.sdm.pos_ecef : e.initial.rx_pos_ecef);
    if (gnss::HasPosition(e.solution.status)) add(ne, e.solution.rx_pos_ecef);
  }

  std::printf("urban-drive, %zu epochs: %zu at corners left out, %zu straight with a fix, "
              "%zu matched by shadow matching\n",
              epochs.size(), corners, wls.cross_m.size(), matched);
  std::printf("%-11s %6s %20s %20s %26s\n", "method", "epochs", "|cross| median/p95",
              "|along| median/p95", "horizontal median/p95/mean");
  const auto row = [](const char* name, const MethodErrors& m) {
    const Summary c = Summarise(m.cross_m), a = Summarise(m.along_m),
                  h = Summarise(m.horizontal_m);
    std::printf("%-11s %6zu %9.2f / %7.2f m %9.2f / %7.2f m %8.2f / %6.2f / %6.2f m\n", name,
                c.epochs, c.median_m, c.p95_m, a.median_m, a.p95_m, h.median_m, h.p95_m,
                h.mean_m);
    return c;
  };
  const Summary wls_cross = row("wls-fde", wls);
  const Summary sdm_cross = row("sdm", sdm);
  row("sdm-ne-wls", ne);

  ASSERT_GT(wls.cross_m.size(), 90u);  // of 121 epochs, most on straight streets with a fix
  EXPECT_GT(matched, wls.cross_m.size() * 9 / 10);
  EXPECT_LE(sdm_cross.median_m, 3.0);
  EXPECT_LT(sdm_cross.median_m, wls_cross.median_m);
}

}  // namespace
}  // namespace canyon::aiding
