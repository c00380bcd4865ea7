// Geometric invariants of the propagation paths on any city model (issue 16), shared by
// propagation_invariants_test.cc (generated cities, hand-made structures) and
// propagation_invariants_realdata_test.cc (TST, Munich, Delft). For every receiver and
// satellite given, the reflection and diffraction paths of raytrace and the rays sim makes of
// them are checked against what the test recomputes on its own:
//  - delay: every ray's delay is its geometric extra path over the direct ray, recomputed from
//    the path's points (derivation at ExtraPathM); Keller's law at each diffraction point and
//    the law of reflection at each bounce;
//  - exterior: the air around every diffraction point, probed in its wedge's exterior sector, and
//    the air in front of every bounce point, lie outside every solid of the model (the edge is
//    a real exterior edge of the city, the face a real exterior face);
//  - legs: no leg of any path enters a building;
//  - amplitude: no reflected or diffracted ray is stronger than the unobstructed direct signal
//    (|amplitude| <= 1 with the antenna's elevation pattern off).
// The inside-a-solid test is the test's own (InsideSolid), not the code under test's: Embree is
// used as a ray caster only.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "canyon/raytrace/diffraction.h"
#include "canyon/raytrace/edges.h"
#include "canyon/raytrace/facets.h"
#include "canyon/raytrace/los.h"
#include "canyon/raytrace/reflection.h"
#include "canyon/raytrace/scene.h"
#include "canyon/sim/antenna.h"
#include "canyon/sim/constellation.h"
#include "canyon/sim/generator.h"
#include "canyon/sim/propagation.h"
#include "canyon/sim/receiver_model.h"

