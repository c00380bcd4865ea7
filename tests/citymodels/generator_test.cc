#include "canyon/citymodels/generator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"
#include "mesh_checks.h"

namespace canyon::citymodels {
namespace {

TEST(Generator, PresetNames) {
  for (CityPreset p : kAllCityPresets) {
    EXPECT_EQ(CityPresetFromString(ToString(p)), p);
    EXPECT_EQ(GeneratorPreset(p).Validate(), "");
  }
  EXPECT_EQ(CityPresetFromString("tokyo"), std::nullopt);
  EXPECT_EQ(CityPresetFromString("lod1-stress"), CityPreset::kLod1Stress);
}

TEST(Generator, SameSeedSameCityDifferentSeedDifferentCity) {
  GeneratorOptions o = GeneratorPreset(CityPreset::kHongKong);
  o.seed = 42;
  const CityMesh a = GenerateCity(o), b = GenerateCity(o);
  EXPECT_EQ(a.vertices_enu, b.vertices_enu);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.triangle_material, b.triangle_material);
  EXPECT_EQ(a.building_names, b.building_names);
  o.seed = 43;
  const CityMesh c = GenerateCity(o);
  EXPECT_NE(a.vertices_enu, c.vertices_enu);
}

// Values of the seed-1 Hong Kong city: a change of the draw order, of the transforms or of the
// platform's arithmetic that moves any centimetre shows here. If this fails on a new platform,
// the seed semantics of generator.h are broken there.
constexpr std::size_t kGoldenBuildings = 363, kGoldenStreets = 18;
constexpr double kGoldenHeight0 = 72.17, kGoldenEast0 = -299.0, kGoldenHeightLast = 79.18,
                 kGoldenStreet0 = 11.34;
TEST(Generator, GoldenCityOfSeedOne) {
  const CityLayout l = GenerateLayout(GeneratorPreset(CityPreset::kHongKong));
  ASSERT_EQ(l.buildings.size(), kGoldenBuildings);
  EXPECT_EQ(l.streets.size(), kGoldenStreets);
  EXPECT_DOUBLE_EQ(l.buildings[0].height_m, kGoldenHeight0);
  EXPECT_DOUBLE_EQ(l.buildings[0].min_east_m, kGoldenEast0);
  EXPECT_DOUBLE_EQ(l.buildings.back().height_m, kGoldenHeightLast);
  EXPECT_DOUBLE_EQ(l.streets[0].width_m, kGoldenStreet0);
}

// The street grid's gaps: every street width drawn in range, buildings off the streets by at
// least the setback, heights in range, and the city fills its area.
void CheckGrid(const GeneratorOptions& o, const CityLayout& l) {
  ASSERT_FALSE(l.buildings.empty());
  const double half = o.size_m / 2;
  for (const GeneratedStreet& s : l.streets) {
    const Range& r = s.north_south ? o.street_ns_width_m : o.street_ew_width_m;
    EXPECT_GE(s.width_m, r.min);
    EXPECT_LE(s.width_m, r.max);
    for (const GeneratedBuilding& b : l.buildings) {
      // The building's footprint stays clear of the street by the setback.
      const double lo = s.north_south ? b.min_east_m : b.min_north_m;
      const double hi = s.north_south ? b.max_east_m : b.max_north_m;
      const double clearance =
          std::max(lo - (s.center_m + s.width_m / 2), (s.center_m - s.width_m / 2) - hi);
      EXPECT_GE(clearance, o.setback_m - 0.011) << b.name;
    }
  }
  const auto through_origin = [&](bool ns) {
    for (const GeneratedStreet& s : l.streets) {
      if (s.north_south == ns && s.center_m == 0.0) return true;
    }
    return false;
  };
  EXPECT_TRUE(through_origin(true));
  EXPECT_TRUE(through_origin(false));
  Bounds all;
  for (const GeneratedBuilding& b : l.buildings) {
    EXPECT_GE(b.height_m, o.height_m.min) << b.name;
    EXPECT_LE(b.height_m, o.height_m.max) << b.name;
    EXPECT_EQ(std::round(b.height_m * 100) / 100, b.height_m) << b.name;  // centimetres
    all.Extend({b.min_east_m, b.min_north_m, 0});
    all.Extend({b.max_east_m, b.max_north_m, b.height_m});
  }
  EXPECT_GE(all.min_enu.x(), -half);
  EXPECT_LE(all.max_enu.x(), half);
  EXPECT_GT(all.Size().x(), 0.9 * o.size_m);
  EXPECT_GT(all.Size().y(), 0.9 * o.size_m);
}

TEST(Generator, HongKongPresetStatistics) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    GeneratorOptions o = GeneratorPreset(CityPreset::kHongKong);
    o.seed = seed;
    const CityLayout l = GenerateLayout(o);
    CheckGrid(o, l);
    // Dense: a few hundred towers on 600 m x 600 m, median near the 70 m of the distribution.
    EXPECT_GT(l.buildings.size(), 250u);
    std::vector<double> h;
    int glass = 0;
    for (const auto& b : l.buildings) {
      h.push_back(b.height_m);
      glass += b.facade == Material::kGlass;
    }
    std::nth_element(h.begin(), h.begin() + static_cast<long>(h.size() / 2), h.end());
    EXPECT_NEAR(h[h.size() / 2], 70.0, 8.0) << seed;
    EXPECT_NEAR(static_cast<double>(glass) / l.buildings.size(), 0.5, 0.1);
  }
}

