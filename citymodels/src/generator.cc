#include "canyon/citymodels/generator.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <numbers>
#include <random>
#include <tuple>

#include "canyon/gnss/constants.h"
#include "text_util.h"

namespace canyon::citymodels {
namespace {

// Rounds to the centimetre (see the seed semantics in generator.h).
double Cm(double x) { return std::round(x * 100.0) / 100.0; }

class Draws {
 public:
  explicit Draws(std::uint64_t seed) : engine_(seed) {}
  std::uint64_t Raw() { return engine_(); }
  // [0, 1) from the top 53 bits.
  double Uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(const Range& r) { return r.min + (r.max - r.min) * Uniform01(); }
  // Box-Muller (G. E. P. Box and M. E. Muller, 1958): u1 in (0, 1], u2 in [0, 1).
  double Normal() {
    const double u1 = 1.0 - Uniform01();
    const double u2 = Uniform01();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::mt19937_64 engine_;
};

// A height from its own stream, so that every lot takes the same number of draws from the main
// one whatever the rejections.
double DrawHeight(const GeneratorOptions& o, std::uint64_t seed) {
  Draws d(seed);
  if (o.height_distribution == HeightDistribution::kUniform) return Cm(d.Uniform(o.height_m));
  for (int attempt = 0; attempt < 64; ++attempt) {
    const double h = o.height_median_m * std::exp(o.height_log_sigma * d.Normal());
    if (h >= o.height_m.min && h <= o.height_m.max) return Cm(h);
  }
  return Cm(std::clamp(o.height_median_m, o.height_m.min, o.height_m.max));
}

struct Interval {
  double begin = 0.0, end = 0.0;
};

struct AxisLayout {
  std::vector<Interval> blocks;                    // sorted
  std::vector<std::pair<double, double>> streets;  // centre, width
};

// Streets and blocks along one axis over [-half, half]: a street centred on 0, then blocks and
// streets alternating outwards, first towards +, then towards -.
AxisLayout LayAxis(double half, const Range& street, const Range& block, Draws& d) {
  AxisLayout a;
  const double w0 = Cm(d.Uniform(street));
  a.streets.emplace_back(0.0, w0);
  for (const double sign : {1.0, -1.0}) {
    double x = Cm(w0 / 2);  // distance from 0 of the next block's near edge
    while (x < half) {
      const double b = Cm(d.Uniform(block));
      const double far = std::min(Cm(x + b), half);
      a.blocks.push_back(sign > 0 ? Interval{x, far} : Interval{-far, -x});
      x = Cm(x + b);
      if (x >= half) break;
      const double w = Cm(d.Uniform(street));
      a.streets.emplace_back(sign * Cm(x + w / 2), w);
      x = Cm(x + w);
    }
  }
  std::sort(a.blocks.begin(), a.blocks.end(), [](const Interval& p, const Interval& q) {
    return p.begin < q.begin;
  });
  return a;
}

std::string Name(std::size_t index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "b%04zu", index);
  return buf;
}

std::string CheckRange(const char* name, const Range& r, bool allow_zero) {
  const bool ok = (allow_zero ? r.min >= 0 : r.min > 0) && r.min <= r.max && std::isfinite(r.max);
  if (ok) return "";
  return std::string("GeneratorOptions::") + name + " = [" + text::FormatDouble(r.min) + ", " +
         text::FormatDouble(r.max) + "], min must be " + (allow_zero ? ">= 0" : "> 0") +
         " and <= max";
}

}  // namespace

std::string_view ToString(CityPreset preset) {
  switch (preset) {
    case CityPreset::kHongKong:
      return "hongkong";
    case CityPreset::kManhattan:
      return "manhattan";
    case CityPreset::kOpen:
      return "open";
    case CityPreset::kLod1Stress:
      return "lod1-stress";
  }
  return "hongkong";
}

std::optional<CityPreset> CityPresetFromString(std::string_view name) {
  for (CityPreset p : kAllCityPresets) {
    if (name == ToString(p)) return p;
  }
  return std::nullopt;
}

std::string CityPresetNames() {
  std::string names;
  for (std::size_t i = 0; i < std::size(kAllCityPresets); ++i) {
    if (i > 0) names += i + 1 == std::size(kAllCityPresets) ? " or " : ", ";
    names += ToString(kAllCityPresets[i]);
  }
  return names;
}

std::string_view ToString(Lod1Structure kind) {
  switch (kind) {
    case Lod1Structure::kBox:
      return "box";
    case Lod1Structure::kTieredTower:
      return "tiered-tower";
    case Lod1Structure::kTouchingBlocks:
      return "touching-blocks";
    case Lod1Structure::kOverlappingBlocks:
      return "overlapping-blocks";
    case Lod1Structure::kCourtyard:
      return "courtyard";
    case Lod1Structure::kTallBesideLow:
      return "tall-beside-low";
  }
  return "box";
}

std::string GeneratorOptions::Validate() const {
  const auto fmt = [](double v) { return text::FormatDouble(v); };
  if (!(std::abs(origin.lat_rad) <= std::numbers::pi / 2) ||
      !(std::abs(origin.lon_rad) <= std::numbers::pi) || !std::isfinite(origin.height_m)) {
    return "GeneratorOptions::origin is not a latitude in [-pi/2, pi/2], a longitude in "
           "[-pi, pi] and a finite height";
  }
  if (!(size_m > 0 && size_m <= 20000)) {
    return "GeneratorOptions::size_m = " + fmt(size_m) + ", must be in (0, 20000]";
  }
  for (const auto& [name, range, zero] :
       {std::tuple{"street_ns_width_m", street_ns_width_m, false},
        std::tuple{"street_ew_width_m", street_ew_width_m, false},
        std::tuple{"block_east_m", block_east_m, false},
        std::tuple{"block_north_m", block_north_m, false},
        std::tuple{"height_m", height_m, false},
        std::tuple{"scattered_distance_m", scattered_distance_m, true},
        std::tuple{"scattered_footprint_m", scattered_footprint_m, false},
        std::tuple{"lod1.podium_height_m", lod1.podium_height_m, false},
        std::tuple{"lod1.tower_height_m", lod1.tower_height_m, false},
        std::tuple{"lod1.block_height_m", lod1.block_height_m, false},
        std::tuple{"lod1.courtyard_wing_m", lod1.courtyard_wing_m, false}}) {
    if (std::string e = CheckRange(name, range, zero); !e.empty()) return e;
  }
  if (!(lot_size_m > 0))
    return "GeneratorOptions::lot_size_m = " + fmt(lot_size_m) + ", must be > 0";
  if (!(setback_m >= 0 && setback_m < lot_size_m / 2)) {
    return "GeneratorOptions::setback_m = " + fmt(setback_m) + ", must be in [0, lot_size_m / 2)";
  }
  if (!(min_lot_m >= 0))
    return "GeneratorOptions::min_lot_m = " + fmt(min_lot_m) + ", must be >= 0";
  if (!(empty_lot_fraction >= 0 && empty_lot_fraction <= 1)) {
    return "GeneratorOptions::empty_lot_fraction = " + fmt(empty_lot_fraction) +
           ", must be in [0, 1]";
  }
  if (!(glass_fraction >= 0 && glass_fraction <= 1)) {
    return "GeneratorOptions::glass_fraction = " + fmt(glass_fraction) + ", must be in [0, 1]";
  }
  if (height_distribution == HeightDistribution::kLogNormal &&
      (!(height_median_m > 0) || !(height_log_sigma >= 0 && height_log_sigma < 10))) {
    return "GeneratorOptions::height_median_m = " + fmt(height_median_m) +
           ", height_log_sigma = " + fmt(height_log_sigma) + ", must be > 0 and in [0, 10)";
  }
  for (std::size_t i = 0; i < open_areas.size(); ++i) {
    const OpenArea& a = open_areas[i];
    if (!(std::isfinite(a.east_m) && std::isfinite(a.north_m) && a.radius_m > 0 &&
          a.radius_m <= 1.0e5)) {
      return "GeneratorOptions::open_areas[" + std::to_string(i) + "].radius_m = " +
             fmt(a.radius_m) + ", must be in (0, 1e5] with a finite centre";
    }
    if (!(a.max_height_m >= 0 && a.max_height_m <= 1.0e4)) {
      return "GeneratorOptions::open_areas[" + std::to_string(i) + "].max_height_m = " +
             fmt(a.max_height_m) + ", must be in [0, 1e4]";
    }
  }
  if (!(scattered_buildings >= 0 && scattered_buildings <= 10000)) {
    return "GeneratorOptions::scattered_buildings = " + std::to_string(scattered_buildings) +
           ", must be in [0, 10000]";
  }
  return "";
}

GeneratorOptions GeneratorPreset(CityPreset preset) {
  constexpr double kDeg = gnss::kDegToRad;
  GeneratorOptions o;
  // Tsim Sha Tsui, the origin of the PolyU TST model (tst_enu.obj).
  o.origin = gnss::Geodetic{22.2998 * kDeg, 114.1782 * kDeg, 0.0};
  switch (preset) {
    case CityPreset::kHongKong:
      break;  // the defaults of GeneratorOptions
    case CityPreset::kManhattan:
      o.origin = gnss::Geodetic{40.7580 * kDeg, -73.9855 * kDeg, 0.0};  // Times Square
      o.size_m = 800.0;
      o.street_ns_width_m = {30.0, 30.0};  // avenues
      o.street_ew_width_m = {20.0, 20.0};  // streets
      o.block_east_m = {250.0, 250.0};
      o.block_north_m = {80.0, 80.0};
      o.lot_size_m = 25.0;
      o.setback_m = 0.5;
      o.empty_lot_fraction = 0.03;
      o.height_m = {20.0, 250.0};
      o.height_median_m = 60.0;
      o.height_log_sigma = 0.6;
      o.glass_fraction = 0.4;
      break;
    case CityPreset::kOpen:
      o.street_grid = false;
      o.scattered_buildings = 6;
      o.scattered_distance_m = {150.0, 280.0};
      o.scattered_footprint_m = {8.0, 20.0};
      o.height_distribution = HeightDistribution::kUniform;
      o.height_m = {3.0, 10.0};
      o.glass_fraction = 0.0;
      break;
    case CityPreset::kLod1Stress:
      // 4 x 4 blocks of 2-6 lots: about 50 lots, 80 prisms (docs/citymodels.md).
      o.size_m = 200.0;
      o.block_east_m = {40.0, 70.0};
      o.block_north_m = {40.0, 70.0};
      o.lot_size_m = 30.0;
      o.height_m = {10.0, 120.0};
      o.height_median_m = 40.0;
      o.height_log_sigma = 0.5;
      o.lod1.enabled = true;
      break;
  }
  return o;
}

namespace {

// The height cap of the open areas the rectangle comes within the radius of: 0 = no building
// there, infinity = no area.
double AreaHeightCap(const GeneratorOptions& o, double min_e, double max_e, double min_n,
                     double max_n) {
  double cap_m = std::numeric_limits<double>::infinity();
  for (const GeneratorOptions::OpenArea& a : o.open_areas) {
    const double de = std::max({min_e - a.east_m, 0.0, a.east_m - max_e});
    const double dn = std::max({min_n - a.north_m, 0.0, a.north_m - max_n});
    if (de * de + dn * dn < a.radius_m * a.radius_m) cap_m = std::min(cap_m, a.max_height_m);
  }
  return cap_m;
}

// The prisms of one LoD1 structure on a footprint (the lot less its setback), from the lot's
// own stream; names "<name>/<part>". Every length is rounded to the centimetre.
// `round` counts the passes through the cycle of kinds (it picks the tiered tower's variant).
void AddLod1Structure(const GeneratorOptions& o,
                      Lod1Structure kind,
                      std::size_t round,
                      const GeneratedBuilding& lot,
                      std::uint64_t seed,
                      std::vector<GeneratedBuilding>& out) {
  Draws d(seed);
  const double e0 = lot.min_east_m, e1 = lot.max_east_m, n0 = lot.min_north_m, n1 = lot.max_north_m;
  const double w = e1 - e0, depth = n1 - n0;
  const auto part = [&](const char* suffix,
                        double min_e,
                        double min_n,
                        double max_e,
                        double max_n,
                        double height_m) {
    GeneratedBuilding b = lot;
    b.name = lot.name + "/" + suffix;
    b.min_east_m = Cm(min_e);
    b.min_north_m = Cm(min_n);
    b.max_east_m = Cm(max_e);
    b.max_north_m = Cm(max_n);
    b.height_m = Cm(height_m);
    b.structure = kind;
    out.push_back(b);
    return out.size() - 1;
  };
  const Lod1StructureOptions& s = o.lod1;
  switch (kind) {
    case Lod1Structure::kBox:
      out.push_back(lot);
      return;
    case Lod1Structure::kTieredTower: {
      const std::size_t variant = round % 3;
      const double fw = d.Uniform({0.4, 0.7}), fd = d.Uniform({0.4, 0.7});
      const double podium_m = d.Uniform(s.podium_height_m), tower_m = d.Uniform(s.tower_height_m);
      const double inset_e = d.Uniform({0.1, 0.25}) * w, inset_n = d.Uniform({0.1, 0.25}) * depth;
      if (variant == 0) {  // flush: the tower's west and south walls in the podium's planes
        part("podium", e0, n0, e1, n1, podium_m);
        part("tower", e0, n0, e0 + fw * w, n0 + fd * depth, tower_m);
      } else if (variant == 1) {  // inset: the tower's footprint inside the podium's
        part("podium", e0, n0, e1, n1, podium_m);
        part("tower",
             e0 + inset_e,
             n0 + inset_n,
             std::min(e0 + inset_e + fw * w, e1 - inset_e),
             std::min(n0 + inset_n + fd * depth, n1 - inset_n),
             tower_m);
      } else {  // straddling: the podium covers the south part, the tower crosses its north wall
        const double podium_north = n0 + 0.6 * depth;
        part("podium", e0, n0, e1, podium_north, podium_m);
        part("tower", e0 + inset_e, n0 + 0.3 * depth, e1 - inset_e, n1, tower_m);
      }
      return;
    }
    case Lod1Structure::kTouchingBlocks: {
      const double split = e0 + d.Uniform({0.35, 0.65}) * w;
      const double b_depth = d.Uniform({0.5, 0.9}) * depth;
      const double ha = d.Uniform(s.block_height_m), hb = d.Uniform(s.block_height_m);
      part("a", e0, n0, split, n1, ha);
      part("b", split, n0, e1, n0 + b_depth, hb);
      return;
    }
    case Lod1Structure::kOverlappingBlocks: {
      const double ae = d.Uniform({0.55, 0.7}), an = d.Uniform({0.55, 0.7});
      const double be = d.Uniform({0.3, 0.45}), bn = d.Uniform({0.3, 0.45});
      const double ha = d.Uniform(s.block_height_m), hb = d.Uniform(s.block_height_m);
      part("a", e0, n0, e0 + ae * w, n0 + an * depth, ha);
      part("b", e0 + be * w, n0 + bn * depth, e1, n1, hb);
      return;
    }
    case Lod1Structure::kCourtyard: {
      const double wing_m = std::min(d.Uniform(s.courtyard_wing_m), 0.3 * std::min(w, depth));
      const double h = d.Uniform(s.block_height_m);
      GeneratedBuilding& ring = out[part("ring", e0, n0, e1, n1, h)];
      ring.has_yard = true;
      ring.yard_min_east_m = Cm(e0 + wing_m);
      ring.yard_min_north_m = Cm(n0 + wing_m);
      ring.yard_max_east_m = Cm(e1 - wing_m);
      ring.yard_max_north_m = Cm(n1 - wing_m);
      return;
    }
    case Lod1Structure::kTallBesideLow: {
      const double split = e0 + d.Uniform({0.35, 0.55}) * w;
      const double low_depth = d.Uniform({0.6, 1.0}) * depth;
      const double tower_m = d.Uniform(s.tower_height_m), low_m = d.Uniform(s.podium_height_m);
      part("tower", e0, n0, split, n1, tower_m);
      part("low", split, n0, e1, n0 + low_depth, low_m);
      return;
    }
  }
}

constexpr Lod1Structure kLod1Cycle[] = {Lod1Structure::kTieredTower,
                                        Lod1Structure::kTouchingBlocks,
                                        Lod1Structure::kOverlappingBlocks,
                                        Lod1Structure::kCourtyard,
                                        Lod1Structure::kTallBesideLow,
                                        Lod1Structure::kBox};

}  // namespace

CityLayout GenerateLayout(const GeneratorOptions& o) {
  assert(o.Validate().empty());
  CityLayout layout;
  Draws d(o.seed);
  const double half = o.size_m / 2;
  if (o.street_grid) {
    const AxisLayout east = LayAxis(half, o.street_ns_width_m, o.block_east_m, d);
    const AxisLayout north = LayAxis(half, o.street_ew_width_m, o.block_north_m, d);
    for (const auto& [c, w] : east.streets) layout.streets.push_back({true, c, w});
    for (const auto& [c, w] : north.streets) layout.streets.push_back({false, c, w});
    // Lots of the blocks, rows south to north, west to east within a row.
    struct Lot {
      Interval e, n;
    };
    std::vector<Lot> lots;
    for (const Interval& row : north.blocks) {
      const int ny =
          std::max(1, static_cast<int>(std::lround((row.end - row.begin) / o.lot_size_m)));
      for (int j = 0; j < ny; ++j) {
        const Interval n{Cm(row.begin + (row.end - row.begin) * j / ny),
                         Cm(row.begin + (row.end - row.begin) * (j + 1) / ny)};
        for (const Interval& col : east.blocks) {
          const int nx =
              std::max(1, static_cast<int>(std::lround((col.end - col.begin) / o.lot_size_m)));
          for (int i = 0; i < nx; ++i) {
            const Interval e{Cm(col.begin + (col.end - col.begin) * i / nx),
                             Cm(col.begin + (col.end - col.begin) * (i + 1) / nx)};
            lots.push_back({e, n});
          }
        }
      }
    }
    std::size_t num_structures = 0;
    for (const Lot& lot : lots) {
      const double u_empty = d.Uniform01();
      const std::uint64_t height_seed = d.Raw();
      const double u_facade = d.Uniform01();
      // The seed of the lot's LoD1 structure (a spare draw without lod1, so that using it does
      // not shift the lots after it).
      const std::uint64_t structure_seed = d.Raw();
      const bool small =
          lot.e.end - lot.e.begin < o.min_lot_m || lot.n.end - lot.n.begin < o.min_lot_m;
      if (u_empty < o.empty_lot_fraction || small) continue;
      GeneratedBuilding b;
      b.min_east_m = Cm(lot.e.begin + o.setback_m);
      b.max_east_m = Cm(lot.e.end - o.setback_m);
      b.min_north_m = Cm(lot.n.begin + o.setback_m);
      b.max_north_m = Cm(lot.n.end - o.setback_m);
      if (!(b.max_east_m - b.min_east_m >= 1.0 && b.max_north_m - b.min_north_m >= 1.0)) continue;
      const double cap_m = AreaHeightCap(o, b.min_east_m, b.max_east_m, b.min_north_m, b.max_north_m);
      if (cap_m <= 0) continue;
      b.height_m = std::min(DrawHeight(o, height_seed), cap_m);
      b.facade = u_facade < o.glass_fraction ? Material::kGlass : Material::kConcrete;
      if (!o.lod1.enabled) {
        b.name = Name(layout.buildings.size() + 1);
        layout.buildings.push_back(std::move(b));
        continue;
      }
      // Structures are numbered by lot, their prisms named after the structure. The open
      // areas' cap applies to every prism.
      b.name = Name(++num_structures);
      const std::size_t first = layout.buildings.size();
      const std::size_t cycle = std::size(kLod1Cycle);
      AddLod1Structure(o,
                       kLod1Cycle[(num_structures - 1) % cycle],
                       (num_structures - 1) / cycle,
                       b,
                       structure_seed,
                       layout.buildings);
      for (std::size_t k = first; k < layout.buildings.size(); ++k) {
        layout.buildings[k].height_m = std::min(layout.buildings[k].height_m, cap_m);
      }
    }
  }
  for (int k = 0; k < o.scattered_buildings; ++k) {
    const double azimuth_rad = 2.0 * std::numbers::pi * d.Uniform01();
    const double distance_m = d.Uniform(o.scattered_distance_m);
    const double side_m = Cm(d.Uniform(o.scattered_footprint_m));
    const std::uint64_t height_seed = d.Raw();
    const double ce = Cm(distance_m * std::sin(azimuth_rad));
    const double cn = Cm(distance_m * std::cos(azimuth_rad));
    GeneratedBuilding b;
    b.min_east_m = Cm(ce - side_m / 2);
    b.max_east_m = Cm(ce + side_m / 2);
    b.min_north_m = Cm(cn - side_m / 2);
    b.max_north_m = Cm(cn + side_m / 2);
    const double cap_m = AreaHeightCap(o, b.min_east_m, b.max_east_m, b.min_north_m, b.max_north_m);
    if (cap_m <= 0) continue;
    b.height_m = std::min(DrawHeight(o, height_seed), cap_m);
    b.facade = Material::kConcrete;
    b.name = Name(layout.buildings.size() + 1);
    layout.buildings.push_back(std::move(b));
  }
  return layout;
}

namespace {

// A courtyard building: the outer ring 0..3 (ground) and 4..7 (roof), the yard's ring 8..11 and
// 12..15, each counter-clockwise seen from above from the south-west corner. Outer walls face
// out, the yard's walls face the yard, and the roof and floor are four trapezoids each.
void AddRing(const GeneratedBuilding& b, std::int32_t id, CityMesh& mesh) {
  const int base = static_cast<int>(mesh.vertices_enu.size());
  const double oe[4] = {b.min_east_m, b.max_east_m, b.max_east_m, b.min_east_m};
  const double on[4] = {b.min_north_m, b.min_north_m, b.max_north_m, b.max_north_m};
  const double ie[4] = {b.yard_min_east_m, b.yard_max_east_m, b.yard_max_east_m, b.yard_min_east_m};
  const double in[4] = {
      b.yard_min_north_m, b.yard_min_north_m, b.yard_max_north_m, b.yard_max_north_m};
  for (const auto* ring : {&oe, &ie}) {
    const double* n = ring == &oe ? on : in;
    for (const double up : {0.0, b.height_m}) {
      for (int k = 0; k < 4; ++k) mesh.vertices_enu.emplace_back((*ring)[k], n[k], up);
    }
  }
  const auto add = [&](int a, int c, int d, Material m) {
    mesh.triangles.emplace_back(base + a, base + c, base + d);
    mesh.triangle_building.push_back(id);
    mesh.triangle_material.push_back(m);
  };
  for (int k = 0; k < 4; ++k) {
    const int j = (k + 1) % 4;
    add(k, j, 4 + j, b.facade);  // outer wall, out of the counter-clockwise outline
    add(k, 4 + j, 4 + k, b.facade);
    add(8 + j, 8 + k, 12 + k, b.facade);  // the yard's wall, reversed: into the yard
    add(8 + j, 12 + k, 12 + j, b.facade);
    add(4 + k, 4 + j, 12 + j, Material::kConcrete);  // roof trapezoid, up
    add(4 + k, 12 + j, 12 + k, Material::kConcrete);
    add(k, 8 + j, j, Material::kConcrete);  // floor trapezoid, down
    add(k, 8 + k, 8 + j, Material::kConcrete);
  }
}

}  // namespace

CityMesh MeshFromLayout(const CityLayout& layout, const gnss::Geodetic& origin) {
  CityMesh mesh;
  mesh.origin = origin;
  mesh.vertices_enu.reserve(layout.buildings.size() * 8);
  mesh.triangles.reserve(layout.buildings.size() * 12);
  for (const GeneratedBuilding& b : layout.buildings) {
    const std::int32_t id = mesh.AddBuilding(b.name);
    if (b.has_yard) {
      AddRing(b, id, mesh);
      continue;
    }
    const int base = static_cast<int>(mesh.vertices_enu.size());
    // Corners counter-clockwise seen from above: 0..3 on the ground, 4..7 on the roof.
    const double e[4] = {b.min_east_m, b.max_east_m, b.max_east_m, b.min_east_m};
    const double n[4] = {b.min_north_m, b.min_north_m, b.max_north_m, b.max_north_m};
    for (const double up : {0.0, b.height_m}) {
      for (int k = 0; k < 4; ++k) mesh.vertices_enu.emplace_back(e[k], n[k], up);
    }
    const auto add = [&](int a, int c, int d, Material m) {
      mesh.triangles.emplace_back(base + a, base + c, base + d);
      mesh.triangle_building.push_back(id);
      mesh.triangle_material.push_back(m);
    };
    for (int k = 0; k < 4; ++k) {
      const int j = (k + 1) % 4;
      add(k, j, 4 + j, b.facade);  // (b - a) x up points out of a counter-clockwise outline
      add(k, 4 + j, 4 + k, b.facade);
    }
    add(4, 5, 6, Material::kConcrete);  // roof, up
    add(4, 6, 7, Material::kConcrete);
    add(0, 2, 1, Material::kConcrete);  // floor, down
    add(0, 3, 2, Material::kConcrete);
  }
  return mesh;
}

CityMesh GenerateCity(const GeneratorOptions& options) {
  return MeshFromLayout(GenerateLayout(options), options.origin);
}

}  // namespace canyon::citymodels
