// The open-sky simulator's options (open_sky.h): each invalid member named with its value. The
// simulator itself is tested through SPP on its epochs (tests/gnss/spp_test.cc).
#include "canyon/sim/open_sky.h"

#include <cmath>

#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"

namespace canyon::sim {
namespace {

TEST(OpenSkyOptions, ValidateNamesTheMemberAndItsValue) {
  EXPECT_EQ(OpenSkyOptions{}.Validate(), "");
  const auto message = [](auto change) {
    OpenSkyOptions o;
    change(o);
    return o.Validate();
  };
  EXPECT_EQ(message([](OpenSkyOptions& o) { o.elevation_cutoff_rad = 0.5 * gnss::kPi; }),
            "OpenSkyOptions::elevation_cutoff_rad = 1.570796, must be in [0, pi/2)");
  EXPECT_EQ(message([](OpenSkyOptions& o) { o.pseudorange_sigma_m = -0.1; }),
            "OpenSkyOptions::pseudorange_sigma_m = -0.100000, must be >= 0");
  EXPECT_EQ(message([](OpenSkyOptions& o) { o.iono_truth_scale = std::nan(""); }),
            "OpenSkyOptions::iono_truth_scale = nan, must be >= 0");
  EXPECT_EQ(message([](OpenSkyOptions& o) { o.tropo_truth_relative_humidity = 1.5; }),
            "OpenSkyOptions::tropo_truth_relative_humidity = 1.500000, must be in [0, 1]");
  EXPECT_EQ(message([](OpenSkyOptions& o) { o.cn0_zenith_dbhz = 0.0; }),
            "OpenSkyOptions::cn0_zenith_dbhz = 0.000000, must be in (0, 100)");
}

}  // namespace
}  // namespace canyon::sim