TEST(Generator, ManhattanIsARegularGrid) {
  const GeneratorOptions o = GeneratorPreset(CityPreset::kManhattan);
  const CityLayout l = GenerateLayout(o);
  CheckGrid(o, l);
  for (const GeneratedStreet& s : l.streets) EXPECT_EQ(s.width_m, s.north_south ? 30.0 : 20.0);
  // Avenues every 250 + 30 m, streets every 80 + 20 m.
  for (const GeneratedStreet& s : l.streets) {
    const double pitch = s.north_south ? 280.0 : 100.0;
    EXPECT_NEAR(std::remainder(s.center_m, pitch), 0.0, 1e-9) << s.center_m;
  }
  double tallest = 0;
  for (const auto& b : l.buildings) tallest = std::max(tallest, b.height_m);
  EXPECT_GT(tallest, 150.0);
}

TEST(Generator, OpenSkyKeepsBuildingsFarAndLow) {
  const GeneratorOptions o = GeneratorPreset(CityPreset::kOpen);
  const CityLayout l = GenerateLayout(o);
  EXPECT_TRUE(l.streets.empty());
  ASSERT_EQ(l.buildings.size(), 6u);
  for (const auto& b : l.buildings) {
    const double ce = (b.min_east_m + b.max_east_m) / 2, cn = (b.min_north_m + b.max_north_m) / 2;
    EXPECT_GE(std::hypot(ce, cn), 150.0 - 0.01);
    EXPECT_LE(std::hypot(ce, cn), 280.0 + 0.01);
    EXPECT_LE(b.height_m, 10.0);
    // The highest elevation any of them reaches from the origin: below 5 degrees.
    const double nearest =
        std::hypot(std::max(0.0, std::abs(ce) - (b.max_east_m - b.min_east_m) / 2),
                   std::max(0.0, std::abs(cn) - (b.max_north_m - b.min_north_m) / 2));
    EXPECT_LT(std::atan2(b.height_m, nearest) * gnss::kRadToDeg, 5.0);
  }
}

