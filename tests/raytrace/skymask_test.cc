#include "canyon/raytrace/skymask.h"

#include <cmath>
#include <iostream>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "test_meshes.h"

namespace canyon::raytrace {
namespace {

using canyon::gnss::kDegToRad;
using canyon::gnss::kRadToDeg;
using canyon::testing::AddBox;
using canyon::testing::BoxCity;
using Eigen::Vector3d;

constexpr double kToleranceDeg = 0.05;

std::unique_ptr<Scene> BuildOrDie(const citymodels::CityMesh& mesh) {
  std::string error;
  auto scene = Scene::Build(mesh, &error);
  EXPECT_NE(scene, nullptr) << error;
  return scene;
}

// Every combination of search and packets, so each path is held to the closed forms.
std::vector<SkymaskOptions> AllSearches() {
  std::vector<SkymaskOptions> all;
  for (SkymaskSearch search : {SkymaskSearch::kBracketed, SkymaskSearch::kBisection}) {
    for (bool packets : {true, false}) {
      SkymaskOptions o;
      o.search = search;
      o.packets = packets;
      all.push_back(o);
    }
  }
  return all;
}

std::string Describe(const SkymaskOptions& o) {
  return std::string(o.search == SkymaskSearch::kBracketed ? "bracketed" : "bisection") +
         (o.packets ? " packets" : " single rays");
}

// A box east of the point: west face x = 10 m for y in [-50, 10], so its north-west vertical
// edge is at azimuth 45 deg; 30 m high, the point at 1.5 m.
TEST(SkymaskTest, BoxEdgeIsAtanOfHeightOverDistance) {
  citymodels::CityMesh mesh;
  AddBox(mesh, Vector3d(10, -50, 0), Vector3d(40, 10, 30));
  const auto scene = BuildOrDie(mesh);
  const Vector3d point(0, 0, 1.5);
  const double h = 30.0 - 1.5, d = 10.0;
  for (const SkymaskOptions& options : AllSearches()) {
    const Skymask mask = ComputeSkymask(*scene, point, options);
    ASSERT_EQ(mask.elevation_rad.size(), 361u) << Describe(options);
    // Normal to the wall.
    EXPECT_NEAR(mask.elevation_rad[90] * kRadToDeg, std::atan(h / d) * kRadToDeg, kToleranceDeg)
        << Describe(options);
    // Every azimuth the wall covers: the near roof edge at horizontal distance d / sin(az).
    // The south end (y = -50) is at azimuth 180 - atan(10 / 50) = 168.69 deg.
    for (int az = 0; az <= 360; ++az) {
      const double a = az * kDegToRad;
      double expected_deg = 0.0;
      if (az > 45 && az < 169) expected_deg = std::atan(h * std::sin(a) / d) * kRadToDeg;
      if (az == 45 || az == 169) continue;  // the vertical edges themselves: either side
      EXPECT_NEAR(
          mask.elevation_rad[static_cast<std::size_t>(az)] * kRadToDeg, expected_deg, kToleranceDeg)
          << Describe(options) << " azimuth " << az;
    }
    // Corner azimuths: open just north of the edge, blocked just south of it.
    EXPECT_EQ(mask.elevation_rad[44], 0.0);
    EXPECT_NEAR(mask.elevation_rad[46] * kRadToDeg,
                std::atan(h * std::sin(46 * kDegToRad) / d) * kRadToDeg,
                kToleranceDeg);
    EXPECT_EQ(mask.elevation_rad[170], 0.0);
    EXPECT_EQ(mask.elevation_rad.front(), mask.elevation_rad.back());
  }
}

TEST(SkymaskTest, BracketedSearchTracesFarFewerRaysThanBisection) {
  citymodels::CityMesh mesh;
  AddBox(mesh, Vector3d(10, -50, 0), Vector3d(40, 10, 30));
  const auto scene = BuildOrDie(mesh);
  SkymaskOptions bisection;
  bisection.search = SkymaskSearch::kBisection;
  const Skymask a = ComputeSkymask(*scene, Vector3d(0, 0, 1.5));
  const Skymask b = ComputeSkymask(*scene, Vector3d(0, 0, 1.5), bisection);
  // Bisection: 1 ray per open azimuth, 11 per blocked one (0.1 deg over 90 deg: 1 + 10).
  std::uint64_t blocked = 0;
  for (int k = 0; k < 360; ++k) blocked += b.elevation_rad[static_cast<std::size_t>(k)] > 0.0;
  EXPECT_EQ(b.rays_traced, (360 - blocked) + 11 * blocked);
  EXPECT_LT(a.rays_traced, b.rays_traced / 2);
  std::cout << "rays per skymask: bracketed " << a.rays_traced << ", bisection " << b.rays_traced
            << " (" << blocked << " blocked azimuths)\n";
}

TEST(SkymaskTest, OpenSceneIsZeroEverywhere) {
  citymodels::CityMesh mesh;
  AddBox(mesh, Vector3d(100, 100, 0), Vector3d(120, 120, 1.0));  // low, far: below the horizon
  const auto scene = BuildOrDie(mesh);
  for (const SkymaskOptions& options : AllSearches()) {
    const Skymask mask = ComputeSkymask(*scene, Vector3d(0, 0, 1.5), options);
    for (double e : mask.elevation_rad) EXPECT_EQ(e, 0.0) << Describe(options);
    EXPECT_EQ(mask.rays_traced, 360u);  // one horizon ray per azimuth
  }
  const auto empty = BuildOrDie(citymodels::CityMesh{});
  const Skymask mask = ComputeSkymask(*empty, Vector3d(5, 5, 5));
  EXPECT_EQ(mask.elevation_rad, std::vector<double>(361, 0.0));
}

TEST(SkymaskTest, PointInsideACourtyard) {
  // Four wings 40 m high around a 30 m x 30 m courtyard centred on the origin.
  citymodels::CityMesh mesh;
  const double w = 15.0, depth = 12.0, height = 40.0;
  AddBox(mesh, Vector3d(-w - depth, -w - depth, 0), Vector3d(w + depth, -w, height));  // south
  AddBox(mesh, Vector3d(-w - depth, w, 0), Vector3d(w + depth, w + depth, height));    // north
  AddBox(mesh, Vector3d(-w - depth, -w, 0), Vector3d(-w, w, height));                  // west
  AddBox(mesh, Vector3d(w, -w, 0), Vector3d(w + depth, w, height));                    // east
  const auto scene = BuildOrDie(mesh);
  const double z = 1.5;
  for (const SkymaskOptions& options : AllSearches()) {
    const Skymask mask = ComputeSkymask(*scene, Vector3d(0, 0, z), options);
    for (int az = 0; az <= 360; ++az) {
      const double a = az * kDegToRad;
      const double d = w / std::max(std::abs(std::sin(a)), std::abs(std::cos(a)));
      EXPECT_NEAR(mask.elevation_rad[static_cast<std::size_t>(az)] * kRadToDeg,
                  std::atan((height - z) / d) * kRadToDeg,
                  kToleranceDeg)
          << Describe(options) << " azimuth " << az;
    }
  }
}

TEST(SkymaskTest, FinerResolutionAndAzimuthStep) {
  citymodels::CityMesh mesh;
  AddBox(mesh, Vector3d(10, -50, 0), Vector3d(40, 10, 30));
  const auto scene = BuildOrDie(mesh);
  SkymaskOptions options;
  options.azimuth_step_rad = 0.5 * kDegToRad;
  options.elevation_resolution_rad = 0.01 * kDegToRad;
  const Skymask mask = ComputeSkymask(*scene, Vector3d(0, 0, 1.5), options);
  ASSERT_EQ(mask.elevation_rad.size(), 721u);
  EXPECT_NEAR(mask.elevation_rad[181] * kRadToDeg,  // azimuth 90.5
              std::atan(28.5 * std::sin(90.5 * kDegToRad) / 10.0) * kRadToDeg,
              0.005);
}

TEST(SkymaskTest, IsBlockedAgreesWithLineOfSight) {
  const auto scene = BuildOrDie(BoxCity(4, 4, 30.0, 14.0, -80.0, -80.0));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> street(0.0, 14.0), el_deg(0.0, 89.0);
  std::uniform_int_distribution<int> block(0, 2), az_deg(0, 359);
  int compared = 0, blocked = 0;
  for (int p = 0; p < 12; ++p) {
    // A point in a north-south street.
    const Vector3d point(
        -80.0 + 30.0 + block(rng) * 44.0 + street(rng), -80.0 + 120.0 * ((p + 0.37) / 12.0), 1.5);
    const Skymask mask = ComputeSkymask(*scene, point);
    for (int i = 0; i < 200; ++i) {
      const gnss::AzEl direction{az_deg(rng) * kDegToRad, el_deg(rng) * kDegToRad};
      const double boundary = mask.ElevationAt(direction.azimuth_rad);
      if (std::abs(direction.elevation_rad - boundary) < 0.06 * kDegToRad) continue;
      ++compared;
      blocked += mask.IsBlocked(direction);
      EXPECT_EQ(mask.IsBlocked(direction), !IsLineOfSight(*scene, point, direction))
          << point.transpose() << " az " << direction.azimuth_rad * kRadToDeg << " el "
          << direction.elevation_rad * kRadToDeg << " mask " << boundary * kRadToDeg;
    }
  }
  EXPECT_GT(compared, 2000);
  EXPECT_GT(blocked, compared / 5);
}

TEST(SkymaskTest, GridEqualsPointsOneByOneOnAnyThreadCount) {
  const auto scene = BuildOrDie(BoxCity(4, 4, 25.0, 12.0, -60.0, -60.0));
  EnuGrid grid;
  // Off every face (faces are at whole metres): a ray exactly along a face may be answered
  // differently by Embree's packet and single-ray code, and packets mix points differently in
  // a grid and alone.
  grid.min_en = Eigen::Vector2d(-69.5, -69.5);
  grid.max_en = Eigen::Vector2d(70.5, 70.5);
  grid.spacing_m = 7.0;
  grid.up_m = 1.5;
  ASSERT_EQ(grid.Validate(), "");
  const std::vector<Vector3d> points = GridPoints(grid);
  ASSERT_EQ(points.size(), 21u * 21u);
  for (const SkymaskOptions& options : AllSearches()) {
    const std::vector<Skymask> one_thread = ComputeSkymasks(*scene, points, options, 1);
    ASSERT_EQ(one_thread.size(), points.size());
    for (std::size_t i = 0; i < points.size(); i += 13) {
      const Skymask single = ComputeSkymask(*scene, points[i], options);
      for (std::size_t k = 0; k < single.elevation_rad.size(); ++k) {
        ASSERT_EQ(single.elevation_rad[k], one_thread[i].elevation_rad[k])
            << Describe(options) << " point " << i << " " << points[i].transpose() << " azimuth "
            << k;
      }
      ASSERT_EQ(single.rays_traced, one_thread[i].rays_traced);
    }
    for (int threads : {2, 3, 4, 0}) {
      const std::vector<Skymask> many = ComputeSkymasks(*scene, points, options, threads);
      for (std::size_t i = 0; i < points.size(); ++i) {
        ASSERT_EQ(many[i].elevation_rad, one_thread[i].elevation_rad)
            << Describe(options) << " threads " << threads << " point " << i;
      }
    }
  }
}

TEST(SkymaskTest, PacketsEqualSingleRays) {
  const auto scene = BuildOrDie(BoxCity(4, 4, 25.0, 12.0, -60.0, -60.0));
  SkymaskOptions single;
  single.packets = false;
  // (7, 0) saw a wall vanish at azimuth 112 when the packets were flagged coherent.
  for (const Vector3d& p : {Vector3d(7, 0, 1.5),
                            Vector3d(-29.3, 8.2, 1.5),
                            Vector3d(44.5, 47.1, 3.0),
                            Vector3d(0.0, -100.0, 1.5)}) {
    EXPECT_EQ(ComputeSkymask(*scene, p).elevation_rad,
              ComputeSkymask(*scene, p, single).elevation_rad)
        << p.transpose();
  }
}

TEST(SkymaskTest, SearchesAgreeWithinTheResolution) {
  const auto scene = BuildOrDie(BoxCity(4, 4, 25.0, 12.0, -60.0, -60.0));
  SkymaskOptions bisection;
  bisection.search = SkymaskSearch::kBisection;
  for (const Vector3d& p :
       {Vector3d(-31, -20, 1.5), Vector3d(6.5, 3.0, 1.5), Vector3d(44, 44, 10.0)}) {
    const Skymask a = ComputeSkymask(*scene, p);
    const Skymask b = ComputeSkymask(*scene, p, bisection);
    for (std::size_t k = 0; k < a.elevation_rad.size(); ++k) {
      // Both are within resolution / 2 of the boundary, except where an azimuth lands on a
      // building's vertical edge.
      if (std::abs(a.elevation_rad[k] - b.elevation_rad[k]) > 0.1 * kDegToRad + 1e-12) {
        ADD_FAILURE() << p.transpose() << " azimuth " << k << ": " << a.elevation_rad[k] * kRadToDeg
                      << " vs " << b.elevation_rad[k] * kRadToDeg;
      }
    }
  }
}

TEST(SkymaskTest, ElevationAtInterpolatesAndWraps) {
  Skymask mask;
  mask.azimuth_step_rad = 90.0 * kDegToRad;
  mask.elevation_rad = {0.1, 0.3, 0.2, 0.0, 0.1};  // azimuths 0, 90, 180, 270, 360
  EXPECT_DOUBLE_EQ(mask.ElevationAt(0.0), 0.1);
  EXPECT_DOUBLE_EQ(mask.ElevationAt(45.0 * kDegToRad), 0.2);
  EXPECT_DOUBLE_EQ(mask.ElevationAt(315.0 * kDegToRad), 0.05);
  EXPECT_DOUBLE_EQ(mask.ElevationAt(-45.0 * kDegToRad), 0.05);
  EXPECT_DOUBLE_EQ(mask.ElevationAt(360.0 * kDegToRad + 0.5 * gnss::kPi), 0.3);
  EXPECT_TRUE(mask.IsBlocked(gnss::AzEl{90.0 * kDegToRad, 0.29}));
  EXPECT_FALSE(mask.IsBlocked(gnss::AzEl{90.0 * kDegToRad, 0.3}));
  EXPECT_EQ(Skymask{}.ElevationAt(1.0), 0.0);
}

TEST(SkymaskTest, OptionsValidate) {
  SkymaskOptions options;
  EXPECT_EQ(options.Validate(), "");
  EXPECT_EQ(options.NumDistinctAzimuths(), 360);
  options.azimuth_step_rad = 0.7 * kDegToRad;
  EXPECT_NE(options.Validate().find("must divide 2 pi"), std::string::npos);
  options.azimuth_step_rad = std::nan("");
  EXPECT_NE(options.Validate(), "");
  options = SkymaskOptions{};
  options.elevation_resolution_rad = 0.0;
  EXPECT_EQ(options.Validate(),
            "SkymaskOptions::elevation_resolution_rad = 0.000000, must be in (0, pi/2]");
  EnuGrid grid;
  grid.spacing_m = 0.0;
  EXPECT_EQ(grid.Validate(), "EnuGrid::spacing_m = 0.000000, must be > 0");
}

}  // namespace
}  // namespace canyon::raytrace
