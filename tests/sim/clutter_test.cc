// The clutter model (sim/clutter.h): its table, its draws, and its fit recovering known
// parameters from samples drawn from them.
#include "canyon/sim/clutter.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"
#include "canyon/sim/random.h"

namespace canyon::sim {
namespace {

using gnss::kDegToRad;

ClutterModel Steps() {
  ClutterModel m;
  m.elevation_from_rad = {5 * kDegToRad, 15 * kDegToRad, 30 * kDegToRad};
  m.shadowed_probability = {0.9, 0.5, 0.1};
  m.loss_mean_db = 12.0;
  m.loss_sd_db = 3.0;
  return m;
}

const gnss::SatId kG07{gnss::Constellation::kGps, 7};

TEST(Clutter, OffTouchesNothing) {
  const ClutterModel off;
  EXPECT_FALSE(off.enabled());
  EXPECT_EQ(off.Validate(), "");
  EXPECT_EQ(off.Loss_db(1, kG07, {0.4, 2.0, 5.0}, 10.0, 0.5), 0.0);
  EXPECT_EQ(ClutterModelByName("none")->enabled(), false);
  EXPECT_FALSE(ClutterModelByName("hk-rural").has_value());
}

TEST(Clutter, ShareIsAStepTableByElevation) {
  const ClutterModel m = Steps();
  EXPECT_EQ(m.ShadowedProbability(0.0), 0.9);  // below the first band: the first band's
  EXPECT_EQ(m.ShadowedProbability(10 * kDegToRad), 0.9);
  EXPECT_EQ(m.ShadowedProbability(15 * kDegToRad), 0.5);
  EXPECT_EQ(m.ShadowedProbability(29.9 * kDegToRad), 0.5);
  EXPECT_EQ(m.ShadowedProbability(80 * kDegToRad), 0.1);
}

// Over many cells the shadowed share is the table's (4 sigma of a binomial), the shadowed
// loss has the model's mean and spread, and a draw is a pure function of cell and block.
TEST(Clutter, DrawsFollowTheModel) {
  const ClutterModel m = Steps();
  const double el = 20 * kDegToRad;  // share 0.5
  constexpr int kN = 20000;
  int shadowed = 0;
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < kN; ++i) {
    // Cells 25 m apart along a meridian (1 cell = 25 m / 6378137 m rad of latitude).
    const gnss::Geodetic rx{0.3 + (i + 0.5) * m.cell_m / 6378137.0, 2.0, 10.0};
    const double loss = m.Loss_db(7, kG07, rx, 5.0, el);
    EXPECT_EQ(loss, m.Loss_db(7, kG07, rx, 5.0 + 0.5 * m.time_block_s, el));  // same block
    if (loss > 0.0) {
      ++shadowed;
      sum += loss;
      sum2 += loss * loss;
    }
  }
  const double sigma = std::sqrt(kN * 0.5 * 0.5);
  EXPECT_NEAR(shadowed, 0.5 * kN, 4 * sigma);
  const double mean = sum / shadowed;
  EXPECT_NEAR(mean, 12.0, 0.15);
  EXPECT_NEAR(std::sqrt(sum2 / shadowed - mean * mean), 3.0, 0.15);
  // Another time block, another satellite or another seed: other draws.
  const gnss::Geodetic rx{0.3, 2.0, 10.0};
  int same_block = 0, same_sat = 0, same_seed = 0;
  for (int i = 0; i < 200; ++i) {
    const gnss::Geodetic r{rx.lat_rad + i * m.cell_m / 6378137.0, rx.lon_rad, 0.0};
    const double base = m.Loss_db(7, kG07, r, 5.0, el);
    same_block += base == m.Loss_db(7, kG07, r, 5.0 + m.time_block_s, el);
    same_sat += base == m.Loss_db(7, {gnss::Constellation::kGps, 8}, r, 5.0, el);
    same_seed += base == m.Loss_db(8, kG07, r, 5.0, el);
  }
  // Equal only when both are clear (0): about a quarter of the time.
  EXPECT_LT(same_block, 80);
  EXPECT_LT(same_sat, 80);
  EXPECT_LT(same_seed, 80);
}

TEST(Clutter, ClearSpreadReachesEverySignal) {
  ClutterModel m = Steps();
  m.shadowed_probability = {0.0, 0.0, 0.0};
  m.clear_sd_db = 2.0;
  double sum = 0.0, sum2 = 0.0;
  constexpr int kN = 20000;
  for (int i = 0; i < kN; ++i) {
    const gnss::Geodetic rx{0.3 + (i + 0.5) * m.cell_m / 6378137.0, 2.0, 10.0};
    const double v = m.Loss_db(3, kG07, rx, 0.0, 0.7);
    sum += v;
    sum2 += v * v;
  }
  EXPECT_NEAR(sum / kN, 0.0, 0.06);
  EXPECT_NEAR(std::sqrt(sum2 / kN), 2.0, 0.05);
}

TEST(Clutter, ValidateNamesTheMemberAndValue) {
  ClutterModel m = Steps();
  m.shadowed_probability[1] = 1.5;
  EXPECT_EQ(m.Validate(), "ClutterModel::shadowed_probability[1] = 1.5, must be in [0, 1]");
  m = Steps();
  m.elevation_from_rad[2] = m.elevation_from_rad[1];
  EXPECT_NE(m.Validate().find("elevation_from_rad[2]"), std::string::npos);
  m = Steps();
  m.shadowed_probability.pop_back();
  EXPECT_EQ(m.Validate(), "ClutterModel: 3 elevation bands but 2 shadowed probabilities");
  m = Steps();
  m.cell_m = 0.0;
  EXPECT_EQ(m.Validate(), "ClutterModel::cell_m = 0, must be in (0, 10000]");
  m = Steps();
  m.clear_sd_db = -1.0;
  EXPECT_EQ(m.Validate(), "ClutterModel::clear_sd_db = -1, must be in [0, 30]");
  EXPECT_EQ(ClutterModelByName("hk-urban")->Validate(), "");
}

// Samples drawn from known parameters, censored at a tracking threshold as a receiver does;
// the fit finds them again.
std::vector<ClutterSample> Draw(double offset_db, double clear_sd, double mu, double sd,
                                const std::vector<double>& shares, int per_band,
                                std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<ClutterSample> out;
  const std::vector<double> centres = {10, 22, 37, 52, 75};
  for (std::size_t b = 0; b < shares.size(); ++b) {
    for (int i = 0; i < per_band; ++i) {
      ClutterSample s;
      s.elevation_rad = centres[b] * kDegToRad;
      const double open_sky = 35.0 + 0.1 * centres[b];
      s.max_trackable_loss_db = open_sky - 16.0;
      double loss = -offset_db + clear_sd * BitStableStandardNormal(rng);
      if (BitStableUniform(rng) < shares[b]) {
        loss += mu + sd * BitStableStandardNormal(rng);
      }
      if (loss <= s.max_trackable_loss_db) s.loss_db = loss;
      out.push_back(s);
    }
  }
  return out;
}

TEST(Clutter, FitRecoversKnownParameters) {
  const std::vector<double> shares = {0.8, 0.5, 0.3, 0.1, 0.05};
  const auto samples = Draw(-8.0, 2.0, 12.0, 3.0, shares, 2000, 11);
  const std::vector<double> edges = {5 * kDegToRad, 15 * kDegToRad, 30 * kDegToRad,
                                     45 * kDegToRad, 60 * kDegToRad, 90.1 * kDegToRad};
  const ClutterFit fit = FitClutterModel(samples, edges);
  EXPECT_EQ(fit.num_samples, samples.size());
  EXPECT_NEAR(fit.cn0_offset_db, -8.0, 0.1);
  EXPECT_NEAR(fit.model.clear_sd_db, 2.0, 0.1);
  EXPECT_NEAR(fit.model.loss_mean_db, 12.0, 0.3);
  EXPECT_NEAR(fit.model.loss_sd_db, 3.0, 0.3);
  ASSERT_EQ(fit.model.shadowed_probability.size(), shares.size());
  for (std::size_t b = 0; b < shares.size(); ++b) {
    EXPECT_NEAR(fit.model.shadowed_probability[b], shares[b], 0.03) << b;
    EXPECT_DOUBLE_EQ(fit.model.elevation_from_rad[b], edges[b]);
  }
  EXPECT_EQ(fit.model.Validate(), "");
  // The offset alone, with the true model held.
  ClutterModel truth = fit.model;
  truth.clear_sd_db = 2.0;
  truth.loss_mean_db = 12.0;
  truth.loss_sd_db = 3.0;
  truth.shadowed_probability = shares;
  const auto other = Draw(-3.0, 2.0, 12.0, 3.0, shares, 1000, 12);
  EXPECT_NEAR(FitCn0Offset(other, truth), -3.0, 0.1);
}

}  // namespace
}  // namespace canyon::sim