TEST(Generator, MeshOfBoxesFacingOut) {
  const CityLayout l = GenerateLayout(GeneratorPreset(CityPreset::kHongKong));
  const CityMesh m = MeshFromLayout(l, GeneratorPreset(CityPreset::kHongKong).origin);
  EXPECT_EQ(m.Validate(), "");
  ASSERT_EQ(m.NumBuildings(), l.buildings.size());
  EXPECT_EQ(m.NumTriangles(), 12 * l.buildings.size());
  EXPECT_EQ(m.vertices_enu.size(), 8 * l.buildings.size());
  for (std::int32_t b = 0; b < 20; ++b) {
    EXPECT_EQ(testing::InwardFacingTriangles(m, b), 0);
    const auto& g = l.buildings[static_cast<std::size_t>(b)];
    EXPECT_NEAR(testing::UpFacingArea(m, b),
                (g.max_east_m - g.min_east_m) * (g.max_north_m - g.min_north_m),
                1e-9);
  }
  // Walls carry the facade material, roofs and floors concrete.
  const std::size_t glass_building = static_cast<std::size_t>(
      std::find_if(l.buildings.begin(),
                   l.buildings.end(),
                   [](const GeneratedBuilding& b) { return b.facade == Material::kGlass; }) -
      l.buildings.begin());
  for (std::size_t t = 12 * glass_building; t < 12 * glass_building + 12; ++t) {
    EXPECT_EQ(m.triangle_material[t],
              t - 12 * glass_building < 8 ? Material::kGlass : Material::kConcrete);
  }
}

// ---------------------------------------------------------------------------------------------
// The lod1-stress preset

double Overlap(double a0, double a1, double b0, double b1) {
  return std::max(0.0, std::min(a1, b1) - std::max(a0, b0));
}
double FootprintOverlap_m2(const GeneratedBuilding& a, const GeneratedBuilding& b) {
  return Overlap(a.min_east_m, a.max_east_m, b.min_east_m, b.max_east_m) *
         Overlap(a.min_north_m, a.max_north_m, b.min_north_m, b.max_north_m);
}
bool Inside(const GeneratedBuilding& in, const GeneratedBuilding& out) {
  return in.min_east_m >= out.min_east_m && in.max_east_m <= out.max_east_m &&
         in.min_north_m >= out.min_north_m && in.max_north_m <= out.max_north_m;
}