namespace canyon::testing {

using Eigen::Vector3d;

// The outward normal of a mesh triangle from its winding (not normalised).
inline Vector3d TriangleAreaVector(const citymodels::CityMesh& mesh, std::uint32_t t) {
  const auto& tri = mesh.triangles[t];
  const Vector3d& a = mesh.vertices_enu[static_cast<std::size_t>(tri[0])];
  return (mesh.vertices_enu[static_cast<std::size_t>(tri[1])] - a)
      .cross(mesh.vertices_enu[static_cast<std::size_t>(tri[2])] - a);
}

// True when p is inside a solid of a consistently, outward-wound model: from inside any closed
// solid (overlapping solids included) the first surface met in any direction is seen from its
// back. Six fixed directions, tilted off the axes so they do not run along axis-aligned walls;
// inside when at least four of them first meet a back face (a prism without a floor still has
// five: its roof and walls; a point under an overhang outside has one). Directions that meet
// nothing vote outside.
inline bool InsideSolid(const raytrace::Scene& scene, const Vector3d& p_enu) {
  static const std::array<Vector3d, 6> kDirections = {Vector3d(0.013, 0.021, 1.0).normalized(),
                                                      Vector3d(0.019, -0.011, -1.0).normalized(),
                                                      Vector3d(1.0, 0.31, 0.053).normalized(),
                                                      Vector3d(-0.29, 1.0, 0.071).normalized(),
                                                      Vector3d(-1.0, -0.33, 0.037).normalized(),
                                                      Vector3d(0.27, -1.0, -0.043).normalized()};
  int back = 0;
  for (const Vector3d& d : kDirections) {
    raytrace::Ray ray;
    ray.origin_enu = p_enu;
    ray.direction_enu = d;
    ray.t_far = 5000.0;
    const auto hit = scene.Intersect(ray);
    if (hit && TriangleAreaVector(scene.mesh(), hit->triangle).dot(d) > 0.0) ++back;
  }
  return back >= 4;
}

// True when the open segment a -> b enters a building: a surface it meets between 2 cm from
// either end is followed by a point at least 5 mm behind that surface's plane that is inside a
// solid with a 5 mm margin all round (the point and four points 5 mm off it across the leg). A
// leg that grazes a face or an edge, runs within a few degrees of a wall that is not quite
// planar, or runs in the plane of a wall (the streets of a generated grid line up) stays out.
inline bool LegEntersBuilding(const raytrace::Scene& scene,
                              const Vector3d& a_enu,
                              const Vector3d& b_enu,
                              std::string* where = nullptr) {
  const double length_m = (b_enu - a_enu).norm();
  if (!(length_m > 0.05)) return false;
  const Vector3d d = (b_enu - a_enu) / length_m;
  raytrace::Ray ray;
  ray.origin_enu = a_enu;
  ray.direction_enu = d;
  ray.t_near = 0.02;
  ray.t_far = length_m - 0.02;
  for (int step = 0; step < 16; ++step) {
    const auto hit = scene.Intersect(ray);
    if (!hit) return false;
    const Vector3d n = TriangleAreaVector(scene.mesh(), hit->triangle).normalized();
    const double past_m = std::max(0.02, 0.005 / std::max(std::abs(d.dot(n)), 1e-6));
    const Vector3d p = a_enu + (hit->t + past_m) * d;
    const Vector3d u = d.unitOrthogonal(), v = d.cross(u);
    const auto inside = [&](const Vector3d& x) { return InsideSolid(scene, x); };
    if (hit->t + past_m < length_m - 0.02 && inside(p) && inside(p + 0.005 * u) &&
        inside(p - 0.005 * u) && inside(p + 0.005 * v) && inside(p - 0.005 * v)) {
      if (where != nullptr) {
        char buf[200];
        std::snprintf(buf,
                      sizeof buf,
                      ", enters building %s at (%.3f, %.3f, %.3f), %.3f m along",
                      scene.mesh()
                          .building_names[static_cast<std::size_t>(
                              scene.mesh().triangle_building[hit->triangle])]
                          .c_str(),
                      hit->point_enu.x(),
                      hit->point_enu.y(),
                      hit->point_enu.z(),
                      hit->t);
        *where = buf;
      }
      return true;
    }
    ray.t_near = hit->t + 0.02;  // a graze: look further along
    if (!(ray.t_near < ray.t_far)) return false;
  }
  return false;
}

// The extra path of a ray over the direct one, for a satellite at infinity in unit direction s
// (a plane wave). Measure every path from a wavefront plane far towards the satellite,
// {X : X . s = D}: a point X on the ray from the satellite is reached after D - X . s. The
// direct path to the receiver R is D - R . s; a path that first meets the city at P1 and then
// runs through P2 ... Pk to R is D - P1 . s + |P2 - P1| + ... + |R - Pk|. The difference:
//   extra = |P2 - P1| + ... + |R - Pk| + (R - P1) . s,
// one point P1 = Pk = Q for a diffraction (|R - Q| + (R - Q) . s).
inline double ExtraPathM(const std::vector<Vector3d>& points_enu,
                         const Vector3d& rx_enu,
                         const Vector3d& s_enu) {
  double legs_m = 0.0;
  for (std::size_t i = 0; i + 1 < points_enu.size(); ++i) {
    legs_m += (points_enu[i + 1] - points_enu[i]).norm();
  }
  legs_m += (rx_enu - points_enu.back()).norm();
  return legs_m + (rx_enu - points_enu.front()).dot(s_enu);
}

struct InvariantQuery {
  Vector3d rx_enu;
  gnss::AzEl sat;
};

struct InvariantOptions {
  int max_reflection_order = 2;
  double double_bounce_max_distance_m = 100.0;
  double delay_tolerance_m = 1e-6;
  // Exterior probes this far from the edge or face: the air within this distance (less than
  // a quarter of the L1 wavelength, 4.8 cm) must be free for a wedge or a face to count.
  double probe_distance_m = 0.04;
  int max_examples = 6;           // failures described in InvariantReport::examples
  bool check_reflections = true;  // false: diffraction paths only
};

struct InvariantReport {
  std::size_t queries = 0, reflections = 0, diffractions = 0;
  std::size_t delay_mismatches = 0;     // ray delay != recomputed extra path
  std::size_t law_violations = 0;       // Keller's law or the law of reflection
  std::size_t buried_diffractions = 0;  // exterior probes of the edge inside a solid
  std::size_t buried_reflections = 0;   // the air in front of a bounce inside a solid
  std::size_t legs_through_buildings = 0;
  std::size_t amplitudes_above_direct = 0;
  std::size_t duplicates = 0;  // two paths of one query through the same points
  double max_amplitude = 0.0;
  double seconds = 0.0;
  std::vector<std::string> examples;
  // Failures of the exterior checks by the name of the building the edge or face belongs to.
  std::map<std::string, std::size_t> buried_by_building;

