// The measurement generator (sim/generator.h) against closed forms, in small hand-built cities
// whose walls are known planes, with synthesized ephemerides:
//  - an NLOS-only signal's code error is the extra path of the traced reflection (and the
//    image-method 2 h cos(incidence) of the wall it bounces on), and the pseudorange minus an
//    independent model of range, clocks, group delay and atmosphere is that error;
//  - LOS + multipath code errors stay within the early-late DLL bound of the correlator spacing
//    d and the other rays (rays recomputed here from the ray tracer and the propagation models):
//    a / (1 - a) min(delta, d/2) chips for the direct ray and one ray of amplitude a and delay
//    delta (tests/sim/correlator_test.cc), min((d/2) P, sum a_i^2 delta_i / (1 - P)) for the
//    power sum of rays of total relative power P;
//  - the carrier ambiguity is constant over a continuous track and drawn anew after a loss of
//    lock, which the RINEX LLI flags, and the RINEX carrier minus the code gives it back; with
//    NLOS rays the same holds over every carrier lock, and no phase is written without one;
//  - a seed gives byte-identical files whatever the thread count and block size; another seed
//    does not.
#include "canyon/sim/generator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "canyon/citymodels/city_mesh.h"
#include "canyon/gnss/atmosphere.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/orbit.h"
#include "canyon/raytrace/diffraction.h"
#include "canyon/raytrace/edges.h"
#include "canyon/raytrace/facets.h"
#include "canyon/raytrace/los.h"
#include "canyon/raytrace/reflection.h"
#include "canyon/raytrace/scene.h"
#include "canyon/sim/constellation.h"
#include "canyon/sim/correlator.h"
#include "canyon/sim/outputs.h"
#include "canyon/sim/propagation.h"
#include "canyon/sim/receiver_model.h"
#include "canyon/sim/tracking.h"
#include "rtklib_peer.h"
#include "run_command.h"

namespace canyon::sim {
namespace {

using citymodels::CityMesh;
using citymodels::Material;
using gnss::Constellation;
using gnss::GpsTime;
using gnss::kDegToRad;
using gnss::kSpeedOfLight_mps;

// Tsim Sha Tsui, on the ground.
gnss::Geodetic Origin() { return {22.2983 * kDegToRad, 114.1792 * kDegToRad, 0.0}; }
GpsTime Start() { return gnss::GpsTimeFromCivil(gnss::CivilTime{2020, 6, 3, 3, 0, 0}); }

std::array<bool, gnss::kNumConstellations> Systems(std::initializer_list<Constellation> list) {
  std::array<bool, gnss::kNumConstellations> s{};
  for (Constellation c : list) s[gnss::Index(c)] = true;
  return s;
}

gnss::NavData Nav(const std::array<bool, gnss::kNumConstellations>& systems, double duration_s) {
  SyntheticNavOptions o;
  o.toe = Start();
  o.end = Start() + duration_s;
  o.seed = 5;
  return SynthesizeNavData(systems, o);
}

// A closed axis-aligned box, faces counter-clockwise seen from outside.
void AddBox(CityMesh& mesh, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, Material m) {
  const std::int32_t b = mesh.AddBuilding("b" + std::to_string(mesh.NumBuildings()));
  using V = Eigen::Vector3d;
  const auto quad = [&](const V& a, const V& bb, const V& c, const V& d, Material mat) {
    mesh.AddTriangle(a, bb, c, b, mat);
    mesh.AddTriangle(a, c, d, b, mat);
  };
  const double x0 = lo.x(), y0 = lo.y(), z0 = lo.z(), x1 = hi.x(), y1 = hi.y(), z1 = hi.z();
  quad(V(x0, y0, z0), V(x0, y0, z1), V(x0, y1, z1), V(x0, y1, z0), m);                    // -x
  quad(V(x1, y0, z0), V(x1, y1, z0), V(x1, y1, z1), V(x1, y0, z1), m);                    // +x
  quad(V(x0, y0, z0), V(x1, y0, z0), V(x1, y0, z1), V(x0, y0, z1), m);                    // -y
  quad(V(x0, y1, z0), V(x0, y1, z1), V(x1, y1, z1), V(x1, y1, z0), m);                    // +y
  quad(V(x0, y0, z0), V(x0, y1, z0), V(x1, y1, z0), V(x1, y0, z0), Material::kConcrete);  // floor
  quad(V(x0, y0, z1), V(x1, y0, z1), V(x1, y1, z1), V(x0, y1, z1), Material::kConcrete);  // roof
}

// A city with its scene, facets and edges (as scenarios/src/runner.cc builds them).
struct City {
  CityMesh mesh;
  std::unique_ptr<raytrace::Scene> scene;
  std::optional<raytrace::FacetSet> facets;
  std::optional<raytrace::EdgeSet> edges;

