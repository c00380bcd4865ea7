// What the offline run (`canyon run`) and the live server (`canyon server`) share to solve
// alike (docs/live.md), besides collab::CollabOptions::ForSystems: the scene the 3D-aided
// methods trace in (the city's, or an empty one under an open sky), which receivers' layer one
// is the factor graph (`--layer-one`), CP-3DMA's path and guard (`--cp-3dma-path`,
// `--cp-3dma-guard`), and how a stage that stopped says why. The error map they share is
// run_map.h's.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "canyon/aiding/errormap.h"
#include "canyon/collab/collaborative.h"
#include "canyon/gnss/diagnostic.h"
#include "canyon/gnss/frames.h"
#include "canyon/raytrace/scene.h"
#include "canyon/scenarios/runner.h"

namespace canyon::pipeline {

// Why a stage stopped, for the program to map to its exit code (tools/src/commands.h).
enum class Failure {
  kNone,
  kDataError,   // bad input: the located errors say which
  kCantCreate,  // an output could not be written
  kSoftware,    // options the program built are invalid, a scene could not be built
};

struct Status {
  Failure failure = Failure::kNone;
  std::vector<gnss::Diagnostic> errors;  // each "error: file:line: field: message"
  // The closing line after the program's name ("2 error(s) preparing five.yaml"), and whether
  // nothing was done (the program adds its "; nothing run" or "; not started").
  std::string summary;
  bool nothing_done = false;

  bool ok() const { return failure == Failure::kNone; }
  static Status DataError(std::vector<gnss::Diagnostic> errors, std::string summary);
};

// The scene the 3D-aided methods trace in: the city's, or an empty one under an open sky (at
// the given map's origin, else OpenSkyOrigin).
struct SceneChoice {
  std::unique_ptr<raytrace::Scene> empty;
  const raytrace::Scene* scene = nullptr;
  gnss::Geodetic origin;
};

// The scene of a prepared scenario; with a given map (read from map_dir) whose origin is not
// the city's, a data error naming map_dir/errormap.json; without an empty scene, kSoftware.
Status ChooseScene(const scenarios::PreparedScenario& p,
                   const aiding::ErrorMap* given_map,
                   const std::string& map_dir,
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

// `--cp-3dma-path` and `--cp-3dma-guard`: CP-3DMA's path (collab::CollabOptions::cp3dma_path)
// and whether a receiver's own answer is chosen and its corrections guarded (own_choice and
// guard_correction together; off: the paper's, layer one's position and every correction
// applied).
struct Cp3dmaChoice {
  collab::Cp3dmaPath path = collab::Cp3dmaPath::kSdShadowMatching;
  bool guard = true;
};
// Sets options.cp3dma_path, own_choice and guard_correction for `choice`.
void ApplyCp3dma(const Cp3dmaChoice& choice, collab::CollabOptions& options);
// "sd-shadow-matching (shadow matching on the single differences against the helpers), own
// answer chosen, corrections guarded", for reports and logs.
std::string Cp3dmaText(const collab::CollabOptions& options);

}  // namespace canyon::pipeline
