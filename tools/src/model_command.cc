// canyon model: city models.
//   canyon model info FILE [--origin LAT LON H] [--up z|y] ...   what a model holds, in ENU
//   canyon model generate --preset NAME [--seed N] [--size-m S] [--origin LAT LON H] --out F.obj
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "canyon/citymodels/generator.h"
#include "canyon/citymodels/load.h"
#include "canyon/citymodels/obj_writer.h"
#include "canyon/gnss/constants.h"
#include "commands.h"
#include "report.h"

namespace canyon::tools {
namespace {

using gnss::kDegToRad;
using gnss::kRadToDeg;

struct InfoArgs {
  bool strict = false;  // --strict (AddInputOptions)
  std::string path;
  std::vector<double> origin;  // lat deg, lon deg, h m
  std::string up = "z";
  std::string format = "auto";
  std::string default_material = "concrete";
  double ground_height_m = 0.0;
  bool include_terrain = false, include_other = false;
  std::string lod;
};

struct GenerateArgs {
  std::string preset;
  std::uint64_t seed = 1;
  double size_m = 0.0;  // 0: the preset's
  std::vector<double> origin;
  std::string out_path;
};

// "" or a usage message; fills the origin from --origin LAT LON H (degrees, metres).
std::string ParseOrigin(const std::vector<double>& v, std::optional<gnss::Geodetic>& origin) {
  if (v.empty()) return "";
  if (v.size() != 3) return "--origin: expected LAT LON H (degrees, degrees, metres)";
  if (!(std::abs(v[0]) <= 90.0) || !(std::abs(v[1]) <= 180.0) || !std::isfinite(v[2])) {
    char buf[160];
    std::snprintf(buf,
                  sizeof buf,
                  "--origin: expected a latitude in [-90, 90] and a longitude in [-180, 180] "
                  "degrees, got %g %g",
                  v[0],
                  v[1]);
    return buf;
  }
  origin = gnss::Geodetic{v[0] * kDegToRad, v[1] * kDegToRad, v[2]};
  return "";
}

std::string Fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string Counts(const std::map<std::string, int>& counts) {
  std::string out;
  for (const auto& [name, n] : counts)
    out += (out.empty() ? "" : ", ") + name + " " + std::to_string(n);
  return out.empty() ? "none" : out;
}

int RunInfo(const InfoArgs& a) {
  citymodels::LoadOptions options;
  if (const std::string e = ParseOrigin(a.origin, options.origin); !e.empty()) {
    std::cerr << "canyon model info: " << e << '\n';
    return kExitUsage;
  }
  const auto up = citymodels::UpAxisFromString(a.up);
  if (!up) {
    std::cerr << "canyon model info: --up: expected z or y, got '" << a.up << "'\n";
    return kExitUsage;
  }
  options.up_axis = *up;
  const auto format = citymodels::ModelFormatFromString(a.format);
  if (!format) {
    std::cerr << "canyon model info: --format: expected auto, mesh, ply, kml, cityjson or "
                 "mitsuba, got '"
              << a.format << "'\n";
    return kExitUsage;
  }
  options.format = *format;
  const auto material = citymodels::MaterialFromString(a.default_material);
  if (!material) {
    std::cerr << "canyon model info: --default-material: expected concrete, glass, metal, brick, "
                 "marble, wood, ground or unknown, got '"
              << a.default_material << "'\n";
    return kExitUsage;
  }
  options.default_material = *material;
  options.kml_ground_height_m = a.ground_height_m;
  options.cityjson_include_terrain = a.include_terrain;
  options.cityjson_include_other = a.include_other;
  options.cityjson_lod = a.lod;
  options.strict = a.strict;
  if (const std::string invalid = options.Validate(); !invalid.empty()) {
    std::cerr << "canyon model info: " << invalid << '\n';
    return kExitUsage;
  }
  if (const int missing = CheckInputsExist({a.path}); missing != kExitOk) return missing;

  const auto start = std::chrono::steady_clock::now();
  const auto loaded = citymodels::LoadCityModelWithReport(a.path, options);
  const double load_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!loaded.ok()) {
    PrintErrors(loaded.errors);
    std::cerr << "canyon model info: " << loaded.errors.size() << " error(s) in " << a.path << '\n';
    return kExitDataError;
  }
  const citymodels::CityMesh& mesh = loaded.value.mesh;
  const citymodels::LoadReport& report = loaded.value.report;
  std::map<std::string, int> per_material;
  for (citymodels::Material m : mesh.triangle_material) ++per_material[std::string(ToString(m))];
  const citymodels::Bounds bounds = mesh.ComputeBounds();
  const auto row = [](const char* key, const std::string& value) {
    std::printf("%-11s%s\n", key, value.c_str());
  };
  row("file:", a.path);
  row("format:", std::string(ToString(report.format)) + " (" + report.format_name + ")");
  row("origin:",
      "lat " + Fixed(mesh.origin.lat_rad * kRadToDeg, 8) + " deg, lon " +
          Fixed(mesh.origin.lon_rad * kRadToDeg, 8) + " deg, h " + Fixed(mesh.origin.height_m, 3) +
          " m (" + std::string(ToString(report.origin_source)) + ")");
  row("vertices:",
      std::to_string(mesh.vertices_enu.size()) + " (" + std::to_string(report.source_vertices) +
          " as read, before joining)");
  row("triangles:",
      std::to_string(mesh.NumTriangles()) + " (from " + std::to_string(report.source_faces) +
          " faces as read)");
  row("buildings:", std::to_string(mesh.NumBuildings()));
  row("materials:", Counts(per_material));
  if (bounds.empty) {
    row("bounds:", "empty");
  } else {
    row("bounds:",
        "east " + Fixed(bounds.min_enu.x(), 2) + " .. " + Fixed(bounds.max_enu.x(), 2) +
            " m, north " + Fixed(bounds.min_enu.y(), 2) + " .. " + Fixed(bounds.max_enu.y(), 2) +
            " m, up " + Fixed(bounds.min_enu.z(), 2) + " .. " + Fixed(bounds.max_enu.z(), 2) +
            " m");
  }
  row("loaded:", Counts(report.objects_loaded));
  if (!report.objects_skipped.empty()) row("skipped:", Counts(report.objects_skipped));
  if (!report.crs.empty()) row("crs:", report.crs + ": " + report.crs_operation);
  row("load time:", Fixed(load_s, 3) + " s");
  PrintWarnings(loaded.warnings);
  if (!loaded.warnings.empty()) row("warnings:", std::to_string(loaded.warnings.size()));
  return kExitOk;
}

int RunGenerate(const GenerateArgs& a) {
  const auto preset = citymodels::CityPresetFromString(a.preset);
  if (!preset) {
    std::cerr << "canyon model generate: --preset: expected " << citymodels::CityPresetNames()
              << ", got '" << a.preset << "'\n";
    return kExitUsage;
  }
  citymodels::GeneratorOptions options = citymodels::GeneratorPreset(*preset);
  options.seed = a.seed;
  if (a.size_m != 0.0) options.size_m = a.size_m;
  std::optional<gnss::Geodetic> origin;
  if (const std::string e = ParseOrigin(a.origin, origin); !e.empty()) {
    std::cerr << "canyon model generate: " << e << '\n';
    return kExitUsage;
  }
  if (origin) options.origin = *origin;
  if (const std::string invalid = options.Validate(); !invalid.empty()) {
    std::cerr << "canyon model generate: " << invalid << '\n';
    return kExitUsage;
  }
  const citymodels::CityLayout layout = citymodels::GenerateLayout(options);
  const citymodels::CityMesh mesh = citymodels::MeshFromLayout(layout, options.origin);
  if (const std::string error = citymodels::WriteObj(mesh, a.out_path); !error.empty()) {
    std::cerr << "error: " << error << '\n';
    return kExitCantCreate;
  }
  double min_h = 0.0, max_h = 0.0;
  for (std::size_t i = 0; i < layout.buildings.size(); ++i) {
    const double h = layout.buildings[i].height_m;
    min_h = i == 0 ? h : std::min(min_h, h);
    max_h = i == 0 ? h : std::max(max_h, h);
  }
  std::printf(
      "wrote %s: preset %s, seed %llu, %s m square at lat %s lon %s: %zu buildings, "
      "%zu triangles, heights %s .. %s m, %zu streets\n",
      a.out_path.c_str(),
      a.preset.c_str(),
      static_cast<unsigned long long>(a.seed),
      Fixed(options.size_m, 0).c_str(),
      Fixed(options.origin.lat_rad * kRadToDeg, 6).c_str(),
      Fixed(options.origin.lon_rad * kRadToDeg, 6).c_str(),
      mesh.NumBuildings(),
      mesh.NumTriangles(),
      Fixed(min_h, 2).c_str(),
      Fixed(max_h, 2).c_str(),
      layout.streets.size());
  return kExitOk;
}

}  // namespace

