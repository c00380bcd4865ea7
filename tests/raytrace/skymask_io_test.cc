#include "canyon/raytrace/skymask_io.h"

#include <cmath>
#include <filesystem>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

namespace canyon::raytrace {
namespace {

using canyon::gnss::kDegToRad;
using canyon::gnss::kRadToDeg;

Skymask RandomMask(std::uint32_t seed, int per_circle = 360) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> el(0.0, 85.0);
  Skymask mask;
  mask.azimuth_step_rad = 2.0 * gnss::kPi / per_circle;
  for (int k = 0; k < per_circle; ++k) mask.elevation_rad.push_back(el(rng) * kDegToRad);
  mask.elevation_rad.push_back(mask.elevation_rad.front());
  return mask;
}

TEST(SkymaskIoTest, UrbanNavCsvRoundTrip) {
  std::vector<LocatedSkymask> masks = {
      {gnss::Geodetic{22.298332 * kDegToRad, 114.179559 * kDegToRad, 5.2}, RandomMask(1)},
      {gnss::Geodetic{-33.5 * kDegToRad, -70.25 * kDegToRad, 812.125}, RandomMask(2)},
  };
  std::ostringstream out;
  WriteUrbanNavCsv(out, masks);
  const std::string text = out.str();
  EXPECT_EQ(text.substr(0, 52), "lat_deg,lon_deg,height_m,el_deg_az0,el_deg_az1,el_de");
  EXPECT_NE(text.find(",el_deg_az360\n22.298332000,114.179559000,5.200,"), std::string::npos);
  const auto parsed = ParseUrbanNavCsv(text, "masks.csv");
  ASSERT_TRUE(parsed.ok()) << parsed.errors.front().ToString();
  ASSERT_EQ(parsed.value.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const LocatedSkymask& a = masks[i];
    const LocatedSkymask& b = parsed.value[i];
    EXPECT_NEAR(b.position.lat_rad, a.position.lat_rad, 1e-9 * kDegToRad);
    EXPECT_NEAR(b.position.lon_rad, a.position.lon_rad, 1e-9 * kDegToRad);
    EXPECT_NEAR(b.position.height_m, a.position.height_m, 5e-4);
    EXPECT_DOUBLE_EQ(b.mask.azimuth_step_rad, a.mask.azimuth_step_rad);
    ASSERT_EQ(b.mask.elevation_rad.size(), 361u);
    for (std::size_t k = 0; k < 361; ++k) {
      EXPECT_NEAR(b.mask.elevation_rad[k], a.mask.elevation_rad[k], 5e-4 * kDegToRad);
    }
  }
}

TEST(SkymaskIoTest, UrbanNavCsvWithoutHeaderWithSpacesAndOtherSteps) {
  // 5 elevations: azimuths 0, 90, 180, 270, 360.
  const auto parsed = ParseUrbanNavCsv("22.3, 114.2, 4.5, 10, 20, 30, 40, 10\r\n", "x.csv");
  ASSERT_TRUE(parsed.ok()) << parsed.errors.front().ToString();
  ASSERT_EQ(parsed.value.size(), 1u);
  EXPECT_DOUBLE_EQ(parsed.value[0].mask.azimuth_step_rad, 0.5 * gnss::kPi);
  EXPECT_NEAR(parsed.value[0].mask.ElevationAt(135 * kDegToRad) * kRadToDeg, 25.0, 1e-12);
  // A 0.5 deg mask round-trips with its own header.
  std::vector<LocatedSkymask> masks = {{gnss::Geodetic{}, RandomMask(3, 720)}};
  std::ostringstream out;
  WriteUrbanNavCsv(out, masks);
  EXPECT_NE(out.str().find(",el_deg_az0.5,"), std::string::npos);
  const auto again = ParseUrbanNavCsv(out.str(), "half.csv");
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again.value[0].mask.elevation_rad.size(), 721u);
}

TEST(SkymaskIoTest, UrbanNavCsvErrorsAreLocated) {
  const std::string text =
      "lat_deg,lon_deg,height_m,el_deg_az0,el_deg_az90,el_deg_az180,el_deg_az270,el_deg_az360\n"
      "22.3,114.2,4.5,10,20,30,40,10\n"
      "122.3,114.2,4.5,10,20,30,40,10\n"
      "22.3,114.2,4.5,10,2O,30,40,10\n"
      "22.3,114.2,4.5,10,20,30\n"
      "# a comment\n"
      "\n"
      "22.3,114.2,4.5,10,20,30,95,10\n";
  const auto parsed = ParseUrbanNavCsv(text, "bad.csv");
  ASSERT_EQ(parsed.errors.size(), 4u);
  EXPECT_EQ(parsed.errors[0].ToString(), "bad.csv:3: lat_deg: must be in [-90, 90], got 122.3");
  EXPECT_EQ(parsed.errors[1].ToString(),
            "bad.csv:4: elevation at azimuth 90 deg: expected a number, got '2O'");
  EXPECT_EQ(parsed.errors[2].ToString(),
            "bad.csv:5: line: expected 8 fields (lat, lon, height, 5 elevations), got 6");
  EXPECT_EQ(parsed.errors[3].ToString(),
            "bad.csv:8: elevation at azimuth 270 deg: must be in [-90, 90], got 95");
  EXPECT_EQ(parsed.value.size(), 1u);  // the good line

  const auto header = ParseUrbanNavCsv("lat,lon,h,el_deg_az0,el_deg_az2,el_deg_az360\n", "h.csv");
  ASSERT_EQ(header.errors.size(), 1u);
  EXPECT_EQ(header.errors[0].ToString(),
            "h.csv:1: header: column 5 should be el_deg_az180 for 3 elevations, got 'el_deg_az2'");
}

