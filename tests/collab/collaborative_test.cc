// Collaborative positioning on the five receivers of scenarios/files/five-receivers.yaml (a
// park with RX1 and RX2 in the open, RX3 and RX4 on its edge, RX5 in a street canyon of
// mid-rise blocks; noise, atmosphere residuals, reflections and diffraction on): the classes
// from the predicted error map, every method at every receiver (LS, WLS-FDE, SDM, CP-DD2CC,
// CP-3DMA), the good receivers left as they are; a bad
// receiver without a good helper. The table printed is the one of docs/collab.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/aiding/errormap.h"
#include "canyon/collab/collaborative.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/measurement.h"
#include "canyon/scenarios/runner.h"
#include "canyon/sim/generator.h"
#include "../scenarios/scenario_files.h"

namespace canyon::collab {
namespace {

constexpr double kSpan_s = 120.0;

// The scenario, its simulation and the error map around its receivers, made once.
struct FiveReceivers {
  scenarios::PreparedScenario p;
  sim::SimulationResult run;
  aiding::ErrorMap map;
  std::vector<Eigen::Vector3d> truth_ecef;
};

const FiveReceivers& Shared() {
  static const FiveReceivers* shared = [] {
    auto* f = new FiveReceivers;
    const auto scenario = canyon::testing::LoadRepositoryScenario("five-receivers.yaml");
    EXPECT_TRUE(scenario.ok());
    scenarios::RunOptions run;
    run.duration_s = kSpan_s;
    run.threads = 2;
    auto prepared = scenarios::PrepareScenario(scenario.value, run);
    EXPECT_TRUE(prepared.ok());
    f->p = std::move(prepared.value);
    f->run = sim::Simulate(f->p.receivers, f->p.nav, f->p.city(), f->p.options);
    // The map over the receivers plus 60 m, 4 m spacing, every 30 s of the span, the
    // scenario's models (diffraction on), LS as the receivers' own positioning.
    const gnss::LocalEnuFrame frame(f->p.mesh->origin);
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e9), hi = -lo;
    for (const sim::ReceiverSetup& rx : f->p.receivers) {
      const Eigen::Vector3d ecef = rx.motion.StateAt(0.0).pos_ecef;
      f->truth_ecef.push_back(ecef);
      const Eigen::Vector2d en = frame.EnuFromEcef(ecef).head<2>();
      lo = lo.cwiseMin(en);
      hi = hi.cwiseMax(en);
    }
    aiding::ErrorMapOptions o;
    o.origin = f->p.mesh->origin;
    o.grid = {lo.x() - 60.0, lo.y() - 60.0, hi.x() + 60.0, hi.y() + 60.0, 4.0};
    o.start = f->p.options.start;
    o.window_s = kSpan_s;
    o.step_s = 30.0;
    o.systems = f->p.options.systems;
    o.receiver = f->p.receivers.front().model;
    o.elevation_mask_rad = f->p.options.elevation_mask_rad;
    o.models.diffraction = true;
    o.height_m = 1.5;
    o.threads = 2;
    EXPECT_EQ(o.Validate(), "");
    f->map = aiding::ComputeErrorMap(o, f->p.nav, f->p.city()).map;
    return f;
  }();
  return *shared;
}

CollabOptions Options(const FiveReceivers& f) {
  CollabOptions o;
  o.aided.spp.systems = f.p.options.systems;
  o.ls.systems = f.p.options.systems;
  o.dd.systems = f.p.options.systems;
  o.aided.sdm.grid.threads = 2;
  return o;
}

// The inputs of epoch k: every receiver's code measurements; `modify` may change them.
std::vector<ReceiverEpochInput> Inputs(const FiveReceivers& f, std::size_t k) {
  std::vector<ReceiverEpochInput> in;
  const auto prefs = gnss::SignalPreferences::SingleFrequencyDefaults();
  for (const sim::ReceiverRun& r : f.run.receivers) {
    const gnss::ObsEpoch& e = r.obs.epochs[k];
    in.push_back({r.id, e.time, gnss::ExtractCodeMeasurements(r.obs.header, e, prefs)});
  }
  return in;
}

struct Errors {
  std::vector<double> v;
  void Add(const Eigen::Vector3d& pos_ecef, const Eigen::Vector3d& truth_ecef) {
    const gnss::LocalEnuFrame t(gnss::GeodeticFromEcef(truth_ecef));
    v.push_back(t.EnuFromEcef(pos_ecef).head<2>().norm());
  }
  double Mean() const {
    double s = 0.0;
    for (const double x : v) s += x;
    return v.empty() ? NAN : s / static_cast<double>(v.size());
  }
};

// Per receiver: LS, WLS-FDE, SDM, CP-DD2CC, CP-3DMA errors and the epochs' predicted classes.
struct RunSummary {
  std::map<std::string, std::map<std::string, Errors>> errors;
  std::map<std::string, std::map<aiding::ErrorClass, int>> classes;
  std::map<std::string, int> corrected;
  std::vector<std::vector<ReceiverEpochResult>> epochs;
};

RunSummary RunAll(const FiveReceivers& f,
               const CollabOptions& options,
               const std::function<void(std::vector<ReceiverEpochInput>&)>& modify = {}) {
  CollaborativeSolver solver(*f.p.scene, f.map, options);
  RunSummary s;
  const std::size_t epochs = f.run.receivers.front().obs.epochs.size();
  for (std::size_t k = 0; k < epochs; ++k) {
    std::vector<ReceiverEpochInput> in = Inputs(f, k);
    if (modify) modify(in);
    std::vector<ReceiverEpochResult> out = solver.SolveEpoch(in, f.p.nav);
    for (std::size_t i = 0; i < out.size(); ++i) {
      const ReceiverEpochResult& r = out[i];
      auto& e = s.errors[r.id];
      if (gnss::HasPosition(r.ls.status)) e["ls"].Add(r.ls.rx_pos_ecef, f.truth_ecef[i]);
      if (gnss::HasPosition(r.aided.initial.status)) {
        e["wls-fde"].Add(r.aided.initial.rx_pos_ecef, f.truth_ecef[i]);
      }
      if (r.sdm_pos_ecef) e["sdm"].Add(*r.sdm_pos_ecef, f.truth_ecef[i]);
      if (r.cp_dd2cc.status != CollabStatus::kNoFix) {
        e["cp-dd2cc"].Add(r.cp_dd2cc.pos_ecef, f.truth_ecef[i]);
      }
      if (r.cp_3dma.status != CollabStatus::kNoFix) {
        e["cp-3dma"].Add(r.cp_3dma.pos_ecef, f.truth_ecef[i]);
      }
      ++s.classes[r.id][r.predicted_class];
      if (r.cp_3dma.status == CollabStatus::kCorrected) ++s.corrected[r.id];
    }
    s.epochs.push_back(std::move(out));
  }
  return s;
}

aiding::ErrorClass MostFrequent(const std::map<aiding::ErrorClass, int>& counts) {
  aiding::ErrorClass best = aiding::ErrorClass::kBad;
  int best_n = -1;
  for (const auto& [c, n] : counts) {
    if (n > best_n || (n == best_n && c > best)) best = c, best_n = n;
  }
  return best;
}

TEST(Collaborative, FiveReceiversClassesAndEveryMethodReported) {
  const FiveReceivers& f = Shared();
  const RunSummary s = RunAll(f, Options(f));
  std::printf("%-4s %-8s %9s %9s %9s %9s %9s  %s\n", "rx", "class", "ls", "wls-fde", "sdm",
              "cp-dd2cc", "cp-3dma", "epochs corrected (CP-3DMA)");
  for (const auto& [id, e] : s.errors) {
    std::printf("%-4s %-8s %7.2f m %7.2f m %7.2f m %7.2f m %7.2f m  %d/%zu\n", id.c_str(),
                std::string(aiding::ToString(MostFrequent(s.classes.at(id)))).c_str(),
                e.at("ls").Mean(), e.at("wls-fde").Mean(), e.at("sdm").Mean(),
                e.at("cp-dd2cc").Mean(), e.at("cp-3dma").Mean(),
                s.corrected.count(id) ? s.corrected.at(id) : 0, e.at("ls").v.size());
  }
  // The open-sky receivers are good, the one in the canyon bad (the map's classes at their
  // positions, most frequent over the epochs).
  EXPECT_EQ(MostFrequent(s.classes.at("RX1")), aiding::ErrorClass::kGood);
  EXPECT_EQ(MostFrequent(s.classes.at("RX2")), aiding::ErrorClass::kGood);
  EXPECT_EQ(MostFrequent(s.classes.at("RX5")), aiding::ErrorClass::kBad);
  for (const auto& [id, e] : s.errors) {
    for (const char* m : {"ls", "wls-fde", "sdm", "cp-dd2cc", "cp-3dma"}) {
      EXPECT_EQ(e.at(m).v.size(), s.epochs.size()) << id << " " << m;  // every epoch solved
    }
  }
  // Good receivers are never corrected: CP-3DMA keeps their SDM position.
  for (const auto& epoch : s.epochs) {
    for (const ReceiverEpochResult& r : epoch) {
      if (r.predicted_class == aiding::ErrorClass::kGood) {
        EXPECT_EQ(r.cp_3dma.status, CollabStatus::kOwn) << r.id;
        EXPECT_EQ(r.cp_3dma.pos_ecef, *r.sdm_pos_ecef) << r.id;
      }
    }
  }
}

// The bad receiver with only a medium and another bad one beside it: no helper, so it keeps
// its own (SDM) position and says so.
TEST(Collaborative, ABadReceiverWithoutAGoodHelperKeepsItsOwnSolution) {
  const FiveReceivers& f = Shared();
  CollaborativeSolver solver(*f.p.scene, f.map, Options(f));
  int bad = 0;
  for (std::size_t k = 0; k < 30; ++k) {
    std::vector<ReceiverEpochInput> all = Inputs(f, k);
    const std::vector<ReceiverEpochInput> two = {all[2], all[4]};  // RX3 (medium), RX5 (bad)
    const std::vector<ReceiverEpochResult> out = solver.SolveEpoch(two, f.p.nav);
    ASSERT_EQ(out.size(), 2u);
    const ReceiverEpochResult& rx5 = out[1];
    ASSERT_EQ(rx5.id, "RX5");
    if (rx5.predicted_class != aiding::ErrorClass::kBad) continue;
    ++bad;
    EXPECT_EQ(rx5.cp_3dma.status, CollabStatus::kNoHelper);
    EXPECT_TRUE(rx5.cp_3dma.helpers.empty());
    ASSERT_TRUE(rx5.sdm_pos_ecef.has_value());
    EXPECT_EQ(rx5.cp_3dma.pos_ecef, *rx5.sdm_pos_ecef);
  }
  EXPECT_GT(bad, 15);
}

TEST(Collaborative, OptionsNameTheInvalidMember) {
  CollabOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.max_helpers = 0;
  EXPECT_EQ(o.Validate(), "CollabOptions::max_helpers = 0, must be >= 1");
  o = CollabOptions();
  o.helper_agreement_m = -1.0;
  EXPECT_EQ(o.Validate(), "CollabOptions::helper_agreement_m = -1.000, must be > 0");
}

}  // namespace
}  // namespace canyon::collab
