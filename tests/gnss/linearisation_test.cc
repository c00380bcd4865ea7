// The design matrices of the SPP and double-difference solvers (linearisation.h) against
// central differences of the same measurement models (GTSAM's numericalDerivative habit), on
// simulated open-sky GPS + Galileo (+ GLONASS for the DDs) epochs; and the matrices are the
// ones the solvers use: their covariances are (H^T W H)^-1 with W the solvers' own weights.
#include "canyon/gnss/linearisation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "canyon/sim/constellation.h"
#include "canyon/sim/open_sky.h"

namespace canyon::gnss {
namespace {

using Clocks = std::array<double, kNumConstellations>;

class Linearisation : public ::testing::Test {
 protected:
  void SetUp() override {
    t_ = GpsTimeFromCivil(CivilTime{2020, 6, 3, 3, 0, 0});
    sim::SyntheticNavOptions o;
    o.toe = t_;
    o.end = t_ + 3600.0;
    std::array<bool, kNumConstellations> systems{};
    systems[Index(Constellation::kGps)] = true;
    systems[Index(Constellation::kGalileo)] = true;
    systems[Index(Constellation::kGlonass)] = true;
    nav_ = sim::SynthesizeNavData(systems, o);
    base_.id = "base";
    base_.rx_pos_ecef = EcefFromGeodetic({22.2983 * kDegToRad, 114.1796 * kDegToRad, 12.0});
    base_.clock = {1.0e-4, 5.0e-9};
    rover_.id = "rover";
    rover_.rx_pos_ecef =
        LocalEnuFrame::AtEcef(base_.rx_pos_ecef).EcefFromEnu(Eigen::Vector3d(120.0, -80.0, 15.0));
    rover_.clock = {-3.0e-4, -2.0e-8};
    sim::OpenSkyOptions exact;
    exact.noise = false;
    base_meas_ = Measure(base_, exact);
    rover_meas_ = Measure(rover_, exact);
  }

  std::vector<CodeMeasurement> Measure(const sim::SimulatedReceiver& rx,
                                       const sim::OpenSkyOptions& o) {
    const ObsEpoch epoch = sim::SimulateOpenSkyEpoch(rx, nav_, t_, t_, o, rng_);
    return ExtractCodeMeasurements(
        sim::OpenSkyHeader(rx, nav_), epoch, SignalPreferences::SingleFrequencyDefaults());
  }

