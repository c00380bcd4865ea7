#include "errormap_files.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include "canyon/aiding/errormap_io.h"
#include "canyon/gnss/constants.h"

namespace canyon::tools {

namespace fs = std::filesystem;
using gnss::kRadToDeg;

std::string JsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
std::string JsonNumber(std::int64_t v) { return std::to_string(v); }
std::string JsonString(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}
std::string JsonBool(bool b) { return b ? "true" : "false"; }
std::string JsonDegrees(double rad) { return JsonNumber(std::round(rad * kRadToDeg * 1e9) / 1e9); }

std::string JsonObject::Inline() const {
  std::string s = "{";
  for (std::size_t i = 0; i < members_.size(); ++i) {
    s += (i ? ", " : "") + JsonString(members_[i].first) + ": " + members_[i].second;
  }
  return s + "}";
}

std::string JsonObject::Block() const {
  std::string s = "{\n";
  for (std::size_t i = 0; i < members_.size(); ++i) {
    s += "  " + JsonString(members_[i].first) + ": " + members_[i].second +
         (i + 1 < members_.size() ? ",\n" : "\n");
  }
  return s + "}\n";
}

std::string SystemLetters(const std::array<bool, gnss::kNumConstellations>& systems) {
  std::string s;
  for (std::size_t i = 0; i < systems.size(); ++i) {
    if (systems[i]) s += gnss::ToRinexLetter(static_cast<gnss::Constellation>(i));
  }
  return s;
}

namespace {

std::string CityJson(const CitySource& c) {
  JsonObject o;
  switch (c.kind) {
    case CitySource::Kind::kNone:
      o.Add("source", JsonString("none"));
      break;
    case CitySource::Kind::kFile:
      o.Add("source", JsonString("file"))
          .Add("path", JsonString(c.path))
          .Add("up", JsonString(c.up));
      break;
    case CitySource::Kind::kGenerated:
      o.Add("source", JsonString("generated"))
          .Add("preset", JsonString(c.preset))
          .Add("seed", JsonNumber(static_cast<std::int64_t>(c.seed)))
          .Add("size_m", c.size_m ? JsonNumber(*c.size_m) : "null");
      break;
  }
  return o.Inline();
}

}  // namespace

ErrorMapSources ScenarioMapSources(const scenarios::Scenario& s) {
  ErrorMapSources out;
  if (s.city.source == scenarios::CitySpec::Source::kFile) {
    out.city.kind = CitySource::Kind::kFile;
    out.city.path = s.city.path;
    out.city.up = s.city.up_axis;
  } else if (s.city.source == scenarios::CitySpec::Source::kGenerated) {
    out.city.kind = CitySource::Kind::kGenerated;
    out.city.preset = s.city.preset;
    out.city.seed = s.city.seed;
    out.city.size_m = s.city.size_m;
  }
  if (s.ephemeris.source == scenarios::EphemerisSpec::Source::kSynthesized) {
    out.nav_json = JsonString("synthesized by the scenario (seed " + std::to_string(s.seed) + ")");
  } else {
    std::string list = "[";
    for (std::size_t i = 0; i < s.ephemeris.files.size(); ++i) {
      list += (i ? ", " : "") + JsonString(s.ephemeris.files[i]);
    }
    out.nav_json = list + "]";
  }
  return out;
}

std::string SummaryJson(const aiding::ErrorMap& map) {
  std::size_t inside = 0, no_fix = 0, fixed = 0;
  std::array<std::size_t, 3> by_class{};
  for (const aiding::ErrorMapPoint& p : map.points) {
    if (p.state == aiding::PointState::kInsideBuilding) ++inside;
    if (p.state == aiding::PointState::kNoFix) ++no_fix;
    if (p.state == aiding::PointState::kFix) {
      ++fixed;
      ++by_class[static_cast<std::size_t>(p.error_class)];
    }
  }
  const auto n = [](std::size_t v) { return JsonNumber(static_cast<std::int64_t>(v)); };
  return JsonObject()
      .Add("points", n(map.points.size()))
      .Add("inside", n(inside))
      .Add("fix", n(fixed))
      .Add("no_fix", n(no_fix))
      .Add("good", n(by_class[0]))
      .Add("medium", n(by_class[1]))
      .Add("bad", n(by_class[2]))
      .Inline();
}

std::string TileJson(const aiding::ErrorMap& map) {
  return JsonObject()
      .Add("index", JsonNumber(static_cast<std::int64_t>(map.tile.index)))
      .Add("count", JsonNumber(static_cast<std::int64_t>(map.tile.count)))
      .Add("row_begin", JsonNumber(static_cast<std::int64_t>(map.row_begin)))
      .Add("row_end", JsonNumber(static_cast<std::int64_t>(map.row_end)))
      .Inline();
}

JsonObject ErrorMapMetadata(const aiding::ErrorMapOptions& o,
                            const aiding::ErrorMap& map,
                            const ErrorMapSources& src) {
  const std::size_t epochs = static_cast<std::size_t>(std::floor(o.window_s / o.step_s + 1e-9)) + 1;
  JsonObject meta;
  meta.Add("format", JsonString(kErrorMapMetadataFormat))
      .Add("canyon_version", JsonString(src.canyon_version))
      .Add("city", CityJson(src.city))
      .Add("scenario", src.scenario_path.empty() ? "null" : JsonString(src.scenario_path))
      .Add("origin",
           JsonObject()
               .Add("lat_deg", JsonNumber(o.origin.lat_rad * kRadToDeg))
               .Add("lon_deg", JsonNumber(o.origin.lon_rad * kRadToDeg))
               .Add("height_m", JsonNumber(o.origin.height_m))
               .Add("lat_rad", JsonNumber(o.origin.lat_rad))
               .Add("lon_rad", JsonNumber(o.origin.lon_rad))
               .Inline())
      .Add("time_gpst", JsonString(gnss::FormatCivil(gnss::CivilFromGpsTime(o.start), 3)))
      .Add("window_s", JsonNumber(o.window_s))
      .Add("step_s", JsonNumber(o.step_s))
      .Add("epochs", JsonNumber(static_cast<std::int64_t>(epochs)))
      .Add("area_enu_m",
           JsonObject()
               .Add("west", JsonNumber(o.grid.west_m))
               .Add("south", JsonNumber(o.grid.south_m))
               .Add("east", JsonNumber(o.grid.east_m))
               .Add("north", JsonNumber(o.grid.north_m))
               .Inline())
      .Add("bbox_deg",
           src.bbox_deg.size() != 4 ? "null"
                                    : JsonObject()
                                          .Add("west", JsonNumber(src.bbox_deg[0]))
                                          .Add("south", JsonNumber(src.bbox_deg[1]))
                                          .Add("east", JsonNumber(src.bbox_deg[2]))
                                          .Add("north", JsonNumber(src.bbox_deg[3]))
                                          .Inline())
      .Add("spacing_m", JsonNumber(o.grid.spacing_m))
      .Add("columns", JsonNumber(static_cast<std::int64_t>(o.grid.NumCols())))
      .Add("rows", JsonNumber(static_cast<std::int64_t>(o.grid.NumRows())))
      .Add("points",
           JsonString("cell centres: (west + (col + 1/2) spacing, south + (row + 1/2) "
                      "spacing), rows south to north"))
      .Add("height_m", JsonNumber(o.height_m))
      .Add("tile", TileJson(map))
      .Add("thresholds_m",
           JsonObject()
               .Add("good_below", JsonNumber(o.thresholds.good_below_m))
               .Add("bad_above", JsonNumber(o.thresholds.bad_above_m))
               .Inline())
      .Add("systems", JsonString(SystemLetters(o.systems)))
      .Add("receiver_model", JsonString(o.receiver.name))
      .Add("models",
           JsonObject()
               .Add("reflections", JsonBool(o.models.reflections))
               .Add("double_reflections", JsonBool(o.models.double_reflections))
               .Add("diffraction", JsonBool(o.models.diffraction))
               .Add("multipath", JsonBool(o.models.multipath))
               .Add("noise", JsonBool(o.models.noise))
               .Add("atmosphere_residuals", JsonBool(o.models.atmosphere_residuals))
               .Add("elevation_mask_deg", JsonDegrees(o.elevation_mask_rad))
               .Inline())
      .Add("expected_noise", JsonBool(o.expected_noise))
      .Add("positioning",
           JsonObject()
               .Add("method", JsonString(gnss::ToString(o.spp.method)))
               .Add("weighting", JsonString(gnss::ToString(o.spp.weighting.model)))
               .Add("elevation_mask_deg", JsonDegrees(o.spp.elevation_mask_rad))
               .Add("snr_mask_dbhz", JsonNumber(o.spp.snr_mask_dbhz))
               .Inline())
      .Add("nav", src.nav_json.empty() ? "null" : src.nav_json)
      .Add("lookup", JsonString(kLookupRule))
      .Add("summary", SummaryJson(map));
  return meta;
}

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
