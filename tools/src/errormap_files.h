// The folder `canyon errormap` writes, read back: DIR/errormap.json (the metadata: the map's
// grid, origin, height, thresholds and tile) and DIR/errormap.csv (its points), for `canyon
// errormap merge` and `canyon run --errormap`. docs/cli.md, "canyon errormap".
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "canyon/aiding/errormap.h"
#include "canyon/gnss/diagnostic.h"

namespace canyon::tools {

// The "format" member of the metadata `canyon errormap` writes.
inline constexpr const char* kErrorMapMetadataFormat = "canyon errormap metadata 1";

// The number of a metadata member; records an error when absent or not a finite number.
double NumberAt(const YAML::Node& node,
                const std::string& field,
                const std::string& file,
                std::vector<gnss::Diagnostic>& errors);

struct ErrorMapFiles {
  std::string dir, json_path, csv_path;
  YAML::Node meta;       // the whole metadata
  aiding::ErrorMap map;  // the metadata's shape; its points once ReadErrorMapPoints read them
};

// Reads DIR/errormap.json into `files`: its format, and map's origin, grid (validated), height,
// thresholds and tile (not validated); false when it recorded an error in `errors`.
bool ReadErrorMapMetadata(const std::string& dir,
                          ErrorMapFiles& files,
                          std::vector<gnss::Diagnostic>& errors);

// Reads files.csv_path into files.map, the rows [map.row_begin, map.row_end) the caller set
// from the metadata's tile; false when it recorded errors (located) in `errors`.
bool ReadErrorMapPoints(ErrorMapFiles& files, std::vector<gnss::Diagnostic>& errors);

}  // namespace canyon::tools
