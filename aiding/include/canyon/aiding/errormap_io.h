// The predicted error map (errormap.h) as files: a CSV of its points, read back for merging
// tiles, and a PNG heat map with a colour bar in metres and the buildings drawn.
//
// CSV (one header line, then one line per grid point, rows south to north, each row west to
// east; numbers with fixed decimals, so that a map read back and written again is the same
// bytes):
//   row, col           grid indices (ErrorMapGrid)
//   x_east_m, y_north_m  the point in the grid's ENU frame, m (3 decimals)
//   lat_deg, lon_deg   WGS-84, deg (9 decimals)
//   height_m           ellipsoidal, m (3 decimals)
//   error_m            predicted horizontal error, m (3 decimals); empty without a fix
//   class              good | medium | bad | no-fix | inside
//   satellites, nlos   mean tracked satellites per epoch, and of them NLOS (2 decimals; empty
//                      inside buildings)
//   fixes, epochs      epochs with an SPP fix, epochs simulated
#pragma once

#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "canyon/aiding/errormap.h"
#include "canyon/citymodels/city_mesh.h"
#include "canyon/gnss/diagnostic.h"

namespace canyon::aiding {

// The header line of the CSV (without the newline).
std::string_view ErrorMapCsvHeader();
// The CSV class column of a point: its ErrorClass with a fix, else "no-fix" or "inside".
std::string_view CsvClassOf(const ErrorMapPoint& point);

// Writes the header and every point of the map.
void WriteErrorMapCsv(std::ostream& out, const ErrorMap& map);

// Reads a CSV written by WriteErrorMapCsv into a map whose grid, origin, height, thresholds and
// tile the caller knows (from the metadata written beside it): every line must be the next
// point of the tile's rows with the right indices, and the file must hold them all. Errors are
// located (name:line: column: message), all of them.
gnss::Parsed<ErrorMap> ReadErrorMapCsv(std::string_view text,
                                       const std::string& name,
                                       const ErrorMap& shape);

// Joins the tiles of one map (the same grid, origin, height and thresholds; tile counts equal;
// each index 1..count exactly once, in any order) into the whole map (tile 1/1). names[i]
// names tiles[i] in the errors.
gnss::Parsed<ErrorMap> MergeErrorMapTiles(const std::vector<ErrorMap>& tiles,
                                          const std::vector<std::string>& names);

struct ErrorMapPngOptions {
  // Pixels per grid cell; 0: the largest integer keeping the map within max_map_px.
  int cell_px = 0;
  int max_map_px = 1000;
  // Colour scale 0 .. max_error_m (larger errors get the top colour), m; 0: twice the bad
  // threshold (30 m for the paper's classes).
  double max_error_m = 0.0;
  std::string title;  // drawn above the map when not empty

  // "" or the first invalid member with its value ("ErrorMapPngOptions::cell_px = -1, must be
  // in [0, 1000]").
  std::string Validate() const;
};

// Writes the heat map (turbo colour map of error_m, north up; no-fix points black, points inside
// buildings grey), the footprints of `mesh`'s buildings (its upward-facing triangles projected,
// when mesh is not null; it must be in the map's ENU frame), and a colour bar in metres with the
// class thresholds marked. Returns "" or why the file could not be written (or, first, what is
// invalid in `options`).
std::string WriteErrorMapPng(const ErrorMap& map,
                             const citymodels::CityMesh* mesh,
                             const std::string& path,
                             const ErrorMapPngOptions& options = {});

}  // namespace canyon::aiding
