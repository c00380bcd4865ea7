// A synthetic street canyon for the aiding tests: two long building blocks along the north
// axis with a street between them, so that every skymask and every satellite's visibility is
// known in closed form.
//
//   west block: x in [-kBlockDepth - kHalfStreet, -kHalfStreet], east block: x in
//   [kHalfStreet, kHalfStreet + kBlockDepth], both y in [-kHalfLength, kHalfLength], z in
//   [0, kBlockHeight]; the street is x in (-kHalfStreet, kHalfStreet), its direction azimuth 0.
//
// From a street point (x, y, z) far from the block ends, the east wall at x = kHalfStreet
// rises to elevation atan((kBlockHeight - z) / (kHalfStreet - x)) at azimuth 90 deg, the west
// wall to atan((kBlockHeight - z) / (x + kHalfStreet)) at 270 deg.
#pragma once

#include <cmath>
#include <string>

#include <Eigen/Core>

#include "canyon/citymodels/city_mesh.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"

namespace canyon::testing {

inline constexpr double kHalfStreet = 10.0;   // m
inline constexpr double kBlockDepth = 20.0;   // m
inline constexpr double kHalfLength = 300.0;  // m
inline constexpr double kBlockHeight = 30.0;  // m
// The pipelines' canyon (aided solver, NLOS exclusion): blocks this high over the 20 m street
// hide about half of the sky, at this origin in Hong Kong.
inline constexpr double kHalfSkyHeight = 15.0;  // m
inline const gnss::Geodetic kCanyonOrigin{22.3 * gnss::kDegToRad, 114.18 * gnss::kDegToRad, 0.0};

// A quad a-b-c-d as two triangles a-b-c and a-c-d (counter-clockwise seen from outside unless
// the caller reverses it).
inline void AddQuad(citymodels::CityMesh& mesh,
                    const Eigen::Vector3d& a,
                    const Eigen::Vector3d& b,
                    const Eigen::Vector3d& c,
                    const Eigen::Vector3d& d,
                    std::int32_t building,
                    bool reversed) {
  if (reversed) {
    mesh.AddTriangle(a, c, b, building, citymodels::Material::kConcrete);
    mesh.AddTriangle(a, d, c, building, citymodels::Material::kConcrete);
  } else {
    mesh.AddTriangle(a, b, c, building, citymodels::Material::kConcrete);
    mesh.AddTriangle(a, c, d, building, citymodels::Material::kConcrete);
  }
}

// A closed box [min, max], faces counter-clockwise seen from outside; `reversed` winds every
// face the other way (normals pointing in, as a badly wound model would).
inline void AddBox(citymodels::CityMesh& mesh,
                   const Eigen::Vector3d& min,
                   const Eigen::Vector3d& max,
                   const std::string& name,
                   bool reversed = false) {
  const std::int32_t b = mesh.AddBuilding(name);
  const double x0 = min.x(), y0 = min.y(), z0 = min.z();
  const double x1 = max.x(), y1 = max.y(), z1 = max.z();
  using V = Eigen::Vector3d;
  AddQuad(mesh, V(x0, y0, z0), V(x0, y0, z1), V(x0, y1, z1), V(x0, y1, z0), b, reversed);  // -x
  AddQuad(mesh, V(x1, y0, z0), V(x1, y1, z0), V(x1, y1, z1), V(x1, y0, z1), b, reversed);  // +x
  AddQuad(mesh, V(x0, y0, z0), V(x1, y0, z0), V(x1, y0, z1), V(x0, y0, z1), b, reversed);  // -y
  AddQuad(mesh, V(x0, y1, z0), V(x0, y1, z1), V(x1, y1, z1), V(x1, y1, z0), b, reversed);  // +y
  AddQuad(mesh, V(x0, y0, z0), V(x0, y1, z0), V(x1, y1, z0), V(x1, y0, z0), b, reversed);  // bottom
  AddQuad(mesh, V(x0, y0, z1), V(x1, y0, z1), V(x1, y1, z1), V(x0, y1, z1), b, reversed);  // top
}

// The two blocks, at a geodetic origin (the ENU frame's), kBlockHeight high unless told.
inline citymodels::CityMesh StreetCanyon(const gnss::Geodetic& origin = {},
                                         double height_m = kBlockHeight) {
  citymodels::CityMesh mesh;
  mesh.origin = origin;
  AddBox(mesh,
         {-kHalfStreet - kBlockDepth, -kHalfLength, 0.0},
         {-kHalfStreet, kHalfLength, height_m},
         "west");
  AddBox(mesh,
         {kHalfStreet, -kHalfLength, 0.0},
         {kHalfStreet + kBlockDepth, kHalfLength, height_m},
         "east");
  return mesh;
}

// Elevation (rad) of the east or west wall top seen from the street point (x, z).
inline double EastWallElevation(double x_m, double z_m) {
  return std::atan2(kBlockHeight - z_m, kHalfStreet - x_m);
}
inline double WestWallElevation(double x_m, double z_m) {
  return std::atan2(kBlockHeight - z_m, x_m + kHalfStreet);
}

}  // namespace canyon::testing