  explicit City(CityMesh m) : mesh(std::move(m)) {
    mesh.origin = Origin();
    std::string error;
    scene = raytrace::Scene::Build(mesh, &error);
    EXPECT_TRUE(scene) << error;
    facets = raytrace::FacetSet::Build(mesh);
    edges = raytrace::EdgeSet::Build(*scene);
  }
  CityPropagation propagation() const { return {scene.get(), &*facets, &*edges}; }
  Eigen::Vector3d Enu(const Eigen::Vector3d& pos_ecef) const {
    return gnss::LocalEnuFrame(mesh.origin).EnuFromEcef(pos_ecef);
  }
};

// A street running east-west between two long slabs: the north one's south face is the plane
// y = kNorthWall_m (normal -y), the south one's north face y = -kSouthWall_m (normal +y).
constexpr double kNorthWall_m = 10.0;
constexpr double kSouthWall_m = 10.0;
CityMesh StreetBetweenSlabs(double north_height_m, double south_height_m) {
  CityMesh mesh;
  AddBox(mesh, {-150.0, kNorthWall_m, 0.0}, {150.0, 40.0, north_height_m}, Material::kConcrete);
  AddBox(mesh, {-150.0, -40.0, 0.0}, {150.0, -kSouthWall_m, south_height_m}, Material::kGlass);
  return mesh;
}

gnss::Geodetic GeodeticAtEnu(const Eigen::Vector3d& enu) {
  return gnss::GeodeticFromEcef(gnss::LocalEnuFrame(Origin()).EcefFromEnu(enu));
}

ReceiverSetup Receiver(const std::string& id,
                       const std::string& model,
                       const Eigen::Vector3d& enu) {
  ReceiverSetup rx;
  rx.id = id;
  rx.model = *ReceiverModelByName(model);
  rx.motion = ReceiverMotion::Static(GeodeticAtEnu(enu));
  return rx;
}

SimulationOptions Options(double duration_s,
                          double interval_s,
                          const std::array<bool, gnss::kNumConstellations>& systems) {
  SimulationOptions o;
  o.start = Start();
  o.duration_s = duration_s;
  o.interval_s = interval_s;
  o.systems = systems;
  o.threads = 2;
  o.seed = 11;
  return o;
}

const gnss::ObsValue* CodeOf(const gnss::ObsData& obs,
                             std::size_t epoch,
                             const gnss::SatId& sat,
                             char type) {
  for (const gnss::SatObservation& so : obs.epochs.at(epoch).sats) {
    if (so.sat != sat) continue;
    const gnss::ObsCode code = sat.constellation == Constellation::kBeidou
                                   ? gnss::ObsCode{type, '2', 'I'}
                                   : gnss::ObsCode{type, '1', 'C'};
    return obs.Find(so, code);
  }
  return nullptr;
}

// An independent model of a GPS L1 C/A pseudorange without its code error: the emission
// instant from tau = |R3(-omega tau) r_sat(T - tau) - r_rx| / c at the true reception time T,
// the satellite clock at emission, TGD, Klobuchar and Saastamoinen (humidity 0.7: no
// atmosphere residuals).
struct ModelledGps {
  double pseudorange_m = 0.0;
  double iono_m = 0.0;
  double tropo_m = 0.0;
  double group_delay_m = 0.0;
};
ModelledGps ModelGpsPseudorange(const gnss::NavData& nav,
                                const gnss::SatId& sat,
                                const ReceiverTruth& truth,
                                const gnss::EphemerisSelectionOptions& selection) {
  double tau_s = 0.07;
  gnss::SatState state;
  Eigen::Vector3d sat_ecef;
  for (int i = 0; i < 8; ++i) {
    state = *gnss::BroadcastSatState(nav, sat, truth.true_time - tau_s, selection);
    sat_ecef = Eigen::AngleAxisd(-gnss::kGpsEarthRate_radps * tau_s, Eigen::Vector3d::UnitZ()) *
               state.pos_ecef;
    tau_s = (sat_ecef - truth.pos_ecef).norm() / kSpeedOfLight_mps;
  }
  const gnss::Geodetic rx_geo = gnss::GeodeticFromEcef(truth.pos_ecef);
  const gnss::AzEl azel = gnss::AzElFromEcef(truth.pos_ecef, sat_ecef);
  ModelledGps m;
  const gnss::KeplerEphemeris* eph =
      gnss::SelectKepler(nav, sat, truth.true_time - tau_s, selection);
  m.group_delay_m =
      kSpeedOfLight_mps * gnss::BroadcastGroupDelay_s(*eph, gnss::ObsCode{'C', '1', 'C'});
  m.iono_m = gnss::KlobucharL1Delay_m(nav.gps_klobuchar, truth.true_time, rx_geo, azel);
  m.tropo_m = gnss::SaastamoinenDelay_m(rx_geo, azel.elevation_rad, 0.7);
  m.pseudorange_m = (sat_ecef - truth.pos_ecef).norm() +
                    kSpeedOfLight_mps * (truth.clock_bias_s - state.clock_bias_s) +
                    m.group_delay_m + m.iono_m + m.tropo_m;
  return m;
}

// ---------------------------------------------------------------------------------------------
// a. NLOS-only delay

TEST(GeneratorTest, NlosOnlyDelayIsTheTracedExtraPath) {
  // The south slab (20 m) hides southern satellites below ~60 deg from a receiver in the
  // street; the north slab's south face (60 m) reflects them back down to it when they stand
  // above ~30 deg (the leg from the bounce to the satellite clears the south slab).
  const City city(StreetBetweenSlabs(60.0, 20.0));
  const auto systems = Systems({Constellation::kGps,
                                Constellation::kGlonass,
                                Constellation::kGalileo,
                                Constellation::kBeidou});
  const double duration_s = 600.0;
  const gnss::NavData nav = Nav(systems, duration_s);
  SimulationOptions o = Options(duration_s, 10.0, systems);
  o.models.multipath = false;
  o.models.noise = false;
  o.models.atmosphere_residuals = false;
  o.models.diffraction = false;
  const std::vector<Eigen::Vector3d> positions = {
      {0.0, 0.0, 1.5}, {40.0, 3.0, 1.5}, {-70.0, -4.0, 2.0}, {100.0, 6.0, 1.5}};
  std::vector<ReceiverSetup> receivers;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    receivers.push_back(Receiver("R" + std::to_string(i), "ublox-f9p", positions[i]));
  }
  const SimulationResult result = Simulate(receivers, nav, city.propagation(), o);
  ASSERT_EQ(result.receivers.size(), receivers.size());

