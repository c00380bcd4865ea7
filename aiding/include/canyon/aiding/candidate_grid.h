// Candidate positions of shadow matching and their skymasks, cached.
//
// Candidates lie on one lattice of the mesh's ENU frame, the points (i * spacing, j * spacing)
// for integers i, j, at a height; a search area is the lattice points within a radius of a
// centre. Because every search area of a CandidateGrid snaps to the same lattice, the search
// areas of successive epochs (a static receiver's scattered SPP fixes, a moving receiver's
// track) share most of their points, and each point's skymask is traced once: the cache is
// keyed by the lattice point (i, j, height), i.e. by the grid the point belongs to.
//
// A candidate is dropped when it is inside a building (the ray straight up leaves through the
// back of a surface, whose outward normal points up along it) or when its skymask is blocked
// up to the zenith at every azimuth (under a roof, an overhang, or in a building whose shell is
// not closed).
//
// A CandidateGrid is state the caller owns (one per receiver or per thread): not thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "canyon/gnss/constants.h"
#include "canyon/raytrace/scene.h"
#include "canyon/raytrace/skymask.h"

namespace canyon::aiding {

struct CandidateGridOptions {
  double radius_m = 40.0;  // search radius around the centre
  double spacing_m = 2.0;  // lattice spacing (east and north)
  raytrace::SkymaskOptions skymask;
  // A candidate whose skymask is at least this high at every azimuth is dropped (rad). The
  // skymask search reports a fully blocked azimuth at 90 deg minus half its resolution.
  double all_blocked_elevation_rad = 89.0 * gnss::kDegToRad;
  int threads = 0;  // for tracing new skymasks; 0 = all hardware threads
  // Cache size limit (lattice points). Beyond it, the points least recently used are dropped
  // (never those of the current search area). 50,000 points of 361 elevations are ~150 MB.
  std::size_t max_cached_points = 50000;

  std::string Validate() const;  // "" or "CandidateGridOptions::spacing_m = 0, must be > 0"
};

enum class CandidateState : std::uint8_t { kOutdoors, kInsideBuilding, kAllBlocked };

// A usable candidate: a lattice point outdoors, with its skymask.
struct Candidate {
  Eigen::Vector3d pos_enu = Eigen::Vector3d::Zero();  // mesh ENU, m
  // Owned by the grid; valid until the next call of CandidateGrid::Around.
  const raytrace::Skymask* skymask = nullptr;
};

// What one search area cost.
struct CandidateStats {
  int lattice_points = 0;   // within the radius
  int inside_building = 0;  // dropped
  int all_blocked = 0;      // dropped
  int traced = 0;           // points whose skymask was computed by this call
  int reused = 0;           // points found in the cache
  std::uint64_t rays = 0;   // occlusion rays of the new skymasks
};

class CandidateGrid {
 public:
  // scene must outlive the grid; options must be valid (asserted).
  CandidateGrid(const raytrace::Scene& scene, const CandidateGridOptions& options);

  // The outdoor candidates within options.radius_m of center_en (mesh ENU east, north, m), at
  // mesh ENU height up_m, rows south to north, each row west to east.
  std::vector<Candidate> Around(const Eigen::Vector2d& center_en,
                                double up_m,
                                CandidateStats* stats = nullptr);

  const CandidateGridOptions& options() const { return options_; }
  const raytrace::Scene& scene() const { return scene_; }
  std::size_t cached_points() const { return cache_.size(); }
  // Totals over the grid's life.
  std::uint64_t total_traced() const { return total_traced_; }
  std::uint64_t total_reused() const { return total_reused_; }

 private:
  struct Key {
    std::int64_t i = 0, j = 0, up_mm = 0;
    friend bool operator==(const Key&, const Key&) = default;
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const noexcept;
  };
  struct Entry {
    raytrace::Skymask skymask;
    CandidateState state = CandidateState::kOutdoors;
    std::uint64_t last_used = 0;
  };
  void Evict(std::uint64_t keep_generation);

  const raytrace::Scene& scene_;
  CandidateGridOptions options_;
  std::unordered_map<Key, Entry, KeyHash> cache_;
  std::uint64_t generation_ = 0;
  std::uint64_t total_traced_ = 0, total_reused_ = 0;
};


// The state of any point (mesh ENU), by the tests of CandidateGrid, and its skymask when it is
// outdoors (not cached; *skymask may be null).
CandidateState ClassifyPoint(const raytrace::Scene& scene,
                             const Eigen::Vector3d& point_enu,
                             const CandidateGridOptions& options,
                             raytrace::Skymask* skymask);

}  // namespace canyon::aiding
