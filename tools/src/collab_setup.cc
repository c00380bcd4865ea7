// The solver setup `canyon run` and `canyon server` share (collab_setup.h).
#include "collab_setup.h"

#include <filesystem>
#include <iostream>

#include "commands.h"
#include "run_errormap.h"

namespace canyon::tools {

int ChooseScene(const scenarios::PreparedScenario& p,
                const std::optional<aiding::ErrorMap>& given_map,
                const std::string& map_dir,
                const std::string& cmd,
                SceneChoice& out) {
  if (p.mesh) {
    out.scene = p.scene.get();
    out.origin = p.mesh->origin;
    if (given_map) {
      if (const std::string d = OriginMismatch(*given_map, out.origin); !d.empty()) {
        std::cerr << "error: " << (std::filesystem::path(map_dir) / "errormap.json").string()
                  << ": origin: the map's origin is not the city's: " << d << '\n'
                  << cmd << ": 1 error in the map of " << map_dir << "; nothing run\n";
        return kExitDataError;
      }
    }
    return kExitOk;
  }
  out.origin = given_map ? given_map->origin : OpenSkyOrigin(p);
  std::string error;
  out.empty = EmptyScene(out.origin, &error);
  if (!out.empty) {
    std::cerr << cmd << ": cannot build the empty scene of an open sky: " << error << '\n';
    return kExitSoftware;
  }
  out.scene = out.empty.get();
  return kExitOk;
}

}  // namespace canyon::tools
