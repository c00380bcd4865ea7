// Skymask computation: a per-azimuth search for the building boundary with occlusion rays, run
// on 16 lanes at once so each step is one Embree packet call.
#include "canyon/raytrace/skymask.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>

#include "canyon/parallel/parallel_for.h"

namespace canyon::raytrace {
namespace {

constexpr int kLanes = 16;
// Every point's circle is cut into this many sectors whatever the caller (one point or a grid,
// any thread count), so a point's skymask never depends on how it was scheduled: a warm-started
// search only ever looks back within its own sector.
constexpr int kSectors = 16;

// What one azimuth's search established: `lo` was seen blocked, `hi` open (or is the upper
// limit, assumed open), or the horizon itself was open.
struct Bracket {
  double lo = 0.0;
  double hi = 0.0;
  bool open_at_horizon = false;
};

// The search for the boundary elevation at one azimuth as a state machine: test_elevation() is
// the ray to trace next, Feed() takes its answer. Every tested elevation below the boundary is
// blocked and every one above is open (a monotone profile), so the invariant is
// lo < boundary <= hi and the search ends when hi - lo <= resolution.
class BoundarySearch {
 public:
  BoundarySearch(double max_elevation_rad, double resolution_rad)
      : max_(max_elevation_rad), resolution_(resolution_rad) {}

  // Without a previous azimuth: the horizon first (open sky costs one ray), then bisection of
  // [0, max].
  void StartCold() {
    cold_ = true;
    phase_ = Phase::kHorizon;
    test_ = 0.0;
  }
  // From a predicted boundary (extrapolated from the previous azimuths): probe just above and
  // just below it, which brackets the boundary with two rays where it is smooth; otherwise
  // gallop outwards with doubling steps, then bisect.
  void StartWarm(double predicted_rad) {
    cold_ = false;
    const double above = predicted_rad + 0.5 * resolution_;
    const double below = predicted_rad - 0.5 * resolution_;
    if (below <= 0.0) {  // at the horizon: one ray if it is open, else up from 0
      phase_ = Phase::kHorizon;
      test_ = 0.0;
      first_step_ = std::max(above, resolution_);
      return;
    }
    probe_below_ = below;
    if (above >= max_) {  // the upper limit is never traced; probe the lower side only
      hi_ = max_;
      phase_ = Phase::kProbeLo;
      test_ = below;
      return;
    }
    phase_ = Phase::kProbeHi;
    test_ = above;
  }

  bool done() const { return phase_ == Phase::kDone; }
  double test_elevation() const { return test_; }
  double result() const {
    return bracket_.open_at_horizon ? 0.0 : 0.5 * (bracket_.lo + bracket_.hi);
  }
  const Bracket& bracket() const { return bracket_; }

  void Feed(bool blocked) {
    if (!blocked && test_ <= 0.0) {  // open down to the horizon
      Finish(true);
      return;
    }
    switch (phase_) {
      case Phase::kHorizon:
        lo_ = 0.0;
        if (cold_) {
          hi_ = max_;
          Bisect();
        } else {
          delta_ = first_step_;
          GallopUp();
        }
        return;
      case Phase::kProbeHi:
        if (blocked) {
          lo_ = test_;
          delta_ = resolution_;
          GallopUp();
          return;
        }
        hi_ = test_;
        phase_ = Phase::kProbeLo;
        test_ = probe_below_;
        return;
      case Phase::kProbeLo:
        if (blocked) {
          lo_ = test_;
          Bisect();
          return;
        }
        hi_ = test_;
        delta_ = resolution_;
        GallopDown();
        return;
      case Phase::kGallopUp:
        if (blocked) {
          lo_ = test_;
          delta_ *= 2.0;
          GallopUp();
          return;
        }
        hi_ = test_;
        Bisect();
        return;
      case Phase::kGallopDown:
        if (blocked) {
          lo_ = test_;
          Bisect();
          return;
        }
        hi_ = test_;
        delta_ *= 2.0;
        GallopDown();
        return;
      case Phase::kBisect:
        (blocked ? lo_ : hi_) = test_;
        Bisect();
        return;
      case Phase::kDone:
        assert(false);
        return;
    }
  }

