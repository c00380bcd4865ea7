// fgo on a simulated drive whose measurements follow the single-point model exactly: the
// truth is recovered, NLOS-like biases are down-weighted, clock jumps and gaps are handled, and
// the window and the batch agree on clean data.
#include "canyon/fusion/gnss_graph.h"

#include <cmath>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "canyon/fusion/sdm_graph.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "canyon/sim/constellation.h"

namespace canyon::fusion {
namespace {

using gnss::Constellation;

struct TrueEpoch {
  gnss::GpsTime time;
  Eigen::Vector3d pos_ecef, vel_ecef;
  double clock_m = 0.0, drift_mps = 0.0;
  std::vector<gnss::CodeMeasurement> measurements;
};

class FgoSimulated : public ::testing::Test {
 protected:
  void SetUp() override {
    t0_ = gnss::GpsTimeFromCivil(gnss::CivilTime{2020, 6, 3, 3, 0, 0});
    sim::SyntheticNavOptions o;
    o.toe = t0_;
    o.end = t0_ + 3600.0;
    sim::AddWalkerEphemerides(sim::GpsNominalPattern(), o, nav_);
    sim::AddWalkerEphemerides(sim::GalileoNominalPattern(), o, nav_);
    nav_.gps_klobuchar = sim::TypicalKlobuchar();
    frame_ = std::make_unique<gnss::LocalEnuFrame>(
        gnss::Geodetic{22.2983 * gnss::kDegToRad, 114.1796 * gnss::kDegToRad, 12.0});
  }

  // A car accelerating east from rest, then turning north, at 1 Hz for n epochs; the clock
  // drifts 30 m/s from 1e5 m and steps by clock_jump_m from epoch jump_epoch on.
  std::vector<TrueEpoch> Drive(int n,
                               double dt_s = 1.0,
                               int jump_epoch = -1,
                               double clock_jump_m = 0.0) const {
    std::vector<TrueEpoch> out;
    const gnss::SppSolver model(gnss::SppOptions{});
    for (int k = 0; k < n; ++k) {
      const double t = k * dt_s;
      // East: a = 0.5 m/s^2 for 20 s then constant 10 m/s; north: a sine weave.
      const double ve = t < 20 ? 0.5 * t : 10.0;
      const double e = t < 20 ? 0.25 * t * t : 100.0 + 10.0 * (t - 20);
      const double n_m = 15.0 * std::sin(t / 15.0);
      const double vn = std::cos(t / 15.0);
      TrueEpoch ep;
      ep.time = t0_ + t;
      ep.pos_ecef = frame_->EcefFromEnu(Eigen::Vector3d(e, n_m, 0.0));
      ep.vel_ecef = frame_->enu_from_ecef().transpose() * Eigen::Vector3d(ve, vn, 0.0);
      ep.clock_m = 1.0e5 + 30.0 * t + (jump_epoch >= 0 && k >= jump_epoch ? clock_jump_m : 0.0);
      ep.drift_mps = 30.0;
      ep.measurements = Measure(model, ep);
      out.push_back(std::move(ep));
    }
    return out;
  }

  // Pseudoranges and Dopplers that the single-point model reproduces exactly at the truth.
  std::vector<gnss::CodeMeasurement> Measure(const gnss::SppSolver& model,
                                             const TrueEpoch& ep) const {
    std::vector<gnss::CodeMeasurement> out;
    std::array<double, gnss::kNumConstellations> clocks{};
    clocks.fill(ep.clock_m);
    for (const auto& [sat, list] : nav_.kepler) {
      gnss::CodeMeasurement m;
      m.sat = sat;
      m.code = *gnss::ObsCode::Parse("C1C");
      m.pseudorange_m = 2.2e7;
      m.cn0_dbhz = 45.0;
      bool visible = true;
      for (int it = 0; it < 4 && visible; ++it) {
        const std::vector<gnss::SatelliteResult> r =
            model.ModelAt(ep.time, {&m, 1}, nav_, ep.pos_ecef, clocks);
        // A degree above the 15 deg mask, so that the solver, which models at its own
        // estimate, takes every one.
        visible = r[0].use == gnss::MeasurementUse::kUsed &&
                  r[0].azel.elevation_rad > 16.0 * gnss::kDegToRad;
        m.pseudorange_m -= r[0].residual_m;
      }
      if (!visible) continue;
      const gnss::SatelliteResult r =
          model.ModelAt(ep.time, {&m, 1}, nav_, ep.pos_ecef, clocks)[0];
      gnss::DopplerObservation o;
      o.sat_pos_ecef = r.sat_pos_ecef;
      o.sat_vel_ecef = r.sat_vel_ecef;
      o.sat_clock_drift_mps = r.sat_clock_drift_mps;
      m.doppler_hz =
          -gnss::ModelledRangeRate_mps(o, ep.pos_ecef, ep.vel_ecef, ep.drift_mps) / r.wavelength_m;
      out.push_back(m);
    }
    return out;
  }

  double HorizontalError(const gnss::SppSolution& s, const TrueEpoch& truth) const {
    const gnss::LocalEnuFrame f(gnss::GeodeticFromEcef(truth.pos_ecef));
    return f.EnuFromEcef(s.rx_pos_ecef).head<2>().norm();
  }