TEST(Generator, Lod1StressHasEveryStructure) {
  const GeneratorOptions o = GeneratorPreset(CityPreset::kLod1Stress);
  const CityLayout l = GenerateLayout(o);
  // Tens of structures, small enough for fast tests.
  EXPECT_GT(l.buildings.size(), 40u);
  EXPECT_LT(l.buildings.size(), 150u);
  std::map<Lod1Structure, int> structures;
  int flush = 0, inset = 0, straddling = 0, shared_walls = 0, overlaps = 0, yards = 0;
  for (std::size_t i = 0; i < l.buildings.size(); ++i) {
    const GeneratedBuilding& a = l.buildings[i];
    EXPECT_GT(a.height_m, 0.0) << a.name;
    EXPECT_LT(a.min_east_m, a.max_east_m);
    EXPECT_LT(a.min_north_m, a.max_north_m);
    const std::string base = a.name.substr(0, a.name.find('/'));
    const bool first_part = i == 0 || l.buildings[i - 1].name.substr(0, base.size()) != base;
    if (first_part) ++structures[a.structure];
    if (a.has_yard) {
      ++yards;
      EXPECT_GT(a.yard_min_east_m, a.min_east_m);
      EXPECT_LT(a.yard_max_east_m, a.max_east_m);
      EXPECT_GT(a.yard_min_north_m, a.min_north_m);
      EXPECT_LT(a.yard_max_north_m, a.max_north_m);
    }
    if (i + 1 == l.buildings.size() || a.name.find('/') == std::string::npos) continue;
    const GeneratedBuilding& b = l.buildings[i + 1];
    if (b.name.substr(0, base.size() + 1) != base + "/") continue;
    // a and b are the two prisms of one structure.
    switch (a.structure) {
      case Lod1Structure::kTieredTower:
        EXPECT_EQ(a.name, base + "/podium");
        EXPECT_GE(a.height_m, 5.0);
        EXPECT_LE(a.height_m, 10.0);
        EXPECT_GE(b.height_m, 200.0);
        EXPECT_GT(FootprintOverlap_m2(a, b), 0.0) << b.name;
        if (b.min_east_m == a.min_east_m && b.min_north_m == a.min_north_m) ++flush;
        if (Inside(b, a) && b.min_east_m > a.min_east_m) ++inset;
        if (b.max_north_m > a.max_north_m) ++straddling;
        break;
      case Lod1Structure::kTouchingBlocks:
      case Lod1Structure::kTallBesideLow:
        // The shared wall plane east = const, the south fronts in one plane.
        EXPECT_EQ(a.max_east_m, b.min_east_m) << b.name;
        EXPECT_EQ(a.min_north_m, b.min_north_m) << b.name;
        EXPECT_EQ(FootprintOverlap_m2(a, b), 0.0);
        ++shared_walls;
        if (a.structure == Lod1Structure::kTallBesideLow) {
          EXPECT_GE(a.height_m, 200.0);
          EXPECT_LE(b.height_m, 10.0);
        }
        break;
      case Lod1Structure::kOverlappingBlocks:
        EXPECT_GT(FootprintOverlap_m2(a, b), 1.0) << b.name;
        EXPECT_FALSE(Inside(a, b) || Inside(b, a));
        ++overlaps;
        break;
      default:
        ADD_FAILURE() << "two prisms in a one-prism structure: " << a.name;
    }
  }
  for (const Lod1Structure k : {Lod1Structure::kBox,
                                Lod1Structure::kTieredTower,
                                Lod1Structure::kTouchingBlocks,
                                Lod1Structure::kOverlappingBlocks,
                                Lod1Structure::kCourtyard,
                                Lod1Structure::kTallBesideLow}) {
    EXPECT_GE(structures[k], 2) << ToString(k);
  }
  std::printf("lod1-stress seed 1: %zu prisms, %zu streets;", l.buildings.size(), l.streets.size());
  for (const auto& [kind, count] : structures) {
    std::printf(" %s %d", std::string(ToString(kind)).c_str(), count);
  }
  std::printf("\n");
  EXPECT_GE(flush, 1);
  EXPECT_GE(inset, 1);
  EXPECT_GE(straddling, 1);
  EXPECT_GE(shared_walls, 4);
  EXPECT_GE(overlaps, 2);
  EXPECT_GE(yards, 2);
}

TEST(Generator, Lod1KeepsTheStreetGridAndIsDeterministic) {
  GeneratorOptions o = GeneratorPreset(CityPreset::kLod1Stress);
  const CityLayout a = GenerateLayout(o), b = GenerateLayout(o);
  ASSERT_EQ(a.buildings.size(), b.buildings.size());
  for (std::size_t i = 0; i < a.buildings.size(); ++i) {
    EXPECT_EQ(a.buildings[i].name, b.buildings[i].name);
    EXPECT_EQ(a.buildings[i].min_east_m, b.buildings[i].min_east_m);
    EXPECT_EQ(a.buildings[i].height_m, b.buildings[i].height_m);
  }
  // The same options without lod1: the same streets, one box per lot the structures stand on.
  o.lod1.enabled = false;
  const CityLayout plain = GenerateLayout(o);
  ASSERT_EQ(plain.streets.size(), a.streets.size());
  for (std::size_t i = 0; i < a.streets.size(); ++i) {
    EXPECT_EQ(plain.streets[i].center_m, a.streets[i].center_m);
    EXPECT_EQ(plain.streets[i].width_m, a.streets[i].width_m);
  }
  for (const GeneratedBuilding& s : a.buildings) {
    bool on_a_lot = false;
    for (const GeneratedBuilding& lot : plain.buildings) on_a_lot = on_a_lot || Inside(s, lot);
    EXPECT_TRUE(on_a_lot) << s.name;
  }
  o.lod1.enabled = true;
  o.seed = 2;
  EXPECT_NE(GenerateLayout(o).buildings[0].max_east_m + GenerateLayout(o).buildings[1].height_m,
            a.buildings[0].max_east_m + a.buildings[1].height_m);
  o.lod1.tower_height_m = {300.0, 200.0};
  EXPECT_EQ(o.Validate(),
            "GeneratorOptions::lod1.tower_height_m = [300, 200], min must be > 0 and <= max");
}