 private:
  enum class Phase { kHorizon, kProbeHi, kProbeLo, kGallopUp, kGallopDown, kBisect, kDone };

  void GallopUp() {
    if (lo_ + delta_ >= max_) {
      hi_ = max_;
      Bisect();
      return;
    }
    phase_ = Phase::kGallopUp;
    test_ = lo_ + delta_;
  }
  void GallopDown() {
    phase_ = Phase::kGallopDown;
    test_ = std::max(hi_ - delta_, 0.0);
  }
  void Bisect() {
    if (hi_ - lo_ <= resolution_) {
      Finish(false);
      return;
    }
    phase_ = Phase::kBisect;
    test_ = 0.5 * (lo_ + hi_);
  }
  void Finish(bool open_at_horizon) {
    bracket_ = Bracket{lo_, hi_, open_at_horizon};
    phase_ = Phase::kDone;
  }

  double max_, resolution_;
  bool cold_ = true;
  Phase phase_ = Phase::kDone;
  double test_ = 0.0, lo_ = 0.0, hi_ = 0.0, delta_ = 0.0;
  double probe_below_ = 0.0, first_step_ = 0.0;
  Bracket bracket_;
};

// One point being masked: its ray origin, the rotation of its horizon into the mesh frame, and
// where its elevations go.
struct PointJob {
  float origin[3] = {0.0f, 0.0f, 0.0f};
  Eigen::Matrix3d mesh_from_horizon = Eigen::Matrix3d::Identity();
  Skymask* out = nullptr;
};

// A run of consecutive azimuths of one point that one lane walks in order.
struct LaneTask {
  PointJob* point = nullptr;
  int az_begin = 0, az_end = 0;
  bool warm = false;  // warm-start each azimuth from the previous one in the run
};

struct AzimuthTable {
  std::vector<double> sin_az, cos_az;
  explicit AzimuthTable(const SkymaskOptions& options) {
    const int n = options.NumDistinctAzimuths();
    sin_az.resize(static_cast<std::size_t>(n));
    cos_az.resize(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
      const double az = k * options.azimuth_step_rad;
      sin_az[static_cast<std::size_t>(k)] = std::sin(az);
      cos_az[static_cast<std::size_t>(k)] = std::cos(az);
    }
  }
};

// Runs tasks on kLanes lanes: each round traces one ray per busy lane, as one rtcOccluded16
// packet (or kLanes rtcOccluded1 calls), and a lane that finishes its task takes the next.
class LaneEngine {
 public:
  LaneEngine(RTCScene scene, const AzimuthTable& azimuths, const SkymaskOptions& options)
      : scene_(scene), azimuths_(azimuths), options_(options) {}

