// Edge diffraction of a plane wave: the Keller point and the UTD angles.
//
// Keller's law (Keller 1962): an incident ray meeting an edge at angle beta0 excites a cone of
// diffracted rays making the same angle beta0 with the edge. With the edge the line
// A + u e (unit e), the receiver R at r = R - A, its distance rho = |r - (r . e) e| from the
// line and w = (R - Q) . e for Q = A + u e, the law (R - Q) . e / |R - Q| = cos(beta0) reads
//   w / sqrt(w^2 + rho^2) = cos(beta0)   =>   w = rho cot(beta0)   (w has the sign of cos),
// so for a plane wave (one beta0 along the whole edge, cos(beta0) = -s . e) the point is in
// closed form,
//   Q = A + (r . e - rho cot(beta0)) e,   |R - Q| = rho / sin(beta0),
// and the extra path over the direct ray is |R - Q| + (R - Q) . s = rho sin(beta0) + r_perp . s
// with r_perp = r - (r . e) e (the same two parallel-wavefront argument as for reflections).
#include "canyon/raytrace/diffraction.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <memory>

#include <Eigen/Geometry>

#include "canyon/gnss/constants.h"

namespace canyon::raytrace {
namespace {

// Angle of the in-plane vector (x along t0, y along n0) in [0, 2 pi).
double AngleFromZeroFace(const Eigen::Vector3d& v,
                         const Eigen::Vector3d& t0,
                         const Eigen::Vector3d& n0) {
  double angle = std::atan2(v.dot(n0), v.dot(t0));
  if (angle < 0.0) angle += 2.0 * gnss::kPi;
  return angle;
}

struct Candidate {
  DiffractionPath path;
  Eigen::Vector3d sat_origin_enu = Eigen::Vector3d::Zero();  // occlusion ray origins, off the
  Eigen::Vector3d rx_origin_enu = Eigen::Vector3d::Zero();   // edge into the air
};

}  // namespace

std::string DiffractionOptions::Validate() const {
  if (!(max_distance_m > 0.0)) {
    return "DiffractionOptions::max_distance_m = " + std::to_string(max_distance_m) +
           ", must be > 0";
  }
  if (!(ray_offset_m > 0.0)) {
    return "DiffractionOptions::ray_offset_m = " + std::to_string(ray_offset_m) + ", must be > 0";
  }
  if (!(edge_end_tolerance_m >= 0.0)) {
    return "DiffractionOptions::edge_end_tolerance_m = " + std::to_string(edge_end_tolerance_m) +
           ", must be >= 0";
  }
  if (!(min_sin_beta0 > 0.0 && min_sin_beta0 < 1.0)) {
    return "DiffractionOptions::min_sin_beta0 = " + std::to_string(min_sin_beta0) +
           ", must be in (0, 1)";
  }
  if (std::string los_error = los.Validate(); !los_error.empty()) {
    return "DiffractionOptions::los: " + los_error;
  }
  return "";
}

std::vector<DiffractionPath> FindDiffractions(const Scene& scene,
                                              const EdgeSet& edges,
                                              const Eigen::Vector3d& rx_enu,
                                              const gnss::AzEl& sat,
                                              const DiffractionOptions& options) {
  assert(options.Validate().empty());
  assert(edges.num_mesh_triangles == scene.mesh().NumTriangles());
  if (options.los.earth_blocks_below_horizon && sat.elevation_rad < 0.0) return {};
  const Ray direct = SatelliteRay(scene, rx_enu, sat, options.los);
  const Eigen::Vector3d s_enu = direct.direction_enu;  // unit, mesh frame
  const double eps = options.ray_offset_m;

  // Two passes without branches (edge orientations come in no order, so branches on them
  // mispredict), each appending its survivors branch-free: first over the compact bounding
  // spheres alone (Q is no nearer than a sphere's surface), then, for the edges within reach,
  // a face lit (n . s > 0) and the receiver in front of a face (the solid of a convex wedge is
  // behind both).
  const std::size_t num_edges = edges.edges.size();
  std::unique_ptr<std::uint32_t[]> near(new std::uint32_t[num_edges + 1]);
  std::size_t num_near = 0;
  for (std::size_t i = 0; i < num_edges; ++i) {
    const Eigen::Vector4d& sphere = edges.bounding_spheres[i];
    const double reach_m = options.max_distance_m + sphere.w();
    near[num_near] = static_cast<std::uint32_t>(i);
    num_near += (rx_enu - sphere.head<3>()).squaredNorm() <= reach_m * reach_m ? 1 : 0;
  }
  std::size_t num_kept = 0;
  for (std::size_t k = 0; k < num_near; ++k) {
    const Edge& edge = edges.edges[near[k]];
    const Eigen::Vector3d r = rx_enu - edge.start_enu;
    const bool keep =
        ((s_enu.dot(edge.face_normal_enu[0]) > 0.0) | (s_enu.dot(edge.face_normal_enu[1]) > 0.0)) &
        ((edge.face_normal_enu[0].dot(r) > 0.0) | (edge.face_normal_enu[1].dot(r) > 0.0));
    near[num_kept] = near[k];
    num_kept += keep ? 1 : 0;
  }
  num_near = num_kept;

  std::vector<Candidate> candidates;
  for (std::size_t k = 0; k < num_near; ++k) {
    const std::size_t i = near[k];
    const Edge& edge = edges.edges[i];

    // The 0-face is a lit face: a face the satellite is in front of.
    int zero_face = 0;
    if (!(s_enu.dot(edge.face_normal_enu[0]) > 0.0)) {
      if (!(s_enu.dot(edge.face_normal_enu[1]) > 0.0)) continue;  // edge in its own shadow
      zero_face = 1;
    }
    const Eigen::Vector3d& t0 = edge.face_tangent_enu[static_cast<std::size_t>(zero_face)];
    const Eigen::Vector3d& n0 = edge.face_normal_enu[static_cast<std::size_t>(zero_face)];
    const Eigen::Vector3d r = rx_enu - edge.start_enu;
    const Eigen::Vector3d e = t0.cross(n0);  // unit (t0, n0 orthonormal); = n0 x nn / |.|

    const Eigen::Vector3d incident = -s_enu;  // s', the direction the incident wave travels
    const double cos_beta0 = incident.dot(e);
    const double sin_beta0 = std::sqrt(std::max(0.0, 1.0 - cos_beta0 * cos_beta0));
    if (!(sin_beta0 >= options.min_sin_beta0)) continue;

    // The receiver in the edge-fixed frame.
    const double r_par = r.dot(e);
    const Eigen::Vector3d r_perp = r - r_par * e;
    const double rho = r_perp.norm();
    if (!(rho > 0.0)) continue;

    // The Keller point (derivation above), and the segment test in the Edge's own direction.
    const double q_along_e = r_par - rho * cos_beta0 / sin_beta0;
    const double u = q_along_e * e.dot(edge.direction_enu);
    if (!(u >= -options.edge_end_tolerance_m &&
          u <= edge.length_m + options.edge_end_tolerance_m)) {
      continue;
    }
    const double distance_m = rho / sin_beta0;  // |R - Q|
    if (!(distance_m <= options.max_distance_m)) continue;
    // phi in [0, n pi] (exactly, now that the cheap tests have passed).
    const double phi = AngleFromZeroFace(r_perp, t0, n0);
    if (!(phi <= edge.exterior_angle_rad)) continue;
    const Eigen::Vector3d q = edge.start_enu + q_along_e * e;
    const Eigen::Vector3d rq = rx_enu - q;

    Candidate c;
    DiffractionPath& p = c.path;
    p.point_enu = q;
    p.edge = static_cast<std::uint32_t>(i);
    p.building = edge.building;
    p.zero_face = zero_face;
    for (int k = 0; k < 2; ++k) {
      // k = 0: the 0-face, k = 1: the n-face.
      const std::uint32_t t =
          edge.face_triangle[static_cast<std::size_t>(k == 0 ? zero_face : 1 - zero_face)];
      p.face_triangle[static_cast<std::size_t>(k)] = t;
      p.face_material[static_cast<std::size_t>(k)] = scene.mesh().triangle_material[t];
    }
    // |rq| + rq.s >= 0 for the unit s (Cauchy-Schwarz); on an edge point all but on the line of
    // sight the sum cancels to a round-off of a few nanometres either side of 0, kept at 0 so
    // that no ray arrives before the direct one.
    p.extra_path_m = std::max(0.0, distance_m + rq.dot(s_enu));
    p.distance_m = distance_m;
    p.beta0_rad = std::acos(std::clamp(cos_beta0, -1.0, 1.0));
    p.phi_incident_rad = AngleFromZeroFace(s_enu, t0, n0);
    p.phi_rad = phi;
    p.wedge_n = edge.wedge_n;
    p.in_shadow_region = phi > gnss::kPi + p.phi_incident_rad;
    p.edge_dir_enu = e;
    p.zero_face_normal_enu = n0;
    p.incident_dir_enu = incident;
    p.diffracted_dir_enu = rq / distance_m;
    // Ray-fixed unit vectors: (beta0_hat', phi_hat', s') and (beta0_hat, phi_hat, s) are
    // right-handed, phi_hat' and phi_hat the directions of increasing phi' and phi.
    p.phi_hat_incident_enu = -e.cross(incident).normalized();
    p.beta0_hat_incident_enu = p.phi_hat_incident_enu.cross(incident);
    p.phi_hat_enu = e.cross(p.diffracted_dir_enu).normalized();
    p.beta0_hat_enu = p.phi_hat_enu.cross(p.diffracted_dir_enu);
    p.arrival_azel = gnss::AzElFromEnu(q - rx_enu);

    // Leave the edge into the air: along the bisector of the outward face normals, which is in
    // front of both faces of a convex wedge. A half-plane has no bisector (the normals are
    // opposite); there each leg leaves on its own side.
    const Eigen::Vector3d bisector = edge.face_normal_enu[0] + edge.face_normal_enu[1];
    if (bisector.norm() > 1e-6) {
      c.sat_origin_enu = c.rx_origin_enu = q + eps * bisector.normalized();
    } else {
      c.sat_origin_enu = q + eps * n0;
      c.rx_origin_enu = q + eps * (n0.dot(rq) >= 0.0 ? n0 : Eigen::Vector3d(-n0));
    }
    candidates.push_back(c);
  }

  // Occlusion in two batches, as for reflections: the direct ray and the legs into the
  // receiver first (most candidates are hidden from it), then the legs to the sky of the
  // survivors.
  const double stop_short_m = options.los.t_near_m;
  std::vector<Ray> rays;
  rays.reserve(1 + candidates.size());
  rays.push_back(direct);
  for (const Candidate& c : candidates) {
    Ray to_rx;
    to_rx.origin_enu = c.rx_origin_enu;
    to_rx.direction_enu = rx_enu - c.rx_origin_enu;
    const double leg_m = to_rx.direction_enu.norm();
    to_rx.t_far = leg_m > stop_short_m ? 1.0 - stop_short_m / leg_m : 0.0;
    rays.push_back(to_rx);
  }
  std::vector<std::uint8_t> occluded(rays.size(), 0);
  scene.OccludedBatch(rays, occluded);
  const bool los_blocked = occluded[0] != 0;

  std::vector<const Candidate*> survivors;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (occluded[1 + k] == 0) survivors.push_back(&candidates[k]);
  }
  rays.clear();
  for (const Candidate* c : survivors) {
    Ray to_sat;
    to_sat.origin_enu = c->sat_origin_enu;
    to_sat.direction_enu = s_enu;
    rays.push_back(to_sat);
  }
  occluded.assign(rays.size(), 0);
  scene.OccludedBatch(rays, occluded);

  std::vector<DiffractionPath> paths;
  for (std::size_t k = 0; k < survivors.size(); ++k) {
    if (occluded[k] != 0) continue;
    paths.push_back(survivors[k]->path);
    paths.back().direct_los_blocked = los_blocked;
  }
  std::stable_sort(
      paths.begin(), paths.end(), [](const DiffractionPath& a, const DiffractionPath& b) {
        return a.extra_path_m < b.extra_path_m;
      });
  return paths;
}

}  // namespace canyon::raytrace
