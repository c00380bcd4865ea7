// The estimate from candidate costs and the time-averaged costs of a static receiver
// (dd_shadow_matching.h), against closed forms.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/collab/dd_shadow_matching.h"

namespace canyon::collab {
namespace {

aiding::Candidate At(double east_m, double north_m) {
  aiding::Candidate c;  // no skymask: neither function looks at it
  c.pos_enu = Eigen::Vector3d(east_m, north_m, 1.5);
  return c;
}

gnss::GpsTime T(double s) { return gnss::GpsTime::FromWeekTow(2000, 0.0) + s; }

TEST(EstimateFromCosts, WeightedMeanOfTheCandidatesWithinTheTie) {
  const std::vector<aiding::Candidate> c = {At(0, 0), At(10, 0), At(0, 20)};
  const std::vector<double> cost = {1.0, 1.5, 4.0};  // the third is beyond best + 1
  const CostEstimate e = EstimateFromCosts(c, cost, 1.0);
  const double w = std::exp(-0.5);
  EXPECT_EQ(e.num_best, 2);
  EXPECT_DOUBLE_EQ(e.best_cost, 1.0);
  EXPECT_NEAR(e.pos_enu.x(), 10.0 * w / (1.0 + w), 1e-12);
  EXPECT_NEAR(e.pos_enu.y(), 0.0, 1e-12);
  // A tie of 0 keeps the best alone.
  EXPECT_EQ(EstimateFromCosts(c, cost, 0.0).num_best, 1);
  EXPECT_NEAR(EstimateFromCosts(c, cost, 0.0).pos_enu.x(), 0.0, 1e-12);
}

TEST(StaticCostMemory, AveragesEachLatticePointWithAnExponentialMemory) {
  const double tau_s = 10.0;
  StaticCostMemory m(2.0, tau_s);
  // The same lattice point given twice, once a rounding away: one point.
  const std::vector<aiding::Candidate> first = {At(2.0, 4.0), At(4.0, 4.0)};
  const std::vector<double> a = m.Update(first, std::vector<double>{2.0, 6.0}, T(0));
  EXPECT_DOUBLE_EQ(a[0], 2.0);
  EXPECT_DOUBLE_EQ(a[1], 6.0);
  // tau ln 2 later the old sums count half: (2 / 2 + 4) / (1 / 2 + 1).
  const double dt_s = tau_s * std::log(2.0);
  const std::vector<aiding::Candidate> second = {At(1.9999999, 4.0000001), At(6.0, 4.0)};
  const std::vector<double> b = m.Update(second, std::vector<double>{4.0, 1.0}, T(dt_s));
  EXPECT_NEAR(b[0], (2.0 * 0.5 + 4.0) / (0.5 + 1.0), 1e-9);
  EXPECT_DOUBLE_EQ(b[1], 1.0);  // new: its own cost
  EXPECT_EQ(m.points(), 3u);
  EXPECT_EQ(m.epochs(), 2);
  // (4, 4) was not scored in the second epoch: its memory decays from its own last time.
  const std::vector<double> c = m.Update(std::vector<aiding::Candidate>{At(4.0, 4.0)},
                                         std::vector<double>{0.0}, T(2 * dt_s));
  EXPECT_NEAR(c[0], 6.0 * 0.25 / (0.25 + 1.0), 1e-9);
}

// One epoch in which a wrong mode wins by a little does not move the estimate of a receiver
// whose true mode has won the epochs before; a snapshot estimate jumps.
TEST(StaticCostMemory, OneEpochOfAWrongModeDoesNotMoveTheEstimate) {
  StaticCostMemory m(2.0, 120.0);
  const std::vector<aiding::Candidate> c = {At(0, 0), At(40, 0)};  // the truth, a wrong mode
  for (int k = 0; k < 10; ++k) m.Update(c, std::vector<double>{1.0, 3.0}, T(k));
  const std::vector<double> flipped = {3.0, 1.0};
  EXPECT_NEAR(EstimateFromCosts(c, flipped, 1.0).pos_enu.x(), 40.0, 1e-12);  // snapshot
  const std::vector<double> avg = m.Update(c, flipped, T(10));
  EXPECT_LT(avg[0], avg[1]);
  EXPECT_NEAR(EstimateFromCosts(c, avg, 1.0).pos_enu.x(), 0.0, 1e-12);
}

TEST(StaticCostMemory, TheSearchCentreIsTheMeanOfTheSdmPositions) {
  StaticCostMemory m(2.0, 120.0);
  EXPECT_EQ(m.Centre(Eigen::Vector2d(10, 0)), Eigen::Vector2d(10, 0));
  EXPECT_EQ(m.Centre(Eigen::Vector2d(-50, 30)), Eigen::Vector2d(-20, 15));
  EXPECT_EQ(m.Centre(Eigen::Vector2d(40, -30)), Eigen::Vector2d(0, 0));
}

}  // namespace
}  // namespace canyon::collab
