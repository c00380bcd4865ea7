#include "canyon/raytrace/reflection.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <utility>

#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"
#include "propagation_test_meshes.h"
#include "test_meshes.h"
#include "reflection_reference.h"

namespace canyon::raytrace {
namespace {

using citymodels::CityMesh;
using Eigen::Vector3d;
using gnss::AzEl;
using gnss::kDegToRad;
using gnss::kPi;

// The satellite directions of these tests are in the mesh's own horizon, so s is exactly
// EnuUnitFromAzEl(sat) and the closed forms below hold to rounding.
ReflectionOptions MeshFrameOptions() {
  ReflectionOptions options;
  options.los.horizon = AzElHorizon::kMesh;
  return options;
}

// The extra path from its definition, independently of the image construction:
// |P2 - P1| + ... + |R - Pk| + (R - P1) . s.
double ExtraPathFromLegs(const ReflectionPath& path, const Vector3d& rx, const Vector3d& s) {
  double length = 0.0;
  for (int k = 0; k + 1 < path.order; ++k) {
    length += (path.bounces[k + 1].point_enu - path.bounces[k].point_enu).norm();
  }
  length += (rx - path.last_bounce().point_enu).norm();
  return length + (rx - path.bounces[0].point_enu).dot(s);
}

// Mirror law at every bounce: the outgoing direction is the incoming one reflected in the
// facet normal.
void ExpectSpecular(const ReflectionPath& path, const Vector3d& rx, const Vector3d& s) {
  Vector3d incoming = -s;  // propagation direction towards bounce 0
  for (int k = 0; k < path.order; ++k) {
    const Bounce& b = path.bounces[k];
    const Vector3d next = k + 1 < path.order ? path.bounces[k + 1].point_enu : rx;
    const Vector3d outgoing = (next - b.point_enu).normalized();
    const Vector3d mirrored = incoming - 2.0 * incoming.dot(b.normal_enu) * b.normal_enu;
    EXPECT_LT((outgoing - mirrored).norm(), 1e-9) << "bounce " << k;
    EXPECT_NEAR(std::cos(b.incidence_rad), -incoming.dot(b.normal_enu), 1e-12);
    EXPECT_NEAR(b.incidence_rad + b.grazing_rad, kPi / 2, 1e-15);
    incoming = outgoing;
  }
}

// A vertical wall in y = d facing south, 100 m long and 60 m high; the receiver at the origin,
// 1.5 m up; the satellite due south (the wall normal) at elevation el. The image method gives
// P = (0, d, 1.5 + d tan(el)) and extra path 2 d cos(el) (Hsu 2018), and the incidence angle
// from the wall normal is el itself: n . s = cos(el).
TEST(Reflection, SingleVerticalWallClosedForm) {
  const double d = 20.0;
  CityMesh mesh;
  const std::int32_t wall =
      testing::AddVerticalWall(mesh, Vector3d(-50, d, 0), Vector3d(50, d, 0), 60.0);
  const auto scene = testing::BuildScene(mesh);
  const FacetSet facets = FacetSet::Build(mesh);
  const Vector3d rx(0, 0, 1.5);
  for (double el_deg : {1.0, 10.0, 30.0, 45.0, 60.0, 70.0}) {
    const double el = el_deg * kDegToRad;
    const AzEl sat{kPi, el};
    const Vector3d s = gnss::EnuUnitFromAzEl(sat);
    const auto paths = FindReflections(*scene, facets, rx, sat, MeshFrameOptions());
    ASSERT_EQ(paths.size(), 1u) << el_deg;
    const ReflectionPath& p = paths[0];
    EXPECT_EQ(p.order, 1);
    EXPECT_NEAR(p.extra_path_m, 2.0 * d * std::cos(el), 1e-9) << el_deg;
    EXPECT_NEAR(ExtraPathFromLegs(p, rx, s), 2.0 * d * std::cos(el), 1e-9);
    const Bounce& b = p.bounces[0];
    EXPECT_LT((b.point_enu - Vector3d(0, d, 1.5 + d * std::tan(el))).norm(), 1e-9) << el_deg;
    EXPECT_NEAR(b.incidence_rad, el, 1e-12);
    EXPECT_NEAR(b.grazing_rad, kPi / 2 - el, 1e-12);
    EXPECT_EQ(b.building, wall);
    EXPECT_EQ(b.material, citymodels::Material::kConcrete);
    EXPECT_NEAR(b.normal_enu.y(), -1.0, 1e-12);
    EXPECT_EQ(facets.facet_of_triangle(b.triangle), static_cast<std::int32_t>(b.facet));
    // Arrival from the wall, due north, at the elevation of the specular point: el again.
    EXPECT_NEAR(p.arrival_azel.azimuth_rad, 0.0, 1e-12);
    EXPECT_NEAR(p.arrival_azel.elevation_rad, el, 1e-12);
    EXPECT_NEAR(p.last_leg_m, d / std::cos(el), 1e-9);
    EXPECT_FALSE(p.direct_los_blocked);  // multipath: the satellite is in view
    ExpectSpecular(p, rx, s);
  }
  // Above 75 deg the specular point (1.5 + 20 tan(el) > 60 m) is above the wall: none.
  EXPECT_TRUE(
      FindReflections(*scene, facets, rx, {kPi, 75.0 * kDegToRad}, MeshFrameOptions()).empty());
}

// Any azimuth: the extra path is 2 h cos(theta_i) with h the receiver's distance from the
// plane and cos(theta_i) = n . s, here for an oblique wall and oblique satellites.
// Two overlapping blocks with a common south front that share no vertex (issue 16): their
// fronts are two facets in one plane, and the bounce where they overlap was found on each. One
// surface, one path; where only one block's front is, one path too.
TEST(Reflection, CoplanarFrontsOfOverlappingBlocksReflectOnce) {
  CityMesh mesh;
  testing::AddBox(mesh, Vector3d(0, 0, 0), Vector3d(10, 10, 20), "a");
  testing::AddBox(mesh, Vector3d(5, 0, 0), Vector3d(15, 10, 30), "b");
  const auto scene = testing::BuildScene(mesh);
  const FacetSet facets = FacetSet::Build(mesh);
  const AzEl sat{kPi, 30 * kDegToRad};
  const double d = 12.0;
  for (const double x : {2.5, 7.5, 12.5}) {
    const auto paths = FindReflections(*scene, facets, Vector3d(x, -d, 1.5), sat,
                                       MeshFrameOptions());
    ASSERT_EQ(paths.size(), 1u) << x;
    EXPECT_NEAR(paths[0].extra_path_m, 2 * d * std::cos(sat.elevation_rad), 1e-9);
    EXPECT_NEAR(paths[0].bounces[0].point_enu.y(), 0.0, 1e-9);
  }
}

TEST(Reflection, ObliqueWallAndSatellite) {
  CityMesh mesh;
  // A wall through (0, 30) running 30 deg north of east, front to the south-east.
  const Vector3d along(std::cos(30 * kDegToRad), std::sin(30 * kDegToRad), 0);
  testing::AddVerticalWall(
      mesh, Vector3d(0, 30, 0) - 200 * along, Vector3d(0, 30, 0) + 200 * along, 80.0);
  const auto scene = testing::BuildScene(mesh);
  const FacetSet facets = FacetSet::Build(mesh);
  const Vector3d n = along.cross(Vector3d::UnitZ());
  const Vector3d rx(3, -4, 2);
  const double h = n.dot(rx - Vector3d(0, 30, 0));
  ASSERT_GT(h, 0.0);
  for (double az_deg : {100.0, 140.0, 180.0, 210.0}) {
    for (double el_deg : {5.0, 25.0, 50.0}) {
      const AzEl sat{az_deg * kDegToRad, el_deg * kDegToRad};
      const Vector3d s = gnss::EnuUnitFromAzEl(sat);
      const auto paths = FindReflections(*scene, facets, rx, sat, MeshFrameOptions());
      if (!(n.dot(s) > 0.0)) {
        EXPECT_TRUE(paths.empty()) << az_deg << " " << el_deg;
        continue;
      }
      ASSERT_EQ(paths.size(), 1u) << az_deg << " " << el_deg;
      EXPECT_NEAR(paths[0].extra_path_m, 2.0 * h * n.dot(s), 1e-9);
      EXPECT_NEAR(ExtraPathFromLegs(paths[0], rx, s), paths[0].extra_path_m, 1e-9);
      EXPECT_NEAR(n.dot(paths[0].bounces[0].point_enu - Vector3d(0, 30, 0)), 0.0, 1e-9);
      ExpectSpecular(paths[0], rx, s);
    }
  }
}

TEST(Reflection, SatelliteBehindTheWallGivesNoPath) {
  CityMesh mesh;
  testing::AddVerticalWall(mesh, Vector3d(-50, 20, 0), Vector3d(50, 20, 0), 60.0);
  const auto scene = testing::BuildScene(mesh);
  const FacetSet facets = FacetSet::Build(mesh);
  for (bool two_sided : {false, true}) {
    ReflectionOptions options = MeshFrameOptions();
    options.two_sided_facets = two_sided;
    // From 40 m up, the line from the image away from the satellite meets the wall plane at
    // 40 - 20 tan(30 deg) = 28.5 m, inside the wall: only the front-side test rejects it.
    for (double rx_height_m : {1.5, 40.0}) {
      for (double az_deg : {0.0, 30.0, 300.0}) {
        EXPECT_TRUE(FindReflections(*scene,
                                    facets,
                                    Vector3d(0, 0, rx_height_m),
                                    {az_deg * kDegToRad, 30 * kDegToRad},
                                    options)
                        .empty())
            << az_deg << " " << two_sided << " " << rx_height_m;
      }
    }
  }
}

TEST(Reflection, ReceiverBehindAOneSidedWallNeedsTwoSidedFacets) {
  CityMesh mesh;
  // The same wall wound the other way: its front faces north, away from the receiver.
  testing::AddVerticalWall(mesh, Vector3d(50, 20, 0), Vector3d(-50, 20, 0), 60.0);
  const auto scene = testing::BuildScene(mesh);
  const FacetSet facets = FacetSet::Build(mesh);
  const AzEl sat{kPi, 30 * kDegToRad};
  ReflectionOptions options = MeshFrameOptions();
  EXPECT_TRUE(FindReflections(*scene, facets, Vector3d(0, 0, 1.5), sat, options).empty());
  options.two_sided_facets = true;
  const auto paths = FindReflections(*scene, facets, Vector3d(0, 0, 1.5), sat, options);
  ASSERT_EQ(paths.size(), 1u);
  EXPECT_NEAR(paths[0].extra_path_m, 40.0 * std::cos(30 * kDegToRad), 1e-9);
  EXPECT_NEAR(paths[0].bounces[0].normal_enu.y(), -1.0, 1e-12);  // the side the wave hits
}

// With el = 30 deg and d = 20 m the reflected ray runs from P = (0, 20, 13.05) down to the
// receiver, and the incoming ray from P up and south, over the receiver at 24.6 m.
class WallWithObstacle : public ::testing::Test {
 protected:
  static constexpr double kD = 20.0;
  const AzEl sat_{kPi, 30 * kDegToRad};
  const Vector3d rx_{0, 0, 1.5};

