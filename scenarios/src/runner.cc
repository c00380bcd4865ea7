#include "canyon/scenarios/runner.h"

#include <chrono>
#include <cstdio>

#include <Eigen/Geometry>

#include "canyon/citymodels/generator.h"
#include "canyon/citymodels/load.h"
#include "canyon/citymodels/obj_writer.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/orbit.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/raytrace/los.h"
#include "canyon/sim/constellation.h"
#include "canyon/sim/receiver_model.h"

namespace canyon::scenarios {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// The city mesh of a scenario (nullopt for open sky); errors go to `errors`.
std::optional<citymodels::CityMesh> BuildCity(const Scenario& s,
                                              std::vector<gnss::Diagnostic>& errors) {
  const CitySpec& city = s.city;
  switch (city.source) {
    case CitySpec::Source::kNone:
      return std::nullopt;
    case CitySpec::Source::kGenerated: {
      citymodels::GeneratorOptions g =
          citymodels::GeneratorPreset(*citymodels::CityPresetFromString(city.preset));
      g.origin = *city.origin;
      g.seed = city.seed;
      if (city.size_m) g.size_m = *city.size_m;
      const gnss::LocalEnuFrame frame(g.origin);
      for (const CitySpec::OpenArea& a : city.open_areas) {
        const Eigen::Vector3d c = frame.EnuFromEcef(gnss::EcefFromGeodetic(a.centre));
        g.open_areas.push_back({c.x(), c.y(), a.radius_m, a.max_height_m});
      }
      if (const std::string invalid = g.Validate(); !invalid.empty()) {
        errors.push_back({s.source_path, 0, "city.generate", invalid});
        return std::nullopt;
      }
      return citymodels::GenerateCity(g);
    }
    case CitySpec::Source::kFile: {
      citymodels::LoadOptions load;
      load.origin = city.origin;
      load.up_axis = *citymodels::UpAxisFromString(city.up_axis);
      auto mesh = citymodels::LoadCityModel(city.path, load);
      if (!mesh.ok()) {
        errors.insert(errors.end(), mesh.errors.begin(), mesh.errors.end());
        return std::nullopt;
      }
      return std::move(mesh.value);
    }
  }
  return std::nullopt;
}

// The navigation data of the span: synthesized, or read from the scenario's RINEX files.
gnss::NavData BuildNav(const Scenario& s,
                       const gnss::GpsTime& end,
                       std::vector<gnss::Diagnostic>& errors) {
  if (s.ephemeris.source == EphemerisSpec::Source::kSynthesized) {
    sim::SyntheticNavOptions o;
    o.toe = s.time.start;
    o.end = end;
    o.seed = s.seed;
    return sim::SynthesizeNavData(s.systems, o);
  }
  auto nav = gnss::ReadRinexNavFiles(s.ephemeris.files);
  errors.insert(errors.end(), nav.errors.begin(), nav.errors.end());
  return std::move(nav.value);
}

// True when some satellite of the scenario's systems has a valid ephemeris at the start and
// at the end of the span (else the files are of another day, or the span is too long).
bool NavCoversSpan(const gnss::NavData& nav,
                   const Scenario& s,
                   const gnss::GpsTime& end,
                   const gnss::EphemerisSelectionOptions& selection) {
  const auto covers = [&](const gnss::GpsTime& t) {
    for (const auto& [sat, list] : nav.kepler) {
      if (s.systems[gnss::Index(sat.constellation)] && gnss::BroadcastSatState(nav, sat, t, selection)) {
        return true;
      }
    }
    for (const auto& [sat, list] : nav.glonass) {
      if (s.systems[gnss::Index(sat.constellation)] && gnss::BroadcastSatState(nav, sat, t, selection)) {
        return true;
      }
    }
    return false;
  };
  return covers(s.time.start) && covers(end);
}

sim::ReceiverMotion MotionOf(const ReceiverSpec& spec) {
  if (spec.position) return sim::ReceiverMotion::Static(*spec.position);
  std::vector<sim::TimedPosition> points;
  for (const TrajectoryPoint& p : spec.trajectory) points.push_back({p.t_s, p.position});
  return sim::ReceiverMotion::Trajectory(std::move(points));
}

}  // namespace

sim::CityPropagation PreparedScenario::city() const {
  sim::CityPropagation c;
  c.scene = scene.get();
  c.facets = facets ? &*facets : nullptr;
  c.edges = edges ? &*edges : nullptr;
  return c;
}

sim::ReceiverModel ReceiverModelOf(const ReceiverSpec& spec) {
  sim::ReceiverModel m = *sim::ReceiverModelByName(spec.model);
  if (spec.cn0_offset_dbhz) {
    for (double& offset : m.cn0_offset_db) offset += *spec.cn0_offset_dbhz;
  }
  if (spec.tracking_threshold_dbhz) {
    const double hysteresis_db =
        m.tracking.acquisition_threshold_dbhz - m.tracking.tracking_threshold_dbhz;
    m.tracking.tracking_threshold_dbhz = *spec.tracking_threshold_dbhz;
    m.tracking.acquisition_threshold_dbhz = *spec.tracking_threshold_dbhz + hysteresis_db;
  }
  if (spec.acquisition_threshold_dbhz) {
    m.tracking.acquisition_threshold_dbhz = *spec.acquisition_threshold_dbhz;
    m.tracking.tracking_threshold_dbhz =
        std::min(m.tracking.tracking_threshold_dbhz, *spec.acquisition_threshold_dbhz);
  }
  if (!spec.ray_combination.empty()) {
    m.correlator.combination = *sim::RayCombinationFromString(spec.ray_combination);
  }
  return m;
}

