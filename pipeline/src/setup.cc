// The solver setup `canyon run` and `canyon server` share (setup.h).
#include "canyon/pipeline/setup.h"

#include <filesystem>
#include <utility>

#include "canyon/pipeline/run_map.h"

namespace canyon::pipeline {

Status Status::DataError(std::vector<gnss::Diagnostic> errors, std::string summary) {
  Status s;
  s.failure = Failure::kDataError;
  s.errors = std::move(errors);
  s.summary = std::move(summary);
  s.nothing_done = true;
  return s;
}

Status ChooseScene(const scenarios::PreparedScenario& p,
                   const aiding::ErrorMap* given_map,
                   const std::string& map_dir,
                   SceneChoice& out) {
  if (p.mesh) {
    out.scene = p.scene.get();
    out.origin = p.mesh->origin;
    if (given_map) {
      if (const std::string d = OriginMismatch(*given_map, out.origin); !d.empty()) {
        return Status::DataError({{(std::filesystem::path(map_dir) / "errormap.json").string(),
                                   0,
                                   "origin",
                                   "the map's origin is not the city's: " + d}},
                                 "1 error in the map of " + map_dir);
      }
    }
    return {};
  }
  out.origin = given_map ? given_map->origin : OpenSkyOrigin(p);
  std::string error;
  out.empty = EmptyScene(out.origin, &error);
  if (!out.empty) {
    Status s;
    s.failure = Failure::kSoftware;
    s.summary = "cannot build the empty scene of an open sky: " + error;
    return s;
  }
  out.scene = out.empty.get();
  return {};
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

void ApplyCp3dma(const Cp3dmaChoice& choice, collab::CollabOptions& options) {
  options.cp3dma_path = choice.path;
  options.own_choice = choice.guard;
  options.guard_correction = choice.guard;
}

std::string Cp3dmaText(const collab::CollabOptions& options) {
  std::string s(collab::ToString(options.cp3dma_path));
  s += options.cp3dma_path == collab::Cp3dmaPath::kDdBaseline
           ? " (the paper's: each good helper's SDM position plus its DD baseline)"
           : " (shadow matching on the single differences against the helpers)";
  s += options.own_choice ? ", own answer chosen" : ", own answer layer one's";
  s += options.guard_correction ? ", corrections guarded" : ", every correction applied";
  return s;
}

}  // namespace canyon::pipeline