  std::vector<ReflectionPath> Run(const CityMesh& mesh) {
    scene_ = testing::BuildScene(mesh);
    facets_ = FacetSet::Build(mesh);
    return FindReflections(*scene_, facets_, rx_, sat_, MeshFrameOptions());
  }
  CityMesh WallMesh() {
    CityMesh mesh;
    wall_ = testing::AddVerticalWall(mesh, Vector3d(-50, kD, 0), Vector3d(50, kD, 0), 60.0);
    return mesh;
  }
  std::unique_ptr<Scene> scene_;
  FacetSet facets_;
  std::int32_t wall_ = -1;
};

TEST_F(WallWithObstacle, ObstacleOnTheReceiverLegRemovesThePath) {
  CityMesh mesh = WallMesh();
  // A 15 m box between receiver and wall: the leg P -> R passes it at 5.4..6.7 m height.
  const std::int32_t box =
      testing::AddGridBox(mesh, Vector3d(-5, 8, 0), Vector3d(5, 10, 15), 1, "kiosk");
  const auto paths = Run(mesh);
  // Only the box's own south face (y = 8) still reflects: 2 * 8 * cos(30 deg).
  ASSERT_EQ(paths.size(), 1u);
  EXPECT_EQ(paths[0].bounces[0].building, box);
  EXPECT_NE(paths[0].bounces[0].building, wall_);
  EXPECT_NEAR(paths[0].extra_path_m, 16.0 * std::cos(30 * kDegToRad), 1e-9);
}

TEST_F(WallWithObstacle, ObstacleOnTheIncomingLegRemovesThePath) {
  CityMesh mesh = WallMesh();
  // A footbridge deck south of the receiver at 28..33 m: the incoming ray from P crosses it
  // (at 30.4..31.5 m) while the direct ray passes below (7.3..8.4 m).
  testing::AddGridBox(mesh, Vector3d(-5, -12, 28), Vector3d(5, -10, 33), 1, "bridge");
  const auto paths = Run(mesh);
  EXPECT_TRUE(paths.empty());
}

TEST_F(WallWithObstacle, ObstacleOnTheDirectRayMakesItNlos) {
  CityMesh mesh = WallMesh();
  // A 10 m box south of the receiver blocks the direct ray (7.3..8.4 m) but not the
  // reflection's incoming ray (30.4..31.5 m): an NLOS reception with delay 2 d cos(el).
  testing::AddGridBox(mesh, Vector3d(-5, -12, 0), Vector3d(5, -10, 10), 1, "bus");
  const auto paths = Run(mesh);
  ASSERT_EQ(paths.size(), 1u);
  EXPECT_EQ(paths[0].bounces[0].building, wall_);
  EXPECT_TRUE(paths[0].direct_los_blocked);
  EXPECT_NEAR(paths[0].extra_path_m, 2.0 * kD * std::cos(30 * kDegToRad), 1e-9);
}

// The specular point on the diagonal shared by the wall's two triangles (and, for a second
// wall, on the seam between two buildings' coplanar walls) is one path, never zero or two.
TEST(Reflection, PointOnSharedEdgeIsFoundOnce) {
  const double d = 20.0;
  const double el = 30 * kDegToRad;
  const double z_p = 1.5 + d * std::tan(el);
  CityMesh mesh;
  // Wall x in [-20, 20], height 2 z_p: the diagonal from (-20, d, 0) to (20, d, 2 z_p)
  // passes through (0, d, z_p).
  testing::AddVerticalWall(mesh, Vector3d(-20, d, 0), Vector3d(20, d, 0), 2.0 * z_p);
  // Two buildings' walls meeting at x = 100.
  testing::AddVerticalWall(mesh, Vector3d(80, d, 0), Vector3d(100, d, 0), 50.0, "left");
  testing::AddVerticalWall(mesh, Vector3d(100, d, 0), Vector3d(120, d, 0), 50.0, "right");
  const auto scene = testing::BuildScene(mesh);
  const FacetSet facets = FacetSet::Build(mesh);
  ASSERT_EQ(facets.facets().size(), 2u);
  for (double x0 : {0.0, 100.0}) {
    for (double dx : {-1e-7, -1e-12, 0.0, 1e-12, 1e-7}) {
      const auto paths =
          FindReflections(*scene, facets, Vector3d(x0 + dx, 0, 1.5), {kPi, el}, MeshFrameOptions());
      ASSERT_EQ(paths.size(), 1u) << x0 << " " << dx;
      EXPECT_NEAR(paths[0].bounces[0].point_enu.x(), x0 + dx, 1e-9);
      EXPECT_NEAR(paths[0].bounces[0].point_enu.z(), z_p, 1e-9);
    }
  }
}

TEST(Reflection, MaxDistanceAndGrazingCutoff) {
  CityMesh mesh;
  testing::AddVerticalWall(mesh, Vector3d(-100, 300, 0), Vector3d(100, 300, 0), 600.0);
  const auto scene = testing::BuildScene(mesh);
  const FacetSet facets = FacetSet::Build(mesh);
  const AzEl sat{kPi, 60 * kDegToRad};  // |R - P| = 300 / cos(60 deg) = 600 m
  ReflectionOptions options = MeshFrameOptions();
  EXPECT_TRUE(FindReflections(*scene, facets, Vector3d(0, 0, 1.5), sat, options).empty());
  options.max_distance_m = 700.0;
  ASSERT_EQ(FindReflections(*scene, facets, Vector3d(0, 0, 1.5), sat, options).size(), 1u);
  options.min_grazing_rad = 31 * kDegToRad;  // the grazing angle is 30 deg
  EXPECT_TRUE(FindReflections(*scene, facets, Vector3d(0, 0, 1.5), sat, options).empty());
}

// A corner reflector: a wall in y = 20 facing south (x <= 20) and a wall in x = 20 facing west
// (y <= 20), the receiver at the origin, the satellite at azimuth 210 deg (in front of both),
// elevation 30 deg, s = (-0.433, -0.75, 0.5).
// Single bounces: extra 2 h (n . s): north wall 2 * 20 * 0.75 = 30 m, east wall 2 * 20 *
// 0.433 = 17.32 m. Double bounce, east wall first, north wall last: the images are
// I1 = (0, 40, 1.5) (R in the north wall) and I2 = (40, 40, 1.5) (I1 in the east wall), so
// extra = (R - I2) . s = -40 s_x - 40 s_y = 40 cos(el) (sin 30 + cos 30) = 47.32 m, with
// P1 = I2 + (20 / 0.433) s = (20, 5.36, 24.59) and P2 = (11.55, 20, 14.83). The other order
// (north wall first) would need its first bounce at x = 40 - 0.577 * 20 = 28.5 > 20: absent.
TEST(Reflection, CornerReflectorDoubleBounce) {
  CityMesh mesh;
  const std::int32_t north =
      testing::AddVerticalWall(mesh, Vector3d(-50, 20, 0), Vector3d(20, 20, 0), 40.0, "north");
  const std::int32_t east =
      testing::AddVerticalWall(mesh, Vector3d(20, 20, 0), Vector3d(20, -50, 0), 40.0, "east");
  const auto scene = testing::BuildScene(mesh);
  const FacetSet facets = FacetSet::Build(mesh);
  const Vector3d rx(0, 0, 1.5);
  const AzEl sat{210 * kDegToRad, 30 * kDegToRad};
  const Vector3d s = gnss::EnuUnitFromAzEl(sat);
  const double ce = std::cos(30 * kDegToRad);

  ReflectionOptions options = MeshFrameOptions();
  const auto single = FindReflections(*scene, facets, rx, sat, options);
  ASSERT_EQ(single.size(), 2u);
  EXPECT_EQ(single[0].bounces[0].building, east);
  EXPECT_NEAR(single[0].extra_path_m, 40.0 * ce * 0.5, 1e-9);
  EXPECT_EQ(single[1].bounces[0].building, north);
  EXPECT_NEAR(single[1].extra_path_m, 40.0 * ce * std::cos(30 * kDegToRad), 1e-9);

  options.max_order = 2;
  const auto paths = FindReflections(*scene, facets, rx, sat, options);
  ASSERT_EQ(paths.size(), 3u);
  const ReflectionPath& p = paths[2];  // sorted by extra path: the double bounce is last
  ASSERT_EQ(p.order, 2);
  EXPECT_NEAR(p.extra_path_m, 40.0 * ce * (0.5 + std::cos(30 * kDegToRad)), 1e-9);
  EXPECT_NEAR(p.extra_path_m, -40.0 * s.x() - 40.0 * s.y(), 1e-9);
  EXPECT_NEAR(ExtraPathFromLegs(p, rx, s), p.extra_path_m, 1e-9);
  EXPECT_EQ(p.bounces[0].building, east);
  EXPECT_EQ(p.bounces[1].building, north);
  const Vector3d image2(40, 40, 1.5);
  const Vector3d p1 = image2 + (20.0 / -s.x()) * s;
  EXPECT_LT((p.bounces[0].point_enu - p1).norm(), 1e-9);
  EXPECT_NEAR(p.bounces[0].point_enu.x(), 20.0, 1e-9);
  EXPECT_NEAR(p.bounces[1].point_enu.y(), 20.0, 1e-9);
  // P2 on the segment P1 -> I1 = (0, 40, 1.5).
  const Vector3d image1(0, 40, 1.5);
  const Vector3d p2 = p.bounces[1].point_enu;
  EXPECT_NEAR(((p2 - p1).cross(image1 - p1)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(std::cos(p.bounces[0].incidence_rad), -s.x(), 1e-12);
  ExpectSpecular(p, rx, s);
  EXPECT_FALSE(p.direct_los_blocked);
  // Its first bounce is |P1 - R| = 31.0 m away: out of a 30 m double-bounce reach.
  options.double_bounce_max_distance_m = 30.0;
  EXPECT_EQ(FindReflections(*scene, facets, rx, sat, options).size(), 2u);
  options.double_bounce_max_distance_m = 32.0;
  EXPECT_EQ(FindReflections(*scene, facets, rx, sat, options).size(), 3u);
}

TEST(Reflection, DoubleBounceNeedsItsMiddleLegClear) {
  CityMesh mesh;
  testing::AddVerticalWall(mesh, Vector3d(-50, 20, 0), Vector3d(20, 20, 0), 40.0, "north");
  testing::AddVerticalWall(mesh, Vector3d(20, 20, 0), Vector3d(20, -50, 0), 40.0, "east");
  // A pillar across the middle leg P1 (20, 5.36, 24.6) -> P2 (11.55, 20, 14.8), at its middle
  // (15.8, 12.7, 19.7), clear of both single-bounce paths and of the double bounce's other legs.
  testing::AddGridBox(mesh, Vector3d(15, 12, 18), Vector3d(16.5, 13.5, 21.5), 1, "pillar");
  const auto scene = testing::BuildScene(mesh);
  const FacetSet facets = FacetSet::Build(mesh);
  ReflectionOptions options = MeshFrameOptions();
  options.max_order = 2;
  const auto paths = FindReflections(
      *scene, facets, Vector3d(0, 0, 1.5), {210 * kDegToRad, 30 * kDegToRad}, options);
  for (const ReflectionPath& p : paths) EXPECT_EQ(p.order, 1);
  EXPECT_EQ(paths.size(), 2u);
}

// The double-bounce search prunes facet pairs with a bounding-sphere tree; here every pair is
// tried the plain way (reflection_reference.h), on a small city with a ground plane: both must
// find the same paths.
// With and without a ground plane: the ground's bounding sphere contains every receiver's
// image, which switches the beam test off, so the city without it checks the pruning of
// wall-to-wall pairs.
class DoubleBounceSearch : public ::testing::TestWithParam<bool> {};

TEST_P(DoubleBounceSearch, MatchesExhaustiveSearch) {
  const bool with_ground = GetParam();
  // 5 x 5 small blocks (12 m x 10 m, 8 m streets) on a ground plane: many facets far from the
  // receiver relative to their size, where the tree's beam test prunes.
  CityMesh mesh;
  const double heights[] = {12.0, 35.0, 20.0, 48.0, 27.0, 15.0, 40.0};
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      const Vector3d lo(-50 + 20.0 * i, -50 + 18.0 * j, 0.0);
      testing::AddGridBox(mesh, lo, lo + Vector3d(12, 10, heights[(5 * i + j) % 7]), 2);
    }
  }
  if (with_ground) {
    testing::AddGrid(mesh,
                     Vector3d(-100, -100, 0),
                     Vector3d(200, 0, 0),
                     Vector3d(0, 200, 0),
                     4,
                     4,
                     mesh.AddBuilding("ground"),
                     citymodels::Material::kGround);
  }
  const auto scene = testing::BuildScene(mesh);
  const FacetSet facets = FacetSet::Build(mesh);
  ReflectionOptions options = MeshFrameOptions();
  options.max_order = 2;
  options.double_bounce_max_distance_m = 120.0;
  // Streets run along x = -34, -14, 6, 26 and y = -36, -18, 0, 18 (+-3 m).
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> along(-50.0, 40.0), across(-3.0, 3.0), az(0.0, 2 * kPi),
      el(0.1, 1.4);
  std::uniform_int_distribution<int> street(0, 3);
  std::bernoulli_distribution coin(0.5);
  int compared = 0;
  std::size_t total = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Vector3d rx;
    if (coin(rng)) {
      rx = Vector3d(-34.0 + 20.0 * street(rng) + across(rng), along(rng), 1.5);
    } else {
      rx = Vector3d(along(rng), -36.0 + 18.0 * street(rng) + across(rng), 1.5);
    }
    const AzEl sat{az(rng), el(rng)};
    const Vector3d s = gnss::EnuUnitFromAzEl(sat);
    std::map<std::pair<std::uint32_t, std::uint32_t>, double> fast;
    for (const ReflectionPath& p : FindReflections(*scene, facets, rx, sat, options)) {
      if (p.order == 2) fast[{p.bounces[0].facet, p.bounces[1].facet}] = p.extra_path_m;
    }
    const auto slow = testing::ExhaustiveDoubleBounces(*scene, facets, rx, s, options);
    ASSERT_EQ(fast.size(), slow.size()) << "trial " << trial;
    for (const auto& [pair, extra] : slow) {
      ASSERT_EQ(fast.count(pair), 1u) << "trial " << trial;
      EXPECT_NEAR(fast[pair], extra, 1e-9);
    }
    total += slow.size();
    ++compared;
  }
  std::printf("%zu double bounces compared (%s ground)\n", total, with_ground ? "with" : "without");
  EXPECT_EQ(compared, 200);
  // Not an empty comparison (with this seed: 94 with the ground, 34 without).
  EXPECT_GT(total, with_ground ? 80u : 25u);
}

INSTANTIATE_TEST_SUITE_P(Reflection, DoubleBounceSearch, ::testing::Bool());

// A double bounce off a small, tilted panel 92 m from the receiver's image I1, then near the
// end of a short wall (the ray from I1 to P1 runs 3.2 deg off the axis from I1 to the wall's
// centre). The geometry is built backwards from the path: P2 on the wall, P1 on the line from
// I1 through P2, and the panel's normal bisecting the incoming and outgoing rays at P1, so the
// expected points are exact.
TEST(Reflection, DoubleBounceOffASmallDistantPanel) {
  CityMesh mesh;
  // Wall y = 20 facing south, x in [40, 60], 10 m high.
  const std::int32_t wall =
      testing::AddVerticalWall(mesh, Vector3d(40, 20, 0), Vector3d(60, 20, 0), 10.0, "wall");
  const Vector3d rx(0, 0, 1.5);
  const Vector3d image1(0, 40, 1.5);
  const Vector3d p2(58, 20, 5.5);
  const Vector3d p1 = p2 + 0.5 * (p2 - image1);  // (87, 10, 7.5)
  const AzEl sat{120 * kDegToRad, 30 * kDegToRad};
  const Vector3d s = gnss::EnuUnitFromAzEl(sat);
  const Vector3d n_panel = ((p2 - p1).normalized() + s).normalized();
  const Vector3d e1 = n_panel.cross(Vector3d::UnitZ()).normalized();
  const Vector3d e2 = n_panel.cross(e1);
  const std::int32_t panel = mesh.AddBuilding("panel");
  testing::AddGrid(mesh, p1 - e1 - e2, 2.0 * e1, 2.0 * e2, 1, 1, panel);
  const auto scene = testing::BuildScene(mesh);
  const FacetSet facets = FacetSet::Build(mesh);
  ASSERT_NEAR(facets.facets()[facets.facet_of_triangle(2)].normal_enu.dot(n_panel), 1.0, 1e-12);

  ReflectionOptions options = MeshFrameOptions();
  options.max_order = 2;
  const ReflectionPath* found = nullptr;
  const auto paths = FindReflections(*scene, facets, rx, sat, options);
  for (const ReflectionPath& p : paths) {
    if (p.order == 2) found = &p;
  }
  ASSERT_NE(found, nullptr);
  EXPECT_EQ(found->bounces[0].building, panel);
  EXPECT_EQ(found->bounces[1].building, wall);
  EXPECT_LT((found->bounces[0].point_enu - p1).norm(), 1e-9);
  EXPECT_LT((found->bounces[1].point_enu - p2).norm(), 1e-9);
  EXPECT_NEAR(found->extra_path_m, (p2 - p1).norm() + (rx - p2).norm() + (rx - p1).dot(s), 1e-9);
  ExpectSpecular(*found, rx, s);
}

// A merged facet is flat only to coplanar_distance_m: its triangles may stand off its mean
// plane, and an occlusion ray starting ray_offset_m off that plane would start behind its own
// triangle. Here a 10 m plate whose two triangles meet in a crease (corners 4 mm up): at the
// specular point the triangle is 1.5 mm above the facet's mean plane.
TEST(Reflection, SlightlyWarpedFacetDoesNotOccludeItself) {
  CityMesh mesh;
  const std::int32_t b = mesh.AddBuilding("plate");
  const Vector3d p00(0, 0, 0), p10(10, 0, 0.004), p11(10, 10, 0), p01(0, 10, 0.004);
  mesh.AddTriangle(p00, p10, p11, b, citymodels::Material::kMetal);
  mesh.AddTriangle(p00, p11, p01, b, citymodels::Material::kMetal);
  const auto scene = testing::BuildScene(mesh);
  const FacetSet facets = FacetSet::Build(mesh);
  ASSERT_EQ(facets.facets().size(), 1u);
  ASSERT_GT(facets.facets()[0].flatness_m, 2e-3);
  // Receiver 1.5 m up at (7, 1.5), satellite east at 45 deg: P ~ (8.5, 1.5), where the first
  // triangle is at z = 4 mm * (x - y) / 10 = 2.8 mm.
  const auto paths = FindReflections(
      *scene, facets, Vector3d(7.0, 1.5, 1.5), {kPi / 2, kPi / 4}, MeshFrameOptions());
  ASSERT_EQ(paths.size(), 1u);
  EXPECT_NEAR(paths[0].bounces[0].point_enu.x(), 8.5, 0.01);
}

TEST(Reflection, SatelliteBelowTheHorizonHasNoPaths) {
  CityMesh mesh;
  testing::AddVerticalWall(mesh, Vector3d(-50, 20, 0), Vector3d(50, 20, 0), 60.0);
  const auto scene = testing::BuildScene(mesh);
  const FacetSet facets = FacetSet::Build(mesh);
  ReflectionOptions options = MeshFrameOptions();
  EXPECT_TRUE(
      FindReflections(*scene, facets, Vector3d(0, 0, 30), {kPi, -2 * kDegToRad}, options).empty());
  options.los.earth_blocks_below_horizon = false;  // from a height, the wall still reflects
  EXPECT_EQ(
      FindReflections(*scene, facets, Vector3d(0, 0, 30), {kPi, -2 * kDegToRad}, options).size(),
      1u);
}

TEST(Reflection, OptionsValidate) {
  EXPECT_EQ(ReflectionOptions{}.Validate(), "");
  ReflectionOptions bad;
  bad.max_order = 3;
  EXPECT_EQ(bad.Validate(), "ReflectionOptions::max_order = 3, must be in [1, 2]");
  bad = ReflectionOptions{};
  bad.max_distance_m = std::nan("");
  EXPECT_EQ(bad.Validate(), "ReflectionOptions::max_distance_m = nan, must be > 0");
  bad = ReflectionOptions{};
  bad.los.t_near_m = -1.0;
  EXPECT_EQ(bad.Validate().rfind("ReflectionOptions::los: LosOptions::t_near_m", 0), 0u);
}

}  // namespace
}  // namespace canyon::raytrace
