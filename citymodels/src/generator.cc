#include "canyon/citymodels/generator.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <tuple>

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
  }
  return "hongkong";
}

std::optional<CityPreset> CityPresetFromString(std::string_view name) {
  for (CityPreset p : {CityPreset::kHongKong, CityPreset::kManhattan, CityPreset::kOpen}) {
    if (name == ToString(p)) return p;
  }
  return std::nullopt;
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
        std::tuple{"scattered_footprint_m", scattered_footprint_m, false}}) {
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
  constexpr double kDeg = std::numbers::pi / 180.0;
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
    for (const Lot& lot : lots) {
      const double u_empty = d.Uniform01();
      const std::uint64_t height_seed = d.Raw();
      const double u_facade = d.Uniform01();
      d.Raw();  // spare, so that a later use does not shift the lots after it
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
      b.name = Name(layout.buildings.size() + 1);
      layout.buildings.push_back(std::move(b));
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

CityMesh MeshFromLayout(const CityLayout& layout, const gnss::Geodetic& origin) {
  CityMesh mesh;
  mesh.origin = origin;
  mesh.vertices_enu.reserve(layout.buildings.size() * 8);
  mesh.triangles.reserve(layout.buildings.size() * 12);
  for (const GeneratedBuilding& b : layout.buildings) {
    const std::int32_t id = mesh.AddBuilding(b.name);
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
