// The geometric invariants of propagation_invariants.h on the real city models of
// ../shared/data: the PolyU TST model (hk-tst-model/tst_enu.obj, 39 blocks), the Munich
// OpenStreetMap scene of Sionna RT (munich-osm-mesh, 38,938 triangles) and the 3D BAG Delft
// sample (delft-cityjson, 570 buildings). Receivers in the streets at 1.5 m and higher above the
// model's ground, satellites from 5 to 80 degrees all round. Skipped when ../shared/data is
// absent. docs/raytrace.md, "Invariants".
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/citymodels/load.h"
#include "canyon/gnss/constants.h"
#include "canyon/raytrace/scene.h"
#include "propagation_invariants.h"
#include "test_paths.h"

namespace canyon::sim {
namespace {

using canyon::testing::CheckPropagationInvariants;
using canyon::testing::InvariantReport;
using canyon::testing::SharedDataPath;
using canyon::testing::StreetQueries;
using gnss::kDegToRad;

struct RealModel {
  const char* name;
  const char* path;
  std::optional<gnss::Geodetic> origin;  // the model's local metres refer to it
};

void CheckModel(const RealModel& model, int grid) {
  citymodels::LoadOptions load;
  load.origin = model.origin;
  const auto mesh = citymodels::LoadCityModel(SharedDataPath(model.path), load);
  ASSERT_TRUE(mesh.ok()) << (mesh.errors.empty() ? "" : mesh.errors.front().ToString());
  std::string error;
  const auto scene = raytrace::Scene::Build(mesh.value, &error);
  ASSERT_NE(scene, nullptr) << error;
  const raytrace::FacetSet facets = raytrace::FacetSet::Build(scene->mesh());
  const auto t0 = std::chrono::steady_clock::now();
  const raytrace::EdgeSet mesh_edges = raytrace::EdgeSet::Build(scene->mesh());
  const auto t1 = std::chrono::steady_clock::now();
  const raytrace::EdgeSet edges = raytrace::EdgeSet::Build(*scene);
  const auto t2 = std::chrono::steady_clock::now();
  // Diffraction rays per query with the mesh-only edges, for the record (docs/raytrace.md).
  std::size_t mesh_only_diffractions = 0;
  // The ground: the lowest 2 % of the vertices; the streets: the central 60 % of the extent.
  std::vector<double> z;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30), hi = -lo;
  for (const Eigen::Vector3d& v : mesh.value.vertices_enu) {
    z.push_back(v.z());
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  std::nth_element(z.begin(), z.begin() + static_cast<long>(z.size() / 50), z.end());
  const double ground_m = z[z.size() / 50];
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double half_m = 0.3 * std::min(hi.x() - lo.x(), hi.y() - lo.y());
  const auto queries = StreetQueries(*scene,
                                     centre.head<2>(),
                                     half_m,
                                     grid,
                                     ground_m,
                                     {1.5, 1.5, 12.0, 30.0},
                                     {5.0, 15.0, 35.0, 60.0, 80.0},
                                     6);
  const auto t3 = std::chrono::steady_clock::now();
  raytrace::DiffractionOptions dopt;
  dopt.los.horizon = raytrace::AzElHorizon::kMesh;
  for (const auto& q : queries) {
    mesh_only_diffractions +=
        raytrace::FindDiffractions(*scene, mesh_edges, q.rx_enu, q.sat, dopt).size();
  }
  const auto t4 = std::chrono::steady_clock::now();
  for (const auto& q : queries) raytrace::FindDiffractions(*scene, edges, q.rx_enu, q.sat, dopt);
  const auto t5 = std::chrono::steady_clock::now();
  const auto seconds = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
  std::printf(
      "%s: EdgeSet::Build(mesh) %.3f s, Build(scene) %.3f s; FindDiffractions %.1f us "
      "per query with the mesh-only edges (%.2f paths), %.1f us with the scene's\n",
      model.name,
      seconds(t0, t1),
      seconds(t1, t2),
      1e6 * seconds(t3, t4) / static_cast<double>(queries.size()),
      static_cast<double>(mesh_only_diffractions) / static_cast<double>(queries.size()),
      1e6 * seconds(t4, t5) / static_cast<double>(queries.size()));
  const InvariantReport r = CheckPropagationInvariants(*scene, facets, edges, queries);
  std::printf(
      "%s\n  ground %.2f m, edges %zu (mesh only: %zu; %zu removed, %zu cut, %.1f m of "
      "%zu)\n",
      r.Summary(model.name).c_str(),
      ground_m,
      edges.edges.size(),
      mesh_edges.edges.size(),
      edges.num_buried_removed,
      edges.num_buried_cut,
      edges.buried_length_m,
      mesh_edges.edges.size());
  // The same diffraction checks with the edges of EdgeSet::Build(mesh), which knows one solid
  // at a time: what failed before issue 16 (printed, not asserted).
  canyon::testing::InvariantOptions mesh_only;
  mesh_only.check_reflections = false;
  mesh_only.max_examples = 0;
  const InvariantReport before =
      CheckPropagationInvariants(*scene, facets, mesh_edges, queries, mesh_only);
  std::printf(
      "  with EdgeSet::Build(mesh): %zu diffractions, %zu on buried edges, %zu legs "
      "through buildings, %zu duplicates\n",
      before.diffractions,
      before.buried_diffractions,
      before.legs_through_buildings,
      before.duplicates);
  EXPECT_GT(r.queries, 200u);
  EXPECT_GT(r.diffractions, 100u);
  canyon::testing::ExpectNoInvariantFailures(r);
}

TEST(PropagationInvariantsRealData, HongKongTst) {
  constexpr char kPath[] = "hk-tst-model/tst_enu.obj";
  CANYON_REQUIRE_SHARED_DATA(kPath);
  // The mesh's local metres refer to this point (docs/validation.md, "Issue 5").
  CheckModel({"hk-tst", kPath, gnss::Geodetic{22.2998 * kDegToRad, 114.1782 * kDegToRad, 0.0}}, 12);
}

TEST(PropagationInvariantsRealData, Munich) {
  constexpr char kPath[] = "munich-osm-mesh/munich.xml";
  CANYON_REQUIRE_SHARED_DATA(kPath);
  // The scene's estimated geographic origin (NOTES.md there); only the ENU orientation matters.
  CheckModel({"munich", kPath, gnss::Geodetic{48.1381 * kDegToRad, 11.5761 * kDegToRad, 0.0}}, 11);
}

// The simulator on TST and Munich with the mesh-only and the scene's edges (figures for
// docs/raytrace.md): no signal gets more diffraction rays with the scene's edges.
void CompareInSimulation(const RealModel& model, double half_m) {
  citymodels::LoadOptions load;
  load.origin = model.origin;
  const auto mesh = citymodels::LoadCityModel(SharedDataPath(model.path), load);
  ASSERT_TRUE(mesh.ok());
  std::string error;
  const auto scene = raytrace::Scene::Build(mesh.value, &error);
  ASSERT_NE(scene, nullptr) << error;
  const raytrace::FacetSet facets = raytrace::FacetSet::Build(scene->mesh());
  const auto c =
      canyon::testing::CompareEdgeSetsInSimulation(*scene, facets, Eigen::Vector2d::Zero(), half_m);
  canyon::testing::PrintEdgeSetComparison(model.name, c);
  EXPECT_GT(c.tracked[1], 1000u);
  EXPECT_EQ(c.labels_with_more_diffractions, 0u);
}

TEST(PropagationInvariantsRealData, SimulatorOnTstAndMunichWithBothEdgeSets) {
  constexpr char kTst[] = "hk-tst-model/tst_enu.obj";
  constexpr char kMunich[] = "munich-osm-mesh/munich.xml";
  CANYON_REQUIRE_SHARED_DATA(kTst);
  CANYON_REQUIRE_SHARED_DATA(kMunich);
  CompareInSimulation(
      {"hk-tst", kTst, gnss::Geodetic{22.2998 * kDegToRad, 114.1782 * kDegToRad, 0.0}}, 150.0);
  CompareInSimulation(
      {"munich", kMunich, gnss::Geodetic{48.1381 * kDegToRad, 11.5761 * kDegToRad, 0.0}}, 300.0);
}

TEST(PropagationInvariantsRealData, Delft) {
  constexpr char kPath[] = "delft-cityjson/delft.city.json";
  CANYON_REQUIRE_SHARED_DATA(kPath);
  CheckModel({"delft", kPath, std::nullopt}, 11);
}

}  // namespace
}  // namespace canyon::sim
