// Wedge edges of a city mesh, the diffracting edges of the UTD: mesh edges shared by two
// triangles whose outward normals turn by more than a threshold and that form a convex
// (salient) wedge, such as the roof edges between a wall and a flat roof and the vertical
// corners of a building. Collinear pieces of one edge with the same two face planes are merged,
// so a diffraction point on a vertex between two pieces is found exactly once.
// Built from a Scene, the parts of edges whose exterior is not air are removed: real LoD1 data
// stacks the tiers of a building as overlapping prisms and sets blocks side by side, so a mesh
// edge of one solid may lie inside another solid or where another solid's face continues one of
// its faces (docs/raytrace.md, "Edges among several solids").
// Built once per mesh; immutable afterwards and safe to share between threads.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "canyon/citymodels/city_mesh.h"
#include "canyon/gnss/constants.h"
#include "canyon/raytrace/scene.h"

namespace canyon::raytrace {

struct EdgeOptions {
  // Vertices closer than this are one vertex when pairing triangles along an edge.
  double weld_distance_m = 1e-4;
  // Only edges whose two face normals differ by more than this angle are wedges. 20 deg keeps
  // building corners and roof edges and drops the shallow creases of tessellated curved surfaces.
  double min_normal_turn_rad = 20.0 * gnss::kDegToRad;
  // Pieces of an edge merge when their directions and their face normals agree to this angle.
  double merge_angle_rad = 0.2 * gnss::kDegToRad;
  // Smaller triangles are ignored.
  double min_triangle_area_m2 = 1e-6;
  // Edges with a single triangle (the rim of an open surface, such as a lone wall) become
  // half-planes (n = 2). Off by default: the rim of a ground plane or a cut-out model is no edge.
  bool include_open_edges = false;

  // EdgeSet::Build(scene) only: keep only the parts of each (closed-wedge) edge whose exterior
  // is air. The edge is sampled every exterior_sample_m; at each sample, rays leave a point
  // 1 mm off the edge along the bisector of its face normals in seven directions spread over
  // the wedge's exterior sector. The sample is buried when one of them meets a surface within
  // exterior_probe_m (another solid's face continues or crowds the wedge: two touching blocks
  // with coplanar fronts, a podium's roof edge along its tower's wall), or when the first
  // surfaces met along the bisector and at 0.2 and 0.8 of the sector are all seen from behind
  // (the point is inside another solid: a tower's corner inside its podium). Runs of buried
  // samples are cut out, their ends found by bisection to exterior_sample_m / 1024. An edge
  // whose ends and middle pass and along which 21 rays parallel to it, up to exterior_probe_m
  // off it in the sector, meet nothing is kept whole without sampling.
  bool remove_buried = true;
  // 5 cm: a quarter of the L1 wavelength; a neighbour closer than that leaves no free wedge.
  double exterior_probe_m = 0.05;
  double exterior_sample_m = 0.25;

  // "" or a message naming the first invalid member.
  std::string Validate() const;
};

// A straight wedge edge. face_normal_enu[i] is the outward normal of face i and
// face_tangent_enu[i] the unit vector in face i, perpendicular to the edge, pointing from the
// edge into the face. Face 0 is the face whose normal points more upwards (the roof of a roof
// edge). The exterior (air) angle of the wedge is exterior_angle_rad = pi + (angle between the
// normals); the UTD wedge index is n = exterior_angle_rad / pi (1.5 for a 90 deg building
// corner, 2 for a half-plane), Kouyoumjian & Pathak (1974).
struct Edge {
  Eigen::Vector3d start_enu = Eigen::Vector3d::Zero();
  Eigen::Vector3d end_enu = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_enu = Eigen::Vector3d::UnitX();  // unit, start -> end
  double length_m = 0.0;
  std::array<Eigen::Vector3d, 2> face_normal_enu = {Eigen::Vector3d::Zero(),
                                                    Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector3d, 2> face_tangent_enu = {Eigen::Vector3d::Zero(),
                                                     Eigen::Vector3d::Zero()};
  std::array<std::uint32_t, 2> face_triangle = {0, 0};  // a mesh triangle of each face
  std::int32_t building = -1;                           // of face 0's triangle
  double exterior_angle_rad = 0.0;
  double wedge_n = 0.0;
  bool open = false;  // a half-plane from EdgeOptions::include_open_edges
};

struct EdgeSet {
  // Extracts the wedge edges of `mesh`, each mesh on its own: no knowledge of other solids
  // (EdgeOptions::remove_buried is not applied). Asserts valid options.
  static EdgeSet Build(const citymodels::CityMesh& mesh, const EdgeOptions& options = {});
  // The wedge edges of scene.mesh(), less their buried parts when options.remove_buried, and
  // coincident edges of different solids merged into one (the set the diffraction search
  // should use). Asserts valid options.
  static EdgeSet Build(const Scene& scene, const EdgeOptions& options = {});

  std::vector<Edge> edges;
  // Per edge: its midpoint (x, y, z) and half length (w), metres. A compact copy for the
  // distance culling of queries, which would otherwise stream the whole Edge array.
  std::vector<Eigen::Vector4d> bounding_spheres;
  std::size_t num_mesh_triangles = 0;  // of the mesh it was built from (to check a Scene)
  // Mesh edges left out, for diagnostics: shared by more than two triangles, traversed in the
  // same direction by both triangles (inconsistent winding: no outside is known), concave
  // (re-entrant) wedges.
  std::size_t num_non_manifold = 0;
  std::size_t num_inconsistent_winding = 0;
  std::size_t num_concave = 0;
  // EdgeOptions::remove_buried: edges removed whole, edges cut into (fewer or more) pieces, and
  // the length removed (m).
  std::size_t num_buried_removed = 0;
  std::size_t num_buried_cut = 0;
  double buried_length_m = 0.0;
  // EdgeSet::Build(scene): edges of different solids on one line with the same faces, whose
  // spans overlap or touch, merged into one (each would give the same diffraction path).
  std::size_t num_coincident_merged = 0;
};

}  // namespace canyon::raytrace