  raytrace::ReflectionOptions reflection = o.reflection;
  reflection.max_order = 1;
  int nlos = 0, on_north_wall = 0, gps_checked = 0, los_checked = 0, blocked = 0;
  double worst_label_m = 0.0, worst_wall_m = 0.0, worst_pseudorange_m = 0.0;
  for (std::size_t r = 0; r < receivers.size(); ++r) {
    const ReceiverRun& run = result.receivers[r];
    for (const SatelliteLabel& l : run.labels) {
      const ReceiverTruth& truth = run.truth.at(l.epoch);
      const Eigen::Vector3d rx_enu = city.Enu(truth.pos_ecef);
      const gnss::ObsValue* code = CodeOf(run.obs, l.epoch, l.sat, 'C');
      EXPECT_EQ(code != nullptr, l.tracked) << l.sat.ToString();  // absent, never 0
      if (l.signal_class == SignalClass::kBlocked) {
        ++blocked;
        EXPECT_FALSE(l.tracked);
        continue;
      }
      if (l.signal_class == SignalClass::kLos) {
        EXPECT_NEAR(l.code_error_m, 0.0, 1e-9);  // the DLL's bisection, not exactly 0
        EXPECT_EQ(l.first_delay_m, 0.0);
      } else {
        ASSERT_EQ(l.signal_class, SignalClass::kNlos) << "multipath and diffraction are off";
        ++nlos;
        const std::vector<raytrace::ReflectionPath> paths =
            raytrace::FindReflections(*city.scene, *city.facets, rx_enu, l.azel, reflection);
        ASSERT_FALSE(paths.empty()) << l.sat.ToString();
        EXPECT_TRUE(paths.front().direct_los_blocked);
        const double extra_m = paths.front().extra_path_m;  // the shortest, FindReflections sorts
        EXPECT_NEAR(l.code_error_m, extra_m, 1e-3) << run.id << " " << l.sat.ToString();
        EXPECT_NEAR(l.first_delay_m, extra_m, 1e-3);
        EXPECT_EQ(l.num_rays_used, 1);
        worst_label_m = std::max(worst_label_m, std::abs(l.code_error_m - extra_m));
        // Image method on the plane y = kNorthWall_m: 2 h cos(incidence), h the receiver's
        // distance from the plane, cos(incidence) = n . s with n = -y.
        const raytrace::Bounce& bounce = paths.front().last_bounce();
        if (std::abs(bounce.point_enu.y() - kNorthWall_m) < 1e-6) {
          ++on_north_wall;
          const Eigen::Vector3d s = raytrace::MeshDirectionToSatellite(
              city.mesh.origin, rx_enu, l.azel, raytrace::AzElHorizon::kReceiver);
          const double closed_form_m = 2.0 * (kNorthWall_m - rx_enu.y()) * (-s.y());
          EXPECT_NEAR(l.code_error_m, closed_form_m, 1e-3) << l.sat.ToString();
          worst_wall_m = std::max(worst_wall_m, std::abs(l.code_error_m - closed_form_m));
        }
      }
      if (!l.tracked || l.sat.constellation != Constellation::kGps) continue;
      // The RINEX pseudorange minus everything but the code error (rounded to the mm in RINEX).
      const ModelledGps m = ModelGpsPseudorange(nav, l.sat, truth, o.ephemeris);
      EXPECT_NEAR(l.iono_m, m.iono_m, 1e-6);
      EXPECT_NEAR(l.tropo_m, m.tropo_m, 1e-6);
      const double residual_m = code->value - m.pseudorange_m;
      EXPECT_NEAR(residual_m, l.code_error_m, 1e-3) << run.id << " " << l.sat.ToString();
      EXPECT_NEAR(l.pseudorange_error_m, l.code_error_m, 0.0);  // no noise
      worst_pseudorange_m = std::max(worst_pseudorange_m, std::abs(residual_m - l.code_error_m));
      if (l.signal_class == SignalClass::kNlos)
        ++gps_checked;
      else
        ++los_checked;
    }
  }
  std::printf(
      "NLOS labels %d (%d on the north wall), blocked %d; GPS pseudoranges checked: %d NLOS, "
      "%d LOS; max |code error - traced extra path| %.2e m, - 2 h cos(i) %.2e m, "
      "|P - model - code error| %.2e m\n",
      nlos,
      on_north_wall,
      blocked,
      gps_checked,
      los_checked,
      worst_label_m,
      worst_wall_m,
      worst_pseudorange_m);
  EXPECT_GE(nlos, 50);
  EXPECT_GE(on_north_wall, 20);
  EXPECT_GE(gps_checked, 10);
  EXPECT_GE(los_checked, 10);
}

// ---------------------------------------------------------------------------------------------
// b. Multipath within the correlator's bound

TEST(GeneratorTest, MultipathCodeErrorWithinTheCorrelatorBound) {
  // The street, and west of it a tower across an open square whose east face sends long
  // reflections (100-300 m, beyond half a chip) to the receivers in the square.
  CityMesh mesh = StreetBetweenSlabs(50.0, 30.0);
  AddBox(mesh, {-420.0, -60.0, 0.0}, {-380.0, 60.0, 100.0}, Material::kGlass);
  const City city(std::move(mesh));
  // BPSK signals only: the bounds below are the triangle correlation's.
  const auto systems =
      Systems({Constellation::kGps, Constellation::kGlonass, Constellation::kBeidou});
  const double duration_s = 600.0;
  const gnss::NavData nav = Nav(systems, duration_s);
  SimulationOptions o = Options(duration_s, 15.0, systems);
  o.models.noise = false;
  o.models.atmosphere_residuals = false;
  const std::vector<Eigen::Vector3d> positions = {{0.0, 0.0, 1.5},
                                                  {20.0, 5.0, 1.5},
                                                  {-35.0, -6.0, 1.5},
                                                  {80.0, 8.0, 2.5},
                                                  {-120.0, 2.0, 1.5},
                                                  {140.0, -8.5, 1.5},
                                                  {-250.0, 0.0, 1.5},
                                                  {-240.0, 35.0, 1.5},
                                                  {-290.0, -30.0, 1.5}};
  // The two ways the correlators may combine the rays, whatever the built-in models choose:
  // the direct ray with the shortest other one, coherently (GNSS-RUMS), and every ray in power.
  std::vector<ReceiverSetup> receivers;
  for (const std::string model : {"ublox-m8t", "ublox-f9p"}) {
    for (const RayCombination combination :
         {RayCombination::kCoherentShortest, RayCombination::kPowerSum}) {
      for (const bool follow : {false, true}) {  // the DLL on the first ray, on the acquired peak
        for (std::size_t i = 0; i < positions.size(); ++i) {
          ReceiverSetup rx = Receiver(model + "-" + std::string(ToString(combination)) +
                                          (follow ? "-acquired-" : "-first-") + std::to_string(i),
                                      model,
                                      positions[i]);
          rx.model.correlator.combination = combination;
          rx.model.correlator.num_shortest = 2;
          rx.model.correlator.follow_acquired_peak = follow;
          receivers.push_back(rx);
        }
      }
    }
  }
  const SimulationResult result = Simulate(receivers, nav, city.propagation(), o);

  raytrace::ReflectionOptions reflection = o.reflection;
  reflection.max_order = 1;
  // Per (combination, spacing): LOS+multipath labels, those with a visible error.
  std::map<std::pair<std::string, double>, int> multipath, nonzero, beyond_half_spacing;
  std::map<std::pair<std::string, double>, double> worst_ratio;
  int strong = 0;
  double largest_m = 0.0;
  for (std::size_t r = 0; r < receivers.size(); ++r) {
    const ReceiverSetup& rx = receivers[r];
    const RayCombination combination = rx.model.correlator.combination;
    const std::string name(ToString(combination));
    for (const SatelliteLabel& l : result.receivers[r].labels) {
      if (l.signal_class == SignalClass::kLos) {
        EXPECT_NEAR(l.code_error_m, 0.0, 1e-9);
        continue;
      }
      if (l.signal_class != SignalClass::kMultipath) continue;
      // The rays again, from the ray tracer and the propagation models.
      const Eigen::Vector3d rx_enu = city.Enu(result.receivers[r].truth.at(l.epoch).pos_ecef);
      const int k = l.sat.constellation == Constellation::kGlonass
                        ? *gnss::GlonassFrequencyNumber(nav, l.sat)
                        : 0;
      const SignalSpec signal = SimulatedSignal(l.sat.constellation, k);
      std::vector<Ray> others;
      for (const raytrace::ReflectionPath& p :
           raytrace::FindReflections(*city.scene, *city.facets, rx_enu, l.azel, reflection)) {
        others.push_back(ReflectionRay(
            p, signal.carrier_hz, l.azel.elevation_rad, rx.model.antenna, o.propagation));
      }
      for (const raytrace::DiffractionPath& p :
           raytrace::FindDiffractions(*city.scene, *city.edges, rx_enu, l.azel, o.diffraction)) {
        others.push_back(DiffractionRay(
            p, signal.carrier_hz, l.azel.elevation_rad, rx.model.antenna, o.propagation));
      }
      ASSERT_FALSE(others.empty()) << "a multipath label needs a second ray";
      const double d = rx.model.correlator.SpacingFor(signal.shape);
      double bound_m = 0.0;
      if (combination == RayCombination::kCoherentShortest) {
        EXPECT_EQ(l.num_rays_used, 2);  // the direct ray and the shortest other
        const Ray& second =
            *std::min_element(others.begin(), others.end(), [](const Ray& x, const Ray& y) {
              return x.delay_m < y.delay_m;
            });
        // One ray of relative amplitude a < 1 and delay delta (chips) beside the direct one:
        // |error| <= (d/2) a / (1 - a) chips for any delay and phase (correlator_test.cc,
        // ErrorNeverExceedsTheBound), and below d/2 the small-delay envelope a delta cos(phi) /
        // (1 + a cos(phi)) (coherent) or delta (a^2 + a cos(phi)) / (1 + a^2 + 2 a cos(phi))
        // (non-coherent power) stays within a delta / (1 - a): together a / (1 - a) min(delta,
        // d/2).
        const double a = std::abs(second.amplitude);
        if (a >= 0.95) {
          ++strong;  // the bound says little that close to 1
          continue;
        }
        const double delta = second.delay_m / signal.chip_length_m;
        if (delta > 0.5 * d) ++beyond_half_spacing[{name, d}];
        bound_m = a / (1.0 - a) * std::min(delta, 0.5 * d) * signal.chip_length_m;
      } else {
        // The correlators follow the direct peak (the largest correlation here): the rays
        // within 20 dB of the direct one (amplitude >= 0.1, CorrelatorOptions::
        // prune_below_strongest_db) and within its reach of 1 + d/2 chips, at most max_rays.
        int followed = 1;
        for (const Ray& ray : others) {
          followed += std::abs(ray.amplitude) >= 0.1 &&
                      ray.delay_m / signal.chip_length_m < 1.0 + 0.5 * d;
        }
        EXPECT_EQ(l.num_rays_used, rx.model.correlator.follow_acquired_peak
                                       ? std::min(followed, rx.model.correlator.max_rays)
                                       : static_cast<int>(others.size()) + 1);
        // Power sum: the discriminator is 2 x (2 - d) for the direct ray inside |x| <= d/2, and
        // each other ray (a_i, delta_i) adds a_i^2 (L(u)^2 - L(u + d)^2), at most a_i^2 (2 - d)
        // min(d, 2 |x - delta_i|) in size. At the zero crossing, with P = sum a_i^2 < 1:
        // |x| <= sum a_i^2 min(d/2, |x| + delta_i), so |x| <= min((d/2) P,
        // sum a_i^2 delta_i / (1 - P)) chips.
        double power = 0.0, power_delay = 0.0;
        for (const Ray& ray : others) {
          power += std::norm(ray.amplitude);
          power_delay += std::norm(ray.amplitude) * ray.delay_m / signal.chip_length_m;
        }
        if (power >= 0.95) {
          ++strong;
          continue;
        }
        bound_m = std::min(0.5 * d * power, power_delay / (1.0 - power)) * signal.chip_length_m;
      }
      ++multipath[{name, d}];
      if (std::abs(l.code_error_m) > 1e-3) ++nonzero[{name, d}];
      largest_m = std::max(largest_m, std::abs(l.code_error_m));
      // (The DLL's root is bisected to 1e-10 chip.)
      EXPECT_LE(std::abs(l.code_error_m), bound_m + 1e-6)
          << rx.id << " " << l.sat.ToString() << " d " << d << " rays " << others.size() + 1;
      if (bound_m > 1e-3) {
        worst_ratio[{name, d}] =
            std::max(worst_ratio[{name, d}], std::abs(l.code_error_m) / bound_m);
      }
    }
  }
  for (const auto& [key, n] : multipath) {
    std::printf(
        "%-17s spacing %.2f chip: %4d LOS+multipath labels, %4d with |code error| > 1 mm, "
        "%4d with the second ray beyond d/2, max |error| / bound %.3f\n",
        key.first.c_str(),
        key.second,
        n,
        nonzero[key],
        beyond_half_spacing[key],
        worst_ratio[key]);
    EXPECT_GE(n, 50) << key.first << " " << key.second;
    EXPECT_GE(nonzero[key], 10) << key.first << " " << key.second;
    if (key.first == "coherent-shortest") {
      EXPECT_GE(beyond_half_spacing[key], 5) << "the spacing must limit some errors";
    }
  }
  std::printf("largest |code error| %.3f m; %d labels left out with a (or sum a^2) >= 0.95\n",
              largest_m,
              strong);
  EXPECT_EQ(multipath.size(), 4u);  // 2 combinations x 1 (M8T) and 0.5 (F9P) chip
  EXPECT_GT(largest_m, 0.1);
}

// ---------------------------------------------------------------------------------------------
// c. Ambiguities, loss of lock and LLI

// A street of separate blocks with gaps between them (north side y in [8, 30], south side
// y in [-30, -8], 20 m blocks every 32 m, 25-40 m high).
CityMesh StreetOfBlocks() {
  CityMesh mesh;
  for (int i = -7; i <= 7; ++i) {
    const double x0 = i * 32.0 - 10.0;
    AddBox(mesh, {x0, 8.0, 0.0}, {x0 + 20.0, 30.0, 25.0 + 10.0 * (i & 1)}, Material::kConcrete);
    AddBox(
        mesh, {x0 + 14.0, -30.0, 0.0}, {x0 + 34.0, -8.0, 40.0 - 10.0 * (i & 1)}, Material::kGlass);
  }
  return mesh;
}

// A u-blox M8T driving east along the street's centre line from x = -150 m to +150 m.
ReceiverSetup Car(double duration_s) {
  ReceiverSetup car;
  car.id = "CAR";
  car.model = *ReceiverModelByName("ublox-m8t");
  car.motion = ReceiverMotion::Trajectory(
      {{0.0, GeodeticAtEnu({-150.0, 0.0, 1.5})}, {duration_s, GeodeticAtEnu({150.0, 0.0, 1.5})}});
  return car;
}

TEST(GeneratorTest, AmbiguityConstantOverATrackAndRedrawnAfterLossOfLock) {
  // A street of separate blocks with gaps between them: a car driving along it at 2.5 m/s sees
  // the satellites across the street through the gaps and loses them behind the blocks. With
  // reflections and diffraction off a hidden satellite sends nothing, so its track ends.
  const City city(StreetOfBlocks());
  const auto systems = Systems({Constellation::kGps,
                                Constellation::kGlonass,
                                Constellation::kGalileo,
                                Constellation::kBeidou});
  const double duration_s = 120.0;
  const gnss::NavData nav = Nav(systems, duration_s);
  SimulationOptions o = Options(duration_s, 1.0, systems);
  o.models.reflections = false;
  o.models.diffraction = false;
  o.models.multipath = false;
  o.models.noise = false;  // no cycle slips: a lock's ambiguity can only change at a new lock
  o.models.atmosphere_residuals = false;
  ReceiverSetup car = Car(duration_s);
  // Every direct signal above the carrier threshold (whatever the model's calibration), so
  // that a code track and its carrier lock begin and end together.
  car.model.tracking.carrier_threshold_dbhz = 20.0;
  const SimulationResult result = Simulate({car}, nav, city.propagation(), o);
  const ReceiverRun& run = result.receivers.at(0);
  EXPECT_NEAR(
      (city.Enu(run.truth.back().pos_ecef) - Eigen::Vector3d(150.0, 0.0, 1.5)).norm(), 0.0, 1e-3);

  struct Last {
    std::size_t epoch = 0;
    int track = -1;
    std::int64_t ambiguity = 0;
  };
  std::map<gnss::SatId, Last> last;
  std::map<std::pair<gnss::SatId, int>, std::int64_t> ambiguity_of_track;
  int tracked = 0, reacquisitions = 0, redrawn = 0, gps_phase_checked = 0;
  double worst_cycles = 0.0;
  const double lambda_m = kSpeedOfLight_mps / gnss::kGpsL1_hz;
  for (const SatelliteLabel& l : run.labels) {
    if (!l.tracked) continue;
    ++tracked;
    const gnss::ObsValue* phase = CodeOf(run.obs, l.epoch, l.sat, 'L');
    ASSERT_NE(phase, nullptr) << "LOS signals are above the carrier threshold";
    EXPECT_EQ(phase->lli, l.lli);
    const auto [it, first_of_track] =
        ambiguity_of_track.emplace(std::make_pair(l.sat, l.track), l.ambiguity_cycles);
    if (!first_of_track) {
      EXPECT_EQ(l.ambiguity_cycles, it->second) << l.sat.ToString() << " track " << l.track;
      EXPECT_EQ(l.lli & kLliLossOfLock, 0) << l.sat.ToString() << " epoch " << l.epoch;
      EXPECT_EQ(l.epoch, last[l.sat].epoch + 1) << "a track is continuous";
    } else {
      // A new track starts a new carrier lock: LLI bit 0, in the labels and in the RINEX.
      EXPECT_NE(l.lli & kLliLossOfLock, 0) << l.sat.ToString() << " epoch " << l.epoch;
      EXPECT_NE(phase->lli & kLliLossOfLock, 0);
      if (const auto p = last.find(l.sat); p != last.end()) {
        ++reacquisitions;
        EXPECT_EQ(l.track, p->second.track + 1);
        EXPECT_GT(l.epoch, p->second.epoch + 1) << "a new track follows a loss of lock";
        if (l.ambiguity_cycles != p->second.ambiguity) ++redrawn;
      } else {
        EXPECT_EQ(l.track, 0);
      }
    }
    last[l.sat] = {l.epoch, l.track, l.ambiguity_cycles};
    if (l.sat.constellation != Constellation::kGps) continue;
    // L lambda - P = -2 I - c TGD + N lambda for a direct ray alone: the RINEX carrier and code
    // give back the label's ambiguity (plus the half cycle while LLI bit 1 says unresolved).
    const gnss::ObsValue* code = CodeOf(run.obs, l.epoch, l.sat, 'C');
    const ModelledGps m = ModelGpsPseudorange(nav, l.sat, run.truth.at(l.epoch), o.ephemeris);
    const double n_cycles =
        phase->value - (code->value - 2.0 * l.iono_m - m.group_delay_m) / lambda_m;
    double offset = n_cycles - static_cast<double>(l.ambiguity_cycles);
    if ((l.lli & kLliHalfCycle) != 0 && std::abs(offset - 0.5) < 0.1) offset -= 0.5;
    EXPECT_NEAR(offset, 0.0, 0.01) << l.sat.ToString() << " epoch " << l.epoch;
    worst_cycles = std::max(worst_cycles, std::abs(offset));
    ++gps_phase_checked;
  }
  std::printf(
      "%d tracked labels, %zu tracks, %d reacquisitions (%d with a new ambiguity); GPS "
      "carrier - code vs ambiguity: %d epochs, max %.4f cycles\n",
      tracked,
      ambiguity_of_track.size(),
      reacquisitions,
      redrawn,
      gps_phase_checked,
      worst_cycles);
  EXPECT_GE(reacquisitions, 5);
  EXPECT_EQ(redrawn, reacquisitions);
  EXPECT_GE(gps_phase_checked, 100);
}

TEST(GeneratorTest, AmbiguityConstantOverEveryCarrierLockWithNlos) {
  // The same drive with reflections, diffraction and multipath: hidden satellites often stay
  // tracked through NLOS rays, too weak for the carrier, which then locks again with a new
  // ambiguity inside the same code track. The label's `track` counts code tracks; a carrier
  // lock is a run of epochs with a carrier phase, opened by LLI bit 0. While the carrier is
  // not locked the RINEX must carry no phase at all (tracking.h, TrackEpoch::carrier_valid).
  const City city(StreetOfBlocks());
  const auto systems = Systems({Constellation::kGps,
                                Constellation::kGlonass,
                                Constellation::kGalileo,
                                Constellation::kBeidou});
  const double duration_s = 120.0;
  const gnss::NavData nav = Nav(systems, duration_s);
  SimulationOptions o = Options(duration_s, 1.0, systems);
  o.models.noise = false;
  o.models.atmosphere_residuals = false;
  const ReceiverSetup car = Car(duration_s);
  const SimulationResult result = Simulate({car}, nav, city.propagation(), o);
  const ReceiverRun& run = result.receivers.at(0);
  struct Lock {
    std::size_t last_epoch = 0;
    int track = -1;
    std::int64_t ambiguity = 0;
    bool open = false;
  };
  std::map<gnss::SatId, Lock> locks;
  int carrier_epochs = 0, new_locks = 0, relocks_in_track = 0, gps_checked = 0, nlos_checked = 0;
  double worst_cycles = 0.0;
  const double lambda_m = kSpeedOfLight_mps / gnss::kGpsL1_hz;
  for (const SatelliteLabel& l : run.labels) {
    Lock& lock = locks[l.sat];
    const gnss::ObsValue* phase = l.tracked ? CodeOf(run.obs, l.epoch, l.sat, 'L') : nullptr;
    const bool continues = lock.open && phase != nullptr && l.epoch == lock.last_epoch + 1;
    if (phase == nullptr) {
      lock.open = false;
      EXPECT_EQ(l.lli, 0);
      continue;
    }
    ++carrier_epochs;
    EXPECT_EQ(phase->lli, l.lli);
    if (continues) {
      EXPECT_EQ(l.ambiguity_cycles, lock.ambiguity) << l.sat.ToString() << " epoch " << l.epoch;
      EXPECT_EQ(l.lli & kLliLossOfLock, 0) << l.sat.ToString() << " epoch " << l.epoch;
    } else {
      EXPECT_NE(l.lli & kLliLossOfLock, 0) << l.sat.ToString() << " epoch " << l.epoch;
      ++new_locks;
      if (l.track == lock.track) ++relocks_in_track;
    }
    lock = {l.epoch, l.track, l.ambiguity_cycles, true};
    if (l.sat.constellation != Constellation::kGps) continue;
    // L lambda - P = -2 I - c TGD + carrier error - code error + N lambda.
    const gnss::ObsValue* code = CodeOf(run.obs, l.epoch, l.sat, 'C');
    const ModelledGps m = ModelGpsPseudorange(nav, l.sat, run.truth.at(l.epoch), o.ephemeris);
    const double n_cycles = phase->value - (code->value - 2.0 * l.iono_m - m.group_delay_m +
                                            l.carrier_error_m - l.code_error_m) /
                                               lambda_m;
    double offset = n_cycles - static_cast<double>(l.ambiguity_cycles);
    if ((l.lli & kLliHalfCycle) != 0 && std::abs(offset - 0.5) < 0.1) offset -= 0.5;
    EXPECT_NEAR(offset, 0.0, 0.01) << l.sat.ToString() << " epoch " << l.epoch;
    worst_cycles = std::max(worst_cycles, std::abs(offset));
    ++gps_checked;
    nlos_checked +=
        l.signal_class == SignalClass::kNlos || l.signal_class == SignalClass::kDiffracted;
  }
  std::printf(
      "%d carrier epochs, %d carrier locks (%d within a continuing code track); GPS "
      "carrier - code vs ambiguity: %d epochs (%d NLOS), max %.4f cycles\n",
      carrier_epochs,
      new_locks,
      relocks_in_track,
      gps_checked,
      nlos_checked,
      worst_cycles);
  EXPECT_GE(gps_checked, 100);
  EXPECT_GE(nlos_checked, 5);
  EXPECT_GE(relocks_in_track, 1) << "the drive must lose and regain a carrier inside a code track";
}

// ---------------------------------------------------------------------------------------------
// d. Determinism

std::vector<std::string> Files(const OutputFiles& f) {
  std::vector<std::string> out = f.observation_paths;
  out.push_back(f.navigation_path);
  out.push_back(f.truth_path);
  out.push_back(f.labels_path);
  return out;
}

// In open sky a signal is the direct ray alone, so its C/N0 before estimate noise is the
// model's open-sky value times whatever the antenna mount and the clutter put on it: the
// vehicle mount's factor |MountFactor(el)|^2 and the clutter's loss, exactly (sim/antenna.h,
// sim/clutter.h).
TEST(GeneratorTest, VehicleMountAndClutterScaleTheOpenSkyCn0Exactly) {
  const auto systems = Systems({Constellation::kGps, Constellation::kGalileo});
  const gnss::NavData nav = Nav(systems, 60.0);
  SimulationOptions o = Options(60.0, 10.0, systems);
  const ReceiverSetup plain = Receiver("CAR", "ublox-f9p", {0.0, 0.0, 1.5});
  ReceiverSetup roof = plain;
  roof.model.antenna.vehicle.enabled = true;
  ASSERT_EQ(roof.model.Validate(), "");
  const SimulationResult off = Simulate({plain}, nav, CityPropagation{}, o);
  const SimulationResult on = Simulate({roof}, nav, CityPropagation{}, o);
  SimulationOptions cluttered = o;
  cluttered.clutter.elevation_from_rad = {0.0};
  cluttered.clutter.shadowed_probability = {1.0};
  cluttered.clutter.loss_mean_db = 6.0;  // every signal shadowed, 6 dB, no spread
  ASSERT_EQ(cluttered.Validate(), "");
  const SimulationResult shadowed = Simulate({plain}, nav, CityPropagation{}, cluttered);
  const auto& a = off.receivers.at(0).labels;
  const auto& b = on.receivers.at(0).labels;
  const auto& c = shadowed.receivers.at(0).labels;
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  ASSERT_GT(a.size(), 50u);
  double lowest_db = 0.0, highest_db = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].sat, b[i].sat);
    const double carrier_hz = 1575.42e6;  // GPS L1 C/A and Galileo E1 C
    const double expected_db =
        20.0 * std::log10(std::abs(roof.model.antenna.MountFactor(a[i].azel.elevation_rad, carrier_hz)));
    EXPECT_NEAR(b[i].cn0_true_dbhz - a[i].cn0_true_dbhz, expected_db, 1e-9) << i;
    EXPECT_NEAR(c[i].cn0_true_dbhz - a[i].cn0_true_dbhz, -6.0, 1e-9) << i;
    lowest_db = std::min(lowest_db, expected_db);
    highest_db = std::max(highest_db, expected_db);
  }
  // The roof's ripple reaches both sides of 0 over the sky (g = 10^(-15/20): +1.4 / -1.7 dB).
  EXPECT_GT(highest_db, 0.3);
  EXPECT_LT(lowest_db, -0.3);
}

