// A city as a scenario or an error map describes it: none (open sky), a model file at an
// origin, or a generated city (preset, seed, size, open areas) around one, and the mesh it
// builds. The one place that turns such a description into a CityMesh: scenarios/ prepares its
// city with it, `canyon errormap` its --model, and an error-map folder rebuilds the city of its
// metadata with it (aiding/errormap_folder.h) to draw the footprints. docs/scenario.md, "city".
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "canyon/citymodels/city_mesh.h"
#include "canyon/gnss/diagnostic.h"
#include "canyon/gnss/frames.h"

namespace canyon::citymodels {

struct CitySpec {
  enum class Source { kNone, kFile, kGenerated };
  Source source = Source::kNone;
  // kFile: the model file, its origin (required for meshes without a georeference, optional
  // for KML/CityJSON) and up axis ("z" or "y").
  std::string path;
  std::optional<gnss::Geodetic> origin;
  std::string up_axis = "z";
  // kGenerated: the GenerateCity preset ("hongkong", "manhattan", "open", "lod1-stress"), seed
  // and side of the square area (m), centred on `origin` (required).
  std::string preset;
  std::uint64_t seed = 1;
  std::optional<double> size_m;
  // Open areas (plazas, parks) left free of buildings, or low-rise districts whose buildings
  // are no taller than max_height_m (> 0): centre and radius (m).
  struct OpenArea {
    gnss::Geodetic centre;
    double radius_m = 0.0;
    double max_height_m = 0.0;
  };
  std::vector<OpenArea> open_areas;
};

// The mesh of a city spec: nullopt for kNone; a generated city (GeneratorPreset with the spec's
// seed, size and open areas, their centres in the city's ENU frame); a model file loaded with
// the spec's origin and up axis (`strict`: its deviations are errors, LoadOptions::strict).
// Errors come back located: the loader's in the model file, an invalid generator option as
// `name: city.generate: ...` (`name`: the scenario file, "--model", the metadata file). The
// preset and up axis must be known names (the spec's readers check them).
gnss::Parsed<std::optional<CityMesh>> BuildCity(const CitySpec& spec,
                                                const std::string& name,
                                                bool strict = false);

}  // namespace canyon::citymodels
