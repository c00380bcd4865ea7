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
};
std::string_view ToString(CityPreset preset);  // "hongkong", "manhattan", "open"
std::optional<CityPreset> CityPresetFromString(std::string_view name);

// A closed interval [min, max] to draw from uniformly (min == max: that value).
struct Range {
  double min = 0.0;
  double max = 0.0;
};

enum class HeightDistribution {
  kUniform,    // uniform in height_m
  kLogNormal,  // exp(N(log(height_median_m), height_log_sigma^2)), redrawn until in height_m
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

// A generated building: an axis-aligned box in ENU, from the ground (up = 0) to height_m.
struct GeneratedBuilding {
  std::string name;
  double min_east_m = 0.0, min_north_m = 0.0, max_east_m = 0.0, max_north_m = 0.0;
  double height_m = 0.0;
  Material facade = Material::kConcrete;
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
// the facade material, roof and floor concrete).
CityMesh MeshFromLayout(const CityLayout& layout, const gnss::Geodetic& origin);
// MeshFromLayout(GenerateLayout(options), options.origin).
CityMesh GenerateCity(const GeneratorOptions& options);

}  // namespace canyon::citymodels
