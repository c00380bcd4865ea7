// Reflections and diffraction on a real city model: the Munich old-town scene of Sionna RT
// (../shared/data/munich-osm-mesh, 38,923 triangles from OpenStreetMap, NOTES.md there).
//  - the pruned double-bounce search finds exactly the paths of the exhaustive reference;
//  - the paths do not depend on the occlusion-ray offset (a regression test: before facets
//    recorded their flatness, 0.4 % of Munich's reflections were lost to their own facet);
//  - the mesh's winding is consistent, so two-sided facets change nothing.
#include <cstdio>
#include <memory>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/citymodels/load.h"
#include "canyon/gnss/constants.h"
#include "canyon/raytrace/diffraction.h"
#include "canyon/raytrace/reflection.h"
#include "reflection_reference.h"
#include "test_paths.h"

namespace canyon::raytrace {
namespace {

using Eigen::Vector3d;
using gnss::kDegToRad;
using gnss::kPi;

constexpr char kMunich[] = "munich-osm-mesh/munich.xml";

class Munich : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!canyon::testing::SharedDataPresent(kMunich)) return;
    citymodels::LoadOptions options;
    // The scene's estimated geographic origin (NOTES.md); only the ENU orientation matters.
    options.origin = gnss::Geodetic{48.1381 * kDegToRad, 11.5761 * kDegToRad, 0.0};
    auto model = citymodels::LoadCityModel(canyon::testing::SharedDataPath(kMunich), options);
    ASSERT_TRUE(model.ok()) << (model.errors.empty() ? "" : model.errors.front().ToString());
    std::string error;
    scene_ = Scene::Build(model.value, &error).release();
    ASSERT_NE(scene_, nullptr) << error;
    facets_ = new FacetSet(FacetSet::Build(scene_->mesh()));
    edges_ = new EdgeSet(EdgeSet::Build(*scene_));
  }
  static void TearDownTestSuite() {
    delete edges_;
    delete facets_;
    delete scene_;
  }
  void SetUp() override {
    CANYON_REQUIRE_SHARED_DATA(kMunich);
    ASSERT_NE(scene_, nullptr);
  }

  // Outdoor receivers at 1.5 m (the ray straight up is clear) and random satellites.
  struct Query {
    Vector3d rx_enu;
    gnss::AzEl sat;
  };
  static std::vector<Query> Queries(int count, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> xy(-400.0, 400.0), az(0.0, 2 * kPi),
        el(5 * kDegToRad, 85 * kDegToRad);
    std::vector<Query> queries;
    while (static_cast<int>(queries.size()) < count) {
      Ray up;
      up.origin_enu = Vector3d(xy(rng), xy(rng), 1.5);
      up.direction_enu = Vector3d::UnitZ();
      if (scene_->Occluded(up)) continue;
      queries.push_back({up.origin_enu, {az(rng), el(rng)}});
    }
    return queries;
  }

  static Scene* scene_;
  static FacetSet* facets_;
  static EdgeSet* edges_;
};
Scene* Munich::scene_ = nullptr;
FacetSet* Munich::facets_ = nullptr;
EdgeSet* Munich::edges_ = nullptr;

TEST_F(Munich, DoubleBouncesMatchExhaustiveSearch) {
  ReflectionOptions options;
  options.los.horizon = AzElHorizon::kMesh;
  options.max_order = 2;
  options.double_bounce_max_distance_m = 100.0;
  std::size_t total = 0;
  for (const Query& q : Queries(60, 11)) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, double> fast;
    for (const ReflectionPath& p : FindReflections(*scene_, *facets_, q.rx_enu, q.sat, options)) {
      if (p.order == 2) fast[{p.bounces[0].facet, p.bounces[1].facet}] = p.extra_path_m;
    }
    const auto slow = canyon::testing::ExhaustiveDoubleBounces(
        *scene_, *facets_, q.rx_enu, gnss::EnuUnitFromAzEl(q.sat), options);
    ASSERT_EQ(fast.size(), slow.size());
    for (const auto& [pair, extra] : slow) {
      ASSERT_EQ(fast.count(pair), 1u);
      EXPECT_NEAR(fast[pair], extra, 1e-9);
    }
    total += slow.size();
  }
  std::printf("Munich: %zu double bounces over 60 queries, pruned = exhaustive\n", total);
  EXPECT_GT(total, 10u);
}

TEST_F(Munich, PathsDoNotDependOnTheRayOffset) {
  // (receiver index, facet) of every reflection and (receiver index, edge) of every
  // diffraction, for offsets of 0.1 mm, 1 mm and 1 cm.
  std::vector<std::set<std::tuple<int, std::uint32_t>>> reflections, diffractions;
  const std::vector<Query> queries = Queries(300, 5);
  for (double offset_m : {1e-4, 1e-3, 1e-2}) {
    ReflectionOptions ro;
    ro.ray_offset_m = offset_m;
    DiffractionOptions dopt;
    dopt.ray_offset_m = offset_m;
    std::set<std::tuple<int, std::uint32_t>> r, d;
    for (int i = 0; i < static_cast<int>(queries.size()); ++i) {
      for (const auto& p :
           FindReflections(*scene_, *facets_, queries[i].rx_enu, queries[i].sat, ro)) {
        r.insert({i, p.bounces[0].facet});
      }
      for (const auto& p :
           FindDiffractions(*scene_, *edges_, queries[i].rx_enu, queries[i].sat, dopt)) {
        d.insert({i, p.edge});
      }
    }
    reflections.push_back(r);
    diffractions.push_back(d);
  }
  std::printf("Munich: %zu reflections, %zu diffractions over %zu queries (1 mm offset)\n",
              reflections[1].size(),
              diffractions[1].size(),
              queries.size());
  EXPECT_GT(reflections[1].size(), 100u);
  EXPECT_EQ(reflections[0], reflections[1]);
  EXPECT_EQ(reflections[1], reflections[2]);
  // Diffraction legs that graze a face within a few degrees may clear or clip a neighbouring
  // surface depending on the offset: allow 0.5 % either way.
  for (int k : {0, 2}) {
    std::vector<std::tuple<int, std::uint32_t>> only;
    std::set_symmetric_difference(diffractions[k].begin(),
                                  diffractions[k].end(),
                                  diffractions[1].begin(),
                                  diffractions[1].end(),
                                  std::back_inserter(only));
    EXPECT_LE(only.size(), diffractions[1].size() / 200) << "offset index " << k;
  }
}

TEST_F(Munich, WindingIsConsistentSoTwoSidedFacetsChangeNothing) {
  std::printf(
      "Munich: %zu triangles, %zu facets, %zu edges (left out: %zu non-manifold, %zu "
      "inconsistently wound, %zu concave)\n",
      scene_->mesh().NumTriangles(),
      facets_->facets().size(),
      edges_->edges.size(),
      edges_->num_non_manifold,
      edges_->num_inconsistent_winding,
      edges_->num_concave);
  EXPECT_LT(edges_->num_inconsistent_winding, 50u);
  ReflectionOptions one_sided, two_sided;
  two_sided.two_sided_facets = true;
  for (const Query& q : Queries(200, 9)) {
    const auto a = FindReflections(*scene_, *facets_, q.rx_enu, q.sat, one_sided);
    const auto b = FindReflections(*scene_, *facets_, q.rx_enu, q.sat, two_sided);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].bounces[0].facet, b[k].bounces[0].facet);
      EXPECT_NEAR(a[k].extra_path_m, b[k].extra_path_m, 1e-12);
    }
  }
}

}  // namespace
}  // namespace canyon::raytrace