  GpsTime t_;
  NavData nav_;
  sim::SimulatedReceiver base_, rover_;
  std::vector<CodeMeasurement> base_meas_, rover_meas_;
  std::mt19937_64 rng_{5};
};

// The largest |H - J| over the matrix, J the central-difference Jacobian of the modelled
// measurement (= -d(residual)/d(state)) with steps of step_m on every state.
template <typename Residuals>
double WorstDifference(const Eigen::MatrixXd& h,
                       const Eigen::VectorXd& state,
                       double step_m,
                       const Residuals& residuals) {
  double worst = 0.0;
  for (Eigen::Index j = 0; j < state.size(); ++j) {
    Eigen::VectorXd plus = state, minus = state;
    plus[j] += step_m;
    minus[j] -= step_m;
    const Eigen::VectorXd numeric = -(residuals(plus) - residuals(minus)) / (2.0 * step_m);
    EXPECT_EQ(numeric.size(), h.rows());
    if (numeric.size() != h.rows()) return INFINITY;
    worst = std::max(worst, (h.col(j) - numeric).cwiseAbs().maxCoeff());
  }
  return worst;
}

// The SPP state vector of a linearisation: position, then the clocks in column order.
struct SppState {
  const SppLinearisation& at;
  Eigen::VectorXd Of(const Eigen::Vector3d& pos_ecef, const Clocks& clocks) const {
    Eigen::VectorXd x(at.h.cols());
    x.head<3>() = pos_ecef;
    for (std::size_t c = 0; c < clocks.size(); ++c) {
      if (at.clock_column[c] >= 0) x[at.clock_column[c]] = clocks[c];
    }
    return x;
  }
  std::pair<Eigen::Vector3d, Clocks> Split(const Eigen::VectorXd& x, Clocks clocks) const {
    for (std::size_t c = 0; c < clocks.size(); ++c) {
      if (at.clock_column[c] >= 0) clocks[c] = x[at.clock_column[c]];
    }
    return {x.head<3>(), clocks};
  }
};

double SppWorst(const SppSolver& solver,
                const GpsTime& t,
                const std::vector<CodeMeasurement>& meas,
                const NavData& nav,
                const Eigen::Vector3d& pos_ecef,
                const Clocks& clocks,
                SppLinearisation* out = nullptr) {
  const SppLinearisation lin = LineariseSpp(solver, t, meas, nav, pos_ecef, clocks);
  EXPECT_GE(lin.h.rows(), 10);
  const SppState state{lin};
  const auto residuals = [&](const Eigen::VectorXd& x) {
    const auto [p, c] = state.Split(x, clocks);
    return LineariseSpp(solver, t, meas, nav, p, c).residual_m;
  };
  // A 1 m step: the rounding of a 2e7 m range stays below 1e-8 m/m, the curvature (1/range)
  // far below.
  const double worst = WorstDifference(lin.h, state.Of(pos_ecef, clocks), 1.0, residuals);
  if (out != nullptr) *out = lin;
  return worst;
}

// Without the atmosphere models the design matrix is the exact Jacobian of the model but for
// the Earth's rotation during the signal's flight (Sagnac), which the rows leave out: about
// 1e-6 m per m (measured 9.9e-7; a sign or a column wrong would be of order 1).
TEST_F(Linearisation, SppRowsAreTheJacobianOfTheGeometricModel) {
  SppOptions o;
  o.ionosphere_correction = false;
  o.troposphere_correction = false;
  const SppSolver solver(o);
  const Clocks clocks = {120.0, 0, -35.0, 0, 0, 0, 0};  // GPS, Galileo
  for (const Eigen::Vector3d& offset :
       {Eigen::Vector3d::Zero().eval(), Eigen::Vector3d(40.0, -25.0, 60.0)}) {
    SppLinearisation lin;
    const double worst = SppWorst(solver, t_, base_meas_, nav_, base_.rx_pos_ecef + offset, clocks,
                                  &lin);
    std::printf("SPP without atmosphere, %.0f m off the truth: max |H - J| %.2e\n", offset.norm(),
                worst);
    EXPECT_LT(worst, 1e-5);
    // The clock columns: 1 in the row's constellation, 0 elsewhere.
    ASSERT_GE(lin.clock_column[Index(Constellation::kGps)], 3);
    ASSERT_GE(lin.clock_column[Index(Constellation::kGalileo)], 3);
    for (Eigen::Index k = 0; k < lin.h.rows(); ++k) {
      const Constellation c = base_meas_[lin.measurement[k]].sat.constellation;
      EXPECT_EQ(lin.h(k, lin.clock_column[Index(c)]), 1.0);
      EXPECT_EQ(lin.h.row(k).tail(lin.h.cols() - 3).sum(), 1.0);
      EXPECT_NEAR(lin.h.row(k).head<3>().norm(), 1.0, 1e-12);  // minus a unit line of sight
    }
  }
}

// With the models (the default) the rows still leave out the atmosphere's gradient: the
// troposphere's change with height and elevation, ~1e-3 m per m near the 15 deg mask (measured
// 8.5e-4; DDs 5.6e-4, the two receivers' gradients nearly cancelling).
TEST_F(Linearisation, SppRowsLeaveOutOnlyTheAtmosphereGradients) {
  const SppSolver solver{SppOptions{}};
  const double worst =
      SppWorst(solver, t_, base_meas_, nav_, base_.rx_pos_ecef, {120.0, 0, -35.0, 0, 0, 0, 0});
  std::printf("SPP with Klobuchar and Saastamoinen: max |H - J| %.2e\n", worst);
  EXPECT_GT(worst, 1e-5);  // the models do move with the position
  EXPECT_LT(worst, 5e-3);
}

// The linearisation is the solver's: at the solution, (H^T W H)^-1 with the weights of ModelAt
// is the solution's position covariance.
TEST_F(Linearisation, SppCovarianceIsTheLinearisationsNormalInverse) {
  const SppSolver solver{SppOptions{}};
  const SppSolution s = solver.Solve(t_, base_meas_, nav_);
  ASSERT_EQ(s.status, SppStatus::kConverged);
  Clocks clocks{};
  for (std::size_t c = 0; c < clocks.size(); ++c) clocks[c] = s.rx_clock_bias_m[c].value_or(0.0);
  const SppLinearisation lin = LineariseSpp(solver, t_, base_meas_, nav_, s.rx_pos_ecef, clocks);
  ASSERT_EQ(static_cast<std::size_t>(lin.h.rows()), s.used.size());
  Eigen::VectorXd w(lin.h.rows());
  for (Eigen::Index k = 0; k < lin.h.rows(); ++k) {
    const double sigma = s.satellites[lin.measurement[k]].sigma_m;
    w[k] = 1.0 / (sigma * sigma);
  }
  const Eigen::MatrixXd n = lin.h.transpose() * w.asDiagonal() * lin.h;
  const Eigen::Matrix3d cov = n.inverse().topLeftCorner<3, 3>();
  EXPECT_LT((cov - s.pos_cov_ecef).cwiseAbs().maxCoeff(), 1e-9 * s.pos_cov_ecef.norm());
  // The residuals at the solution are the solution's.
  for (Eigen::Index k = 0; k < lin.h.rows(); ++k) {
    EXPECT_NEAR(lin.residual_m[k], s.satellites[lin.measurement[k]].residual_m, 1e-9);
  }
}

double DdWorst(const DoubleDifferenceSolver& solver,
               const DdReceiverEpoch& rover,
               const DdReceiverEpoch& base,
               const NavData& nav,
               const Eigen::Vector3d& at_ecef) {
  const DdLinearisation lin = LineariseDoubleDifferences(solver, rover, base, nav, at_ecef);
  EXPECT_EQ(lin.error, "");
  EXPECT_GE(lin.h.rows(), 10);
  const auto residuals = [&](const Eigen::VectorXd& x) {
    return LineariseDoubleDifferences(solver, rover, base, nav, x.head<3>()).residual_m;
  };
  return WorstDifference(lin.h, at_ecef, 1.0, residuals);
}

TEST_F(Linearisation, DoubleDifferenceRowsAreTheJacobianOfTheModel) {
  DdOptions o;
  o.ionosphere_correction = false;
  o.troposphere_correction = false;
  const DoubleDifferenceSolver plain(o);
  const DdReceiverEpoch base{t_, base_meas_, base_.rx_pos_ecef};
  for (const Eigen::Vector3d& offset :
       {Eigen::Vector3d::Zero().eval(), Eigen::Vector3d(25.0, -40.0, 30.0)}) {
    const DdReceiverEpoch rover{t_, rover_meas_, rover_.rx_pos_ecef + offset};
    const double worst = DdWorst(plain, rover, base, nav_, rover_.rx_pos_ecef + offset);
    std::printf("DD without atmosphere, rover %.0f m off the truth: max |H - J| %.2e\n",
                offset.norm(), worst);
    EXPECT_LT(worst, 1e-5);
  }
  const DoubleDifferenceSolver models{DdOptions{}};
  const DdReceiverEpoch rover{t_, rover_meas_, rover_.rx_pos_ecef};
  const double worst = DdWorst(models, rover, base, nav_, rover_.rx_pos_ecef);
  std::printf("DD with Klobuchar and Saastamoinen: max |H - J| %.2e\n", worst);
  EXPECT_LT(worst, 5e-3);
}

// The DD linearisation is the solver's: its rows are the solution's DDs in order, and
// (H^T Sigma_DD^-1 H)^-1 at the solution is the baseline covariance.
TEST_F(Linearisation, DoubleDifferenceCovarianceIsTheLinearisationsNormalInverse) {
  const DoubleDifferenceSolver solver{DdOptions{}};
  const DdReceiverEpoch rover{t_, rover_meas_, rover_.rx_pos_ecef + Eigen::Vector3d(9, -7, 4)};
  const DdReceiverEpoch base{t_, base_meas_, base_.rx_pos_ecef};
  const DdSolution s = solver.Solve(rover, base, nav_);
  ASSERT_EQ(s.status, DdStatus::kConverged);
  ASSERT_TRUE(s.excluded.empty());
  const DdLinearisation lin = LineariseDoubleDifferences(solver, rover, base, nav_, s.rover_pos_ecef);
  ASSERT_EQ(lin.dds.size(), s.dds.size());
  for (std::size_t k = 0; k < s.dds.size(); ++k) {
    EXPECT_EQ(lin.dds[k].first, s.dds[k].sat);
    EXPECT_EQ(lin.dds[k].second, s.dds[k].reference);
    EXPECT_NEAR(lin.residual_m[static_cast<Eigen::Index>(k)], s.dds[k].residual_m, 1e-9);
  }
  const Eigen::Matrix3d n = lin.h.transpose() * s.dd_cov_m2.inverse() * lin.h;
  const Eigen::Matrix3d cov = n.inverse();
  EXPECT_LT((cov - s.baseline_cov_ecef).cwiseAbs().maxCoeff(), 1e-9 * s.baseline_cov_ecef.norm());
}

TEST_F(Linearisation, DoubleDifferenceInvalidInputIsTheSolversMessage) {
  const DoubleDifferenceSolver solver{DdOptions{}};
  const DdReceiverEpoch rover{t_, rover_meas_, Eigen::Vector3d::Zero()};
  const DdReceiverEpoch base{t_, base_meas_, base_.rx_pos_ecef};
  const DdLinearisation lin =
      LineariseDoubleDifferences(solver, rover, base, nav_, rover_.rx_pos_ecef);
  EXPECT_EQ(lin.error, solver.Solve(rover, base, nav_).error);
  EXPECT_FALSE(lin.error.empty());
  EXPECT_TRUE(lin.dds.empty());
}

}  // namespace
}  // namespace canyon::gnss
