// A `canyon agent --scenario` simulates its receiver alone; `canyon run` simulates every
// receiver of the scenario together. The live system gives canyon run's solutions only if both
// give the same observations: the simulator keys every random stream by seed, receiver id and
// satellite (sim/generator.h), so a receiver's observations must not depend on which others are
// simulated beside it, nor on the threads. Checked here bit for bit, on the five receivers of
// five-receivers.yaml over the span the agents of the integration test simulate (60 epochs).
// Also: the synthesized navigation data of that span equals the whole scenario's (what a server
// that prepares the whole scenario has).
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/dds/convert.h"
#include "canyon/scenarios/runner.h"
#include "canyon/scenarios/scenario.h"
#include "canyon/sim/generator.h"
#include "test_paths.h"

namespace canyon::testing {
namespace {

scenarios::PreparedScenario Prepare(std::optional<double> duration_s, int threads) {
  const auto s = scenarios::LoadScenarioFile(ScenarioFile("five-receivers.yaml"));
  EXPECT_TRUE(s.ok());
  scenarios::RunOptions o;
  o.duration_s = duration_s;
  o.threads = threads;
  auto p = scenarios::PrepareScenario(s.value, o);
  EXPECT_TRUE(p.ok());
  return std::move(p.value);
}

TEST(SingleReceiverTest, AReceiverSimulatedAloneGetsTheObservationsItGetsBesideTheOthers) {
  const scenarios::PreparedScenario p = Prepare(59.0, 2);
  const sim::SimulationResult all =
      sim::Simulate(p.SimulatedReceivers(), p.nav, p.city(), p.options);
  ASSERT_EQ(all.receivers.size(), 5u);
  sim::SimulationOptions one_thread = p.options;
  one_thread.threads = 1;
  std::size_t epochs = 0, measurements = 0;
  for (std::size_t i = 0; i < p.receivers.size(); ++i) {
    const sim::SimulationResult alone =
        sim::Simulate({p.receivers[i]}, p.nav, p.city(), i % 2 ? one_thread : p.options);
    ASSERT_EQ(alone.receivers.size(), 1u);
    const gnss::ObsData& a = alone.receivers[0].obs;
    const gnss::ObsData& b = all.receivers[i].obs;
    EXPECT_TRUE(a.header == b.header) << p.receivers[i].id;
    ASSERT_EQ(a.epochs.size(), b.epochs.size()) << p.receivers[i].id;
    for (std::size_t k = 0; k < a.epochs.size(); ++k) {
      EXPECT_TRUE(a.epochs[k] == b.epochs[k]) << p.receivers[i].id << " epoch " << k;
      measurements += a.epochs[k].sats.size();
    }
    epochs += a.epochs.size();
  }
  EXPECT_EQ(epochs, 5u * 60u);
  std::printf("5 receivers alone and together: %zu epochs, %zu satellite records, equal\n",
              epochs,
              measurements);
}

TEST(SingleReceiverTest, TheNavigationDataOfTheFirstMinuteIsTheWholeScenarios) {
  const scenarios::PreparedScenario minute = Prepare(59.0, 2);
  const scenarios::PreparedScenario whole = Prepare(std::nullopt, 2);
  EXPECT_EQ(minute.nav.NumEphemerides(), whole.nav.NumEphemerides());
  // Field for field, through the message the agents send (dds/convert.h: exact).
  const auto a = dds::ToNavMessage("x", minute.nav), b = dds::ToNavMessage("x", whole.nav);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE(a.value == b.value);
}

}  // namespace
}  // namespace canyon::testing
