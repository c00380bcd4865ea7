// The figures of `canyon run`: per receiver its horizontal error over time and its solutions
// east/north of the truth, one series per method (canyon::plot), and the predicted error map
// with the receivers marked on it.
#pragma once

#include <string>
#include <vector>

#include "canyon/aiding/errormap.h"
#include "canyon/citymodels/city_mesh.h"
#include "run_report.h"

namespace canyon::tools {

// DIR/errors-<receiver>.png and DIR/scatter-<receiver>.png for every receiver; the scatter
// spans +-R around the truth, R the largest p95 of the methods plus 20 % (at least 2 m), so
// that a few far outliers do not shrink the rest. "" or what could not be written.
std::string WriteReceiverFigures(const std::string& dir,
                                 const std::vector<ReceiverSummary>& summaries);

// A receiver drawn on the map: its true position (first point) and its id.
struct MapMarker {
  std::string id;
  gnss::Geodetic position;
};

// Writes the heat map as aiding::WriteErrorMapPng draws it (`map_png_path`), then a copy of
// it with the receivers marked (`marked_png_path`): the aiding writer has no hook for
// markers, so the copy is drawn here with OpenCV, the map found in the image by its black
// frame (the writer's cells are cell_px wide, which is fixed here). "" or what failed.
std::string WriteMapFigures(const aiding::ErrorMap& map,
                            const citymodels::CityMesh* mesh,
                            const std::vector<MapMarker>& markers,
                            const std::string& title,
                            const std::string& map_png_path,
                            const std::string& marked_png_path);

}  // namespace canyon::tools
