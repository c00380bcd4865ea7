// What `canyon run` and `canyon server` share to solve alike (docs/live.md), besides
// collab::CollabOptions::ForSystems: the scene its 3D-aided methods trace in (the city's, or an
// empty one under an open sky), and which receivers' layer one is the factor graph
// (`--layer-one`). The error map they share is run_errormap.h's.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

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

// `--layer-one`: which receivers' layer one is the factor graph (collab::CollabOptions::
// fgo_receivers): none, all, or (auto) the moving ones, those with a trajectory.
enum class LayerOneChoice { kAuto, kSnapshot, kFgo };
std::string_view ToString(LayerOneChoice c);  // "auto", "snapshot", "fgo"
std::optional<LayerOneChoice> LayerOneChoiceFromString(std::string_view name);

// Sets options.fgo_receivers / fgo_all_receivers for `choice`: kFgo every receiver, kAuto the
// receivers of `receivers` with a trajectory, or, without any receiver list (a server given a
// model, whose agents are vehicles), every receiver; kSnapshot none.
void ApplyLayerOne(LayerOneChoice choice,
                   const std::vector<scenarios::ReceiverSpec>* receivers,
                   collab::CollabOptions& options);

// "fgo for CAR, CAR2; snapshot for RX1" (ids in the given order), for reports and logs.
std::string LayerOneText(const collab::CollabOptions& options, const std::vector<std::string>& ids);

}  // namespace canyon::tools
