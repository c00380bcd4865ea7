// The skymask readers on the AAE6102 course skymask of the PolyU TST model in ../shared/data
// (hk-tst-model/, NOTES.md there). Skipped with a message when the shared data is absent.
#include <string>

#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"
#include "canyon/raytrace/skymask_io.h"
#include "test_paths.h"

namespace canyon::raytrace {
namespace {

using canyon::gnss::kDegToRad;
using canyon::gnss::kRadToDeg;

TEST(SkymaskIoRealData, ReadsTheTstCourseSkymask) {
  const std::string relative = "hk-tst-model/skymask_TST_AAE6102_2413d9d.csv";
  CANYON_REQUIRE_SHARED_DATA(relative);
  const auto text = ReadTextFile(canyon::testing::SharedDataPath(relative));
  ASSERT_TRUE(text.ok());
  const auto parsed = ParseAzimuthElevationCsv(text.value, relative);
  ASSERT_TRUE(parsed.ok()) << parsed.errors.front().ToString();
  ASSERT_EQ(parsed.value.elevation_rad.size(), 361u);
  EXPECT_NEAR(parsed.value.azimuth_step_rad, kDegToRad, 1e-15);
  EXPECT_NEAR(parsed.value.elevation_rad[0] * kRadToDeg, 55.26, 1e-9);
  EXPECT_EQ(parsed.value.elevation_rad.front(), parsed.value.elevation_rad.back());
}

}  // namespace
}  // namespace canyon::raytrace
