#include "canyon/citymodels/generator.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"
#include "mesh_checks.h"

namespace canyon::citymodels {
namespace {

TEST(Generator, PresetNames) {
  for (CityPreset p : {CityPreset::kHongKong, CityPreset::kManhattan, CityPreset::kOpen}) {
    EXPECT_EQ(CityPresetFromString(ToString(p)), p);
    EXPECT_EQ(GeneratorPreset(p).Validate(), "");
  }
  EXPECT_EQ(CityPresetFromString("tokyo"), std::nullopt);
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
