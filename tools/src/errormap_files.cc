#include "errormap_files.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include "canyon/aiding/errormap_io.h"

namespace canyon::tools {

namespace fs = std::filesystem;

double NumberAt(const YAML::Node& node,
                const std::string& field,
                const std::string& file,
                std::vector<gnss::Diagnostic>& errors) {
  if (node && node.IsScalar()) {
    const std::string& s = node.Scalar();
    double v = 0.0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(v)) return v;
  }
  errors.push_back({file, node ? node.Mark().line + 1 : 0, field, "expected a number"});
  return 0.0;
}

bool ReadErrorMapMetadata(const std::string& dir,
                          ErrorMapFiles& t,
                          std::vector<gnss::Diagnostic>& errors) {
  t.dir = dir;
  t.json_path = (fs::path(dir) / "errormap.json").string();
  t.csv_path = (fs::path(dir) / "errormap.csv").string();
  std::ifstream json(t.json_path);
  if (!json) {
    errors.push_back(
        {t.json_path, 0, "file", "cannot read (not the output folder of canyon errormap?)"});
    return false;
  }
  try {
    t.meta = YAML::Load(json);  // JSON is YAML
  } catch (const YAML::Exception& e) {
    errors.push_back({t.json_path, e.mark.line + 1, "json", e.msg});
    return false;
  }
  if (!t.meta.IsMap() || !t.meta["format"] || !t.meta["format"].IsScalar() ||
      t.meta["format"].Scalar() != kErrorMapMetadataFormat) {
    errors.push_back(
        {t.json_path, 1, "format", std::string("expected \"") + kErrorMapMetadataFormat + "\""});
    return false;
  }
  const std::size_t before = errors.size();
  aiding::ErrorMap& m = t.map;
  const YAML::Node origin = t.meta["origin"], area = t.meta["area_enu_m"], tile = t.meta["tile"],
                   thresholds = t.meta["thresholds_m"];
  m.origin.lat_rad = NumberAt(origin["lat_rad"], "origin.lat_rad", t.json_path, errors);
  m.origin.lon_rad = NumberAt(origin["lon_rad"], "origin.lon_rad", t.json_path, errors);
  m.origin.height_m = NumberAt(origin["height_m"], "origin.height_m", t.json_path, errors);
  m.grid.west_m = NumberAt(area["west"], "area_enu_m.west", t.json_path, errors);
  m.grid.south_m = NumberAt(area["south"], "area_enu_m.south", t.json_path, errors);
  m.grid.east_m = NumberAt(area["east"], "area_enu_m.east", t.json_path, errors);
  m.grid.north_m = NumberAt(area["north"], "area_enu_m.north", t.json_path, errors);
  m.grid.spacing_m = NumberAt(t.meta["spacing_m"], "spacing_m", t.json_path, errors);
  m.height_m = NumberAt(t.meta["height_m"], "height_m", t.json_path, errors);
  m.thresholds.good_below_m =
      NumberAt(thresholds["good_below"], "thresholds_m.good_below", t.json_path, errors);
  m.thresholds.bad_above_m =
      NumberAt(thresholds["bad_above"], "thresholds_m.bad_above", t.json_path, errors);
  m.tile.index = static_cast<int>(NumberAt(tile["index"], "tile.index", t.json_path, errors));
  m.tile.count = static_cast<int>(NumberAt(tile["count"], "tile.count", t.json_path, errors));
  if (errors.size() != before) return false;
  if (const std::string e = m.grid.Validate(); !e.empty()) {
    errors.push_back({t.json_path, area.Mark().line + 1, "area_enu_m", e});
    return false;
  }
  return true;
}

bool ReadErrorMapPoints(ErrorMapFiles& t, std::vector<gnss::Diagnostic>& errors) {
  std::ifstream csv(t.csv_path, std::ios::binary);
  if (!csv) {
    errors.push_back({t.csv_path, 0, "file", "cannot read"});
    return false;
  }
  std::ostringstream text;
  text << csv.rdbuf();
  auto read = aiding::ReadErrorMapCsv(text.str(), t.csv_path, t.map);
  if (!read.ok()) {
    errors.insert(errors.end(), read.errors.begin(), read.errors.end());
    return false;
  }
  t.map = std::move(read.value);
  return true;
}

}  // namespace canyon::tools
