// The factors' residuals against their closed forms, and every analytic Jacobian against a
// central-difference one (GTSAM's numericalDerivative practice).
#include "canyon/fusion/gnss_factors.h"

#include <cmath>
#include <vector>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/velocity.h"

namespace canyon::fusion {
namespace {

// Evaluates `f` at `blocks` and compares each analytic Jacobian block with central
// differences of step h; the largest absolute difference relative to max(1, |J|).
double WorstJacobianError(const ceres::CostFunction& f,
                          std::vector<std::vector<double>> blocks,
                          double h) {
  const int m = f.num_residuals();
  const std::vector<int32_t>& sizes = f.parameter_block_sizes();
  std::vector<const double*> ptrs;
  for (auto& b : blocks) ptrs.push_back(b.data());
  std::vector<std::vector<double>> jac(blocks.size());
  std::vector<double*> jptrs;
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    jac[i].assign(static_cast<std::size_t>(m * sizes[i]), 0.0);
    jptrs.push_back(jac[i].data());
  }
  std::vector<double> r(static_cast<std::size_t>(m));
  EXPECT_TRUE(f.Evaluate(ptrs.data(), r.data(), jptrs.data()));
  double worst = 0.0;
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    for (int k = 0; k < sizes[i]; ++k) {
      std::vector<double> rp(r.size()), rm(r.size());
      const double x = blocks[i][static_cast<std::size_t>(k)];
      blocks[i][static_cast<std::size_t>(k)] = x + h;
      f.Evaluate(ptrs.data(), rp.data(), nullptr);
      blocks[i][static_cast<std::size_t>(k)] = x - h;
      f.Evaluate(ptrs.data(), rm.data(), nullptr);
      blocks[i][static_cast<std::size_t>(k)] = x;
      for (int row = 0; row < m; ++row) {
        const double numeric = (rp[row] - rm[row]) / (2 * h);
        const double analytic = jac[i][static_cast<std::size_t>(row * sizes[i] + k)];
        worst = std::max(worst, std::abs(numeric - analytic) / std::max(1.0, std::abs(analytic)));
      }
    }
  }
  return worst;
}

const gnss::Geodetic kOrigin{22.3 * gnss::kDegToRad, 114.18 * gnss::kDegToRad, 10.0};

TEST(GnssFactors, PseudorangeResidualAndJacobian) {
  const gnss::LocalEnuFrame frame(kOrigin);
  const Eigen::Vector3d sat =
      frame.EcefFromEnu(gnss::EnuUnitFromAzEl({0.8, 0.6}) * 2.1e7) - frame.origin_ecef();
  const Eigen::Vector3d x(12.0, -4.0, 3.0);
  const double clock = 250.0, offset = 1234.5, sigma = 2.0;
  const double range = (sat - x).norm();
  // A pseudorange 6 m longer than the model: residual 6 / sigma.
  const PseudorangeFactor f(sat, range + clock + offset + 6.0, offset, sigma);
  double r = 0.0;
  const double* p[2] = {x.data(), &clock};
  ASSERT_TRUE(f.Evaluate(p, &r, nullptr));
  EXPECT_NEAR(r, 3.0, 1e-9);
  // A step of 0.1 m: smaller ones drown in the rounding of a 2e7 m range.
  EXPECT_LT(WorstJacobianError(f, {{12.0, -4.0, 3.0}, {250.0}}, 0.1), 1e-7);
}

TEST(GnssFactors, DopplerResidualMatchesTheVelocityModelAndJacobian) {
  const gnss::LocalEnuFrame frame(kOrigin);
  gnss::DopplerObservation o;
  o.sat_pos_ecef = frame.EcefFromEnu(gnss::EnuUnitFromAzEl({2.0, 0.4}) * 2.2e7);
  o.sat_vel_ecef = Eigen::Vector3d(1200.0, -2500.0, 2700.0);
  o.sat_clock_drift_mps = 0.3;
  const Eigen::Vector3d x(3.0, 8.0, -2.0), v(9.0, -4.0, 0.5);
  const double drift = 42.0;
  const double model =
      gnss::ModelledRangeRate_mps(o, frame.origin_ecef() + x, v, drift);
  const DopplerFactor f(frame.origin_ecef(),
                        o.sat_pos_ecef,
                        o.sat_vel_ecef,
                        o.sat_clock_drift_mps,
                        model - 0.25,
                        0.05);
  double r = 0.0;
  const double* p[3] = {x.data(), v.data(), &drift};
  ASSERT_TRUE(f.Evaluate(p, &r, nullptr));
  EXPECT_NEAR(r, -5.0, 1e-6);  // -0.25 m/s at 0.05 m/s
  EXPECT_LT(WorstJacobianError(f, {{3.0, 8.0, -2.0}, {9.0, -4.0, 0.5}, {42.0}}, 1e-3), 1e-6);
}