TEST(SkymaskIoTest, AzimuthElevationCsvRoundTripAndErrors) {
  const Skymask mask = RandomMask(4);
  std::ostringstream out;
  WriteAzimuthElevationCsv(out, mask);
  EXPECT_EQ(out.str().substr(0, 38), "Azimuth_angle_deg,Elevation_angle_deg\n");
  const auto parsed = ParseAzimuthElevationCsv(out.str(), "ae.csv");
  ASSERT_TRUE(parsed.ok()) << parsed.errors.front().ToString();
  ASSERT_EQ(parsed.value.elevation_rad.size(), 361u);
  EXPECT_NEAR(parsed.value.azimuth_step_rad, kDegToRad, 1e-15);
  for (std::size_t k = 0; k < 361; ++k) {
    EXPECT_NEAR(parsed.value.elevation_rad[k], mask.elevation_rad[k], 0.005 * kDegToRad);
  }
  const auto bad = ParseAzimuthElevationCsv(
      "Azimuth_angle_deg,Elevation_angle_deg\n0,10\n100,x\n180,10\n200,1\n", "bad.csv");
  ASSERT_EQ(bad.errors.size(), 1u);
  EXPECT_EQ(bad.errors[0].ToString(), "bad.csv:3: Elevation_angle_deg: expected a number, got 'x'");
  const auto uneven = ParseAzimuthElevationCsv("0,10\n100,20\n360,10\n", "uneven.csv");
  ASSERT_EQ(uneven.errors.size(), 1u);
  EXPECT_EQ(uneven.errors[0].ToString(),
            "uneven.csv:2: Azimuth_angle_deg: expected 180.000 (3 rows in equal steps from 0 to "
            "360), got 100.000");
}

TEST(SkymaskIoTest, MissingFileIsAnErrorAtLineZero) {
  const auto text = ReadTextFile("/nonexistent/skymask.csv");
  ASSERT_EQ(text.errors.size(), 1u);
  EXPECT_EQ(text.errors[0].ToString(), "/nonexistent/skymask.csv: cannot open the file");
}

TEST(SkymaskIoTest, PngIsWrittenAndReadableWithTheRightColours) {
  // Blocked to 60 deg from azimuth 45 to 135, open elsewhere.
  Skymask mask;
  mask.azimuth_step_rad = kDegToRad;
  for (int k = 0; k <= 360; ++k)
    mask.elevation_rad.push_back((k >= 45 && k <= 135 ? 60.0 : 0.0) * kDegToRad);
  const SkymaskPngOptions options;
  const auto path = std::filesystem::temp_directory_path() / "canyon_skymask_io_test.png";
  ASSERT_EQ(WriteSkymaskPng(mask, path.string(), options), "");
  const auto image = ReadRgbImage(path.string());
  ASSERT_TRUE(image.has_value());
  EXPECT_EQ(image->width, options.size_px);
  EXPECT_EQ(image->height, options.size_px);
  auto pixel = [&](double az_deg, double el_deg) {
    const auto p = SkyplotPixel(gnss::AzEl{az_deg * kDegToRad, el_deg * kDegToRad}, options);
    return image->At(static_cast<int>(p[0]), static_cast<int>(p[1]));
  };
  // East (right of centre) is blocked at 40 deg, west is sky; between rings and spokes.
  EXPECT_EQ(pixel(95.0, 40.0), options.building_rgb);
  EXPECT_EQ(pixel(275.0, 40.0), options.sky_rgb);
  EXPECT_EQ(pixel(95.0, 67.0), options.sky_rgb);
  EXPECT_EQ(pixel(5.0, 7.0), options.sky_rgb);
  // The building is on the right half of the image (east right).
  const auto east = SkyplotPixel(gnss::AzEl{95.0 * kDegToRad, 40.0 * kDegToRad}, options);
  EXPECT_GT(east[0], options.size_px / 2.0);
  EXPECT_EQ(image->At(2, 2), options.background_rgb);  // outside the horizon
  std::filesystem::remove(path);
  EXPECT_FALSE(ReadRgbImage(path.string()).has_value());
  EXPECT_NE(WriteSkymaskPng(mask, "/nonexistent/dir/x.png", options), "");
}

}  // namespace
}  // namespace canyon::raytrace