// Every prism of the stress city is a closed solid: each directed edge of a building's triangles
// is matched by its reverse in the same building, and its volume (divergence theorem: the sum
// of a . (b x c) / 6 over the outward-wound triangles) is the footprint (less the yard) times
// the height.
TEST(Generator, Lod1PrismsAreClosedSolids) {
  const GeneratorOptions o = GeneratorPreset(CityPreset::kLod1Stress);
  const CityLayout l = GenerateLayout(o);
  const CityMesh m = MeshFromLayout(l, o.origin);
  EXPECT_EQ(m.Validate(), "");
  ASSERT_EQ(m.NumBuildings(), l.buildings.size());
  std::vector<double> volume_m3(l.buildings.size(), 0.0);
  std::vector<std::map<std::pair<std::array<double, 3>, std::array<double, 3>>, int>> edges(
      l.buildings.size());
  const auto key = [](const Eigen::Vector3d& v) {
    return std::array<double, 3>{v.x(), v.y(), v.z()};
  };
  for (std::size_t t = 0; t < m.NumTriangles(); ++t) {
    const auto b = static_cast<std::size_t>(m.triangle_building[t]);
    const Eigen::Vector3d p[3] = {
        testing::Corner(m, t, 0), testing::Corner(m, t, 1), testing::Corner(m, t, 2)};
    volume_m3[b] += p[0].dot(p[1].cross(p[2])) / 6.0;
    for (int k = 0; k < 3; ++k) {
      ++edges[b][{key(p[k]), key(p[(k + 1) % 3])}];
      --edges[b][{key(p[(k + 1) % 3]), key(p[k])}];
    }
  }
  int rings = 0;
  for (std::size_t b = 0; b < l.buildings.size(); ++b) {
    const GeneratedBuilding& g = l.buildings[b];
    double area_m2 = (g.max_east_m - g.min_east_m) * (g.max_north_m - g.min_north_m);
    if (g.has_yard) {
      ++rings;
      area_m2 -=
          (g.yard_max_east_m - g.yard_min_east_m) * (g.yard_max_north_m - g.yard_min_north_m);
      EXPECT_EQ(testing::UpFacingArea(m, static_cast<std::int32_t>(b)) > area_m2 - 1e-6, true);
    }
    EXPECT_NEAR(volume_m3[b], area_m2 * g.height_m, 1e-6 * area_m2 * g.height_m) << g.name;
    for (const auto& [edge, count] : edges[b]) ASSERT_EQ(count, 0) << g.name;
  }
  EXPECT_GE(rings, 2);
}

