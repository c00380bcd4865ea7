// fgo and sdm-fgo on the simulated drive of scenarios/files/urban-drive.yaml (a u-blox F9P in
// the street canyons of the generated Hong Kong city, noise, atmosphere residuals, reflections
// and diffraction on), against wls-fde and the per-epoch sdm of canyon solve. Horizontal
// errors against the simulator's truth over every epoch. The table printed is the one of
// docs/validation.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/aiding/aided_solver.h"
#include "canyon/fusion/gnss_graph.h"
#include "canyon/fusion/sdm_graph.h"
#include "canyon/gnss/frames.h"
#include "canyon/scenarios/runner.h"
#include "canyon/sim/generator.h"
#include "../scenarios/scenario_files.h"
#include "drive_truth.h"

namespace canyon::fusion {
namespace {

using testing::ErrorStats;
using testing::StatsOf;

class UrbanDriveFgo : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto scenario = canyon::testing::LoadRepositoryScenario("urban-drive.yaml");
    ASSERT_TRUE(scenario.ok()) << scenario.errors.front().ToString();
    scenarios::RunOptions run;
    run.threads = 2;
    auto prepared = scenarios::PrepareScenario(scenario.value, run);
    ASSERT_TRUE(prepared.ok()) << prepared.errors.front().ToString();
    prepared_ = new scenarios::PreparedScenario(std::move(prepared.value));
    // The car CAR (the scenario's first; the others drive other loops): simulated alone, which
    // gives it the observations it has beside them (the simulator's streams are keyed by id).
    std::vector<sim::ReceiverSetup> car_only;
    for (const sim::ReceiverSetup& r : prepared_->receivers) {
      if (r.id == "CAR") car_only.push_back(r);
    }
    ASSERT_EQ(car_only.size(), 1u);
    const sim::SimulationResult result =
        sim::Simulate(car_only, prepared_->nav, prepared_->city(), prepared_->options);
    ASSERT_EQ(result.receivers.size(), 1u);
    car_ = new sim::ReceiverRun(result.receivers[0]);
  }
  static void TearDownTestSuite() {
    delete car_;
    delete prepared_;
  }

  // Horizontal errors of solutions (one per epoch, in the truth's order).
  static std::vector<double> Errors(const std::vector<gnss::SppSolution>& sols) {
    std::vector<double> out;
    for (std::size_t i = 0; i < sols.size() && i < car_->truth.size(); ++i) {
      if (!gnss::HasPosition(sols[i].status)) continue;
      out.push_back(testing::HorizontalErrorM(car_->truth[i].pos_ecef, sols[i].rx_pos_ecef));
    }
    return out;
  }
  static gnss::SppOptions Spp() {
    gnss::SppOptions o;
    o.systems = prepared_->options.systems;
    return o;
  }
  static const gnss::SignalPreferences& Prefs() {
    static const gnss::SignalPreferences p = gnss::SignalPreferences::SingleFrequencyDefaults();
    return p;
  }

  static scenarios::PreparedScenario* prepared_;
  static sim::ReceiverRun* car_;
};
scenarios::PreparedScenario* UrbanDriveFgo::prepared_ = nullptr;
sim::ReceiverRun* UrbanDriveFgo::car_ = nullptr;

std::vector<gnss::SppSolution> Solutions(const std::vector<FgoEpochResult>& r) {
  std::vector<gnss::SppSolution> out;
  for (const auto& e : r) out.push_back(e.solution);
  return out;
}


