// The error map's CSV and the merging of tiles (errormap_io.h).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>

#include "canyon/aiding/errormap_io.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/csv.h"

namespace canyon::aiding {
namespace {

constexpr std::string_view kHeader =
    "row,col,x_east_m,y_north_m,lat_deg,lon_deg,height_m,error_m,class,satellites,nlos,fixes,"
    "epochs";
constexpr int kNumColumns = 13;

// The whole token as a finite number; nullopt otherwise.
std::optional<double> ParseNumber(std::string_view s) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<int> ParseInt(std::string_view s) {
  int v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

bool SameShape(const ErrorMap& a, const ErrorMap& b) {
  return a.grid == b.grid && a.origin.lat_rad == b.origin.lat_rad &&
         a.origin.lon_rad == b.origin.lon_rad && a.origin.height_m == b.origin.height_m &&
         a.height_m == b.height_m && a.thresholds.good_below_m == b.thresholds.good_below_m &&
         a.thresholds.bad_above_m == b.thresholds.bad_above_m;
}

}  // namespace

std::string_view ErrorMapCsvHeader() { return kHeader; }

std::string_view CsvClassOf(const ErrorMapPoint& point) {
  switch (point.state) {
    case PointState::kFix:
      return ToString(point.error_class);
    case PointState::kNoFix:
      return "no-fix";
    case PointState::kInsideBuilding:
      return "inside";
  }
  return "?";
}

void WriteErrorMapCsv(std::ostream& out, const ErrorMap& map) {
  out << kHeader << '\n';
  const int cols = map.grid.NumCols();
  char line[320];
  for (int row = map.row_begin; row < map.row_end; ++row) {
    for (int col = 0; col < cols; ++col) {
      const ErrorMapPoint& p = *map.At(row, col);
      const gnss::Geodetic g = map.PointGeodetic(row, col);
      int n = std::snprintf(line,
                            sizeof line,
                            "%d,%d,%.3f,%.3f,%.9f,%.9f,%.3f,",
                            row,
                            col,
                            map.grid.EastOf(col),
                            map.grid.NorthOf(row),
                            g.lat_rad * gnss::kRadToDeg,
                            g.lon_rad * gnss::kRadToDeg,
                            map.height_m);
      if (p.state == PointState::kFix) {
        n += std::snprintf(line + n, sizeof line - static_cast<std::size_t>(n), "%.3f", p.error_m);
      }
      const std::string_view cls = CsvClassOf(p);
      if (p.state == PointState::kInsideBuilding) {
        n += std::snprintf(line + n,
                           sizeof line - static_cast<std::size_t>(n),
                           ",%.*s,,,%d,%d\n",
                           static_cast<int>(cls.size()),
                           cls.data(),
                           p.fixes,
                           p.epochs);
      } else {
        n += std::snprintf(line + n,
                           sizeof line - static_cast<std::size_t>(n),
                           ",%.*s,%.2f,%.2f,%d,%d\n",
                           static_cast<int>(cls.size()),
                           cls.data(),
                           p.satellites,
                           p.nlos,
                           p.fixes,
                           p.epochs);
      }
      out.write(line, n);
    }
  }
}

gnss::Parsed<ErrorMap> ReadErrorMapCsv(std::string_view text,
                                       const std::string& name,
                                       const ErrorMap& shape) {
  gnss::Parsed<ErrorMap> result;
  ErrorMap& map = result.value;
  map = shape;
  const int cols = map.grid.NumCols();
  map.points.assign(static_cast<std::size_t>(std::max(0, map.row_end - map.row_begin)) *
                        static_cast<std::size_t>(cols),
                    ErrorMapPoint{});
  gnss::DiagnosticSink sink(name);
  std::size_t next = 0;  // index of the point the next line must hold
  int line_number = 0;
  std::size_t pos = 0;
  bool header_seen = false;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (!header_seen) {
      header_seen = true;
      if (line != kHeader) {
        sink.Add(line_number, "header", "expected '" + std::string(kHeader) + "'");
        break;
      }
      continue;
    }
    if (line.empty()) continue;
    const std::vector<std::string_view> f = gnss::SplitCsvFields(line);
    if (f.size() != kNumColumns) {
      sink.Add(
          line_number,
          "line",
          "expected " + std::to_string(kNumColumns) + " columns, got " + std::to_string(f.size()));
      continue;
    }
    if (next >= map.points.size()) {
      sink.Add(
          line_number, "line", "more points than the tile's " + std::to_string(map.points.size()));
      break;
    }
    const int want_row = map.row_begin + static_cast<int>(next / static_cast<std::size_t>(cols));
    const int want_col = static_cast<int>(next % static_cast<std::size_t>(cols));
    const std::optional<int> row = ParseInt(f[0]), col = ParseInt(f[1]);
    if (row != want_row || col != want_col) {
      sink.Add(line_number,
               "row,col",
               "expected point " + std::to_string(want_row) + "," + std::to_string(want_col) +
                   " here, got '" + std::string(f[0]) + "," + std::string(f[1]) + "'");
      ++next;
      continue;
    }
    const std::optional<double> x = ParseNumber(f[2]), y = ParseNumber(f[3]);
    if (!x || std::abs(*x - map.grid.EastOf(want_col)) > 6e-4 || !y ||
        std::abs(*y - map.grid.NorthOf(want_row)) > 6e-4) {
      char buf[160];
      std::snprintf(buf,
                    sizeof buf,
                    "expected %.3f,%.3f (the grid of the metadata), got '%s,%s'",
                    map.grid.EastOf(want_col),
                    map.grid.NorthOf(want_row),
                    std::string(f[2]).c_str(),
                    std::string(f[3]).c_str());
      sink.Add(line_number, "x_east_m,y_north_m", buf);
    }
    ErrorMapPoint& p = map.points[next++];
    const std::string_view cls = f[8];
    if (cls == "inside") {
      p.state = PointState::kInsideBuilding;
    } else if (cls == "no-fix") {
      p.state = PointState::kNoFix;
    } else if (cls == "good" || cls == "medium" || cls == "bad") {
      p.state = PointState::kFix;
      p.error_class = cls == "good"     ? ErrorClass::kGood
                      : cls == "medium" ? ErrorClass::kMedium
                                        : ErrorClass::kBad;
      const std::optional<double> e = ParseNumber(f[7]);
      if (!e || *e < 0.0) {
        sink.Add(line_number,
                 "error_m",
                 "expected a number >= 0 for class " + std::string(cls) + ", got '" +
                     std::string(f[7]) + "'");
      } else {
        p.error_m = *e;
      }
    } else {
      sink.Add(line_number,
               "class",
               "expected good, medium, bad, no-fix or inside, got '" + std::string(cls) + "'");
      continue;
    }
    if (p.state != PointState::kFix && !f[7].empty()) {
      sink.Add(line_number, "error_m", "must be empty for class " + std::string(cls));
    }
    if (p.state != PointState::kInsideBuilding) {
      const std::optional<double> sats = ParseNumber(f[9]), nlos = ParseNumber(f[10]);
      if (!sats || *sats < 0.0) {
        sink.Add(
            line_number, "satellites", "expected a number >= 0, got '" + std::string(f[9]) + "'");
      } else {
        p.satellites = *sats;
      }
      if (!nlos || *nlos < 0.0) {
        sink.Add(line_number, "nlos", "expected a number >= 0, got '" + std::string(f[10]) + "'");
      } else {
        p.nlos = *nlos;
      }
    }
    const std::optional<int> fixes = ParseInt(f[11]), epochs = ParseInt(f[12]);
    if (!fixes || *fixes < 0) {
      sink.Add(line_number, "fixes", "expected an integer >= 0, got '" + std::string(f[11]) + "'");
    } else {
      p.fixes = *fixes;
    }
    if (!epochs || *epochs < 0) {
      sink.Add(line_number, "epochs", "expected an integer >= 0, got '" + std::string(f[12]) + "'");
    } else {
      p.epochs = *epochs;
    }
  }
  if (!header_seen) sink.Add(0, "header", "empty file");
  if (sink.empty() && next != map.points.size()) {
    sink.Add(line_number,
             "line",
             "the tile has " + std::to_string(map.points.size()) + " points, the file " +
                 std::to_string(next));
  }
  result.errors = sink.Take();
  return result;
}

gnss::Parsed<ErrorMap> MergeErrorMapTiles(const std::vector<ErrorMap>& tiles,
                                          const std::vector<std::string>& names) {
  gnss::Parsed<ErrorMap> result;
  if (tiles.empty()) {
    result.errors.push_back({"", 0, "tiles", "no tile to merge"});
    return result;
  }
  const auto name_of = [&](std::size_t i) { return i < names.size() ? names[i] : std::string(); };
  const ErrorMap& first = tiles.front();
  const int count = first.tile.count;
  std::vector<int> holder(static_cast<std::size_t>(count) + 1, -1);
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    const ErrorMap& t = tiles[i];
    if (!SameShape(t, first)) {
      result.errors.push_back({name_of(i),
                               0,
                               "grid",
                               "not the map of " + name_of(0) +
                                   " (area, spacing, origin, height or thresholds differ)"});
      continue;
    }
    if (t.tile.count != count) {
      result.errors.push_back({name_of(i),
                               0,
                               "tile",
                               "tile " + std::to_string(t.tile.index) + "/" +
                                   std::to_string(t.tile.count) + " of a split into " +
                                   std::to_string(t.tile.count) + ", " + name_of(0) + " is of " +
                                   std::to_string(count)});
      continue;
    }
    const auto [begin, end] = TileRows(t.grid.NumRows(), t.tile);
    if (t.row_begin != begin || t.row_end != end ||
        t.points.size() !=
            static_cast<std::size_t>(end - begin) * static_cast<std::size_t>(t.grid.NumCols())) {
      result.errors.push_back({name_of(i),
                               0,
                               "tile",
                               "tile " + std::to_string(t.tile.index) + "/" +
                                   std::to_string(count) + " must hold rows " +
                                   std::to_string(begin) + " to " + std::to_string(end - 1)});
      continue;
    }
    int& h = holder[static_cast<std::size_t>(t.tile.index)];
    if (h >= 0) {
      result.errors.push_back({name_of(i),
                               0,
                               "tile",
                               "tile " + std::to_string(t.tile.index) + "/" +
                                   std::to_string(count) + " is also in " +
                                   name_of(static_cast<std::size_t>(h))});
      continue;
    }
    h = static_cast<int>(i);
  }
  if (!result.errors.empty()) return result;
  std::string missing;
  for (int index = 1; index <= count; ++index) {
    if (holder[static_cast<std::size_t>(index)] < 0) {
      missing +=
          (missing.empty() ? "" : ", ") + std::to_string(index) + "/" + std::to_string(count);
    }
  }
  if (!missing.empty()) {
    result.errors.push_back({name_of(0), 0, "tiles", "missing tile(s) " + missing});
    return result;
  }
  ErrorMap& map = result.value;
  map = first;
  map.tile = ErrorMapTile{1, 1};
  map.row_begin = 0;
  map.row_end = first.grid.NumRows();
  map.points.clear();
  map.points.reserve(first.grid.NumPoints());
  for (int index = 1; index <= count; ++index) {
    const ErrorMap& t = tiles[static_cast<std::size_t>(holder[static_cast<std::size_t>(index)])];
    map.points.insert(map.points.end(), t.points.begin(), t.points.end());
  }
  return result;
}

}  // namespace canyon::aiding
