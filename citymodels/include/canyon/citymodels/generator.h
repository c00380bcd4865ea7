// Procedural cities for tests and demos: a street grid of rectangular blocks split into lots,
// one box-shaped building per lot, heights drawn from a seeded distribution.
//
// Seed semantics: a city is a pure function of its GeneratorOptions. One std::mt19937_64 (whose
// output sequence the C++ standard fixes) seeded with `seed` is drawn in a fixed order: the
// width of the north-south street through the origin, the blocks and streets east of it, then
// west; the same for the east-west streets, northwards then southwards; then per lot, in rows
// from south to north and west to east within a row, exactly four draws (empty lot?, the seed of
// the lot's height stream, facade, a spare); then four per scattered building. Uniform variates use
// the top 53 bits of a draw; normal variates come from canyon's own Box-Muller transform (not
// std::normal_distribution, whose algorithm is implementation-defined). Every length is rounded
// to the centimetre, which absorbs last-bit differences between math libraries, so the same
// options give the same city on any machine.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "canyon/citymodels/city_mesh.h"
#include "canyon/gnss/frames.h"

namespace canyon::citymodels {

enum class CityPreset {
  kHongKong,   // narrow streets (10-20 m), small blocks, dense 40-150 m towers
  kManhattan,  // regular grid: 30 m avenues, 20 m streets, 250 x 80 m blocks, 20-250 m
  kOpen,       // no street grid; a few low buildings far from the origin
  // A small (200 m) street grid whose lots hold the structures of real LoD1 exports
  // (GeneratorOptions::lod1): tiers of one building as overlapping prisms, touching blocks with
  // coplanar shared walls, overlapping blocks, courtyards, 200+ m towers beside 5-10 m podiums.
  kLod1Stress,
};
// "hongkong", "manhattan", "open", "lod1-stress"
std::string_view ToString(CityPreset preset);
std::optional<CityPreset> CityPresetFromString(std::string_view name);
// "hongkong, manhattan, open or lod1-stress", for messages.
std::string CityPresetNames();
// Every preset, in the order of the enum.
inline constexpr CityPreset kAllCityPresets[] = {
    CityPreset::kHongKong, CityPreset::kManhattan, CityPreset::kOpen, CityPreset::kLod1Stress};

// A closed interval [min, max] to draw from uniformly (min == max: that value).
struct Range {
  double min = 0.0;
  double max = 0.0;
};

enum class HeightDistribution {
  kUniform,    // uniform in height_m
  kLogNormal,  // exp(N(log(height_median_m), height_log_sigma^2)), redrawn until in height_m
};

// What a lot of the street grid holds when GeneratorOptions::lod1 is enabled: the structures
// that real LoD1 exports are made of, each one or two closed prisms (docs/citymodels.md,
// "Stress cities"). Lots take the kinds in this order, cycling, so every city of a few lots has
// each of them.
enum class Lod1Structure {
  kBox,                // one box, its height from GeneratorOptions::height_m as without lod1
  kTieredTower,        // a podium over the whole lot and a tower prism that overlaps it, both
                       // from the ground: flush with the podium's south-west corner (two wall
                       // planes shared), inset in it, or straddling its north wall (the three
                       // in turn)
  kTouchingBlocks,     // two boxes side by side: a shared wall plane, coplanar south fronts
  kOverlappingBlocks,  // two boxes whose footprints overlap at a corner
  kCourtyard,          // a ring building around an open yard
  kTallBesideLow,      // a tower_height_m tower touching a podium_height_m podium, fronts coplanar
};
std::string_view ToString(Lod1Structure kind);  // "box", "tiered-tower", ...

struct Lod1StructureOptions {
  bool enabled = false;
  Range podium_height_m{5.0, 10.0};
  Range tower_height_m{200.0, 260.0};
  Range block_height_m{15.0, 60.0};  // touching, overlapping and courtyard blocks
  Range courtyard_wing_m{6.0, 9.0};  // depth of a courtyard ring's wings (at most 30 % of the lot)
};

struct GeneratorOptions {
  gnss::Geodetic origin;  // the ENU origin: the centre of the city, on a street crossing
  std::uint64_t seed = 1;
  double size_m = 600.0;  // side of the square area, centred on the origin