  std::size_t failures() const {
    return delay_mismatches + law_violations + buried_diffractions + buried_reflections +
           legs_through_buildings + amplitudes_above_direct + duplicates;
  }
  std::string Summary(const std::string& model) const {
    char buf[512];
    std::snprintf(buf,
                  sizeof buf,
                  "%s: %zu queries, %zu reflections, %zu diffractions (%.2f per query), %.2f s; "
                  "failures: delay %zu, law %zu, buried diffraction %zu, buried reflection %zu, "
                  "leg through a building %zu, amplitude > direct %zu (max |a| %.3f), "
                  "duplicate %zu",
                  model.c_str(),
                  queries,
                  reflections,
                  diffractions,
                  queries ? static_cast<double>(diffractions) / static_cast<double>(queries) : 0.0,
                  seconds,
                  delay_mismatches,
                  law_violations,
                  buried_diffractions,
                  buried_reflections,
                  legs_through_buildings,
                  amplitudes_above_direct,
                  max_amplitude,
                  duplicates);
    std::string s = buf;
    for (const std::string& e : examples) s += "\n  " + e;
    return s;
  }
};

// Every invariant held: no failure counted.
inline void ExpectNoInvariantFailures(const InvariantReport& r) {
  EXPECT_EQ(r.delay_mismatches, 0u);
  EXPECT_EQ(r.law_violations, 0u);
  EXPECT_EQ(r.buried_diffractions, 0u);
  EXPECT_EQ(r.buried_reflections, 0u);
  EXPECT_EQ(r.legs_through_buildings, 0u);
  EXPECT_EQ(r.amplitudes_above_direct, 0u);
  EXPECT_EQ(r.duplicates, 0u);
}

inline std::string Describe(const char* what,
                            const Vector3d& p,
                            const Vector3d& rx,
                            const gnss::AzEl& sat,
                            const std::string& more = "") {
  char buf[400];
  std::snprintf(buf,
                sizeof buf,
                "%s at (%.3f, %.3f, %.3f), rx (%.2f, %.2f, %.2f), sat az %.1f el %.1f deg%s",
                what,
                p.x(),
                p.y(),
                p.z(),
                rx.x(),
                rx.y(),
                rx.z(),
                sat.azimuth_rad * gnss::kRadToDeg,
                sat.elevation_rad * gnss::kRadToDeg,
                more.c_str());
  return buf;
}

// The checks of the header comment over every query.
inline InvariantReport CheckPropagationInvariants(const raytrace::Scene& scene,
                                                  const raytrace::FacetSet& facets,
                                                  const raytrace::EdgeSet& edges,
                                                  const std::vector<InvariantQuery>& queries,
                                                  const InvariantOptions& options = {}) {
  const auto start = std::chrono::steady_clock::now();
  InvariantReport report;
  const auto example = [&](const std::string& text) {
    if (static_cast<int>(report.examples.size()) < options.max_examples) {
      report.examples.push_back(text);
    }
  };
  raytrace::ReflectionOptions ro;
  ro.max_order = options.max_reflection_order;
  ro.double_bounce_max_distance_m = options.double_bounce_max_distance_m;
  ro.los.horizon = raytrace::AzElHorizon::kMesh;  // s = EnuUnitFromAzEl(sat) in the mesh frame
  raytrace::DiffractionOptions dopt;
  dopt.los.horizon = raytrace::AzElHorizon::kMesh;
  const sim::PropagationOptions propagation;  // the simulator's defaults
  sim::AntennaModel antenna;                  // elevation pattern off: the direct ray has 1
  constexpr double kL1Hz = 1575.42e6;
  const double delta = options.probe_distance_m;
  const citymodels::CityMesh& mesh = scene.mesh();

  for (const InvariantQuery& q : queries) {
    ++report.queries;
    const Vector3d s = gnss::EnuUnitFromAzEl(q.sat);
    const Vector3d far_m = 3000.0 * s;
    const auto reflections = options.check_reflections
                                 ? raytrace::FindReflections(scene, facets, q.rx_enu, q.sat, ro)
                                 : std::vector<raytrace::ReflectionPath>{};
    const auto diffractions = raytrace::FindDiffractions(scene, edges, q.rx_enu, q.sat, dopt);
    report.reflections += reflections.size();
    report.diffractions += diffractions.size();
    // One path per geometry: no two diffractions at the same point (two solids' coincident
    // corners would double a path), no two reflections through the same bounce points.
    for (std::size_t i = 0; i < diffractions.size(); ++i) {
      for (std::size_t j = i + 1; j < diffractions.size(); ++j) {
        if ((diffractions[i].point_enu - diffractions[j].point_enu).norm() < 1e-3) {
          ++report.duplicates;
          example(Describe(
              "two diffractions at one point", diffractions[i].point_enu, q.rx_enu, q.sat));
        }
      }
    }
    for (std::size_t i = 0; i < reflections.size(); ++i) {
      for (std::size_t j = i + 1; j < reflections.size(); ++j) {
        const auto& a = reflections[i];
        const auto& b = reflections[j];
        bool same = a.order == b.order;
        for (int k = 0; same && k < a.order; ++k) {
          same = (a.bounces[static_cast<std::size_t>(k)].point_enu -
                  b.bounces[static_cast<std::size_t>(k)].point_enu)
                     .norm() < 1e-3;
        }
        if (same) {
          ++report.duplicates;
          example(Describe(
              "two reflections through the same points", a.bounces[0].point_enu, q.rx_enu, q.sat));
        }
      }
    }

    for (const raytrace::ReflectionPath& p : reflections) {
      std::vector<Vector3d> points;
      for (int i = 0; i < p.order; ++i)
        points.push_back(p.bounces[static_cast<std::size_t>(i)].point_enu);
      const sim::Ray ray = sim::ReflectionRay(p, kL1Hz, q.sat.elevation_rad, antenna, propagation);
      const double extra_m = ExtraPathM(points, q.rx_enu, s);
      if (!(std::abs(ray.delay_m - extra_m) <= options.delay_tolerance_m)) {
        ++report.delay_mismatches;
        example(
            Describe("reflection delay",
                     points[0],
                     q.rx_enu,
                     q.sat,
                     ", delay " + std::to_string(ray.delay_m) + " vs " + std::to_string(extra_m)));
      }
      // The law of reflection at each bounce: the incoming direction mirrored in the bounce's
      // plane is the outgoing one; that plane (the facet's, merged from triangles within 0.2
      // degrees) is the plane of the mesh triangle hit to half a degree.
      Vector3d incoming = -s;
      for (int i = 0; i < p.order; ++i) {
        const raytrace::Bounce& b = p.bounces[static_cast<std::size_t>(i)];
        const Vector3d next =
            i + 1 < p.order ? p.bounces[static_cast<std::size_t>(i + 1)].point_enu : q.rx_enu;
        const Vector3d outgoing = (next - b.point_enu).normalized();
        const Vector3d n = TriangleAreaVector(mesh, b.triangle).normalized();
        const Vector3d mirrored = incoming - 2.0 * incoming.dot(b.normal_enu) * b.normal_enu;
        if (!((mirrored - outgoing).norm() < 1e-6) ||
            !(std::abs(n.dot(b.normal_enu)) > std::cos(0.5 * gnss::kDegToRad))) {
          ++report.law_violations;
          example(Describe("law of reflection", b.point_enu, q.rx_enu, q.sat));
        }
        // The air in front of the bounce, on the side the wave arrives from.
        const Vector3d front = n.dot(-incoming) > 0.0 ? n : Vector3d(-n);
        if (InsideSolid(scene, b.point_enu + delta * front)) {
          ++report.buried_reflections;
          ++report.buried_by_building[mesh.building_names[static_cast<std::size_t>(b.building)]];
          example(Describe("reflection off a face inside a solid",
                           b.point_enu,
                           q.rx_enu,
                           q.sat,
                           ", triangle " + std::to_string(b.triangle) + " of building " +
                               mesh.building_names[static_cast<std::size_t>(b.building)]));
        }
        incoming = outgoing;
      }
      // Legs: satellite -> P1, Pi -> Pi+1, Pk -> R.
      bool through = LegEntersBuilding(scene, points[0], points[0] + far_m);
      for (std::size_t i = 0; i + 1 < points.size(); ++i) {
        through = through || LegEntersBuilding(scene, points[i], points[i + 1]);
      }
      through = through || LegEntersBuilding(scene, points.back(), q.rx_enu);
      if (through) {
        ++report.legs_through_buildings;
        example(Describe("reflection leg through a building", points[0], q.rx_enu, q.sat));
      }
      const double a = std::abs(ray.amplitude);
      report.max_amplitude = std::max(report.max_amplitude, a);
      if (!(a <= 1.0 + 1e-9)) {
        ++report.amplitudes_above_direct;
        example(Describe("reflection above the direct signal",
                         points[0],
                         q.rx_enu,
                         q.sat,
                         ", |a| " + std::to_string(a)));
      }
    }

    for (const raytrace::DiffractionPath& p : diffractions) {
      const sim::Ray ray = sim::DiffractionRay(p, kL1Hz, q.sat.elevation_rad, antenna, propagation);
      const Vector3d& qp = p.point_enu;
      const double extra_m = ExtraPathM({qp}, q.rx_enu, s);
      if (!(std::abs(ray.delay_m - extra_m) <= options.delay_tolerance_m)) {
        ++report.delay_mismatches;
        example(
            Describe("diffraction delay",
                     qp,
                     q.rx_enu,
                     q.sat,
                     ", delay " + std::to_string(ray.delay_m) + " vs " + std::to_string(extra_m)));
      }
      // Keller's law: the diffracted ray makes with the edge the angle the incident one does.
      const raytrace::Edge& edge = edges.edges[p.edge];
      const Vector3d e = edge.direction_enu;
      const Vector3d out = (q.rx_enu - qp).normalized();
      if (!(std::abs(out.dot(e) - (-s).dot(e)) < 1e-6)) {
        ++report.law_violations;
        example(Describe("Keller's law", qp, q.rx_enu, q.sat));
      }
      // The point is on the edge's line, within its segment.
      const double u = (qp - edge.start_enu).dot(e);
      if (!((qp - edge.start_enu - u * e).norm() < 1e-6 && u > -1e-4 && u < edge.length_m + 1e-4)) {
        ++report.law_violations;
        example(Describe("diffraction point off its edge", qp, q.rx_enu, q.sat));
      }
      // The wedge's exterior: directions cos(t) t0 + sin(t) n0 for t in (0, exterior angle),
      // from the 0-face through the air to the other face. Fractions chosen to miss the faces'
      // own planes for 90-degree wedges.
      // The probes stand 1 cm inside the segment when Q is at one of its ends (a vertex, where
      // the wedge stops and the next solid may begin).
      const double u_probe = std::clamp(u,
                                        std::min(0.01, 0.5 * edge.length_m),
                                        std::max(edge.length_m - 0.01, 0.5 * edge.length_m));
      const Vector3d probe_base = edge.start_enu + u_probe * e;
      const std::size_t zf = static_cast<std::size_t>(p.zero_face);
      const Vector3d t0 = edge.face_tangent_enu[zf], n0 = edge.face_normal_enu[zf];
      int inside = 0, probes = 0;
      for (const double f : {0.07, 0.2, 0.35, 0.45, 0.55, 0.65, 0.8, 0.93}) {
        const double t = f * edge.exterior_angle_rad;
        const Vector3d d = std::cos(t) * t0 + std::sin(t) * n0;
        ++probes;
        if (InsideSolid(scene, probe_base + delta * d)) ++inside;
      }
      if (inside > 0) {
        ++report.buried_diffractions;
        ++report.buried_by_building[p.building >= 0
                                        ? mesh.building_names[static_cast<std::size_t>(p.building)]
                                        : std::string("?")];
        example(Describe(
            "diffraction on an edge whose exterior is inside a solid",
            qp,
            q.rx_enu,
            q.sat,
            ", " + std::to_string(inside) + "/" + std::to_string(probes) + " probes inside, edge " +
                std::to_string(p.edge) + " of building " +
                (p.building >= 0 ? mesh.building_names[static_cast<std::size_t>(p.building)]
                                 : std::string("?"))));
      }
      std::string where;
      if (LegEntersBuilding(scene, qp, q.rx_enu, &where) ||
          LegEntersBuilding(scene, qp, qp + far_m, &where)) {
        ++report.legs_through_buildings;
        example(Describe(
            "diffraction leg through a building",
            qp,
            q.rx_enu,
            q.sat,
            where + ", edge of " + mesh.building_names[static_cast<std::size_t>(p.building)]));
      }
      const double a = std::abs(ray.amplitude);
      report.max_amplitude = std::max(report.max_amplitude, a);
      if (!(a <= 1.0 + 1e-9)) {
        ++report.amplitudes_above_direct;
        example(Describe("diffraction above the direct signal",
                         qp,
                         q.rx_enu,
                         q.sat,
                         ", |a| " + std::to_string(a)));
      }
    }
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

// Receivers in the streets of a model: points on a grid over centre + [-half, half]^2 at the
// given heights above z0 whose line up to the sky is clear for 1 km and that are outside every
// solid, each with satellites at the given elevations and azimuths (rotated per receiver so the set
// covers the sky).
inline std::vector<InvariantQuery> StreetQueries(const raytrace::Scene& scene,
                                                 const Eigen::Vector2d& centre_enu,
                                                 double half_m,
                                                 int grid,
                                                 double z0_m,
                                                 const std::vector<double>& heights_m,
                                                 const std::vector<double>& elevations_deg,
                                                 int azimuths) {
  std::vector<InvariantQuery> queries;
  int index = 0;
  for (int i = 0; i < grid; ++i) {
    for (int j = 0; j < grid; ++j) {
      const double x = centre_enu.x() - half_m + (2.0 * half_m) * (i + 0.5) / grid;
      const double y = centre_enu.y() - half_m + (2.0 * half_m) * (j + 0.5) / grid;
      const double h =
          heights_m[static_cast<std::size_t>(index % static_cast<int>(heights_m.size()))];
      const Vector3d rx(x, y, z0_m + h);
      raytrace::Ray up;
      up.origin_enu = rx;
      up.direction_enu = Vector3d::UnitZ();
      up.t_far = 1000.0;
      if (scene.Occluded(up) || InsideSolid(scene, rx)) continue;
      ++index;
      for (const double el : elevations_deg) {
        for (int k = 0; k < azimuths; ++k) {
          const double az_deg = std::fmod(360.0 * (k + 0.37 * index) / azimuths, 360.0);
          queries.push_back({rx, {az_deg * gnss::kDegToRad, el * gnss::kDegToRad}});
        }
      }
    }
  }
  return queries;
}

// The simulator with the two edge sets (issue 16): eight static u-blox M8T receivers at 1.5 m
// in the streets over centre + [-half, half]^2, GPS, GLONASS, Galileo and BeiDou from a
// synthetic constellation, 200 s at 20 s. Per edge set: tracked signals, diffraction rays per
// tracked signal, the share with a code error above 50 and 150 m, the largest, the run time;
// and, label by label, whether the scene's edges ever gave more diffraction rays than the mesh's.
struct EdgeSetComparison {
  std::size_t tracked[2] = {0, 0};
  double diffractions_per_signal[2] = {0, 0};
  double above_50m_percent[2] = {0, 0}, above_150m_percent[2] = {0, 0},
         max_code_error_m[2] = {0, 0};
  double seconds[2] = {0, 0};
  std::size_t labels_with_more_diffractions = 0;  // scene > mesh, same receiver, epoch, satellite
};

inline EdgeSetComparison CompareEdgeSetsInSimulation(const raytrace::Scene& scene,
                                                     const raytrace::FacetSet& facets,
                                                     const Eigen::Vector2d& centre_enu,
                                                     double half_m) {
  const citymodels::CityMesh& mesh = scene.mesh();
  std::vector<sim::ReceiverSetup> receivers;
  for (int i = 0; i < 9 && receivers.size() < 8; ++i) {
    for (int j = 0; j < 9 && receivers.size() < 8; ++j) {
      const Vector3d p(centre_enu.x() - half_m + 2 * half_m * (i + 0.5) / 9,
                       centre_enu.y() - half_m + 2 * half_m * (j + 0.5) / 9,
                       1.5);
      raytrace::Ray up;
      up.origin_enu = p;
      up.direction_enu = Vector3d::UnitZ();
      if (scene.Occluded(up) || InsideSolid(scene, p)) continue;
      sim::ReceiverSetup rx;
      rx.id = "r" + std::to_string(receivers.size());
      rx.model = *sim::ReceiverModelByName("ublox-m8t");
      rx.motion = sim::ReceiverMotion::Static(
          gnss::GeodeticFromEcef(gnss::LocalEnuFrame(mesh.origin).EcefFromEnu(p)));
      receivers.push_back(rx);
    }
  }
  sim::SimulationOptions o;
  o.start = gnss::GpsTimeFromCivil(gnss::CivilTime{2020, 6, 3, 3, 0, 0});
  o.duration_s = 200.0;
  o.interval_s = 20.0;
  o.threads = 2;
  o.seed = 3;
  sim::SyntheticNavOptions nav_options;
  nav_options.toe = o.start;
  nav_options.end = o.start + o.duration_s;
  nav_options.seed = 5;
  const gnss::NavData nav = sim::SynthesizeNavData(o.systems, nav_options);
  EdgeSetComparison c;
  std::vector<sim::SimulationResult> results;
  for (int k = 0; k < 2; ++k) {
    const auto start = std::chrono::steady_clock::now();
    const raytrace::EdgeSet edges =
        k == 0 ? raytrace::EdgeSet::Build(mesh) : raytrace::EdgeSet::Build(scene);
    results.push_back(sim::Simulate(receivers, nav, {&scene, &facets, &edges}, o));
    c.seconds[k] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::size_t diffractions = 0, above_50 = 0, above_150 = 0;
    for (const sim::ReceiverRun& run : results.back().receivers) {
      for (const sim::SatelliteLabel& l : run.labels) {
        if (!l.tracked) continue;
        ++c.tracked[k];
        diffractions += static_cast<std::size_t>(l.num_diffractions);
        const double e = std::abs(l.code_error_m);
        above_50 += e > 50.0 ? 1 : 0;
        above_150 += e > 150.0 ? 1 : 0;
        c.max_code_error_m[k] = std::max(c.max_code_error_m[k], e);
      }
    }
    const double n = static_cast<double>(std::max<std::size_t>(c.tracked[k], 1));
    c.diffractions_per_signal[k] = static_cast<double>(diffractions) / n;
    c.above_50m_percent[k] = 100.0 * static_cast<double>(above_50) / n;
    c.above_150m_percent[k] = 100.0 * static_cast<double>(above_150) / n;
  }
  for (std::size_t r = 0; r < receivers.size(); ++r) {
    const auto& a = results[0].receivers[r].labels;
    const auto& b = results[1].receivers[r].labels;
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
      if (a[i].epoch == b[i].epoch && a[i].sat == b[i].sat &&
          b[i].num_diffractions > a[i].num_diffractions) {
        ++c.labels_with_more_diffractions;
      }
    }
  }
  return c;
}

inline void PrintEdgeSetComparison(const char* model, const EdgeSetComparison& c) {
  for (int k = 0; k < 2; ++k) {
    std::printf(
        "%s, %s: %zu tracked signals, %.2f diffraction rays per tracked signal, code "
        "error > 50 m %.2f %%, > 150 m %.2f %%, max %.1f m, %.2f s\n",
        model,
        k == 0 ? "EdgeSet::Build(mesh) " : "EdgeSet::Build(scene)",
        c.tracked[k],
        c.diffractions_per_signal[k],
        c.above_50m_percent[k],
        c.above_150m_percent[k],
        c.max_code_error_m[k],
        c.seconds[k]);
  }
}

}  // namespace canyon::testing