TEST(GeneratorTest, SameSeedSameBytesWhateverTheThreads) {
  CityMesh mesh = StreetBetweenSlabs(50.0, 30.0);
  AddBox(mesh, {-40.0, -9.0, 0.0}, {-30.0, -5.0, 4.0}, Material::kMetal);  // a kiosk
  const City city(std::move(mesh));
  const auto systems = Systems({Constellation::kGps,
                                Constellation::kGlonass,
                                Constellation::kGalileo,
                                Constellation::kBeidou});
  const double duration_s = 40.0;
  const gnss::NavData nav = Nav(systems, duration_s);
  std::vector<ReceiverSetup> receivers = {Receiver("M8T", "ublox-m8t", {0.0, 0.0, 1.5}),
                                          Receiver("F9P", "ublox-f9p", {25.0, 4.0, 1.5}),
                                          Receiver("GEO", "geodetic", {-60.0, -3.0, 2.0})};
  ReceiverSetup car = Receiver("CAR", "ublox-m8t", {0.0, 0.0, 0.0});
  car.motion = ReceiverMotion::Trajectory(
      {{0.0, GeodeticAtEnu({-100.0, 2.0, 1.5})}, {duration_s, GeodeticAtEnu({100.0, -2.0, 1.5})}});
  receivers.push_back(car);
  const auto run = [&](int threads, int block, std::uint64_t seed, const std::string& name) {
    SimulationOptions o = Options(duration_s, 1.0, systems);  // every model on
    o.threads = threads;
    o.epochs_per_block = block;
    o.seed = seed;
    const SimulationResult result = Simulate(receivers, nav, city.propagation(), o);
    OutputFiles files;
    const auto dir = canyon::testing::MakeTempDir("generator-" + name);
    EXPECT_EQ(WriteSimulationOutputs(result, nav, o.start, dir.string(), OutputOptions{}, &files),
              "");
    return files;
  };
  const OutputFiles one = run(1, 60, 3, "t1");
  const OutputFiles two = run(2, 60, 3, "t2");
  const OutputFiles four = run(4, 60, 3, "t4");
  const OutputFiles small_blocks = run(2, 7, 3, "t2b7");
  const OutputFiles other_seed = run(2, 60, 4, "seed4");
  ASSERT_EQ(one.observation_paths.size(), receivers.size());
  const std::vector<std::string> a = Files(one), b = Files(two), c = Files(small_blocks),
                                 d = Files(other_seed), e = Files(four);
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::string bytes = canyon::testing::ReadWholeFile(a[i]);
    EXPECT_GT(bytes.size(), 1000u) << a[i];
    EXPECT_EQ(std::filesystem::path(a[i]).filename(), std::filesystem::path(b[i]).filename());
    EXPECT_TRUE(bytes == canyon::testing::ReadWholeFile(b[i])) << a[i] << " vs " << b[i];
    EXPECT_TRUE(bytes == canyon::testing::ReadWholeFile(e[i])) << a[i] << " vs " << e[i];
    EXPECT_TRUE(bytes == canyon::testing::ReadWholeFile(c[i])) << a[i] << " vs " << c[i];
  }
  for (std::size_t i = 0; i < one.observation_paths.size(); ++i) {
    EXPECT_FALSE(canyon::testing::ReadWholeFile(one.observation_paths[i]) ==
                 canyon::testing::ReadWholeFile(other_seed.observation_paths[i]))
        << one.observation_paths[i] << ": another seed must give other observations";
  }
  EXPECT_FALSE(canyon::testing::ReadWholeFile(one.labels_path) ==
               canyon::testing::ReadWholeFile(other_seed.labels_path));
  for (const auto* files : {&one, &two, &four, &small_blocks, &other_seed}) {
    std::filesystem::remove_all(std::filesystem::path(files->truth_path).parent_path());
  }
}

}  // namespace
}  // namespace canyon::sim
