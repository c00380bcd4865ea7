// The vehicle mount of sim/antenna.h in closed form: the roof's two-ray ripple and the body's
// shadow.
#include "canyon/sim/antenna.h"

#include <cmath>

#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"

namespace canyon::sim {
namespace {

constexpr double kL1_hz = 1575.42e6;

TEST(VehicleMount, OffIsExactlyOne) {
  const AntennaModel a;
  EXPECT_EQ(a.MountFactor(0.3, kL1_hz), std::complex<double>(1.0, 0.0));
  EXPECT_EQ(a.MountFactor(-0.3, kL1_hz), std::complex<double>(1.0, 0.0));
}

TEST(VehicleMount, RoofRippleAndBodyShadowInClosedForm) {
  AntennaModel a;
  a.vehicle.enabled = true;
  ASSERT_EQ(a.Validate(), "");
  const double h = a.vehicle.roof_height_m, lambda = gnss::kSpeedOfLight_mps / kL1_hz;
  const double g = std::pow(10.0, -a.vehicle.front_to_back_db / 20.0);
  const double psi = std::atan2(h, a.vehicle.roof_edge_m);
  // Below the roof edge: the body's shadow; between the edge's two angles: nothing.
  EXPECT_NEAR(std::abs(a.MountFactor(-psi - 1e-3, kL1_hz)), std::pow(10.0, -20.0 / 20.0), 1e-12);
  EXPECT_EQ(a.MountFactor(-0.5 * psi, kL1_hz), std::complex<double>(1.0, 0.0));
  EXPECT_EQ(a.MountFactor(0.5 * psi, kL1_hz), std::complex<double>(1.0, 0.0));
  // Above it: with the metal's -1, the bounce adds where its extra path 2 h sin(el) is
  // lambda / 2 (the maximum 1 + g).
  const double el_max = std::asin(lambda / (4.0 * h));
  EXPECT_NEAR(std::abs(a.MountFactor(el_max, kL1_hz)), 1.0 + g, 1e-12);
  // Just above the edge the extra path is small: nearly 1 - g.
  const double el_low = psi + 1e-6;
  const double phase = 2.0 * gnss::kPi * 2.0 * h * std::sin(el_low) / lambda;
  EXPECT_NEAR(std::abs(a.MountFactor(el_low, kL1_hz)),
              std::sqrt(1.0 - 2.0 * g * std::cos(phase) + g * g), 1e-12);
  // Validation names the member and value.
  a.vehicle.roof_edge_m = 0.0;
  EXPECT_EQ(a.Validate(), "AntennaModel::vehicle.roof_edge_m = 0, must be in (0, 5]");
}

}  // namespace
}  // namespace canyon::sim
