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

std::string_view ToString(LayerOneChoice c) {
  switch (c) {
    case LayerOneChoice::kAuto:
      return "auto";
    case LayerOneChoice::kSnapshot:
      return "snapshot";
    case LayerOneChoice::kFgo:
      return "fgo";
  }
  return "?";
}

std::optional<LayerOneChoice> LayerOneChoiceFromString(std::string_view name) {
  for (const LayerOneChoice c :
       {LayerOneChoice::kAuto, LayerOneChoice::kSnapshot, LayerOneChoice::kFgo}) {
    if (ToString(c) == name) return c;
  }
  return std::nullopt;
}

void ApplyLayerOne(LayerOneChoice choice,
                   const std::vector<scenarios::ReceiverSpec>* receivers,
                   collab::CollabOptions& options) {
  options.fgo_receivers.clear();
  options.fgo_all_receivers = false;
  switch (choice) {
    case LayerOneChoice::kSnapshot:
      return;
    case LayerOneChoice::kFgo:
      options.fgo_all_receivers = true;
      return;
    case LayerOneChoice::kAuto:
      if (receivers == nullptr) {
        options.fgo_all_receivers = true;
        return;
      }
      for (const scenarios::ReceiverSpec& r : *receivers) {
        if (!r.position) options.fgo_receivers.insert(r.id);
      }
      return;
  }
}

std::string LayerOneText(const collab::CollabOptions& options,
                         const std::vector<std::string>& ids) {
  std::string fgo, snapshot;
  for (const std::string& id : ids) {
    std::string& list = options.UsesFactorGraph(id) ? fgo : snapshot;
    list += (list.empty() ? "" : ", ") + id;
  }
  if (snapshot.empty() && fgo.empty()) return "snapshot";
  if (snapshot.empty()) return "the factor graph (fgo, sdm-fgo) for every receiver";
  if (fgo.empty()) return "the snapshot (wls-fde, sdm, sdm-ne-wls) for every receiver";
  return "the factor graph (fgo, sdm-fgo) for " + fgo + "; the snapshot for " + snapshot;
}

}  // namespace canyon::tools