TEST_F(UrbanDriveFgo, FgoBeatsWlsFdeAndSdmFgoBeatsFgoAndTrackedSdmBeatsWlsFde) {
  const gnss::SppSolver spp(Spp());
  const std::vector<double> wls_m =
      Errors(gnss::SolveObservations(spp, car_->obs, prepared_->nav, Prefs()));
  ASSERT_EQ(wls_m.size(), car_->truth.size());
  const ErrorStats wls = StatsOf(wls_m);
  std::printf("urban-drive.yaml (simulated F9P, %zu epochs):\n", car_->truth.size());
  testing::PrintStats("wls-fde", wls);

  // canyon solve's sdm and sdm-ne-wls: snapshot (the paper's) and tracked (its default).
  std::map<std::string, ErrorStats> aided;
  for (const double memory_s : {0.0, 5.0}) {
    for (const aiding::AidedMethod method :
         {aiding::AidedMethod::kSdm, aiding::AidedMethod::kSdmNeWls}) {
      aiding::AidedOptions ao;
      ao.method = method;
      ao.spp = Spp();
      ao.sdm.grid.threads = 2;
      ao.sdm_memory_s = memory_s;
      aiding::AidedSolver solver(*prepared_->scene, ao);
      std::vector<gnss::SppSolution> sols;
      int fb = 0, nfb = 0;
      for (const auto& e :
           aiding::SolveObservationsAided(solver, car_->obs, prepared_->nav, Prefs())) {
        sols.push_back(e.solution);
        fb += e.integrity == gnss::Integrity::kFellBack;
        nfb += e.nlos_fell_back;
      }
      std::printf("    (integrity fell back in %d epochs, the NLOS exclusion's geometry guard in %d)\n",
                  fb,
                  nfb);
      const std::vector<double> m = Errors(sols);
      const std::string name = std::string(aiding::ToString(method)) +
                               (memory_s > 0 ? " (tracked)" : " (snapshot)");
      aided[name] = StatsOf(m);
      testing::PrintStats(name, aided[name]);
      EXPECT_EQ(testing::BlowUps(m, wls_m), 0) << name;
    }
  }
  // Shadow matching carried across epochs beats the fix it starts from.
  EXPECT_LT(aided["sdm (tracked)"].median_m, wls.median_m);
  EXPECT_LT(aided["sdm (tracked)"].p95_m, wls.p95_m);

  for (FgoMode mode : {FgoMode::kBatch, FgoMode::kWindow}) {
    const char* tag = mode == FgoMode::kBatch ? "batch" : "window";
    FgoOptions fo;
    fo.spp = Spp();
    fo.mode = mode;
    fo.covariance = false;
    const ErrorStats fgo = StatsOf(
        Errors(Solutions(SolveObservationsFgo(fo, car_->obs, prepared_->nav, Prefs()))));
    SdmFgoOptions so;
    so.fgo = fo;
    so.tracker.sdm.grid.threads = 2;
    const SdmFgoRun run =
        SolveObservationsSdmFgo(*prepared_->scene, so, car_->obs, prepared_->nav, Prefs());
    std::vector<gnss::SppSolution> sf;
    int factors = 0;
    for (const auto& e : run.epochs) {
      sf.push_back(e.result.solution);
      factors += e.has_position_factor;
    }
    const std::vector<double> sdm_fgo_m = Errors(sf);
    const ErrorStats sdm_fgo = StatsOf(sdm_fgo_m);
    std::printf("  %s: C/N0 levels %s %.1f / %.1f dB-Hz, %d position factors\n",
                tag,
                run.calibrated ? "calibrated" : "as given",
                run.levels.nlos_cn0_dbhz,
                run.levels.los_cn0_dbhz,
                factors);
    testing::PrintStats(std::string("fgo ") + tag, fgo);
    testing::PrintStats(std::string("sdm-fgo ") + tag, sdm_fgo);
    EXPECT_TRUE(run.calibrated) << tag;
    EXPECT_GE(factors, static_cast<int>(car_->truth.size()) * 9 / 10) << tag;
    EXPECT_LT(fgo.median_m, wls.median_m) << tag;
    EXPECT_LT(fgo.p95_m, wls.p95_m) << tag;
    EXPECT_LT(sdm_fgo.median_m, fgo.median_m) << tag;
    EXPECT_LT(sdm_fgo.p95_m, fgo.p95_m) << tag;
    EXPECT_EQ(testing::BlowUps(sdm_fgo_m, wls_m), 0) << tag;
  }
}

}  // namespace
}  // namespace canyon::fusion