void RegisterModel(CLI::App& app, CommandRegistry& registry) {
  CLI::App* model = app.add_subcommand("model", "City models: info, generate");
  model->require_subcommand(1);

  auto info_args = std::make_shared<InfoArgs>();
  CLI::App* info = model->add_subcommand(
      "info",
      "Load a city model (OBJ/PLY/glTF/STL/... meshes, KML LoD1, CityJSON, Mitsuba XML) and "
      "print its format, counts, materials and ENU bounds; exit 65 with located errors when "
      "the file is bad.");
  info->add_option("file", info_args->path, "the model file")->required();
  info->add_option("--origin",
                   info_args->origin,
                   "LAT LON H: WGS-84 origin (deg, deg, m) of a mesh's local metres; for KML and "
                   "CityJSON the output origin (default: the model's centroid at 0 m)")
      ->expected(3);
  info->add_option(
          "--up", info_args->up, "z | y: the up axis of a mesh (y: x east, y up, -z north)")
      ->capture_default_str();
  info->add_option("--format", info_args->format, "auto | mesh | ply | kml | cityjson | mitsuba")
      ->capture_default_str();
  info->add_option("--default-material",
                   info_args->default_material,
                   "material of surfaces whose file names none")
      ->capture_default_str();
  info->add_option("--ground-height-m",
                   info_args->ground_height_m,
                   "KML: height of the prism bases above the ellipsoid (m)")
      ->capture_default_str();
  info->add_flag("--include-terrain",
                 info_args->include_terrain,
                 "CityJSON: also LandUse, Road, PlantCover, WaterBody, ...");
  info->add_flag("--include-other",
                 info_args->include_other,
                 "CityJSON: also GenericCityObject, CityFurniture, ...");
  info->add_option(
      "--lod", info_args->lod, "CityJSON: level of detail (default: each object's highest)");
  info->final_callback(
      [&registry, info_args] {
        info_args->strict = registry.input().strict;
        registry.Set([info_args] { return RunInfo(*info_args); });
      });

  auto gen_args = std::make_shared<GenerateArgs>();
  CLI::App* generate = model->add_subcommand(
      "generate",
      "Generate a procedural city (street grid, box buildings, seeded heights) and write it as "
      "Wavefront OBJ with its origin in the header.");
  generate->add_option("--preset", gen_args->preset, "hongkong | manhattan | open | lod1-stress")
      ->required();
  generate->add_option("--seed", gen_args->seed, "the same seed gives the same city")
      ->capture_default_str();
  generate->add_option("--size-m",
                       gen_args->size_m,
                       "side of the square area (m); default: the preset's (600, 800, 600)");
  generate
      ->add_option("--origin",
                   gen_args->origin,
                   "LAT LON H: the city centre (deg, deg, m); default: the preset's")
      ->expected(3);
  generate->add_option("--out", gen_args->out_path, "the OBJ file to write")->required();
  generate->final_callback(
      [&registry, gen_args] { registry.Set([gen_args] { return RunGenerate(*gen_args); }); });
}

}  // namespace canyon::tools
