// The geometric invariants of propagation_invariants.h on the generated cities: the presets
// hongkong, manhattan and open, and the lod1-stress cities of two seeds (tiered towers as
// overlapping prisms, touching blocks with coplanar shared walls, overlapping blocks,
// courtyards, 200+ m towers beside 5-10 m podiums). Receivers in the streets at 1.5 m and
// higher, satellites from 5 to 80 degrees all round. docs/raytrace.md, "Invariants".
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "canyon/citymodels/generator.h"
#include "canyon/raytrace/scene.h"
#include "propagation_invariants.h"

namespace canyon::sim {
namespace {

using canyon::testing::CheckPropagationInvariants;
using canyon::testing::InvariantReport;
using canyon::testing::StreetQueries;

struct Model {
  std::unique_ptr<raytrace::Scene> scene;
  std::unique_ptr<raytrace::FacetSet> facets;
  std::unique_ptr<raytrace::EdgeSet> edges;
};

Model Build(citymodels::CityMesh mesh) {
  Model m;
  std::string error;
  m.scene = raytrace::Scene::Build(mesh, &error);
  EXPECT_NE(m.scene, nullptr) << error;
  m.facets = std::make_unique<raytrace::FacetSet>(raytrace::FacetSet::Build(m.scene->mesh()));
  m.edges = std::make_unique<raytrace::EdgeSet>(raytrace::EdgeSet::Build(*m.scene));
  return m;
}

InvariantReport RunPreset(
    citymodels::CityPreset preset, std::uint64_t seed, double size_m, double half_m, int grid) {
  citymodels::GeneratorOptions o = citymodels::GeneratorPreset(preset);
  o.seed = seed;
  o.size_m = size_m;
  const citymodels::CityLayout layout = citymodels::GenerateLayout(o);
  const Model m = Build(citymodels::MeshFromLayout(layout, o.origin));
  const auto queries = StreetQueries(*m.scene,
                                     Eigen::Vector2d::Zero(),
                                     half_m,
                                     grid,
                                     0.0,
                                     {1.5, 1.5, 12.0, 30.0},
                                     {5.0, 15.0, 35.0, 60.0, 80.0},
                                     8);
  const InvariantReport r = CheckPropagationInvariants(*m.scene, *m.facets, *m.edges, queries);
  std::printf("%s\n  edges %zu (%zu removed, %zu cut, %.1f m)\n",
              r.Summary(std::string(citymodels::ToString(preset)) + " seed " + std::to_string(seed))
                  .c_str(),
              m.edges->edges.size(),
              m.edges->num_buried_removed,
              m.edges->num_buried_cut,
              m.edges->buried_length_m);
  canyon::testing::InvariantOptions mesh_only;
  mesh_only.check_reflections = false;
  mesh_only.max_examples = 0;
  const raytrace::EdgeSet mesh_edges = raytrace::EdgeSet::Build(m.scene->mesh());
  const InvariantReport before =
      CheckPropagationInvariants(*m.scene, *m.facets, mesh_edges, queries, mesh_only);
  std::printf(
      "  with EdgeSet::Build(mesh): %zu edges, %zu diffractions, %zu on buried edges, "
      "%zu legs through buildings, %zu duplicates\n",
      mesh_edges.edges.size(),
      before.diffractions,
      before.buried_diffractions,
      before.legs_through_buildings,
      before.duplicates);
  EXPECT_GT(r.queries, 100u);
  // The exterior failures by the structure of their building.
  std::map<std::string, std::size_t> by_structure;
  for (const auto& [name, count] : r.buried_by_building) {
    for (const citymodels::GeneratedBuilding& b : layout.buildings) {
      if (b.name == name) by_structure[std::string(citymodels::ToString(b.structure))] += count;
    }
  }
  for (const auto& [structure, count] : by_structure) {
    std::printf("  %zu exterior failures on %s\n", count, structure.c_str());
  }
  return r;
}

void AddBox(citymodels::CityMesh& mesh, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const std::int32_t b = mesh.AddBuilding("box" + std::to_string(mesh.NumBuildings()));
  using V = Eigen::Vector3d;
  const auto quad = [&](const V& a, const V& c, const V& d, const V& e) {
    mesh.AddTriangle(a, c, d, b, citymodels::Material::kConcrete);
    mesh.AddTriangle(a, d, e, b, citymodels::Material::kConcrete);
  };
  const double x0 = lo.x(), y0 = lo.y(), z0 = lo.z(), x1 = hi.x(), y1 = hi.y(), z1 = hi.z();
  quad(V(x0, y0, z0), V(x0, y0, z1), V(x0, y1, z1), V(x0, y1, z0));  // -x
  quad(V(x1, y0, z0), V(x1, y1, z0), V(x1, y1, z1), V(x1, y0, z1));  // +x
  quad(V(x0, y0, z0), V(x1, y0, z0), V(x1, y0, z1), V(x0, y0, z1));  // -y
  quad(V(x0, y1, z0), V(x0, y1, z1), V(x1, y1, z1), V(x1, y1, z0));  // +y
  quad(V(x0, y0, z0), V(x0, y1, z0), V(x1, y1, z0), V(x1, y0, z0));  // floor
  quad(V(x0, y0, z1), V(x1, y0, z1), V(x1, y1, z1), V(x0, y1, z1));  // roof
}

// The test's own tools against closed forms, so that they can fail: the inside test on two
// overlapping boxes, the leg test through, along and beside a box, and the extra path of a
// single wall reflection, 2 d cos(el) (plane wave, vertical wall at horizontal distance d, the
// satellite's azimuth normal to the wall).
TEST(PropagationInvariants, TheCheckersAgainstClosedForms) {
  using V = Eigen::Vector3d;
  citymodels::CityMesh mesh;
  AddBox(mesh, V(0, 0, 0), V(10, 10, 20));
  AddBox(mesh, V(5, 0, 0), V(15, 10, 30));  // overlaps the first
  const Model m = Build(mesh);
  using canyon::testing::InsideSolid;
  using canyon::testing::LegEntersBuilding;
  EXPECT_TRUE(InsideSolid(*m.scene, V(2, 5, 5)));
  EXPECT_TRUE(InsideSolid(*m.scene, V(7, 5, 5)));    // inside both
  EXPECT_TRUE(InsideSolid(*m.scene, V(12, 5, 25)));  // above the first, inside the second
  EXPECT_FALSE(InsideSolid(*m.scene, V(2, 5, 25)));
  EXPECT_FALSE(InsideSolid(*m.scene, V(20, 5, 5)));
  EXPECT_FALSE(InsideSolid(*m.scene, V(7, -0.01, 5)));
  EXPECT_TRUE(LegEntersBuilding(*m.scene, V(-5, 5, 5), V(25, 5, 5)));
  EXPECT_TRUE(LegEntersBuilding(*m.scene, V(2, -5, 25), V(12, 15, 25)));
  EXPECT_FALSE(LegEntersBuilding(*m.scene, V(-5, 0, 5), V(25, 0, 5)));  // in the front plane
  EXPECT_FALSE(LegEntersBuilding(*m.scene, V(-5, -1, 5), V(25, -1, 5)));
  EXPECT_FALSE(LegEntersBuilding(*m.scene, V(1, 5, 20.5), V(4.5, 5, 20.5)));  // over the roof
  EXPECT_TRUE(LegEntersBuilding(*m.scene, V(1, 5, 20.5), V(8, 5, 20.5)));  // into the second
  // A wall y = 0 facing south, the receiver d = 12 m south of it at 1.5 m, the satellite due
  // south at el: the bounce at height 1.5 + d tan(el) on the wall.
  const double d = 12.0;
  for (const double el_deg : {5.0, 30.0, 60.0}) {
    const gnss::AzEl sat{gnss::kPi, el_deg * gnss::kDegToRad};
    const V rx(3, -d, 1.5);
    const V bounce(3, 0, 1.5 + d * std::tan(sat.elevation_rad));
    EXPECT_NEAR(canyon::testing::ExtraPathM({bounce}, rx, gnss::EnuUnitFromAzEl(sat)),
                2 * d * std::cos(sat.elevation_rad), 1e-9);
    // raytrace finds that path on the first box's south wall, and the checks pass on it.
    raytrace::ReflectionOptions ro;
    ro.los.horizon = raytrace::AzElHorizon::kMesh;
    const V rx_box(7.5, -d, 1.5);
    const auto paths = raytrace::FindReflections(*m.scene, *m.facets, rx_box, sat, ro);
    ASSERT_FALSE(paths.empty()) << el_deg;
    EXPECT_NEAR(paths[0].extra_path_m, 2 * d * std::cos(sat.elevation_rad), 1e-9);
  }
  const auto report = CheckPropagationInvariants(
      *m.scene, *m.facets, *m.edges,
      {{V(7.5, -12, 1.5), {gnss::kPi, 30 * gnss::kDegToRad}},
       {V(25, 5, 1.5), {0.5 * gnss::kPi, 10 * gnss::kDegToRad}}});
  EXPECT_GT(report.reflections + report.diffractions, 0u);
  EXPECT_EQ(report.failures(), 0u) << report.Summary("two boxes");
}

TEST(PropagationInvariants, HongKongPreset) {
  const InvariantReport r = RunPreset(citymodels::CityPreset::kHongKong, 1, 300.0, 120.0, 9);
  EXPECT_GT(r.diffractions, 100u);
  testing::ExpectNoInvariantFailures(r);
}

TEST(PropagationInvariants, ManhattanPreset) {
  const InvariantReport r = RunPreset(citymodels::CityPreset::kManhattan, 1, 400.0, 150.0, 9);
  EXPECT_GT(r.diffractions, 100u);
  testing::ExpectNoInvariantFailures(r);
}

TEST(PropagationInvariants, OpenPreset) {
  const InvariantReport r = RunPreset(citymodels::CityPreset::kOpen, 1, 600.0, 250.0, 6);
  testing::ExpectNoInvariantFailures(r);
}

TEST(PropagationInvariants, Lod1StressSeedOne) {
  const InvariantReport r = RunPreset(citymodels::CityPreset::kLod1Stress, 1, 200.0, 95.0, 12);
  EXPECT_GT(r.diffractions, 100u);
  testing::ExpectNoInvariantFailures(r);
}

TEST(PropagationInvariants, Lod1StressSeedTwo) {
  const InvariantReport r = RunPreset(citymodels::CityPreset::kLod1Stress, 2, 200.0, 95.0, 12);
  EXPECT_GT(r.diffractions, 100u);
  testing::ExpectNoInvariantFailures(r);
}

// The simulator on the stress city with the mesh-only and the scene's edges: the false edges
// gone, no signal has more diffraction rays, and fewer have them overall.
TEST(PropagationInvariants, SimulatorOnLod1StressWithBothEdgeSets) {
  const citymodels::GeneratorOptions o =
      citymodels::GeneratorPreset(citymodels::CityPreset::kLod1Stress);
  const Model m = Build(citymodels::GenerateCity(o));
  const auto c = canyon::testing::CompareEdgeSetsInSimulation(
      *m.scene, *m.facets, Eigen::Vector2d::Zero(), 90.0);
  canyon::testing::PrintEdgeSetComparison("lod1-stress", c);
  EXPECT_GT(c.tracked[1], 1000u);
  EXPECT_EQ(c.labels_with_more_diffractions, 0u);
  EXPECT_LT(c.diffractions_per_signal[1], c.diffractions_per_signal[0]);
}

}  // namespace
}  // namespace canyon::sim
