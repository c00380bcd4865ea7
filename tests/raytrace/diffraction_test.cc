#include "canyon/raytrace/diffraction.h"

#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"
#include "propagation_test_meshes.h"
#include "test_meshes.h"

namespace canyon::raytrace {
namespace {

using citymodels::CityMesh;
using Eigen::Vector3d;
using gnss::AzEl;
using gnss::kDegToRad;
using gnss::kPi;

DiffractionOptions MeshFrameOptions() {
  DiffractionOptions options;
  options.los.horizon = AzElHorizon::kMesh;
  return options;
}

double AngleBetween(const Vector3d& a, const Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// A long wall as a box: x in [-500, 500], y in [0, 1], z in [0, 20]. The satellite is to the
// south; its roof edges run along x: the front one at (y, z) = (0, 20), the back one at (1, 20).
class LongWall : public ::testing::Test {
 protected:
  static constexpr double kHeight = 20.0;
  static constexpr double kThickness = 1.0;
  void SetUp() override { Build(1); }
  void Build(int subdivisions) {
    mesh_ = CityMesh();
    testing::AddGridBox(
        mesh_, Vector3d(-500, 0, 0), Vector3d(500, kThickness, kHeight), subdivisions, "wall");
    scene_ = testing::BuildScene(mesh_);
    edges_ = EdgeSet::Build(mesh_);
  }
  // The paths over the roof edge at (y, z) = (y_edge, kHeight).
  std::vector<DiffractionPath> AtRoofEdge(const std::vector<DiffractionPath>& paths,
                                          double y_edge) {
    std::vector<DiffractionPath> out;
    for (const DiffractionPath& p : paths) {
      if (std::abs(p.point_enu.y() - y_edge) < 1e-9 && std::abs(p.point_enu.z() - kHeight) < 1e-9) {
        out.push_back(p);
      }
    }
    return out;
  }
  CityMesh mesh_;
  std::unique_ptr<Scene> scene_;
  EdgeSet edges_;
};

// Receiver 10 m behind the wall, satellite due south (perpendicular to the edge): Q is the
// foot of the perpendicular from R on the back roof edge, beta0 = 90 deg. With the roof as the
// 0-face (t0 = -y, n0 = +z, e = t0 x n0 = -x): phi' = el, and phi = pi + atan(18.5 / 10),
// beyond the incident shadow boundary pi + phi' (the receiver is in the shadow).
TEST_F(LongWall, ShadowedReceiverPerpendicularIncidence) {
  const double el = 20 * kDegToRad;
  const AzEl sat{kPi, el};
  const Vector3d s = gnss::EnuUnitFromAzEl(sat);
  const Vector3d rx(0, kThickness + 10, 1.5);
  const auto all = FindDiffractions(*scene_, edges_, rx, sat, MeshFrameOptions());
  const auto paths = AtRoofEdge(all, kThickness);
  ASSERT_EQ(paths.size(), 1u);
  // The front roof edge cannot see the receiver (the roof is in the way).
  EXPECT_TRUE(AtRoofEdge(all, 0.0).empty());
  const DiffractionPath& p = paths[0];
  const Vector3d q(0, kThickness, kHeight);
  EXPECT_LT((p.point_enu - q).norm(), 1e-9);
  EXPECT_NEAR(p.extra_path_m, (rx - q).norm() + (rx - q).dot(s), 1e-9);
  EXPECT_NEAR(p.distance_m, (rx - q).norm(), 1e-9);
  EXPECT_TRUE(std::isinf(p.source_distance_m));
  EXPECT_NEAR(p.wedge_n, 1.5, 1e-12);
  EXPECT_NEAR(p.beta0_rad, kPi / 2, 1e-12);
  EXPECT_EQ(p.zero_face, 0);
  EXPECT_LT((p.zero_face_normal_enu - Vector3d::UnitZ()).norm(), 1e-12);
  EXPECT_LT((p.edge_dir_enu - Vector3d(-1, 0, 0)).norm(), 1e-12);
  EXPECT_NEAR(p.phi_incident_rad, el, 1e-12);
  EXPECT_NEAR(p.phi_rad, kPi + std::atan2(kHeight - 1.5, 10.0), 1e-12);
  EXPECT_GT(p.phi_rad, kPi + p.phi_incident_rad);
  EXPECT_LE(p.phi_rad, p.wedge_n * kPi);
  EXPECT_TRUE(p.in_shadow_region);
  EXPECT_TRUE(p.direct_los_blocked);
  // Arrival from Q: due south, elevated by atan(18.5 / 10).
  EXPECT_NEAR(p.arrival_azel.azimuth_rad, kPi, 1e-12);
  EXPECT_NEAR(p.arrival_azel.elevation_rad, std::atan2(kHeight - 1.5, 10.0), 1e-12);
}

// Oblique incidence (azimuth 150 deg): Q slides along the edge so that Keller's law holds,
// Q_x = R_x + rho cot(beta0) with cos(beta0) = -s . e = s_x (e = -x) and rho the distance of R
// from the edge line.
TEST_F(LongWall, ObliqueIncidenceObeysKellersLaw) {
  const Vector3d rx(7, kThickness + 10, 1.5);
  for (double az_deg : {100.0, 150.0, 200.0, 250.0}) {
    for (double el_deg : {5.0, 20.0, 40.0}) {
      const AzEl sat{az_deg * kDegToRad, el_deg * kDegToRad};
      const Vector3d s = gnss::EnuUnitFromAzEl(sat);
      const auto paths =
          AtRoofEdge(FindDiffractions(*scene_, edges_, rx, sat, MeshFrameOptions()), kThickness);
      ASSERT_EQ(paths.size(), 1u) << az_deg << " " << el_deg;
      const DiffractionPath& p = paths[0];
      const Vector3d e(-1, 0, 0);
      const double beta0 = AngleBetween(-s, e);
      const double rho = std::hypot(10.0, kHeight - 1.5);
      EXPECT_NEAR(p.point_enu.x(), rx.x() + rho / std::tan(beta0), 1e-9);
      // Keller: the diffracted ray makes the incident ray's angle with the edge.
      EXPECT_NEAR(AngleBetween(rx - p.point_enu, e), AngleBetween(-s, e), 1e-9);
      EXPECT_NEAR(p.beta0_rad, beta0, 1e-9);
      EXPECT_NEAR(p.extra_path_m, (rx - p.point_enu).norm() + (rx - p.point_enu).dot(s), 1e-9);
      // phi and phi' are angles in the plane perpendicular to the edge: unchanged by the
      // satellite's component along the edge.
      EXPECT_NEAR(p.phi_rad, kPi + std::atan2(kHeight - 1.5, 10.0), 1e-12);
      EXPECT_NEAR(p.phi_incident_rad, std::atan2(s.z(), -s.y()), 1e-12);
      // For this (long) wall, beyond the incident shadow boundary is exactly where the
      // direct ray is blocked; at azimuth 100 deg and el 40 deg it clears the wall.
      EXPECT_EQ(p.in_shadow_region, p.phi_rad > kPi + p.phi_incident_rad);
      EXPECT_EQ(p.in_shadow_region, p.direct_los_blocked) << az_deg << " " << el_deg;
    }
  }
}

// The receiver in front of the wall: the front roof edge diffracts into the lit region
// (phi < pi + phi'), with the roof as the 0-face (t0 = +y, n0 = +z, e = +x) and phi' = pi - el.
TEST_F(LongWall, LitReceiverFrontEdge) {
  const double el = 20 * kDegToRad;
  const AzEl sat{kPi, el};
  const Vector3d rx(0, -10, 1.5);
  const auto all = FindDiffractions(*scene_, edges_, rx, sat, MeshFrameOptions());
  EXPECT_TRUE(AtRoofEdge(all, kThickness).empty());  // behind the wall as seen from R
  const auto paths = AtRoofEdge(all, 0.0);
  ASSERT_EQ(paths.size(), 1u);
  const DiffractionPath& p = paths[0];
  EXPECT_LT((p.point_enu - Vector3d(0, 0, kHeight)).norm(), 1e-9);
  EXPECT_LT((p.edge_dir_enu - Vector3d(1, 0, 0)).norm(), 1e-12);
  EXPECT_NEAR(p.phi_incident_rad, kPi - el, 1e-12);
  EXPECT_NEAR(p.phi_rad, kPi + std::atan2(kHeight - 1.5, 10.0), 1e-12);
  EXPECT_GT(p.phi_incident_rad, 0.0);
  EXPECT_LT(p.phi_incident_rad, kPi);
  EXPECT_LT(p.phi_rad, kPi + p.phi_incident_rad);
  EXPECT_FALSE(p.in_shadow_region);
  EXPECT_FALSE(p.direct_los_blocked);
}

// A Q on the vertex between two collinear pieces of a subdivided roof edge is one path.
TEST_F(LongWall, PointOnAVertexBetweenEdgePiecesIsFoundOnce) {
  Build(4);  // the roof edge is 4 pieces of 250 m, meeting at x = -250, 0, 250
  ASSERT_EQ(edges_.edges.size(), 12u);
  const AzEl sat{kPi, 20 * kDegToRad};
  for (double x : {-250.0, 0.0, 250.0}) {
    for (double dx : {-1e-9, 0.0, 1e-9}) {
      const Vector3d rx(x + dx, kThickness + 10, 1.5);
      const auto paths =
          AtRoofEdge(FindDiffractions(*scene_, edges_, rx, sat, MeshFrameOptions()), kThickness);
      ASSERT_EQ(paths.size(), 1u) << x << " " << dx;
      EXPECT_NEAR(paths[0].point_enu.x(), x + dx, 1e-9);
    }
  }
}

TEST_F(LongWall, BlockedLegRemovesThePath) {
  // A second wall 5 m behind, 10 m high, across the leg Q (0, 1, 20) -> R (0, 11, 1.5), which
  // passes y = 6 at z = 10.75.
  testing::AddGridBox(mesh_, Vector3d(-500, 5.5, 0), Vector3d(500, 6.5, 12), 1, "fence");
  scene_ = testing::BuildScene(mesh_);
  edges_ = EdgeSet::Build(mesh_);
  const auto paths = FindDiffractions(
      *scene_, edges_, Vector3d(0, 11, 1.5), {kPi, 20 * kDegToRad}, MeshFrameOptions());
  EXPECT_TRUE(AtRoofEdge(paths, kThickness).empty());
  // The fence's own back roof edge at (6.5, 12) has its satellite leg through the tall wall:
  // it rises only to 12 + 6.5 tan(20 deg) = 14.4 m < 20 m by y = 0.
  for (const DiffractionPath& p : paths) {
    EXPECT_FALSE(std::abs(p.point_enu.y() - 6.5) < 1e-9 && std::abs(p.point_enu.z() - 12) < 1e-9);
  }
}

TEST_F(LongWall, MaxDistance) {
  const AzEl sat{kPi, 20 * kDegToRad};
  DiffractionOptions options = MeshFrameOptions();
  options.max_distance_m = 15.0;  // |R - Q| = 21.03 m
  EXPECT_TRUE(
      AtRoofEdge(FindDiffractions(*scene_, edges_, Vector3d(0, 11, 1.5), sat, options), kThickness)
          .empty());
  options.max_distance_m = 22.0;
  EXPECT_EQ(
      AtRoofEdge(FindDiffractions(*scene_, edges_, Vector3d(0, 11, 1.5), sat, options), kThickness)
          .size(),
      1u);
}

// The ray-fixed unit vectors are the cylindrical phi directions at the source and at the
// receiver about e, and (beta0_hat, phi_hat, s) is a right-handed orthonormal triad.
TEST_F(LongWall, RayFixedUnitVectors) {
  const AzEl sat{150 * kDegToRad, 25 * kDegToRad};
  const Vector3d s = gnss::EnuUnitFromAzEl(sat);
  const Vector3d rx(7, kThickness + 10, 1.5);
  const auto paths =
      AtRoofEdge(FindDiffractions(*scene_, edges_, rx, sat, MeshFrameOptions()), kThickness);
  ASSERT_EQ(paths.size(), 1u);
  const DiffractionPath& p = paths[0];
  const Vector3d& e = p.edge_dir_enu;
  const Vector3d rho_rx = (rx - p.point_enu - (rx - p.point_enu).dot(e) * e).normalized();
  const Vector3d rho_sat = (s - s.dot(e) * e).normalized();
  EXPECT_LT((p.phi_hat_enu - e.cross(rho_rx)).norm(), 1e-12);
  EXPECT_LT((p.phi_hat_incident_enu - e.cross(rho_sat)).norm(), 1e-12);
  EXPECT_LT((p.incident_dir_enu + s).norm(), 1e-15);
  EXPECT_LT((p.beta0_hat_enu.cross(p.phi_hat_enu) - p.diffracted_dir_enu).norm(), 1e-12);
  EXPECT_LT((p.beta0_hat_incident_enu.cross(p.phi_hat_incident_enu) - p.incident_dir_enu).norm(),
            1e-12);
  // The phi directions are consistent with phi itself: t0 rotated by phi about e, plus 90 deg.
  const Vector3d t0 = p.zero_face_normal_enu.cross(e);  // t0 = n0 x e
  // e = n0 x nn, nn the other face (the back wall, +y).
  EXPECT_LT((p.zero_face_normal_enu.cross(Vector3d::UnitY()) - e).norm(), 1e-12);
  const Vector3d rho_from_phi =
      std::cos(p.phi_rad) * t0 + std::sin(p.phi_rad) * p.zero_face_normal_enu;
  EXPECT_LT((rho_from_phi - rho_rx).norm(), 1e-12);
  const Vector3d rho_from_phi_inc =
      std::cos(p.phi_incident_rad) * t0 + std::sin(p.phi_incident_rad) * p.zero_face_normal_enu;
  EXPECT_LT((rho_from_phi_inc - rho_sat).norm(), 1e-12);
}

// A vertical corner edge of a box lit on one face only: the 0-face is the lit wall, and phi and
// phi' are measured from it. Box x in [0, 10], y in [0, 10], z in [0, 30]; the satellite at
// azimuth 160 deg (s_x > 0, s_y < 0) lights the south (-y) face but not the west (-x) one.
TEST(Diffraction, VerticalCornerEdgeUsesTheLitFaceAsZeroFace) {
  CityMesh mesh;
  testing::AddGridBox(mesh, Vector3d(0, 0, 0), Vector3d(10, 10, 30), 1, "tower");
  const auto scene = testing::BuildScene(mesh);
  const EdgeSet edges = EdgeSet::Build(mesh);
  const AzEl sat{160 * kDegToRad, 10 * kDegToRad};
  const Vector3d s = gnss::EnuUnitFromAzEl(sat);
  // Receiver north-west of the tower, in its shadow (the direct ray crosses the tower's
  // footprint at 5.3 m height); it sees the south-west corner edge past the west face.
  const Vector3d rx(-5, 30, 1.5);
  const auto paths = FindDiffractions(*scene, edges, rx, sat, MeshFrameOptions());
  const DiffractionPath* corner = nullptr;
  for (const DiffractionPath& p : paths) {
    if (std::abs(p.point_enu.x()) < 1e-9 && std::abs(p.point_enu.y()) < 1e-9) corner = &p;
  }
  ASSERT_NE(corner, nullptr);
  EXPECT_NEAR(corner->wedge_n, 1.5, 1e-12);
  // The 0-face is the south wall (n0 = -y, t0 = +x into the face), e = t0 x n0 = -z.
  EXPECT_LT((corner->zero_face_normal_enu - Vector3d(0, -1, 0)).norm(), 1e-12);
  // Its triangles: the south (-y) face's, then the west (-x) face's (AddGridBox order: -x
  // first, then +x, -y: triangles 0-1 are -x, 4-5 are -y).
  EXPECT_TRUE(corner->face_triangle[0] == 4 || corner->face_triangle[0] == 5);
  EXPECT_TRUE(corner->face_triangle[1] == 0 || corner->face_triangle[1] == 1);
  EXPECT_EQ(corner->face_material[0], citymodels::Material::kConcrete);
  EXPECT_LT((corner->edge_dir_enu - Vector3d(0, 0, -1)).norm(), 1e-12);
  // phi' = atan2(s . n0, s . t0) = atan2(-s_y, s_x), in (0, pi/2) here.
  EXPECT_NEAR(corner->phi_incident_rad, std::atan2(-s.y(), s.x()), 1e-12);
  // phi of R - Q = (-5, 30) (t0 component -5, n0 component -30): atan2(-30, -5) + 2 pi, past
  // the incident shadow boundary pi + phi' and short of the n-face at 1.5 pi.
  EXPECT_NEAR(corner->phi_rad, std::atan2(-30.0, -5.0) + 2 * kPi, 1e-12);
  EXPECT_GT(corner->phi_rad, kPi + corner->phi_incident_rad);
  EXPECT_LT(corner->phi_rad, 1.5 * kPi);
  EXPECT_TRUE(corner->in_shadow_region);
  EXPECT_TRUE(corner->direct_los_blocked);
  // Keller along the vertical edge: Q's height.
  EXPECT_NEAR(AngleBetween(rx - corner->point_enu, corner->edge_dir_enu),
              AngleBetween(-s, corner->edge_dir_enu),
              1e-9);
  const double rho = std::hypot(5.0, 30.0);
  EXPECT_NEAR(corner->point_enu.z(), rx.z() + rho * std::tan(10 * kDegToRad), 1e-9);
  EXPECT_NEAR(corner->extra_path_m,
              (rx - corner->point_enu).norm() + (rx - corner->point_enu).dot(s),
              1e-9);
}

// Regression tests of issue 16: diffraction at mesh edges that are no edge of the city, where
// the tiers or blocks of real LoD1 data meet. The receiver stands 20 m south and 10 m east of
// a vertical line, the satellite at azimuth 200 deg, 10 deg elevation (lighting the south
// faces), so the Keller point on any vertical edge through that line is at
// z = 1.5 + hypot(10, 20) tan(10 deg) = 5.44 m.
struct LineHits {
  int below = 0, above = 0;  // paths on the vertical line through (x, y), below and above z_m
};
LineHits OnVerticalLine(const std::vector<DiffractionPath>& paths, double x, double y, double z_m) {
  LineHits h;
  for (const DiffractionPath& p : paths) {
    if (std::abs(p.point_enu.x() - x) < 1e-6 && std::abs(p.point_enu.y() - y) < 1e-6) {
      ++(p.point_enu.z() < z_m ? h.below : h.above);
    }
  }
  return h;
}

// A tower flush with its 8 m podium's south-west corner: its south wall continues the
// podium's, so below 8 m its south-east corner (20, 0) is a flat wall, not a wedge. Before
// EdgeSet::Build(scene) that corner diffracted; the podium's own corner (40, 0) is real.
TEST(DiffractionAmongSolids, NoneAtATowerCornerInItsPodiumsWall) {
  CityMesh mesh;
  testing::AddBox(mesh, Vector3d(0, 0, 0), Vector3d(40, 30, 8), "podium");
  testing::AddBox(mesh, Vector3d(0, 0, 0), Vector3d(20, 15, 200), "tower");
  const auto scene = testing::BuildScene(mesh);
  const EdgeSet mesh_only = EdgeSet::Build(mesh);
  const EdgeSet edges = EdgeSet::Build(*scene);
  const AzEl sat{200 * kDegToRad, 10 * kDegToRad};
  const double z_q = 1.5 + std::hypot(10.0, 20.0) * std::tan(10 * kDegToRad);
  const auto before =
      FindDiffractions(*scene, mesh_only, Vector3d(30, -20, 1.5), sat, MeshFrameOptions());
  const auto after =
      FindDiffractions(*scene, edges, Vector3d(30, -20, 1.5), sat, MeshFrameOptions());
  EXPECT_EQ(OnVerticalLine(before, 20, 0, 8).below, 1);  // the bug
  EXPECT_EQ(OnVerticalLine(after, 20, 0, 8).below, 0);
  // The podium's real corner, seen from 10 m east of it: the same Keller height.
  const auto real =
      FindDiffractions(*scene, edges, Vector3d(50, -20, 1.5), sat, MeshFrameOptions());
  ASSERT_EQ(OnVerticalLine(real, 40, 0, 8).below, 1);
  for (const DiffractionPath& p : real) {
    if (std::abs(p.point_enu.x() - 40) < 1e-6) {
      EXPECT_NEAR(p.point_enu.z(), z_q, 1e-9);
    }
  }
}

// Two touching blocks with coplanar south fronts: below the 10 m block their shared corner
// (20, 0) is a flat front; both blocks' corners diffracted there, doubling a path that does not
// exist. Above 10 m the 30 m block's corner is real.
TEST(DiffractionAmongSolids, NoneAtTheSharedCornerOfTouchingBlocks) {
  CityMesh mesh;
  testing::AddBox(mesh, Vector3d(0, 0, 0), Vector3d(20, 20, 30), "a");
  testing::AddBox(mesh, Vector3d(20, 0, 0), Vector3d(40, 12, 10), "b");
  const auto scene = testing::BuildScene(mesh);
  const EdgeSet mesh_only = EdgeSet::Build(mesh);
  const EdgeSet edges = EdgeSet::Build(*scene);
  const Vector3d rx(30, -20, 1.5);
  const AzEl low{200 * kDegToRad, 10 * kDegToRad};
  EXPECT_EQ(
      OnVerticalLine(FindDiffractions(*scene, mesh_only, rx, low, MeshFrameOptions()), 20, 0, 10)
          .below,
      2);  // the bug: a's and b's corners
  EXPECT_EQ(
      OnVerticalLine(FindDiffractions(*scene, edges, rx, low, MeshFrameOptions()), 20, 0, 10).below,
      0);
  // 30 deg: Keller point at 1.5 + 22.36 tan(30 deg) = 14.4 m, on a's corner above b.
  const AzEl high{200 * kDegToRad, 30 * kDegToRad};
  EXPECT_EQ(OnVerticalLine(FindDiffractions(*scene, edges, rx, high, MeshFrameOptions()), 20, 0, 10)
                .above,
            1);
}

// A lone thin wall's top rim as a half-plane (n = 2) when open edges are asked for.
TEST(Diffraction, KnifeEdgeOfAThinWall) {
  CityMesh mesh;
  testing::AddVerticalWall(mesh, Vector3d(-100, 0, 0), Vector3d(100, 0, 0), 15.0);
  const auto scene = testing::BuildScene(mesh);
  EXPECT_TRUE(EdgeSet::Build(mesh).edges.empty());
  EdgeOptions edge_options;
  edge_options.include_open_edges = true;
  const EdgeSet edges = EdgeSet::Build(mesh, edge_options);
  ASSERT_EQ(edges.edges.size(), 4u);
  const AzEl sat{kPi, 30 * kDegToRad};
  const Vector3d s = gnss::EnuUnitFromAzEl(sat);
  const Vector3d rx(0, 8, 1.5);
  // The wall floats (no ground), so its foot diffracts too; the ends' Keller points lie above
  // the wall (z = 1.5 + 100.3 tan(30 deg)).
  const auto paths = FindDiffractions(*scene, edges, rx, sat, MeshFrameOptions());
  ASSERT_EQ(paths.size(), 2u);
  const bool top_first = paths[0].point_enu.z() > paths[1].point_enu.z();
  EXPECT_LT((paths[top_first ? 1 : 0].point_enu - Vector3d(0, 0, 0)).norm(), 1e-9);
  const DiffractionPath& p = paths[top_first ? 0 : 1];
  EXPECT_LT((p.point_enu - Vector3d(0, 0, 15)).norm(), 1e-9);
  EXPECT_NEAR(p.wedge_n, 2.0, 1e-12);
  // 0-face: the lit (south) side, n0 = -y, t0 = -z (down the wall), e = t0 x n0 = -x.
  EXPECT_LT((p.zero_face_normal_enu - Vector3d(0, -1, 0)).norm(), 1e-12);
  EXPECT_NEAR(p.phi_incident_rad, kPi / 2 + 30 * kDegToRad, 1e-12);
  EXPECT_NEAR(p.phi_rad, 2 * kPi - std::atan2(8.0, 13.5), 1e-12);
  EXPECT_TRUE(p.in_shadow_region);
  EXPECT_NEAR(p.extra_path_m, (rx - p.point_enu).norm() + (rx - p.point_enu).dot(s), 1e-9);
}

TEST(Diffraction, OptionsValidate) {
  EXPECT_EQ(DiffractionOptions{}.Validate(), "");
  DiffractionOptions bad;
  bad.min_sin_beta0 = 0.0;
  EXPECT_EQ(bad.Validate(), "DiffractionOptions::min_sin_beta0 = 0.000000, must be in (0, 1)");
  bad = DiffractionOptions{};
  bad.ray_offset_m = -1e-3;
  EXPECT_EQ(bad.Validate(), "DiffractionOptions::ray_offset_m = -0.001000, must be > 0");
}

}  // namespace
}  // namespace canyon::raytrace
