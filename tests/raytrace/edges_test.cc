#include "canyon/raytrace/edges.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"
#include "propagation_test_meshes.h"
#include "test_meshes.h"

namespace canyon::raytrace {
namespace {

using citymodels::CityMesh;
using Eigen::Vector3d;
using gnss::kPi;

TEST(Edges, BoxHasTwelveRightAngleEdgesAndNoneOnItsSubdividedFaces) {
  for (int n : {1, 4}) {
    CityMesh mesh;
    testing::AddGridBox(mesh, Vector3d(-5, -10, 0), Vector3d(5, 10, 30), n);
    const EdgeSet set = EdgeSet::Build(mesh);
    ASSERT_EQ(set.edges.size(), 12u) << n;
    int along[3] = {0, 0, 0};
    for (const Edge& e : set.edges) {
      EXPECT_NEAR(e.wedge_n, 1.5, 1e-12);
      EXPECT_NEAR(e.exterior_angle_rad, 1.5 * kPi, 1e-12);
      EXPECT_NEAR(e.face_normal_enu[0].dot(e.face_normal_enu[1]), 0.0, 1e-12);
      // Tangents lie in their faces, perpendicular to the edge, and point into the face: from
      // the edge towards the box's centre line.
      const Vector3d dir = (e.end_enu - e.start_enu).normalized();
      EXPECT_LT((e.direction_enu - dir).norm(), 1e-12);
      for (int k = 0; k < 2; ++k) {
        EXPECT_NEAR(e.face_tangent_enu[k].dot(dir), 0.0, 1e-12);
        EXPECT_NEAR(e.face_tangent_enu[k].dot(e.face_normal_enu[k]), 0.0, 1e-12);
        EXPECT_NEAR(e.face_tangent_enu[k].dot(-e.face_normal_enu[1 - k]), 1.0, 1e-12);
      }
      Eigen::Index axis = 0;
      dir.cwiseAbs().maxCoeff(&axis);
      ++along[axis];
      // The merged edge spans the whole box side, whatever the subdivision.
      const double expected[3] = {10.0, 20.0, 30.0};
      EXPECT_NEAR(e.length_m, expected[axis], 1e-9);
      // Face 0 is the more upward one: the roof for top edges, the wall for bottom ones.
      EXPECT_GE(e.face_normal_enu[0].z(), e.face_normal_enu[1].z());
      EXPECT_FALSE(e.open);
    }
    EXPECT_EQ(along[0], 4);
    EXPECT_EQ(along[1], 4);
    EXPECT_EQ(along[2], 4);
    EXPECT_EQ(set.num_concave, 0u);
    EXPECT_EQ(set.num_inconsistent_winding, 0u);
    EXPECT_EQ(set.num_non_manifold, 0u);
  }
}

TEST(Edges, FlatSubdividedSurfaceHasNoEdges) {
  CityMesh mesh;
  testing::AddGrid(mesh,
                   Vector3d(0, 0, 0),
                   Vector3d(30, 0, 0),
                   Vector3d(0, 20, 0),
                   5,
                   4,
                   mesh.AddBuilding("plaza"));
  EXPECT_TRUE(EdgeSet::Build(mesh).edges.empty());
  // Its rim becomes 4 half-planes only when asked for.
  EdgeOptions options;
  options.include_open_edges = true;
  const EdgeSet open = EdgeSet::Build(mesh, options);
  ASSERT_EQ(open.edges.size(), 4u);
  for (const Edge& e : open.edges) {
    EXPECT_TRUE(e.open);
    EXPECT_NEAR(e.wedge_n, 2.0, 1e-12);
    EXPECT_NEAR(e.face_normal_enu[0].z(), 1.0, 1e-12);  // the upper side is face 0
  }
}

// A triangular prism along x with an equilateral cross-section: three 60 deg wedges along x
// (exterior 300 deg, n = 5/3) and six 90 deg edges around the two end caps.
TEST(Edges, PrismWedgeIndexFollowsItsInteriorAngle) {
  CityMesh mesh;
  const std::int32_t b = mesh.AddBuilding("prism");
  const double h = 10.0 * std::sqrt(3.0) / 2.0;
  const Vector3d p0(0, -5, 0), p1(0, 5, 0), p2(0, 0, h);
  const Vector3d x(40, 0, 0);
  const Vector3d centre = (p0 + p1 + p2) / 3.0 + 0.5 * x;
  // Each triangle wound so that its normal points away from the prism's centre.
  auto outward = [&](const Vector3d& a, const Vector3d& bb, const Vector3d& c) {
    if ((bb - a).cross(c - a).dot(a - centre) > 0.0) {
      mesh.AddTriangle(a, bb, c, b, citymodels::Material::kMetal);
    } else {
      mesh.AddTriangle(a, c, bb, b, citymodels::Material::kMetal);
    }
  };
  for (const auto& [a, c] : {std::pair{p0, p1}, std::pair{p1, p2}, std::pair{p2, p0}}) {
    outward(a, a + x, c + x);
    outward(a, c + x, c);
  }
  outward(p0, p1, p2);
  outward(p0 + x, p1 + x, p2 + x);
  ASSERT_EQ(mesh.Validate(), "");
  const EdgeSet set = EdgeSet::Build(mesh);
  ASSERT_EQ(set.edges.size(), 9u);
  int long_edges = 0;
  for (const Edge& e : set.edges) {
    if (e.length_m > 20.0) {
      ++long_edges;
      EXPECT_NEAR(e.wedge_n, 5.0 / 3.0, 1e-12);
    } else {
      EXPECT_NEAR(e.wedge_n, 1.5, 1e-12);
    }
  }
  EXPECT_EQ(long_edges, 3);
}

// An L-shaped building: its re-entrant vertical corner is a concave wedge and no edge.
TEST(Edges, LShapedBuildingDropsTheConcaveCorner) {
  CityMesh mesh;
  const std::int32_t b = mesh.AddBuilding("L");
  const double h = 25.0;
  const Vector3d v[6] = {{0, 0, 0}, {20, 0, 0}, {20, 10, 0}, {10, 10, 0}, {10, 20, 0}, {0, 20, 0}};
  const Vector3d up(0, 0, h);
  for (int i = 0; i < 6; ++i) {  // walls, outward for a counter-clockwise footprint
    const Vector3d& a = v[i];
    const Vector3d& c = v[(i + 1) % 6];
    mesh.AddTriangle(a, c, c + up, b, citymodels::Material::kBrick);
    mesh.AddTriangle(a, c + up, a + up, b, citymodels::Material::kBrick);
  }
  // Roof and floor: a fan from the re-entrant vertex v3, which sees every other vertex.
  for (int i : {4, 0, 1}) {
    const int j = i == 4 ? 5 : i + 1;
    mesh.AddTriangle(v[3] + up, v[i] + up, v[j] + up, b, citymodels::Material::kBrick);
    mesh.AddTriangle(v[3], v[j], v[i], b, citymodels::Material::kBrick);
  }
  mesh.AddTriangle(v[3] + up, v[5] + up, v[0] + up, b, citymodels::Material::kBrick);
  mesh.AddTriangle(v[3], v[0], v[5], b, citymodels::Material::kBrick);
  const EdgeSet set = EdgeSet::Build(mesh);
  EXPECT_EQ(set.num_concave, 1u);
  // 5 convex vertical corners, 6 roof edges, 6 floor edges.
  ASSERT_EQ(set.edges.size(), 17u);
  for (const Edge& e : set.edges) {
    EXPECT_NEAR(e.wedge_n, 1.5, 1e-12);
    const Vector3d mid = 0.5 * (e.start_enu + e.end_enu);
    EXPECT_FALSE(std::abs(mid.x() - 10) < 1e-9 && std::abs(mid.y() - 10) < 1e-9)
        << "the re-entrant corner at (10, 10) is no wedge";
  }
}

TEST(Edges, ThresholdDropsShallowCreases) {
  CityMesh mesh;
  const std::int32_t b = mesh.AddBuilding("gable");
  // A gable-like crease of 10 deg between two roof planes.
  const double a = 10.0 * gnss::kDegToRad;
  const Vector3d ridge0(0, 0, 10), ridge1(30, 0, 10);
  const Vector3d down_s(0, -10 * std::cos(a / 2), -10 * std::sin(a / 2));
  const Vector3d down_n(0, 10 * std::cos(a / 2), -10 * std::sin(a / 2));
  mesh.AddTriangle(ridge0, ridge0 + down_s, ridge1 + down_s, b, citymodels::Material::kWood);
  mesh.AddTriangle(ridge0, ridge1 + down_s, ridge1, b, citymodels::Material::kWood);
  mesh.AddTriangle(ridge0, ridge1, ridge1 + down_n, b, citymodels::Material::kWood);
  mesh.AddTriangle(ridge0, ridge1 + down_n, ridge0 + down_n, b, citymodels::Material::kWood);
  EXPECT_TRUE(EdgeSet::Build(mesh).edges.empty());
  EdgeOptions options;
  options.min_normal_turn_rad = 5.0 * gnss::kDegToRad;
  const EdgeSet set = EdgeSet::Build(mesh, options);
  ASSERT_EQ(set.edges.size(), 1u);
  EXPECT_NEAR(set.edges[0].exterior_angle_rad, kPi + a, 1e-12);
}

TEST(Edges, OptionsValidate) {
  EXPECT_EQ(EdgeOptions{}.Validate(), "");
  EdgeOptions bad;
  bad.min_normal_turn_rad = -1.0;
  EXPECT_EQ(bad.Validate(), "EdgeOptions::min_normal_turn_rad = -1.000000, must be in [0, pi)");
  bad = EdgeOptions{};
  bad.exterior_probe_m = 0.0;
  EXPECT_EQ(bad.Validate(), "EdgeOptions::exterior_probe_m = 0.000000, must be in (0, 10]");
  bad = EdgeOptions{};
  bad.exterior_sample_m = std::nan("");
  EXPECT_EQ(bad.Validate(), "EdgeOptions::exterior_sample_m = nan, must be in [0.01, 100]");
}

// ---------------------------------------------------------------------------------------------
// Edges among several solids (issue 16): the structures of real LoD1 exports, each prism a
// closed box of its own. EdgeSet::Build(mesh) knows one solid at a time and keeps every wedge
// of every box; EdgeSet::Build(scene) keeps only the parts whose exterior is air.

// The parts of the set's edges on the line through `point` along the axis `axis` (0 = east,
// 1 = north, 2 = up), as sorted [min, max] coordinates along that axis.
std::vector<std::pair<double, double>> OnLine(const EdgeSet& set, const Vector3d& point, int axis) {
  std::vector<std::pair<double, double>> parts;
  for (const Edge& e : set.edges) {
    if (!(std::abs(std::abs(e.direction_enu[axis]) - 1.0) < 1e-9)) continue;
    Vector3d off = e.start_enu - point;
    off[axis] = 0.0;
    if (!(off.norm() < 1e-6)) continue;
    parts.emplace_back(std::min(e.start_enu[axis], e.end_enu[axis]),
                       std::max(e.start_enu[axis], e.end_enu[axis]));
  }
  std::sort(parts.begin(), parts.end());
  return parts;
}

// One part [lo, hi] to a millimetre (the bisection's resolution is 1 m / 1024).
void ExpectOnePart(const std::vector<std::pair<double, double>>& parts,
                   double lo,
                   double hi,
                   const char* what) {
  ASSERT_EQ(parts.size(), 1u) << what;
  EXPECT_NEAR(parts[0].first, lo, 1e-3) << what;
  EXPECT_NEAR(parts[0].second, hi, 1e-3) << what;
}

TEST(EdgesAmongSolids, SeparateBoxesKeepEveryEdge) {
  const CityMesh mesh = testing::BoxCity(3, 3, 20.0, 12.0, -40.0, -40.0);
  const auto scene = testing::BuildScene(mesh);
  const EdgeSet plain = EdgeSet::Build(mesh);
  const EdgeSet set = EdgeSet::Build(*scene);
  ASSERT_EQ(set.edges.size(), plain.edges.size());
  for (std::size_t i = 0; i < set.edges.size(); ++i) {
    EXPECT_EQ(set.edges[i].start_enu, plain.edges[i].start_enu);
    EXPECT_EQ(set.edges[i].end_enu, plain.edges[i].end_enu);
  }
  EXPECT_EQ(set.num_buried_removed + set.num_buried_cut, 0u);
  EXPECT_EQ(set.buried_length_m, 0.0);
}

// A tower flush with its podium's south-west corner, both from the ground: the tower's south
// and west walls are in the planes of the podium's. Below the podium's roof the tower's
// south-east and north-west corners are no edge (the walls continue flat), and the podium's
// roof edges along the tower's walls are none either; the shared south-west corner is a real
// corner all the way up.
TEST(EdgesAmongSolids, TowerFlushWithItsPodium) {
  CityMesh mesh;
  testing::AddBox(mesh, Vector3d(0, 0, 0), Vector3d(40, 30, 8), "podium");
  testing::AddBox(mesh, Vector3d(0, 0, 0), Vector3d(20, 15, 200), "tower");
  const auto scene = testing::BuildScene(mesh);
  const EdgeSet plain = EdgeSet::Build(mesh);
  const EdgeSet set = EdgeSet::Build(*scene);
  // Without the other solid: the whole corner and the whole roof edge.
  ExpectOnePart(OnLine(plain, Vector3d(20, 0, 0), 2), 0.0, 200.0, "SE corner, mesh only");
  ExpectOnePart(OnLine(plain, Vector3d(0, 0, 8), 0), 0.0, 40.0, "podium south roof edge");
  // With it:
  ExpectOnePart(OnLine(set, Vector3d(20, 0, 0), 2), 8.0, 200.0, "tower SE corner");
  ExpectOnePart(OnLine(set, Vector3d(0, 15, 0), 2), 8.0, 200.0, "tower NW corner");
  ExpectOnePart(OnLine(set, Vector3d(0, 0, 0), 2), 0.0, 200.0, "shared SW corner");
  ExpectOnePart(OnLine(set, Vector3d(0, 0, 8), 0), 20.0, 40.0, "podium south roof edge");
  ExpectOnePart(OnLine(set, Vector3d(0, 0, 8), 1), 15.0, 30.0, "podium west roof edge");
  ExpectOnePart(OnLine(set, Vector3d(40, 30, 0), 2), 0.0, 8.0, "podium NE corner");
  // The tower's floor edges inside the podium's floor are gone.
  EXPECT_TRUE(OnLine(set, Vector3d(0, 15, 0), 0).empty());
  EXPECT_TRUE(OnLine(set, Vector3d(20, 0, 0), 1).empty());
  EXPECT_GT(set.num_buried_cut + set.num_buried_removed, 4u);
}

// A tower inside its podium's footprint, from the ground: its four corners are inside the
// podium up to the podium's roof.
TEST(EdgesAmongSolids, TowerInsideItsPodium) {
  CityMesh mesh;
  testing::AddBox(mesh, Vector3d(0, 0, 0), Vector3d(40, 30, 8), "podium");
  testing::AddBox(mesh, Vector3d(10, 8, 0), Vector3d(25, 20, 150), "tower");
  const auto scene = testing::BuildScene(mesh);
  const EdgeSet set = EdgeSet::Build(*scene);
  for (const Vector3d& corner :
       {Vector3d(10, 8, 0), Vector3d(25, 8, 0), Vector3d(25, 20, 0), Vector3d(10, 20, 0)}) {
    ExpectOnePart(OnLine(set, corner, 2), 8.0, 150.0, "tower corner");
  }
  // The podium keeps its 12 edges, the tower its 4 roof edges and 4 cut corners; its floor
  // edges (in the podium's floor plane) are gone.
  EXPECT_EQ(set.edges.size(), 12u + 4u + 4u);
  EXPECT_EQ(set.num_buried_removed, 4u);
  EXPECT_EQ(set.num_buried_cut, 4u);
  EXPECT_NEAR(set.buried_length_m, 4 * 8.0 + 2 * (15.0 + 12.0), 1e-2);
}

// Two touching blocks with coplanar south fronts: the taller block's south-east corner is a
// real corner only above the lower block; the lower block's west corners and its roof edge
// along the shared wall are inside the plane of the taller one's wall.
TEST(EdgesAmongSolids, TouchingBlocksWithCoplanarFronts) {
  CityMesh mesh;
  testing::AddBox(mesh, Vector3d(0, 0, 0), Vector3d(20, 20, 30), "a");
  testing::AddBox(mesh, Vector3d(20, 0, 0), Vector3d(40, 12, 10), "b");
  const auto scene = testing::BuildScene(mesh);
  const EdgeSet plain = EdgeSet::Build(mesh);
  const EdgeSet set = EdgeSet::Build(*scene);
  EXPECT_EQ(OnLine(plain, Vector3d(20, 0, 0), 2).size(), 2u);  // both blocks' corners
  ExpectOnePart(OnLine(set, Vector3d(20, 0, 0), 2), 10.0, 30.0, "shared front corner");
  EXPECT_TRUE(OnLine(set, Vector3d(20, 12, 0), 2).empty()) << "b's north-west corner";
  EXPECT_TRUE(OnLine(set, Vector3d(20, 0, 10), 1).empty()) << "b's roof edge on a's wall";
  ExpectOnePart(OnLine(set, Vector3d(20, 20, 0), 2), 0.0, 30.0, "a's north-east corner");
  ExpectOnePart(OnLine(set, Vector3d(0, 0, 10), 0), 20.0, 40.0, "b's south roof edge");
  ExpectOnePart(OnLine(set, Vector3d(40, 0, 0), 2), 0.0, 10.0, "b's south-east corner");
}

// Two overlapping blocks with a common south front: their bottom front edges overlap on one
// line with the same two faces but share no vertex; Build(scene) makes them one edge (two
// would give the same diffraction path twice).
TEST(EdgesAmongSolids, CoincidentEdgesOfTwoSolidsAreOne) {
  CityMesh mesh;
  testing::AddBox(mesh, Vector3d(0, 0, 0), Vector3d(10, 10, 20), "a");
  testing::AddBox(mesh, Vector3d(5, 0, 0), Vector3d(15, 10, 30), "b");
  const auto scene = testing::BuildScene(mesh);
  EXPECT_EQ(OnLine(EdgeSet::Build(mesh), Vector3d(0, 0, 0), 0).size(), 2u);
  const EdgeSet set = EdgeSet::Build(*scene);
  ExpectOnePart(OnLine(set, Vector3d(0, 0, 0), 0), 0.0, 15.0, "bottom front edge");
  ExpectOnePart(OnLine(set, Vector3d(0, 10, 0), 0), 0.0, 15.0, "bottom back edge");
  EXPECT_EQ(set.num_coincident_merged, 2u);
}

// Two blocks whose footprints overlap at a corner: each one's edges inside the other go.
TEST(EdgesAmongSolids, OverlappingBlocks) {
  CityMesh mesh;
  testing::AddBox(mesh, Vector3d(0, 0, 0), Vector3d(20, 20, 30), "a");
  testing::AddBox(mesh, Vector3d(12, 10, 0), Vector3d(35, 32, 18), "b");
  const auto scene = testing::BuildScene(mesh);
  const EdgeSet set = EdgeSet::Build(*scene);
  EXPECT_TRUE(OnLine(set, Vector3d(12, 10, 0), 2).empty()) << "b's corner inside a";
  ExpectOnePart(OnLine(set, Vector3d(20, 20, 0), 2), 18.0, 30.0, "a's corner inside b");
  ExpectOnePart(OnLine(set, Vector3d(0, 10, 18), 0), 20.0, 35.0, "b's south roof edge");
  ExpectOnePart(OnLine(set, Vector3d(12, 0, 18), 1), 20.0, 32.0, "b's west roof edge");
  ExpectOnePart(OnLine(set, Vector3d(0, 20, 30), 0), 0.0, 20.0, "a's north roof edge");
}

}  // namespace
}  // namespace canyon::raytrace