gnss::Parsed<PreparedScenario> PrepareScenario(const Scenario& scenario,
                                               const RunOptions& options) {
  gnss::Parsed<PreparedScenario> result;
  PreparedScenario& p = result.value;
  p.scenario = scenario;
  std::vector<gnss::Diagnostic>& errors = result.errors;
  const std::string& file = scenario.source_path;

  sim::SimulationOptions& o = p.options;
  o.start = scenario.time.start;
  o.duration_s = options.duration_s ? std::min(*options.duration_s, scenario.time.duration_s)
                                    : scenario.time.duration_s;
  o.interval_s = scenario.time.interval_s;
  o.systems = scenario.systems;
  o.models.reflections = scenario.models.reflections;
  o.models.double_reflections = scenario.models.double_reflections;
  o.models.diffraction = scenario.models.diffraction;
  o.models.multipath = scenario.models.multipath;
  o.models.atmosphere_residuals = scenario.models.atmosphere_residuals;
  o.models.noise = scenario.models.noise;
  o.elevation_mask_rad = scenario.models.elevation_mask_rad;
  o.seed = scenario.seed;
  o.threads = options.threads;
  if (const std::string invalid = o.Validate(); !invalid.empty()) {
    errors.push_back({file, 0, "scenario", invalid});
    return result;
  }
  const gnss::GpsTime end = o.start + o.duration_s;

  p.mesh = BuildCity(scenario, errors);
  if (p.mesh) {
    std::string error;
    p.scene = raytrace::Scene::Build(*p.mesh, &error);
    if (!p.scene) {
      errors.push_back({scenario.city.source == CitySpec::Source::kFile ? scenario.city.path : file,
                        0, "city", "cannot build the ray-tracing scene: " + error});
    } else {
      if (o.models.reflections) p.facets = raytrace::FacetSet::Build(*p.mesh);
      if (o.models.diffraction) p.edges = raytrace::EdgeSet::Build(*p.mesh);
    }
  }

  p.nav = BuildNav(scenario, end, errors);
  if (errors.empty() && !NavCoversSpan(p.nav, scenario, end, o.ephemeris)) {
    errors.push_back({file, 0, "ephemeris",
                      "no broadcast ephemeris of the scenario's constellations is valid at the "
                      "start and the end of the time span (" +
                          gnss::FormatCivil(gnss::CivilFromGpsTime(o.start), 0) + " to " +
                          gnss::FormatCivil(gnss::CivilFromGpsTime(end), 0) + " GPST)"});
  }

  for (std::size_t i = 0; i < scenario.receivers.size(); ++i) {
    const ReceiverSpec& spec = scenario.receivers[i];
    sim::ReceiverSetup rx;
    rx.id = spec.id;
    rx.model = ReceiverModelOf(spec);
    if (const std::string invalid = rx.model.Validate(); !invalid.empty()) {
      errors.push_back({file, 0, "receivers[" + std::to_string(i) + "]", invalid});
      continue;
    }
    rx.motion = MotionOf(spec);
    rx.excluded_satellites = spec.exclude_satellites;
    if (p.scene) {
      const gnss::LocalEnuFrame frame(p.mesh->origin);
      const Eigen::Vector3d enu = frame.EnuFromEcef(rx.motion.StateAt(0.0).pos_ecef);
      if (raytrace::InsideBuilding(*p.scene, enu)) {
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "receiver %s starts inside a building (ENU %.1f, %.1f, %.1f m): every "
                      "signal is blocked",
                      spec.id.c_str(), enu.x(), enu.y(), enu.z());
        p.warnings.push_back(buf);
      }
    }
    p.receivers.push_back(std::move(rx));
  }
  return result;
}

gnss::Parsed<RunResult> RunScenario(const Scenario& scenario,
                                    const std::string& out_dir,
                                    const RunOptions& options) {
  gnss::Parsed<RunResult> result;
  const auto t0 = Clock::now();
  gnss::Parsed<PreparedScenario> prepared = PrepareScenario(scenario, options);
  if (!prepared.ok()) {
    result.errors = std::move(prepared.errors);
    return result;
  }
  PreparedScenario& p = prepared.value;
  RunResult& r = result.value;
  r.warnings = p.warnings;
  const auto t1 = Clock::now();
  r.simulation = sim::Simulate(p.receivers, p.nav, p.city(), p.options, options.progress);
  const auto t2 = Clock::now();
  sim::OutputOptions out;
  if (p.mesh) out.building_names = p.mesh->building_names;
  if (const std::string err =
          sim::WriteSimulationOutputs(r.simulation, p.nav, p.options.start, out_dir, out, &r.files);
      !err.empty()) {
    result.errors.push_back({out_dir, 0, "output", err});
  }
  // A generated city exists nowhere else: write it beside the measurements, so that the
  // aided methods (canyon solve --model) and viewers can use the very same model.
  if (result.errors.empty() && p.mesh && scenario.city.source == CitySpec::Source::kGenerated) {
    r.city_model_path = out_dir + "/city.obj";
    if (const std::string err = citymodels::WriteObj(*p.mesh, r.city_model_path); !err.empty()) {
      result.errors.push_back({out_dir, 0, "output", err});
    }
  }
  const auto t3 = Clock::now();
  r.prepare_s = Seconds(t0, t1);
  r.simulate_s = Seconds(t1, t2);
  r.write_s = Seconds(t2, t3);
  return result;
}

}  // namespace canyon::scenarios