TEST(Generator, OpenAreasClearTheirBuildingsAndLeaveTheRest) {
  GeneratorOptions o = GeneratorPreset(CityPreset::kHongKong);
  const CityLayout full = GenerateLayout(o);
  o.open_areas = {{60.0, -40.0, 50.0}, {-150.0, 120.0, 30.0}};
  const CityLayout cleared = GenerateLayout(o);
  // The distance from an area's centre to a footprint (0 inside it).
  const auto distance = [](const GeneratorOptions::OpenArea& a, const GeneratedBuilding& b) {
    const double de = std::max({b.min_east_m - a.east_m, 0.0, a.east_m - b.max_east_m});
    const double dn = std::max({b.min_north_m - a.north_m, 0.0, a.north_m - b.max_north_m});
    return std::hypot(de, dn);
  };
  std::size_t kept = 0, removed = 0;
  for (const GeneratedBuilding& b : full.buildings) {
    const bool in_area = distance(o.open_areas[0], b) < o.open_areas[0].radius_m ||
                         distance(o.open_areas[1], b) < o.open_areas[1].radius_m;
    // Every building outside the areas is still there, with the same footprint and height.
    bool found = false;
    for (const GeneratedBuilding& c : cleared.buildings) {
      found = found || (c.min_east_m == b.min_east_m && c.min_north_m == b.min_north_m &&
                        c.max_east_m == b.max_east_m && c.height_m == b.height_m);
    }
    EXPECT_EQ(found, !in_area) << b.name;
    (in_area ? removed : kept) += 1;
  }
  EXPECT_GT(removed, 5u);
  EXPECT_EQ(cleared.buildings.size(), kept);
  o.open_areas = {{0.0, 0.0, -1.0}};
  EXPECT_EQ(o.Validate(),
            "GeneratorOptions::open_areas[0].radius_m = -1, must be in (0, 1e5] with a finite "
            "centre");
  o.open_areas = {{0.0, 0.0, 10.0, -2.0}};
  EXPECT_EQ(o.Validate(), "GeneratorOptions::open_areas[0].max_height_m = -2, must be in [0, 1e4]");
}

// A low-rise district (max_height_m > 0) keeps its buildings but caps their heights; where it
// overlaps a park (max_height_m = 0) the park wins; the rest of the city is unchanged.
TEST(Generator, LowRiseAreasCapHeightsAndLeaveTheRest) {
  GeneratorOptions o = GeneratorPreset(CityPreset::kHongKong);
  const CityLayout full = GenerateLayout(o);
  const GeneratorOptions::OpenArea low{50.0, -50.0, 150.0, 15.0};
  const GeneratorOptions::OpenArea park{50.0, -50.0, 40.0, 0.0};
  o.open_areas = {low, park};
  const CityLayout capped = GenerateLayout(o);
  const auto within = [](const GeneratorOptions::OpenArea& a, const GeneratedBuilding& b) {
    const double de = std::max({b.min_east_m - a.east_m, 0.0, a.east_m - b.max_east_m});
    const double dn = std::max({b.min_north_m - a.north_m, 0.0, a.north_m - b.max_north_m});
    return std::hypot(de, dn) < a.radius_m;
  };
  std::size_t lowered = 0, in_park = 0;
  for (const GeneratedBuilding& b : full.buildings) {
    const GeneratedBuilding* match = nullptr;
    for (const GeneratedBuilding& c : capped.buildings) {
      if (c.min_east_m == b.min_east_m && c.min_north_m == b.min_north_m &&
          c.max_east_m == b.max_east_m && c.max_north_m == b.max_north_m) {
        match = &c;
      }
    }
    if (within(park, b)) {
      EXPECT_EQ(match, nullptr) << b.name;
      ++in_park;
      continue;
    }
    ASSERT_NE(match, nullptr) << b.name;
    const double expected_m = within(low, b) ? std::min(b.height_m, low.max_height_m) : b.height_m;
    EXPECT_EQ(match->height_m, expected_m) << b.name;
    EXPECT_EQ(match->facade, b.facade) << b.name;
    if (match->height_m < b.height_m) ++lowered;
  }
  EXPECT_GT(lowered, 20u);
  EXPECT_GT(in_park, 2u);
}

TEST(Generator, ValidateNamesTheMember) {
  GeneratorOptions o;
  o.street_ns_width_m = {20, 10};
  EXPECT_EQ(o.Validate(),
            "GeneratorOptions::street_ns_width_m = [20, 10], min must be > 0 and <= max");
  o = GeneratorOptions();
  o.size_m = std::nan("");
  EXPECT_EQ(o.Validate(), "GeneratorOptions::size_m = nan, must be in (0, 20000]");
  o = GeneratorOptions();
  o.setback_m = 20;
  EXPECT_EQ(o.Validate(), "GeneratorOptions::setback_m = 20, must be in [0, lot_size_m / 2)");
}

}  // namespace
}  // namespace canyon::citymodels
