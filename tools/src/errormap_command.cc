// canyon errormap: the predicted positioning-error map of an area (aiding/errormap.h) as
// errormap.csv, errormap.png and errormap.json; `canyon errormap merge` joins tiles computed
// separately (--tile i/N) into the whole map. docs/aiding.md, "Predicted error map";
// docs/cli.md, "canyon errormap".
#include <malloc.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "canyon/aiding/errormap.h"
#include "canyon/aiding/errormap_folder.h"
#include "canyon/aiding/errormap_io.h"
#include "canyon/citymodels/city_spec.h"
#include "canyon/citymodels/generator.h"
#include "canyon/citymodels/load.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/orbit.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/raytrace/edges.h"
#include "canyon/raytrace/facets.h"
#include "canyon/raytrace/scene.h"
#include "canyon/scenarios/runner.h"
#include "canyon/scenarios/scenario.h"
#include "commands.h"
#include "report.h"

namespace canyon::tools {
namespace {

namespace fs = std::filesystem;
using gnss::kDegToRad;
using gnss::kRadToDeg;

struct ErrormapArgs {
  bool strict = false;  // --strict (AddInputOptions)
  std::string model;           // a city model file, or gen:PRESET[:SEED[:SIZE_M]]
  std::vector<double> origin;  // LAT LON H
  std::string up = "z";
  std::string scenario_path;
  std::vector<std::string> nav_paths;
  std::string time;
  double window_s = 0.0;
  double step_s = 10.0;
  std::vector<double> area;      // WEST SOUTH EAST NORTH (m)
  std::vector<double> bbox_deg;  // W S E N (deg: lon, lat, lon, lat)
  double spacing_m = 0.0;
  std::string out_dir;
  int threads = 0;
  std::string tile = "1/1";
  std::optional<double> height_m;
  std::string systems;   // "": the scenario's, else GREC
  std::string receiver;  // "": the scenario's first receiver's, else ublox-m8t
  std::string method = "ls";
  std::string weighting;  // "": the method's default
  double elevation_mask_deg = 15.0;
  double snr_mask_dbhz = 0.0;
  double good_m = 5.0, bad_m = 15.0;
  bool diffraction = false;
  bool no_expected_noise = false;
  bool no_reflections = false;
  bool no_multipath = false;
  int batch = 4;
  bool quiet = false;
};

struct MergeArgs {
  std::vector<std::string> dirs;
  std::string out_dir;
  bool quiet = false;
};

// ---------------------------------------------------------------------------------------------
// Inputs.

// --model gen:PRESET[:SEED[:SIZE_M]]; nullopt when `model` is not of that form, a usage message
// in *error when it is but does not parse. Its origin is the caller's (--origin).
std::optional<citymodels::CitySpec> ParseGeneratedModel(const std::string& model,
                                                        std::string* error) {
  if (model.rfind("gen:", 0) != 0) return std::nullopt;
  std::vector<std::string> parts;
  std::stringstream ss(model.substr(4));
  for (std::string part; std::getline(ss, part, ':');) parts.push_back(part);
  citymodels::CitySpec c;
  c.source = citymodels::CitySpec::Source::kGenerated;
  if (parts.empty() || parts.size() > 3 || !citymodels::CityPresetFromString(parts[0])) {
    *error = "--model: expected gen:PRESET[:SEED[:SIZE_M]] with PRESET " +
             citymodels::CityPresetNames() + ", got '" + model + "'";
    return c;
  }
  c.preset = parts[0];
  if (parts.size() >= 2) {
    const auto r = std::from_chars(parts[1].data(), parts[1].data() + parts[1].size(), c.seed);
    if (r.ec != std::errc() || r.ptr != parts[1].data() + parts[1].size()) {
      *error =
          "--model: the seed of gen:PRESET:SEED must be an integer >= 0, got '" + parts[1] + "'";
    }
  }
  if (parts.size() == 3) {
    double size = 0.0;
    const auto r = std::from_chars(parts[2].data(), parts[2].data() + parts[2].size(), size);
    if (r.ec != std::errc() || r.ptr != parts[2].data() + parts[2].size() || !(size > 0.0)) {
      *error = "--model: the size of gen:PRESET:SEED:SIZE_M must be a number > 0 (m), got '" +
               parts[2] + "'";
    }
    c.size_m = size;
  }
  return c;
}

// True when some satellite of `systems` has a valid ephemeris at t.
bool NavValidAt(const gnss::NavData& nav,
                const std::array<bool, gnss::kNumConstellations>& systems,
                const gnss::GpsTime& t) {
  gnss::EphemerisSelectionOptions selection;
  selection.require_healthy = false;
  for (const auto& [sat, list] : nav.kepler) {
    if (systems[gnss::Index(sat.constellation)] &&
        gnss::BroadcastSatState(nav, sat, t, selection)) {
      return true;
    }
  }
  for (const auto& [sat, list] : nav.glonass) {
    if (systems[gnss::Index(sat.constellation)] &&
        gnss::BroadcastSatState(nav, sat, t, selection)) {
      return true;
    }
  }
  return false;
}

// Everything the map is computed from.
struct MapInputs {
  citymodels::CitySpec city;
  std::optional<citymodels::CityMesh> mesh;
  std::unique_ptr<raytrace::Scene> scene;
  std::optional<raytrace::FacetSet> facets;
  std::optional<raytrace::EdgeSet> edges;
  gnss::NavData nav;
  std::vector<std::string> nav_files;  // the metadata's "nav": the files read,
  std::string nav_note;                // or how the ephemerides were made
  gnss::Geodetic origin;
  // From the scenario, when one is given (else the defaults).
  std::optional<gnss::GpsTime> start;
  std::optional<std::array<bool, gnss::kNumConstellations>> systems;
  std::optional<sim::ReceiverModel> receiver;
  std::optional<double> receiver_height_m;
  std::optional<sim::ModelSwitches> models;
  std::optional<double> elevation_mask_rad;
  std::uint64_t seed = 1;
};

sim::CityPropagation CityOf(const MapInputs& in) {
  sim::CityPropagation c;
  c.scene = in.scene.get();
  c.facets = in.facets ? &*in.facets : nullptr;
  c.edges = in.edges ? &*in.edges : nullptr;
  return c;
}

// Reads the scenario, the model and the navigation files; every error is printed, with the
// exit code in *exit_code.
bool ReadInputs(const ErrormapArgs& a, MapInputs& in, int* exit_code) {
  std::vector<gnss::Diagnostic> errors;
  std::optional<gnss::Geodetic> origin;
  if (!a.origin.empty()) {
    origin = gnss::Geodetic{a.origin[0] * kDegToRad, a.origin[1] * kDegToRad, a.origin[2]};
  }
  if (!a.scenario_path.empty()) {
    const auto scenario = scenarios::LoadScenarioFile(a.scenario_path);
    if (!scenario.ok()) {
      PrintErrors(scenario.errors);
      std::cerr << "canyon errormap: " << scenario.errors.size() << " error(s) in "
                << a.scenario_path << "; no map\n";
      *exit_code = kExitDataError;
      return false;
    }
    const scenarios::Scenario& s = scenario.value;
    scenarios::RunOptions run_options;
    run_options.strict = a.strict;
    auto prepared = scenarios::PrepareScenario(s, run_options);
    PrintWarnings(prepared.warnings);
    if (!prepared.ok()) {
      PrintErrors(prepared.errors);
      std::cerr << "canyon errormap: " << prepared.errors.size() << " error(s) preparing "
                << a.scenario_path << "; no map\n";
      *exit_code = kExitDataError;
      return false;
    }
    scenarios::PreparedScenario& p = prepared.value;
    in.mesh = std::move(p.mesh);
    in.scene = std::move(p.scene);
    in.facets = std::move(p.facets);
    in.edges = std::move(p.edges);
    in.nav = std::move(p.nav);
    in.city = s.city;
    if (s.ephemeris.source == scenarios::EphemerisSpec::Source::kSynthesized) {
      in.nav_note = "synthesized by the scenario (seed " + std::to_string(s.seed) + ")";
    } else {
      in.nav_files = s.ephemeris.files;
    }
    // The grid's frame: the city's, else --origin, else the scenario's origin or its first
    // receiver's point (at 0 m).
    if (in.mesh && origin) {
      std::cerr << "canyon errormap: --origin: the scenario's city has its own origin\n";
      *exit_code = kExitUsage;
      return false;
    }
    if (in.mesh) {
      in.origin = in.mesh->origin;
    } else if (origin) {
      in.origin = *origin;
    } else if (s.city.origin) {
      in.origin = *s.city.origin;
    } else {
      const scenarios::ReceiverSpec& first = s.receivers.front();
      in.origin = first.position ? *first.position : first.trajectory.front().position;
      in.origin.height_m = 0.0;
    }
    in.start = p.scenario.time.start;  // with recorded receivers, the span their files give
    in.systems = s.systems;
    in.receiver = p.receivers.front().model;
    if (s.receivers.front().position) in.receiver_height_m = s.receivers.front().position->height_m;
    sim::ModelSwitches m = aiding::PredictionModels();
    m.reflections = s.models.reflections;
    m.double_reflections = s.models.double_reflections;
    m.multipath = s.models.multipath;
    in.models = m;
    in.elevation_mask_rad = s.models.elevation_mask_rad;
    in.seed = s.seed;
  } else if (!a.model.empty()) {
    std::string usage;
    if (auto generated = ParseGeneratedModel(a.model, &usage)) {
      in.city = *generated;
    } else {
      in.city.source = citymodels::CitySpec::Source::kFile;
      in.city.path = a.model;
      in.city.up_axis = a.up;
    }
    in.city.origin = origin;
    auto mesh = citymodels::BuildCity(in.city, "--model", a.strict);
    PrintWarnings(mesh.warnings);
    errors.insert(errors.end(), mesh.errors.begin(), mesh.errors.end());
    in.mesh = std::move(mesh.value);
    if (in.mesh) in.origin = in.mesh->origin;
  } else {
    in.origin = *origin;  // open sky (checked by the caller)
  }
  if (!a.nav_paths.empty()) {
    gnss::RinexNavReadOptions nav_options;
    nav_options.strict = a.strict;
    auto nav = gnss::ReadRinexNavFiles(a.nav_paths, nav_options);
    PrintWarnings(nav.warnings);
    errors.insert(errors.end(), nav.errors.begin(), nav.errors.end());
    in.nav = std::move(nav.value);
    in.nav_files = a.nav_paths;
    in.nav_note.clear();
  }
  if (in.mesh && !in.scene) {
    std::string error;
    in.scene = raytrace::Scene::Build(*in.mesh, &error);
    if (!in.scene) {
      errors.push_back({in.city.path.empty() ? a.model : in.city.path,
                        0,
                        "model",
                        "cannot build the ray-tracing scene: " + error});
    }
  }
  if (!errors.empty()) {
    PrintErrors(errors);
    std::cerr << "canyon errormap: " << errors.size() << " input error(s); no map\n";
    *exit_code = kExitDataError;
    return false;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// The map.

// Checks what CLI11 cannot; "" or a usage message.
std::string CheckUsage(const ErrormapArgs& a) {
  if (a.scenario_path.empty() && a.model.empty() && a.origin.empty()) {
    return "give --model FILE | gen:PRESET[:SEED[:SIZE_M]], --scenario FILE, or --origin LAT LON H "
           "alone for an open sky";
  }
  if (!a.scenario_path.empty() && !a.model.empty()) {
    return "--model and --scenario: the scenario names its own city; give one of them";
  }
  if (a.model.rfind("gen:", 0) == 0 && a.origin.empty()) {
    return "--model gen:...: a generated city needs --origin LAT LON H (its centre)";
  }
  if (a.scenario_path.empty() && a.nav_paths.empty()) {
    return "--nav FILE...: the broadcast ephemerides (or --scenario, which names its own)";
  }
  if (a.scenario_path.empty() && a.time.empty()) return "--start \"YYYY-MM-DD hh:mm:ss\" (GPST)";
  if (a.area.empty() == a.bbox_deg.empty()) {
    return "give the area as exactly one of --area WEST SOUTH EAST NORTH (m) and --bbox-deg W S E "
           "N";
  }
  if (!(a.spacing_m > 0.0)) return "--spacing-m: must be > 0 (m)";
  if (a.out_dir.empty()) return "--out DIR: the folder of the outputs";
  if (!a.origin.empty()) {
    if (!(std::abs(a.origin[0]) <= 90.0 && std::abs(a.origin[1]) <= 180.0 &&
          std::abs(a.origin[2]) <= 1e5)) {
      return "--origin: expected LAT in [-90, 90], LON in [-180, 180] (deg), H in m";
    }
  }
  for (std::size_t i = 0; i < a.bbox_deg.size(); i += 2) {
    if (!(std::abs(a.bbox_deg[i]) <= 180.0 && std::abs(a.bbox_deg[i + 1]) <= 90.0)) {
      return "--bbox-deg: W S E N: longitudes in [-180, 180], latitudes in [-90, 90]";
    }
  }
  if (a.threads < 0) return "--threads: must be >= 0 (0 = all hardware threads)";
  if (!(a.window_s >= 0.0)) return "--window-s: must be >= 0 (s)";
  if (!(a.step_s > 0.0)) return "--step-s: must be > 0 (s)";
  if (!(a.good_m > 0.0 && a.bad_m >= a.good_m)) {
    return "--good-m / --bad-m: need 0 < good <= bad (m)";
  }
  return "";
}

std::optional<aiding::ErrorMapTile> ParseTile(const std::string& s) {
  aiding::ErrorMapTile t;
  char tail = 0;
  if (std::sscanf(s.c_str(), "%d/%d%c", &t.index, &t.count, &tail) != 2) return std::nullopt;
  if (!t.Validate().empty()) return std::nullopt;
  return t;
}

// The map's folder (aiding/errormap_folder.h); kExitOk or kExitCantCreate after saying why.
int WriteFolder(const std::string& dir,
                const aiding::ErrorMap& map,
                const aiding::ErrorMapMetadata& meta,
                const citymodels::CityMesh* mesh) {
  if (const auto e = aiding::WriteErrorMapFolder(dir, map, meta, mesh)) {
    PrintErrors({*e});
    return kExitCantCreate;
  }
  return kExitOk;
}

// glibc returns freed memory at the top of the heap to the kernel once it exceeds the trim
// threshold, and serves large blocks by mmap; the map allocates and frees the simulator's
// per-receiver state at every batch, so by default that memory is unmapped and faulted in again
// thousands of times (most of a run's time in the kernel). Keep it instead: the peak memory
// does not change, only when it is given back.
void KeepFreedMemory() {
#ifdef __GLIBC__
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
#endif
}

int RunErrormap(const ErrormapArgs& a) {
  KeepFreedMemory();
  if (const std::string usage = CheckUsage(a); !usage.empty()) {
    std::cerr << "canyon errormap: " << usage << '\n';
    return kExitUsage;
  }
  const auto tile = ParseTile(a.tile);
  if (!tile) {
    std::cerr << "canyon errormap: --tile: expected i/N with 1 <= i <= N (e.g. 2/4), got '"
              << a.tile << "'\n";
    return kExitUsage;
  }
  std::optional<gnss::GpsTime> time;
  if (!a.time.empty()) {
    time = gnss::ParseCivilTime(a.time);
    if (!time) {
      std::cerr << "canyon errormap: --start: expected \"YYYY-MM-DD hh:mm:ss\" (GPST), got '"
                << a.time << "'\n";
      return kExitUsage;
    }
  }
  if (!a.model.empty() && a.model.rfind("gen:", 0) == 0) {
    std::string usage;
    ParseGeneratedModel(a.model, &usage);
    if (!usage.empty()) {
      std::cerr << "canyon errormap: " << usage << '\n';
      return kExitUsage;
    }
  }
  if (!citymodels::UpAxisFromString(a.up)) {
    std::cerr << "canyon errormap: --up: expected z or y, got '" << a.up << "'\n";
    return kExitUsage;
  }
  const auto method = gnss::SppMethodFromString(a.method);
  if (!method) {
    std::cerr << "canyon errormap: --method: expected ls, wls or wls-fde, got '" << a.method
              << "'\n";
    return kExitUsage;
  }
  std::optional<gnss::WeightingModel> weighting;
  if (!a.weighting.empty()) {
    weighting = gnss::WeightingModelFromString(a.weighting);
    if (!weighting) {
      std::cerr << "canyon errormap: --weighting: expected none, elevation or elevation-snr, got '"
                << a.weighting << "'\n";
      return kExitUsage;
    }
  }
  if (*method == gnss::SppMethod::kLs && weighting && *weighting != gnss::WeightingModel::kNone) {
    std::cerr << "canyon errormap: --weighting applies to wls and wls-fde; --method ls weights "
                 "every measurement alike\n";
    return kExitUsage;
  }
  std::optional<std::array<bool, gnss::kNumConstellations>> systems;
  if (!a.systems.empty()) {
    systems = gnss::ParseConstellationSet(a.systems);
    bool simulated = systems.has_value();
    if (systems) {
      for (const auto c :
           {gnss::Constellation::kQzss, gnss::Constellation::kSbas, gnss::Constellation::kIrnss}) {
        if ((*systems)[gnss::Index(c)]) simulated = false;
      }
    }
    if (!simulated) {
      std::cerr << "canyon errormap: --systems: expected letters of GREC, got '" << a.systems
                << "'\n";
      return kExitUsage;
    }
  }
  std::optional<sim::ReceiverModel> receiver;
  if (!a.receiver.empty()) {
    receiver = sim::ReceiverModelByName(a.receiver);
    if (!receiver) {
      std::cerr << "canyon errormap: --receiver-model: unknown receiver model '" << a.receiver
                << "' (known: ublox-m8t, ublox-f9p, geodetic)\n";
      return kExitUsage;
    }
  }
  std::vector<std::string> inputs = a.nav_paths;
  if (!a.scenario_path.empty()) inputs.push_back(a.scenario_path);
  if (!a.model.empty() && a.model.rfind("gen:", 0) != 0) inputs.push_back(a.model);
  if (const int missing = CheckInputsExist(inputs); missing != kExitOk) return missing;

  MapInputs in;
  int exit_code = kExitOk;
  if (!ReadInputs(a, in, &exit_code)) return exit_code;

  // The options of the map.
  aiding::ErrorMapOptions o;
  o.origin = in.origin;
  o.tile = *tile;
  o.start = time ? *time : *in.start;
  o.window_s = a.window_s;
  o.step_s = a.step_s;
  if (systems) {
    o.systems = *systems;
  } else if (in.systems) {
    o.systems = *in.systems;
  } else {  // the simulated constellations the navigation data has ephemerides of
    o.systems.fill(false);
    for (const auto& [sat, list] : in.nav.kepler) o.systems[gnss::Index(sat.constellation)] = true;
    for (const auto& [sat, list] : in.nav.glonass) o.systems[gnss::Index(sat.constellation)] = true;
    for (const auto c :
         {gnss::Constellation::kQzss, gnss::Constellation::kSbas, gnss::Constellation::kIrnss}) {
      o.systems[gnss::Index(c)] = false;
    }
  }
  if (receiver) {
    o.receiver = *receiver;
  } else if (in.receiver) {
    o.receiver = *in.receiver;
  }
  o.height_m = a.height_m
                   ? *a.height_m
                   : (in.receiver_height_m ? *in.receiver_height_m : in.origin.height_m + 1.5);
  if (in.models) o.models = *in.models;
  if (a.no_reflections) o.models.reflections = o.models.double_reflections = false;
  if (a.no_multipath) o.models.multipath = false;
  o.models.diffraction = a.diffraction;
  o.expected_noise = !a.no_expected_noise;
  if (in.elevation_mask_rad) o.elevation_mask_rad = *in.elevation_mask_rad;
  o.seed = in.seed;
  o.spp.method = *method;
  if (weighting) {
    o.spp.weighting.model = *weighting;
  } else if (*method == gnss::SppMethod::kLs) {
    o.spp.weighting.model = gnss::WeightingModel::kNone;
  }
  o.spp.elevation_mask_rad = a.elevation_mask_deg * kDegToRad;
  o.spp.snr_mask_dbhz = a.snr_mask_dbhz;
  o.thresholds.good_below_m = a.good_m;
  o.thresholds.bad_above_m = a.bad_m;
  o.threads = a.threads;
  o.points_per_batch = a.batch;
  const gnss::LocalEnuFrame frame(in.origin);
  if (!a.area.empty()) {
    o.grid.west_m = a.area[0];
    o.grid.south_m = a.area[1];
    o.grid.east_m = a.area[2];
    o.grid.north_m = a.area[3];
  } else {
    const Eigen::Vector3d sw = frame.EnuFromEcef(gnss::EcefFromGeodetic(
        gnss::Geodetic{a.bbox_deg[1] * kDegToRad, a.bbox_deg[0] * kDegToRad, in.origin.height_m}));
    const Eigen::Vector3d ne = frame.EnuFromEcef(gnss::EcefFromGeodetic(
        gnss::Geodetic{a.bbox_deg[3] * kDegToRad, a.bbox_deg[2] * kDegToRad, in.origin.height_m}));
    o.grid.west_m = std::min(sw.x(), ne.x());
    o.grid.east_m = std::max(sw.x(), ne.x());
    o.grid.south_m = std::min(sw.y(), ne.y());
    o.grid.north_m = std::max(sw.y(), ne.y());
  }
  o.grid.spacing_m = a.spacing_m;
  if (const std::string invalid = o.Validate(); !invalid.empty()) {
    std::cerr << "canyon errormap: " << invalid << '\n';
    return kExitUsage;
  }
  // The navigation data must cover the window (a file of another day gives a map of no fixes).
  const gnss::GpsTime end = o.start + o.window_s;
  if (!NavValidAt(in.nav, o.systems, o.start) || !NavValidAt(in.nav, o.systems, end)) {
    const std::string where = !a.nav_paths.empty() ? a.nav_paths.front() : a.scenario_path;
    std::cerr << "error: " << where << ": ephemeris: no broadcast ephemeris of "
              << gnss::FormatConstellationSet(o.systems)
              << " is valid at the start and the end of the window ("
              << gnss::FormatCivil(gnss::CivilFromGpsTime(o.start), 0) << " to "
              << gnss::FormatCivil(gnss::CivilFromGpsTime(end), 0) << " GPST)\n"
              << "canyon errormap: 1 input error(s); no map\n";
    return kExitDataError;
  }
  // The propagation sets the models need (a scenario's may lack them).
  if (in.mesh) {
    if (o.models.reflections && !in.facets) in.facets = raytrace::FacetSet::Build(*in.mesh);
    if (o.models.diffraction && !in.edges && in.scene) {
      in.edges = raytrace::EdgeSet::Build(*in.scene);
    }
  }

  Progress progress("canyon errormap", a.quiet, "points");
  const aiding::ErrorMapResult r =
      aiding::ComputeErrorMap(o, in.nav, CityOf(in), [&](std::size_t done, std::size_t total) {
        progress.Update(done, total);
      });
  progress.Finish();
  const aiding::ErrorMap& map = r.map;

  // The metadata.
  aiding::ErrorMapMetadata meta = aiding::DescribeErrorMap(o);
  meta.canyon_version = CANYON_VERSION;
  meta.city = in.city;
  meta.scenario_path = a.scenario_path;
  if (a.bbox_deg.size() == 4) {
    meta.bbox_deg = {a.bbox_deg[0], a.bbox_deg[1], a.bbox_deg[2], a.bbox_deg[3]};
  }
  meta.nav_files = in.nav_files;
  meta.nav_note = in.nav_note;
  const std::size_t epochs = aiding::EpochsOf(meta);
  if (const int w = WriteFolder(a.out_dir, map, meta, in.mesh ? &*in.mesh : nullptr);
      w != kExitOk) {
    return w;
  }
  if (!a.quiet) {
    const aiding::ErrorMapStats& s = r.stats;
    const double seconds = std::max(s.seconds, 1e-9);
    std::fprintf(stderr,
                 "canyon errormap: %zu points (%d x %d, rows %d-%d, tile %d/%d), %zu epoch(s) "
                 "each; %.2f s on %d thread(s): %.0f points/s, %.3g rays/s\n",
                 s.points,
                 o.grid.NumCols(),
                 map.row_end - map.row_begin,
                 map.row_begin,
                 map.row_end - 1,
                 map.tile.index,
                 map.tile.count,
                 epochs,
                 s.seconds,
                 s.threads,
                 static_cast<double>(s.points) / seconds,
                 static_cast<double>(s.rays) / seconds);
    std::fprintf(stderr,
                 "  inside buildings %zu, fix %zu (good %zu, medium %zu, bad %zu), no fix %zu\n"
                 "files in %s: errormap.csv, errormap.png, errormap.json\n",
                 s.inside_building,
                 s.fixed,
                 s.by_class[0],
                 s.by_class[1],
                 s.by_class[2],
                 s.no_fix,
                 a.out_dir.c_str());
  }
  return kExitOk;
}

// ---------------------------------------------------------------------------------------------
// merge

int RunMerge(const MergeArgs& a) {
  if (a.dirs.empty() || a.out_dir.empty()) {
    std::cerr << "canyon errormap merge: give the tiles' folders and --out DIR\n";
    return kExitUsage;
  }
  std::vector<gnss::Diagnostic> errors;
  std::vector<aiding::ErrorMapFolder> tiles;
  for (const std::string& dir : a.dirs) {
    auto t = aiding::ReadErrorMapFolder(dir);
    errors.insert(errors.end(), t.errors.begin(), t.errors.end());
    tiles.push_back(std::move(t.value));
  }
  if (errors.empty()) {
    // Every metadata member but the tile's own must agree: tiles of one command.
    for (std::size_t i = 1; i < tiles.size(); ++i) {
      for (const std::string& key :
           aiding::DifferingMembers(tiles[0].metadata, tiles[i].metadata)) {
        errors.push_back({tiles[i].json_path,
                          aiding::JsonMemberLine(tiles[i].json_text, key),
                          key,
                          "differs from " + tiles[0].json_path +
                              " (tiles must come from the same command but --tile)"});
      }
    }
  }
  aiding::ErrorMap merged;
  if (errors.empty()) {
    std::vector<aiding::ErrorMap> maps;
    std::vector<std::string> names;
    for (const aiding::ErrorMapFolder& t : tiles) {
      maps.push_back(t.map);
      names.push_back(t.json_path);
    }
    auto m = aiding::MergeErrorMapTiles(maps, names);
    errors = std::move(m.errors);
    merged = std::move(m.value);
  }
  if (!errors.empty()) {
    PrintErrors(errors);
    std::cerr << "canyon errormap merge: " << errors.size() << " error(s); nothing merged\n";
    return kExitDataError;
  }
  // The metadata of the first tile, for the whole map, and the city it names rebuilt for the
  // footprints: the merged folder is the one the map computed at once writes, but for
  // merged_from.
  aiding::ErrorMapMetadata meta = tiles[0].metadata;
  meta.tile = merged.tile;
  meta.merged_from = a.dirs;
  auto city = aiding::RebuildCity(tiles[0]);
  PrintWarnings(city.warnings);
  const std::optional<citymodels::CityMesh>& mesh = city.value;
  if (const int w = WriteFolder(a.out_dir, merged, meta, mesh ? &*mesh : nullptr); w != kExitOk) {
    return w;
  }
  if (!a.quiet) {
    std::fprintf(stderr,
                 "canyon errormap merge: %zu tiles, %zu points (%d x %d) into %s%s\n",
                 tiles.size(),
                 merged.points.size(),
                 merged.grid.NumCols(),
                 merged.grid.NumRows(),
                 a.out_dir.c_str(),
                 city.ok() ? "" : " (the city could not be rebuilt: the PNG has no footprints)");
  }
  return kExitOk;
}

}  // namespace

void RegisterErrormap(CLI::App& app, CommandRegistry& registry) {
  auto args = std::make_shared<ErrormapArgs>();
  CLI::App* sub = app.add_subcommand(
      "errormap",
      "Predicted positioning-error map of an area: simulate every grid point in the city "
      "(no noise, no atmosphere residuals), position it with SPP, classify the horizontal "
      "error (good < 5 m, medium, bad > 15 m); errormap.csv, errormap.png, errormap.json");
  sub->require_subcommand(0, 1);
  sub->add_option("--model",
                  args->model,
                  "city model file (OBJ/PLY/glTF/KML/CityJSON/Mitsuba XML), or a generated city "
                  "gen:PRESET[:SEED[:SIZE_M]] (hongkong, manhattan, open, lod1-stress; needs "
                  "--origin)");
  sub->add_option("--origin",
                  args->origin,
                  "LAT LON H: the WGS-84 origin of the model's metres (deg, deg, m); alone: an "
                  "open sky around it")
      ->expected(3);
  sub->add_option("--up", args->up, "which axis of a mesh file is up: z | y")
      ->capture_default_str();
  sub->add_option("--scenario",
                  args->scenario_path,
                  "take the city, origin, start time, ephemerides, systems, receiver model and "
                  "height from a scenario file (docs/scenario.md)");
  sub->add_option("--nav", args->nav_paths, "RINEX navigation file(s)");
  const char* cmd = "canyon errormap";
  auto* start = sub->add_option("--start", args->time, "first epoch, GPST \"YYYY-MM-DD hh:mm:ss\"");
  AddDeprecatedOption(sub, "--time", "--start", args->time, cmd)->excludes(start);
  sub->add_option("--window-s", args->window_s, "window after --start (s); 0: one epoch")
      ->capture_default_str();
  sub->add_option("--step-s", args->step_s, "epoch interval in the window (s)")
      ->capture_default_str();
  auto* area =
      sub->add_option(
             "--area", args->area, "WEST SOUTH EAST NORTH: the area in the model's ENU frame (m)")
          ->expected(4);
  auto* bbox =
      sub->add_option(
             "--bbox-deg", args->bbox_deg, "W S E N: the area as longitudes and latitudes (deg)")
          ->expected(4);
  area->excludes(bbox);
  sub->add_option("--spacing-m", args->spacing_m, "grid spacing (m); points at the cell centres");
  sub->add_option("--out", args->out_dir, "output folder (created if needed)");
  sub->add_option("--threads", args->threads, "threads, 0 = all hardware threads (same output)")
      ->capture_default_str();
  sub->add_option("--tile",
                  args->tile,
                  "i/N: compute only the i-th of N bands of grid rows (merge them with `canyon "
                  "errormap merge`)")
      ->capture_default_str();
  sub->add_option("--height-m",
                  args->height_m,
                  "ellipsoidal height of the grid points (m); default: the scenario receiver's, "
                  "else the origin's + 1.5");
  sub->add_option("--systems",
                  args->systems,
                  "constellations simulated and used, letters of GREC (default: the scenario's, "
                  "else those of GREC the navigation files have)");
  auto* receiver = sub->add_option("--receiver-model",
                                   args->receiver,
                                   "receiver model: ublox-m8t | ublox-f9p | geodetic (default: "
                                   "the scenario's first receiver's, else ublox-m8t)");
  AddDeprecatedOption(sub, "--receiver", "--receiver-model", args->receiver, cmd)
      ->excludes(receiver);
  sub->add_option("--method", args->method, "positioning: ls | wls | wls-fde")
      ->capture_default_str();
  sub->add_option("--weighting",
                  args->weighting,
                  "wls weighting: none | elevation | elevation-snr (default: none for ls, "
                  "elevation otherwise)");
  sub->add_option("--elevation-mask-deg", args->elevation_mask_deg, "SPP elevation mask (deg)")
      ->capture_default_str();
  sub->add_option("--snr-mask-dbhz", args->snr_mask_dbhz, "SPP C/N0 mask (dB-Hz), 0: off")
      ->capture_default_str();
  sub->add_option("--good-m", args->good_m, "good below this error (m)")->capture_default_str();
  sub->add_option("--bad-m", args->bad_m, "bad above this error (m)")->capture_default_str();
  sub->add_flag("--diffraction",
                args->diffraction,
                "add UTD edge diffraction to the propagation (about 30x slower)");
  sub->add_flag("--no-expected-noise",
                args->no_expected_noise,
                "the noise-free error alone (Zhang & Hsu 2018); default: with the expected "
                "thermal noise of the used satellites added in quadrature");
  sub->add_flag("--no-reflections", args->no_reflections, "line of sight only");
  sub->add_flag("--no-multipath",
                args->no_multipath,
                "one ray per satellite (the direct one, else the shortest reflection)");
  sub->add_option("--batch", args->batch, "grid points per simulation call")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_flag("-q,--quiet", args->quiet, "no progress and no summary on stderr");

  auto margs = std::make_shared<MergeArgs>();
  CLI::App* merge = sub->add_subcommand(
      "merge", "Join the tiles of one map (folders written by `canyon errormap --tile i/N`)");
  merge->add_option("dirs", margs->dirs, "the tiles' folders")->required();
  merge->add_option("--out", margs->out_dir, "output folder of the whole map")->required();
  merge->add_flag("-q,--quiet", margs->quiet, "no summary on stderr");

  sub->final_callback([&registry, args, margs, merge] {
    args->strict = registry.input().strict;
    if (merge->parsed()) {
      registry.Set([margs] { return RunMerge(*margs); });
    } else {
      registry.Set([args] { return RunErrormap(*args); });
    }
  });
}

}  // namespace canyon::tools
