// A city spec's mesh (city_spec.h).
#include "canyon/citymodels/city_spec.h"

#include <cassert>
#include <utility>

#include <Eigen/Core>

#include "canyon/citymodels/generator.h"
#include "canyon/citymodels/load.h"

namespace canyon::citymodels {

gnss::Parsed<std::optional<CityMesh>> BuildCity(const CitySpec& spec,
                                                const std::string& name,
                                                bool strict) {
  gnss::Parsed<std::optional<CityMesh>> out;
  switch (spec.source) {
    case CitySpec::Source::kNone:
      return out;
    case CitySpec::Source::kGenerated: {
      const std::optional<CityPreset> preset = CityPresetFromString(spec.preset);
      assert(preset && spec.origin);
      GeneratorOptions g = GeneratorPreset(*preset);
      g.origin = *spec.origin;
      g.seed = spec.seed;
      if (spec.size_m) g.size_m = *spec.size_m;
      const gnss::LocalEnuFrame frame(g.origin);
      for (const CitySpec::OpenArea& a : spec.open_areas) {
        const Eigen::Vector3d c = frame.EnuFromEcef(gnss::EcefFromGeodetic(a.centre));
        g.open_areas.push_back({c.x(), c.y(), a.radius_m, a.max_height_m});
      }
      if (const std::string invalid = g.Validate(); !invalid.empty()) {
        out.errors.push_back({name, 0, "city.generate", invalid});
        return out;
      }
      out.value = GenerateCity(g);
      return out;
    }
    case CitySpec::Source::kFile: {
      const std::optional<UpAxis> up = UpAxisFromString(spec.up_axis);
      assert(up);
      LoadOptions load;
      load.origin = spec.origin;
      load.up_axis = *up;
      load.strict = strict;
      auto mesh = LoadCityModel(spec.path, load);
      out.warnings = std::move(mesh.warnings);
      out.errors = std::move(mesh.errors);
      if (out.errors.empty()) out.value = std::move(mesh.value);
      return out;
    }
  }
  return out;
}

}  // namespace canyon::citymodels