  void Run(std::span<const LaneTask> tasks) {
    const double max_el = 0.5 * gnss::kPi;
    std::array<Lane, kLanes> lanes;
    for (Lane& lane : lanes)
      lane.search = BoundarySearch(max_el, options_.elevation_resolution_rad);
    std::size_t next_task = 0;
    auto take_task = [&](Lane& lane) {
      if (next_task == tasks.size()) {
        lane.task = nullptr;
        return;
      }
      lane.task = &tasks[next_task++];
      lane.az = lane.task->az_begin;
      lane.previous = lane.before_previous = std::numeric_limits<double>::quiet_NaN();
      lane.search.StartCold();
    };
    int busy = 0;
    for (Lane& lane : lanes) {
      take_task(lane);
      busy += lane.task != nullptr;
    }

    // The context stays INCOHERENT (rtcInitIntersectContext's default). The lanes' rays share
    // an origin but not a direction, and with RTC_INTERSECT_CONTEXT_FLAG_COHERENT Embree 3.13.5
    // let a horizontal ray of such a packet pass through a wall (SkymaskTest.PacketsEqualSingleRays
    // holds the regression).
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRay16 packet;
    alignas(64) int valid[kLanes];
    while (busy > 0) {
      for (int i = 0; i < kLanes; ++i) {
        const Lane& lane = lanes[static_cast<std::size_t>(i)];
        if (lane.task == nullptr) {
          valid[i] = 0;
          continue;
        }
        valid[i] = -1;
        const PointJob& p = *lane.task->point;
        const double el = lane.search.test_elevation();
        const double cos_el = std::cos(el);
        const auto k = static_cast<std::size_t>(lane.az);
        const Eigen::Vector3d d =
            p.mesh_from_horizon * Eigen::Vector3d(cos_el * azimuths_.sin_az[k],
                                                  cos_el * azimuths_.cos_az[k],
                                                  std::sin(el));
        packet.org_x[i] = p.origin[0];
        packet.org_y[i] = p.origin[1];
        packet.org_z[i] = p.origin[2];
        packet.tnear[i] = static_cast<float>(options_.t_near_m);
        packet.dir_x[i] = static_cast<float>(d.x());
        packet.dir_y[i] = static_cast<float>(d.y());
        packet.dir_z[i] = static_cast<float>(d.z());
        packet.time[i] = 0.0f;
        packet.tfar[i] = std::numeric_limits<float>::infinity();
        packet.mask[i] = 0xFFFFFFFFu;
        packet.id[i] = static_cast<unsigned>(i);
        packet.flags[i] = 0;
      }
      if (options_.packets) {
        rtcOccluded16(valid, scene_, &context, &packet);
      } else {
        TraceOneByOne(valid, context, packet);
      }
      for (int i = 0; i < kLanes; ++i) {
        Lane& lane = lanes[static_cast<std::size_t>(i)];
        if (lane.task == nullptr) continue;
        PointJob& p = *lane.task->point;
        ++p.out->rays_traced;
        // An occluded ray comes back with tfar = -inf.
        lane.search.Feed(packet.tfar[i] < 0.0f);
        if (!lane.search.done()) continue;
        const double result = lane.search.result();
        p.out->elevation_rad[static_cast<std::size_t>(lane.az)] = result;
        lane.before_previous = lane.previous;
        lane.previous = result;
        if (++lane.az < lane.task->az_end) {
          if (lane.task->warm) {
            lane.search.StartWarm(Predict(lane));
          } else {
            lane.search.StartCold();
          }
          continue;
        }
        take_task(lane);
        busy -= lane.task == nullptr;
      }
    }
  }

 private:
  struct Lane {
    const LaneTask* task = nullptr;
    int az = 0;
    BoundarySearch search{0.0, 0.0};
    // The last two results of this lane's task (NaN = none yet); 0 = open to the horizon.
    double previous = std::numeric_limits<double>::quiet_NaN();
    double before_previous = std::numeric_limits<double>::quiet_NaN();
  };

  // The boundary expected at the next azimuth: linear extrapolation of the last two where the
  // profile looks smooth (both blocked, a slope under kMaxSlope per step), else the last value.
  double Predict(const Lane& lane) const {
    constexpr double kMaxSlope_rad = 5.0 * gnss::kDegToRad;
    const double p1 = lane.previous, p2 = lane.before_previous;
    if (std::isnan(p2) || p1 <= 0.0 || p2 <= 0.0 || std::abs(p1 - p2) > kMaxSlope_rad) return p1;
    return std::clamp(2.0 * p1 - p2, 0.0, 0.5 * gnss::kPi);
  }

  // The same rays through rtcOccluded1, copied in and out of the packet's lanes.
  void TraceOneByOne(const int* valid, RTCIntersectContext& context, RTCRay16& packet) const {
    for (int i = 0; i < kLanes; ++i) {
      if (valid[i] == 0) continue;
      RTCRay ray;
      ray.org_x = packet.org_x[i];
      ray.org_y = packet.org_y[i];
      ray.org_z = packet.org_z[i];
      ray.tnear = packet.tnear[i];
      ray.dir_x = packet.dir_x[i];
      ray.dir_y = packet.dir_y[i];
      ray.dir_z = packet.dir_z[i];
      ray.time = 0.0f;
      ray.tfar = packet.tfar[i];
      ray.mask = packet.mask[i];
      ray.id = packet.id[i];
      ray.flags = 0;
      rtcOccluded1(scene_, &context, &ray);
      packet.tfar[i] = ray.tfar;
    }
  }