  std::vector<FgoEpochResult> RunWindow(const FgoOptions& o, const std::vector<TrueEpoch>& d) {
    FgoSolver solver(o);
    std::vector<FgoEpochResult> out;
    for (const TrueEpoch& e : d) out.push_back(solver.AddEpoch(e.time, e.measurements, nav_));
    return out;
  }

  gnss::GpsTime t0_;
  gnss::NavData nav_;
  std::unique_ptr<gnss::LocalEnuFrame> frame_;
};

TEST_F(FgoSimulated, ExactMeasurementsGiveTheTruthInBothModes) {
  const std::vector<TrueEpoch> drive = Drive(40);
  ASSERT_GE(drive[0].measurements.size(), 10u);
  FgoOptions o;
  const std::vector<FgoEpochResult> window = RunWindow(o, drive);
  // Millimetres: the constant-velocity prior disagrees a little with the car's acceleration.
  for (std::size_t k = 0; k < drive.size(); ++k) {
    ASSERT_EQ(window[k].status, FgoStatus::kSolved) << k;
    EXPECT_LT((window[k].solution.rx_pos_ecef - drive[k].pos_ecef).norm(), 5e-3) << k;
    EXPECT_LT((window[k].solution.velocity.rx_vel_ecef - drive[k].vel_ecef).norm(), 5e-3) << k;
    EXPECT_NEAR(window[k].solution.velocity.rx_clock_drift_mps, 30.0, 1e-3);
    EXPECT_NEAR(*window[k].solution.rx_clock_bias_m[gnss::Index(Constellation::kGps)],
                drive[k].clock_m,
                1e-3);
    EXPECT_EQ(window[k].num_downweighted, 0);
    EXPECT_EQ(window[k].num_pseudoranges, static_cast<int>(drive[k].measurements.size()));
    EXPECT_EQ(window[k].num_dopplers, window[k].num_pseudoranges);
  }
  // The window holds 30 s: 31 epochs at 1 Hz.
  FgoSolver solver(o);
  for (const TrueEpoch& e : drive) solver.AddEpoch(e.time, e.measurements, nav_);
  EXPECT_EQ(solver.window_size(), 31u);
}

TEST_F(FgoSimulated, BatchFromTheFileReaderGivesTheTruthAndCovariances) {
  const std::vector<TrueEpoch> drive = Drive(30);
  // The batch through SolveObservationsFgo needs an ObsData: build it from the measurements.
  gnss::ObsData obs;
  for (Constellation c : {Constellation::kGps, Constellation::kGalileo}) {
    for (const char* code : {"C1C", "D1C", "S1C"}) {
      obs.header.codes[gnss::Index(c)].push_back(*gnss::ObsCode::Parse(code));
    }
  }
  for (const TrueEpoch& e : drive) {
    gnss::ObsEpoch epoch;
    epoch.time = e.time;
    for (const gnss::CodeMeasurement& m : e.measurements) {
      gnss::SatObservation so;
      so.sat = m.sat;
      so.values = {{m.pseudorange_m, true}, {*m.doppler_hz, true}, {*m.cn0_dbhz, true}};
      epoch.sats.push_back(so);
    }
    obs.epochs.push_back(epoch);
  }
  FgoOptions o;
  o.mode = FgoMode::kBatch;
  const std::vector<FgoEpochResult> batch =
      SolveObservationsFgo(o, obs, nav_, gnss::SignalPreferences::SingleFrequencyDefaults());
  ASSERT_EQ(batch.size(), drive.size());
  for (std::size_t k = 0; k < drive.size(); ++k) {
    ASSERT_EQ(batch[k].status, FgoStatus::kSolved);
    EXPECT_LT((batch[k].solution.rx_pos_ecef - drive[k].pos_ecef).norm(), 5e-3) << k;
    // A smoother's marginal: decimetres in the horizontal with metre-level pseudoranges and
    // every epoch tied to the others by the Doppler; positive definite.
    const Eigen::Matrix3d c = batch[k].solution.PosCovEnu();
    EXPECT_GT(c.determinant(), 0.0);
    EXPECT_LT(std::sqrt(c(0, 0) + c(1, 1)), 1.0) << k;
    EXPECT_GT(std::sqrt(c(0, 0) + c(1, 1)), 0.01) << k;
  }
  // The batch's middle epoch knows more than the window's newest: a smaller covariance.
  o.mode = FgoMode::kWindow;
  const std::vector<FgoEpochResult> window = RunWindow(o, drive);
  const std::size_t mid = drive.size() / 2;
  EXPECT_LT(batch[mid].solution.PosCovEnu().trace(), window[mid].solution.PosCovEnu().trace());
}

TEST_F(FgoSimulated, NlosBiasesAreDownWeighted) {
  std::vector<TrueEpoch> drive = Drive(40);
  // Two satellites 35 m and 60 m long (reflections) from epoch 10 on: the kind of error a
  // street canyon gives. Plain WLS follows them, fgo does not.
  const gnss::SatId a = drive[10].measurements[0].sat, b = drive[10].measurements[3].sat;
  for (std::size_t k = 10; k < drive.size(); ++k) {
    for (gnss::CodeMeasurement& m : drive[k].measurements) {
      if (m.sat == a) m.pseudorange_m += 35.0;
      if (m.sat == b) m.pseudorange_m += 60.0;
    }
  }
  gnss::SppOptions wls_o;
  wls_o.method = gnss::SppMethod::kWls;
  const gnss::SppSolver wls(wls_o);
  FgoOptions o;
  const std::vector<FgoEpochResult> fgo = RunWindow(o, drive);
  double worst_wls = 0.0, worst_fgo = 0.0;
  for (std::size_t k = 10; k < drive.size(); ++k) {
    const gnss::SppSolution s = wls.Solve(drive[k].time, drive[k].measurements, nav_);
    worst_wls = std::max(worst_wls, HorizontalError(s, drive[k]));
    worst_fgo = std::max(worst_fgo, HorizontalError(fgo[k].solution, drive[k]));
    EXPECT_EQ(fgo[k].num_downweighted, 2) << k;
    EXPECT_TRUE(std::count(fgo[k].solution.excluded.begin(), fgo[k].solution.excluded.end(), a));
  }
  EXPECT_GT(worst_wls, 3.0);
  EXPECT_LT(worst_fgo, 0.5);
}

TEST_F(FgoSimulated, AReceiverClockJumpIsNotMotion) {
  // u-blox style: the receiver clock steps by 1 ms at epoch 15, every pseudorange with it.
  constexpr double kJump_m = 1e-3 * gnss::kSpeedOfLight_mps;
  const std::vector<TrueEpoch> drive = Drive(30, 1.0, 15, kJump_m);
  const std::vector<FgoEpochResult> fgo = RunWindow(FgoOptions{}, drive);
  for (std::size_t k = 0; k < drive.size(); ++k) {
    EXPECT_LT((fgo[k].solution.rx_pos_ecef - drive[k].pos_ecef).norm(), 1e-2) << k;
    const double clock = *fgo[k].solution.rx_clock_bias_m[0];
    EXPECT_NEAR(clock, drive[k].clock_m, 1e-2) << k;
  }
}

TEST_F(FgoSimulated, AGapStartsANewWindow) {
  std::vector<TrueEpoch> drive = Drive(30);
  drive.erase(drive.begin() + 10, drive.begin() + 20);  // 11 s without data
  FgoOptions o;
  FgoSolver solver(o);
  for (std::size_t k = 0; k < drive.size(); ++k) {
    const FgoEpochResult r = solver.AddEpoch(drive[k].time, drive[k].measurements, nav_);
    EXPECT_EQ(solver.window_size(), k < 10 ? k + 1 : k - 9) << k;
    EXPECT_LT((r.solution.rx_pos_ecef - drive[k].pos_ecef).norm(), 5e-3) << k;
  }
}

TEST_F(FgoSimulated, AnEpochWithoutMeasurementsIsPredicted) {
  std::vector<TrueEpoch> drive = Drive(30);
  drive[25].measurements.clear();  // a bridge of one second
  const std::vector<FgoEpochResult> fgo = RunWindow(FgoOptions{}, drive);
  EXPECT_EQ(fgo[25].status, FgoStatus::kPredicted);
  EXPECT_EQ(fgo[25].num_pseudoranges, 0);
  // Constant velocity across one second of the weave (north acceleration <= 0.07 m/s^2): a
  // few centimetres.
  EXPECT_LT((fgo[25].solution.rx_pos_ecef - drive[25].pos_ecef).norm(), 0.05);
  EXPECT_EQ(fgo[26].status, FgoStatus::kSolved);
}

TEST(FgoOptions, Validate) {
  FgoOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.window_s = 0.0;
  EXPECT_EQ(o.Validate(), "FgoOptions::window_s = 0.000000, must be > 0");
  o = FgoOptions{};
  o.acceleration_psd_vertical = std::nan("");
  EXPECT_NE(o.Validate().find("acceleration_psd"), std::string::npos);
  o = FgoOptions{};
  o.spp.elevation_mask_rad = -1.0;
  EXPECT_NE(o.Validate().find("SppOptions::elevation_mask_rad"), std::string::npos);
  EXPECT_EQ(FgoModeFromString("batch"), FgoMode::kBatch);
  EXPECT_EQ(FgoModeFromString("x"), std::nullopt);
  EXPECT_EQ(RobustLossFromString(ToString(RobustLoss::kHuber)), RobustLoss::kHuber);
}

// sdm-fgo's options pass on the integrity check's message and name their own member's value.
TEST(SdmFgoOptions, Validate) {
  SdmFgoOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.integrity.k_h = -1.0;
  EXPECT_EQ(o.Validate(), "IntegrityOptions::k_h = -1.000000, must be > 0");
  o = SdmFgoOptions();
  o.min_position_sigma_m = 0.0;
  EXPECT_EQ(o.Validate(), "SdmFgoOptions::min_position_sigma_m = 0.000000, must be > 0");
}

}  // namespace
}  // namespace canyon::fusion