TEST(GnssFactors, MotionFactorWhitensTheWhiteNoiseAccelerationModel) {
  const gnss::LocalEnuFrame frame(kOrigin);
  const Eigen::Vector3d q(1.0, 1.0, 0.1);
  const double dt = 0.5;
  const MotionFactor f(frame.enu_from_ecef(), q, dt);
  // Constant velocity: zero residual.
  const Eigen::Vector3d v(5.0, -2.0, 1.0), x0(1.0, 2.0, 3.0);
  const Eigen::Vector3d x1 = x0 + v * dt;
  double r[6];
  const double* p[4] = {x0.data(), v.data(), x1.data(), v.data()};
  ASSERT_TRUE(f.Evaluate(p, r, nullptr));
  for (double ri : r) EXPECT_NEAR(ri, 0.0, 1e-9);
  // An east position error e with no velocity error: |r|^2 = e^2 [Q^-1]_00 = 12 e^2/(q dt^3)
  // for Q = q [dt^3/3, dt^2/2; dt^2/2, dt] (its inverse's (0,0) element).
  const Eigen::Vector3d e_ecef = frame.enu_from_ecef().transpose() * Eigen::Vector3d(0.2, 0, 0);
  const Eigen::Vector3d x1e = x1 + e_ecef;
  const double* pe[4] = {x0.data(), v.data(), x1e.data(), v.data()};
  ASSERT_TRUE(f.Evaluate(pe, r, nullptr));
  double sum = 0.0;
  for (double ri : r) sum += ri * ri;
  EXPECT_NEAR(sum, 12.0 * 0.04 / (q[0] * dt * dt * dt), 1e-9);
  EXPECT_LT(WorstJacobianError(
                f, {{1.0, 2.0, 3.0}, {5.0, -2.0, 1.0}, {3.5, 1.0, 3.5}, {5.5, -2.0, 1.2}}, 1e-4),
            1e-7);
}

TEST(GnssFactors, ClockFactorIntegratesTheDrift) {
  const ClockFactor f(100.0, 2.0, 1.0, 0.1);
  // c_ref step 100 m, offsets 0 and 4, drifts 50 and 52: 104 - 102 = 2 m over sigma sqrt(2).
  double r[2];
  const double c0 = 0.0, c1 = 4.0, d0 = 50.0, d1 = 52.0;
  const double* p[4] = {&c0, &c1, &d0, &d1};
  ASSERT_TRUE(f.Evaluate(p, r, nullptr));
  EXPECT_NEAR(r[0], 2.0 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(r[1], 2.0 / std::sqrt(0.2), 1e-12);
  EXPECT_LT(WorstJacobianError(f, {{0.0}, {4.0}, {50.0}, {52.0}}, 1e-4), 1e-8);
}

// The whitened horizontal offset of the position from the measured one in the ENU frame at the
// measurement: sqrt-information L^T with L L^T = cov_en^-1, so |r|^2 is the Mahalanobis
// distance d^T cov_en^-1 d of the east/north offset d; the vertical is free.
TEST(GnssFactors, HorizontalPositionFactorResidualAndJacobian) {
  const gnss::LocalEnuFrame frame(kOrigin);
  const Eigen::Vector3d measured_ecef = frame.EcefFromEnu(Eigen::Vector3d(30.0, -12.0, 2.0));
  Eigen::Matrix2d cov_en;
  cov_en << 4.0, 1.0, 1.0, 9.0;
  const HorizontalPositionFactor f(frame.origin_ecef(), measured_ecef, cov_en);
  // 3 m east, 2 m north and 50 m up of the measurement (in its own ENU frame).
  const gnss::LocalEnuFrame at(gnss::GeodeticFromEcef(measured_ecef));
  const Eigen::Vector3d d(3.0, -2.0, 50.0);
  const Eigen::Vector3d x = at.EcefFromEnu(d) - frame.origin_ecef();
  double r[2];
  const double* p[1] = {x.data()};
  ASSERT_TRUE(f.Evaluate(p, r, nullptr));
  EXPECT_NEAR(r[0] * r[0] + r[1] * r[1], d.head<2>().dot(cov_en.inverse() * d.head<2>()), 1e-9);
  EXPECT_LT(WorstJacobianError(f, {{x.x(), x.y(), x.z()}}, 1e-2), 1e-9);
}

TEST(GnssFactors, VectorPriorJacobian) {
  Eigen::Matrix2d l;
  l << 2.0, 0.5, 0.0, 1.0;
  const VectorPrior f(Eigen::Vector2d(1.0, -1.0), l);
  double r[2];
  const double y[2] = {2.0, 1.0};
  const double* p[1] = {y};
  ASSERT_TRUE(f.Evaluate(p, r, nullptr));
  EXPECT_NEAR(r[0], 2.0 * 1.0 + 0.5 * 2.0, 1e-12);
  EXPECT_NEAR(r[1], 2.0, 1e-12);
  EXPECT_LT(WorstJacobianError(f, {{2.0, 1.0}}, 1e-4), 1e-9);
}

}  // namespace
}  // namespace canyon::fusion