  // The street grid. A north-south street runs through the origin, and an east-west one; then
  // blocks and streets alternate outwards until the edge of the area (the last blocks are cut
  // there). Widths are drawn per street, block sizes per column (east extent) and per row
  // (north extent).
  bool street_grid = true;
  Range street_ns_width_m{10.0, 20.0};  // streets running north-south
  Range street_ew_width_m{10.0, 20.0};  // streets running east-west
  Range block_east_m{40.0, 80.0};
  Range block_north_m{40.0, 80.0};
  // Blocks are split into a grid of lots of about this side; each building stands on its lot
  // set back by setback_m on every side (so neighbours are 2 * setback_m apart).
  double lot_size_m = 25.0;
  double setback_m = 1.0;
  double empty_lot_fraction = 0.05;  // lots left empty (plazas)
  double min_lot_m = 6.0;            // lots cut smaller than this at the area's edge stay empty

  HeightDistribution height_distribution = HeightDistribution::kLogNormal;
  Range height_m{40.0, 150.0};
  double height_median_m = 70.0;
  double height_log_sigma = 0.45;

  // Fraction of buildings with glass facades (the others concrete); roofs are concrete.
  double glass_fraction = 0.5;

  // LoD1 structures on the lots instead of one box each. Every lot still takes its four draws
  // from the main stream (the fourth, spare before, seeds the lot's structure stream), so the
  // street grid and the empty lots are those of the same options without lod1.
  Lod1StructureOptions lod1;

  // Open areas (parks, plazas, a waterfront) and low-rise districts: every lot and scattered
  // building whose footprint comes within radius_m of the centre is left out (max_height_m =
  // 0) or kept no taller than max_height_m (a low-rise district). Where areas overlap the
  // lowest cap wins. The random draws of every lot are made all the same, so the rest of the
  // city does not change when an area is added.
  struct OpenArea {
    double east_m = 0.0;  // centre, ENU metres from the origin
    double north_m = 0.0;
    double radius_m = 0.0;
    double max_height_m = 0.0;  // 0: no buildings; > 0: buildings capped at this height
  };
  std::vector<OpenArea> open_areas;

  // Buildings placed on a ring around the origin, outside any street grid (the "open" preset).
  int scattered_buildings = 0;
  Range scattered_distance_m{150.0, 280.0};  // from the origin to the footprint centre
  Range scattered_footprint_m{8.0, 20.0};    // side of the square footprint

  // "" or the first invalid member, e.g. "GeneratorOptions::street_ns_width_m = [20, 10], min
  // must be > 0 and <= max".
  std::string Validate() const;
};

// The preset's options (with the preset's default origin: Tsim Sha Tsui for hongkong and open,
// Times Square for manhattan); change the seed, size or origin afterwards.
GeneratorOptions GeneratorPreset(CityPreset preset);

// A generated building: an axis-aligned box in ENU, from the ground (up = 0) to height_m, or,
// with a yard, a rectangular ring around the yard (a courtyard building).
struct GeneratedBuilding {
  std::string name;  // "b0012"; the prisms of a LoD1 structure "b0012/podium", "b0012/tower", ...
  double min_east_m = 0.0, min_north_m = 0.0, max_east_m = 0.0, max_north_m = 0.0;
  double height_m = 0.0;
  Material facade = Material::kConcrete;
  Lod1Structure structure = Lod1Structure::kBox;  // of the structure the prism belongs to
  // The open yard, strictly inside the footprint, when has_yard.
  bool has_yard = false;
  double yard_min_east_m = 0.0, yard_min_north_m = 0.0, yard_max_east_m = 0.0,
         yard_max_north_m = 0.0;
};

// A street of the grid: its centre line and width.
struct GeneratedStreet {
  bool north_south = true;  // runs north-south (centre at east = center_m), else east-west
  double center_m = 0.0;
  double width_m = 0.0;
};

struct CityLayout {
  std::vector<GeneratedStreet> streets;
  std::vector<GeneratedBuilding> buildings;
};

// The layout alone (asserts that options.Validate() is "").
CityLayout GenerateLayout(const GeneratorOptions& options);
// Boxes of a layout as a mesh: per building 8 vertices and 12 triangles (walls facing out with
// the facade material, roof and floor concrete); a ring 16 vertices and 32 triangles (the yard's
// walls facing the yard). Every prism is a closed, consistently wound solid of its own.
CityMesh MeshFromLayout(const CityLayout& layout, const gnss::Geodetic& origin);
// MeshFromLayout(GenerateLayout(options), options.origin).
CityMesh GenerateCity(const GeneratorOptions& options);

}  // namespace canyon::citymodels
