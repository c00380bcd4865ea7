// The folder of a predicted error map, as `canyon errormap`, `canyon errormap merge` and
// `canyon run` write it and `--errormap DIR` reads it (docs/aiding.md, "Predicted error map";
// docs/formats.md has no entry: this is canyon's own):
//   DIR/errormap.json  the metadata (ErrorMapMetadata): the map's grid, origin, height, tile
//                      and thresholds, how it was computed, and the whole city spec, so that the
//                      city can be rebuilt to draw its footprints (JSON, nlohmann-json)
//   DIR/errormap.csv   its points (errormap_io.h)
//   DIR/errormap.png   the heat map with the buildings (errormap_io.h)
//
// Versions: "canyon errormap metadata 2" is written. Version 1 (canyon 0.1 before issue 18:
// the same members, its city without origin and open areas, nested objects on one line) is
// read too: its map is the same; a generated city's open areas are missing from it, so its
// footprints are drawn without them.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "canyon/aiding/errormap.h"
#include "canyon/aiding/errormap_io.h"
#include "canyon/citymodels/city_mesh.h"
#include "canyon/citymodels/city_spec.h"
#include "canyon/gnss/diagnostic.h"
#include "canyon/gnss/spp.h"
#include "canyon/gnss/time.h"
#include "canyon/sim/generator.h"

namespace canyon::aiding {

inline constexpr const char* kErrorMapFormat = "canyon errormap metadata 2";
inline constexpr const char* kErrorMapFormatV1 = "canyon errormap metadata 1";

// What errormap.json says of a map. Angles in radians here, in degrees in the file (origins
// also in radians, exactly).
struct ErrorMapMetadata {
  std::string format = kErrorMapFormat;  // as read; written as kErrorMapFormat
  std::string canyon_version;            // of the program that computed the map
  citymodels::CitySpec city;             // kNone: an open sky
  std::string scenario_path;             // "" without a scenario
  // The map's frame, area and points (the options of ComputeErrorMap).
  gnss::Geodetic origin;
  gnss::GpsTime start;
  double window_s = 0.0;
  double step_s = 10.0;
  ErrorMapGrid grid;
  std::optional<std::array<double, 4>> bbox_deg;  // W S E N, when the area was given so
  double height_m = 1.5;
  ErrorMapTile tile;
  ErrorClassThresholds thresholds;
  // How the measurements were simulated and positioned.
  std::array<bool, gnss::kNumConstellations> systems{};
  std::string receiver_model;  // sim::ReceiverModel::name
  sim::ModelSwitches models;
  double elevation_mask_rad = 0.0;  // of the simulation
  bool expected_noise = true;
  gnss::SppMethod method = gnss::SppMethod::kLs;
  gnss::WeightingModel weighting = gnss::WeightingModel::kNone;
  double spp_elevation_mask_rad = 0.0;
  double snr_mask_dbhz = 0.0;
  // The ephemerides: the navigation files read, or how they were made ("synthesized by the
  // scenario (seed 1)"); neither when unknown.
  std::vector<std::string> nav_files;
  std::string nav_note;
  std::vector<std::string> merged_from;  // the tiles' folders, for a merged map
};

// The metadata of a map computed with `options` (everything but the city, scenario, area as
// degrees, ephemerides, version and merged_from, which only the caller knows).
ErrorMapMetadata DescribeErrorMap(const ErrorMapOptions& options);

// The metadata's number of epochs: start, start + step, ... <= start + window.
std::size_t EpochsOf(const ErrorMapMetadata& meta);

// The title of the map's PNG: "predicted LS error, 2020/06/03 03:00:00 GPST + 20 s, GR".
std::string ErrorMapTitle(const ErrorMapMetadata& meta);

// errormap.json's text: every member of the metadata, the map's tile rows and a summary of its
// points (points per state and class), two-space indented.
std::string ErrorMapJson(const ErrorMapMetadata& meta, const ErrorMap& map);

// Reads errormap.json's text (`name` locates the errors: name:line: member: message, the line
// of the member's key). Both versions; every member the map's shape needs is checked (numbers
// finite, the grid valid, the tile and thresholds valid, a city spec that names a known preset
// or up axis); the descriptive members are read when present.
gnss::Parsed<ErrorMapMetadata> ParseErrorMapJson(const std::string& text, const std::string& name);

// The line (1-based) of the key of member `path` ("thresholds_m.good_below") in errormap.json's
// text; 0 when it is not there.
int JsonMemberLine(const std::string& text, const std::string& path);

// The metadata members (top level) in which two maps' metadata differ, but for the tile, its
// summary and merged_from: empty for tiles of one command.
std::vector<std::string> DifferingMembers(const ErrorMapMetadata& a, const ErrorMapMetadata& b);

// A map folder as read.
struct ErrorMapFolder {
  std::string json_path, csv_path;
  std::string json_text;  // errormap.json as read, to locate its members (JsonMemberLine)
  ErrorMapMetadata metadata;
  ErrorMap map;  // the tile's rows (the whole map for tile 1/1)
};

// Reads DIR/errormap.json and DIR/errormap.csv: a tile or a whole map. Errors located in the
// two files ("DIR/errormap.json: file: cannot read (not the output folder of canyon
// errormap?)" when it is absent).
gnss::Parsed<ErrorMapFolder> ReadErrorMapFolder(const std::string& dir);
// The same, for a map to position with: it must be whole (tile 1/1; else an error: merge the
// tiles first).
gnss::Parsed<ErrorMapFolder> ReadWholeErrorMapFolder(const std::string& dir);

// The city of a map's metadata rebuilt (its spec at the map's origin when it names none), to
// draw the footprints; nullopt without a city, or with the errors of a city that cannot be
// rebuilt (a model file moved since).
gnss::Parsed<std::optional<citymodels::CityMesh>> RebuildCity(const ErrorMapFolder& folder);

// Writes DIR (created if needed): errormap.csv, errormap.json (ErrorMapJson) and errormap.png
// (WriteErrorMapPng with `mesh` and `png`; png.title "" takes ErrorMapTitle). No error, or what
// could not be written ("DIR/errormap.csv: cannot write").
std::optional<gnss::Diagnostic> WriteErrorMapFolder(const std::string& dir,
                                                    const ErrorMap& map,
                                                    const ErrorMapMetadata& meta,
                                                    const citymodels::CityMesh* mesh,
                                                    ErrorMapPngOptions png = {});

}  // namespace canyon::aiding