  RTCScene scene_;
  const AzimuthTable& azimuths_;
  const SkymaskOptions& options_;
};

PointJob MakeJob(const Scene& scene,
                 const Eigen::Vector3d& point_enu,
                 const SkymaskOptions& options,
                 Skymask& out) {
  PointJob job;
  for (int k = 0; k < 3; ++k) job.origin[k] = static_cast<float>(point_enu[k]);
  if (options.horizon == AzElHorizon::kReceiver) {
    job.mesh_from_horizon = scene.MeshFromLocalHorizon(point_enu);
  }
  out.azimuth_step_rad = options.azimuth_step_rad;
  out.elevation_rad.assign(static_cast<std::size_t>(options.NumDistinctAzimuths()) + 1, 0.0);
  out.rays_traced = 0;
  job.out = &out;
  return job;
}

// The lane tasks for a group of points. kBracketed: kSectors sectors per point, ordered
// sector-major so the lanes of a packet trace the same sector of neighbouring points (nearly
// parallel rays). kBisection: one task per azimuth, point-major, so a packet holds 16 adjacent
// azimuths of one point.
std::vector<LaneTask> MakeTasks(std::span<PointJob> jobs, const SkymaskOptions& options) {
  const int n = options.NumDistinctAzimuths();
  std::vector<LaneTask> tasks;
  if (options.search == SkymaskSearch::kBisection) {
    tasks.reserve(jobs.size() * static_cast<std::size_t>(n));
    for (PointJob& job : jobs) {
      for (int k = 0; k < n; ++k) tasks.push_back(LaneTask{&job, k, k + 1, false});
    }
    return tasks;
  }
  const int sectors = std::min(kSectors, n);
  tasks.reserve(jobs.size() * static_cast<std::size_t>(sectors));
  for (int s = 0; s < sectors; ++s) {
    const int begin = s * n / sectors, end = (s + 1) * n / sectors;
    for (PointJob& job : jobs) tasks.push_back(LaneTask{&job, begin, end, true});
  }
  return tasks;
}

void Finalise(Skymask& mask) {
  // Azimuth 360 repeats azimuth 0.
  mask.elevation_rad.back() = mask.elevation_rad.front();
}

}  // namespace

std::string SkymaskOptions::Validate() const {
  const double per_circle = 2.0 * gnss::kPi / azimuth_step_rad;
  if (!(azimuth_step_rad > 0.0 && per_circle >= 1.0 && per_circle <= 1e6 &&
        std::abs(per_circle - std::round(per_circle)) < 1e-6)) {
    return "SkymaskOptions::azimuth_step_rad = " + std::to_string(azimuth_step_rad) +
           ", must divide 2 pi into a whole number (at most 1e6) of steps";
  }
  if (!(elevation_resolution_rad > 0.0 && elevation_resolution_rad <= 0.5 * gnss::kPi)) {
    return "SkymaskOptions::elevation_resolution_rad = " +
           std::to_string(elevation_resolution_rad) + ", must be in (0, pi/2]";
  }
  if (!(t_near_m >= 0.0 && std::isfinite(t_near_m))) {
    return "SkymaskOptions::t_near_m = " + std::to_string(t_near_m) + ", must be >= 0";
  }
  return "";
}

int SkymaskOptions::NumDistinctAzimuths() const {
  return static_cast<int>(std::lround(2.0 * gnss::kPi / azimuth_step_rad));
}

double Skymask::ElevationAt(double azimuth_rad) const {
  if (elevation_rad.empty()) return 0.0;
  if (elevation_rad.size() == 1) return elevation_rad.front();
  const double two_pi = 2.0 * gnss::kPi;
  double az = std::fmod(azimuth_rad, two_pi);
  if (az < 0.0) az += two_pi;
  const double x = az / azimuth_step_rad;
  const auto last = elevation_rad.size() - 1;
  const auto k = std::min(static_cast<std::size_t>(x), last - 1);
  const double f = std::clamp(x - static_cast<double>(k), 0.0, 1.0);
  return (1.0 - f) * elevation_rad[k] + f * elevation_rad[k + 1];
}

bool Skymask::IsBlocked(const gnss::AzEl& direction) const {
  return direction.elevation_rad < ElevationAt(direction.azimuth_rad);
}

Skymask ComputeSkymask(const Scene& scene,
                       const Eigen::Vector3d& point_enu,
                       const SkymaskOptions& options) {
  assert(options.Validate().empty());
  Skymask mask;
  PointJob job = MakeJob(scene, point_enu, options, mask);
  const AzimuthTable azimuths(options);
  LaneEngine engine(static_cast<RTCScene>(scene.native_scene()), azimuths, options);
  engine.Run(MakeTasks(std::span<PointJob>(&job, 1), options));
  Finalise(mask);
  return mask;
}

std::vector<Skymask> ComputeSkymasks(const Scene& scene,
                                     std::span<const Eigen::Vector3d> points_enu,
                                     const SkymaskOptions& options,
                                     int threads) {
  assert(options.Validate().empty());
  std::vector<Skymask> masks(points_enu.size());
  if (points_enu.empty()) return masks;
  const AzimuthTable azimuths(options);
  // Groups of kLanes neighbouring points, one call of the parallel loop each: a group's lanes
  // share one packet engine, and each point writes only its own mask.
  const std::size_t groups = (points_enu.size() + kLanes - 1) / kLanes;
  parallel::ParallelFor(groups, threads, [&](std::size_t g) {
    LaneEngine engine(static_cast<RTCScene>(scene.native_scene()), azimuths, options);
    const std::size_t begin = g * kLanes;
    const std::size_t end = std::min(points_enu.size(), begin + kLanes);
    std::vector<PointJob> jobs;
    jobs.reserve(end - begin);
    for (std::size_t i = begin; i < end; ++i) {
      jobs.push_back(MakeJob(scene, points_enu[i], options, masks[i]));
    }
    engine.Run(MakeTasks(jobs, options));
    for (std::size_t i = begin; i < end; ++i) Finalise(masks[i]);
  });
  return masks;
}

std::string EnuGrid::Validate() const {
  if (!(spacing_m > 0.0 && std::isfinite(spacing_m))) {
    return "EnuGrid::spacing_m = " + std::to_string(spacing_m) + ", must be > 0";
  }
  if (!(min_en.allFinite() && max_en.allFinite() && std::isfinite(up_m))) {
    return "EnuGrid: corners and up_m must be finite";
  }
  if (!(max_en.x() >= min_en.x() && max_en.y() >= min_en.y())) {
    return "EnuGrid: max_en must be north-east of min_en";
  }
  const double cells = ((max_en - min_en) / spacing_m).array().floor().prod();
  if (!(cells <= 1e8)) return "EnuGrid: more than 1e8 points";
  return "";
}

std::vector<Eigen::Vector3d> GridPoints(const EnuGrid& grid) {
  assert(grid.Validate().empty());
  const double tolerance_m = 1e-9;
  const auto nx = static_cast<std::size_t>(std::floor(
                      (grid.max_en.x() - grid.min_en.x() + tolerance_m) / grid.spacing_m)) +
                  1;
  const auto ny = static_cast<std::size_t>(std::floor(
                      (grid.max_en.y() - grid.min_en.y() + tolerance_m) / grid.spacing_m)) +
                  1;
  std::vector<Eigen::Vector3d> points;
  points.reserve(nx * ny);
  for (std::size_t j = 0; j < ny; ++j) {
    for (std::size_t i = 0; i < nx; ++i) {
      points.emplace_back(grid.min_en.x() + static_cast<double>(i) * grid.spacing_m,
                          grid.min_en.y() + static_cast<double>(j) * grid.spacing_m,
                          grid.up_m);
    }
  }
  return points;
}

}  // namespace canyon::raytrace
