// What `canyon run` and `canyon server` share to solve alike (docs/live.md), besides
// collab::CollabOptions::ForSystems: the scene its 3D-aided methods trace in (the city's, or an
// empty one under an open sky). The error map they share is run_errormap.h's.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>

#include "canyon/aiding/errormap.h"
#include "canyon/collab/collaborative.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/sat_id.h"
#include "canyon/raytrace/scene.h"
#include "canyon/scenarios/runner.h"

namespace canyon::tools {

// The scene the 3D-aided methods trace in: the city's, or an empty one under an open sky (at
// the given map's origin, else OpenSkyOrigin).
struct SceneChoice {
  std::unique_ptr<raytrace::Scene> empty;
  const raytrace::Scene* scene = nullptr;
  gnss::Geodetic origin;
};

// kExitOk, or the exit code after saying why on stderr (a given map of another origin than
// the city's: kExitDataError, naming map_dir/errormap.json; no empty scene: kExitSoftware).
// `cmd` names the program in messages.
int ChooseScene(const scenarios::PreparedScenario& p,
                const std::optional<aiding::ErrorMap>& given_map,
                const std::string& map_dir,
                const std::string& cmd,
                SceneChoice& out);

}  // namespace canyon::tools
