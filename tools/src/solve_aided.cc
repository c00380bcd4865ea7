// canyon solve --method sdm | sdm-ne-wls: the hooks canyon-city gives `canyon solve`
// (solve_aided.h). Degrees exist here only, at the command line.
#include "solve_aided.h"

#include "report.h"

#include <cmath>
#include <cstdio>
#include <memory>

#include "canyon/aiding/aided_solver.h"
#include "canyon/citymodels/load.h"
#include "canyon/fusion/gnss_graph.h"
#include "canyon/fusion/sdm_graph.h"
#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "canyon/raytrace/scene.h"

namespace canyon::tools {
namespace {

using gnss::kDegToRad;

// The library's options from the command line; "" or a usage message naming the option.
std::string MakeAidedOptions(const AidedSolveArgs& a,
                             const gnss::SppOptions& spp,
                             aiding::AidedOptions& o) {
  // sdm-fgo takes the shadow-matching options of sdm.
  const auto method = aiding::AidedMethodFromString(a.method == "sdm-fgo" ? "sdm" : a.method);
  if (!method) return "--method: expected sdm, sdm-ne-wls or sdm-fgo, got '" + a.method + "'";
  o.method = *method;
  o.spp = spp;
  if (!(a.radius_m > 0.0)) return "--sdm-radius-m: must be > 0";
  if (!(a.spacing_m > 0.0)) return "--sdm-spacing-m: must be > 0";
  if (!(a.height_m >= 0.0)) return "--sdm-height-m: must be >= 0";
  if (!std::isfinite(a.ground_m)) return "--sdm-ground-m: must be a finite height";
  if (!(a.elevation_mask_deg >= 0.0 && a.elevation_mask_deg < 90.0)) {
    return "--sdm-elevation-mask-deg: must be in [0, 90)";
  }
  if (!(a.ne_margin_deg >= 0.0 && a.ne_margin_deg < 45.0))
    return "--ne-margin-deg: must be in [0, 45)";
  if (a.threads < 0) return "--threads: must be >= 0 (0 = all hardware threads)";
  if (!(a.memory_s >= 0.0)) return "--sdm-memory-s: must be >= 0";
  o.sdm_memory_s = a.memory_s;
  o.sdm.grid.radius_m = a.radius_m;
  o.sdm.grid.spacing_m = a.spacing_m;
  o.sdm.grid.threads = a.threads;
  o.sdm.ground_up_m = a.ground_m;
  if (a.height_from_fix) {
    o.sdm.height_above_ground_m.reset();
  } else {
    o.sdm.height_above_ground_m = a.height_m;
  }
  const auto estimate = aiding::SdmEstimateFromString(a.estimate);
  if (!estimate) {
    return "--sdm-estimate: expected prior-weighted or mean, got '" + a.estimate + "'";
  }
  o.sdm.estimate = *estimate;
  const auto model = aiding::LosProbabilityModelFromString(a.los_model);
  if (!model) return "--sdm-los-model: expected linear or logistic, got '" + a.los_model + "'";
  o.los_probability.model = *model;
  o.los_probability.nlos_cn0_dbhz = a.cn0_nlos_dbhz;
  o.los_probability.los_cn0_dbhz = a.cn0_los_dbhz;
  if (const std::string e = o.los_probability.Validate(); !e.empty()) {
    return "--sdm-cn0-nlos-dbhz / --sdm-cn0-los-dbhz: " + e;
  }
  o.satellites.elevation_mask_rad = a.elevation_mask_deg * kDegToRad;
  o.satellites.include_untracked = a.untracked;
  o.nlos.margin_rad = a.ne_margin_deg * kDegToRad;
  if (const std::string e = o.Validate(); !e.empty()) return e;  // e.g. a radius / spacing ratio
  return "";
}

// The factor graph's options from the command line; "" or a usage message naming the option.
std::string MakeFgoOptions(const FgoSolveArgs& a,
                           const gnss::SppOptions& spp,
                           fusion::FgoOptions& o) {
  o.spp = spp;
  const auto mode = fusion::FgoModeFromString(a.mode);
  if (!mode) return "--fgo-mode: expected batch or window, got '" + a.mode + "'";
  o.mode = *mode;
  const auto loss = fusion::RobustLossFromString(a.loss);
  if (!loss) return "--fgo-loss: expected cauchy, huber or none, got '" + a.loss + "'";
  o.pseudorange_loss = o.doppler_loss = *loss;
  if (!(a.loss_scale > 0.0)) return "--fgo-loss-scale: must be > 0";
  o.pseudorange_loss_scale = o.doppler_loss_scale = a.loss_scale;
  if (!(a.window_s > 0.0)) return "--fgo-window-s: must be > 0";
  o.window_s = a.window_s;
  if (a.elevation_mask_deg) o.elevation_mask_rad = *a.elevation_mask_deg * kDegToRad;
  return o.Validate();
}

// The model and its scene, loaded by load_model and used by solve.
struct CityState {
  citymodels::CityMesh mesh;
  std::unique_ptr<raytrace::Scene> scene;
};

template <typename... Args>
std::string Format(const char* fmt, Args... args) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

// canyon solve --method sdm-fgo.
AidedSolveOutput SolveSdmFgo(const AidedSolveArgs& a,
                             const raytrace::Scene& scene,
                             const gnss::SppOptions& spp,
                             const gnss::ObsData& obs,
                             const gnss::NavData& nav,
                             const std::function<void(std::size_t, std::size_t)>& progress) {
  fusion::SdmFgoOptions options;
  MakeFgoOptions(a.fgo, spp, options.fgo);  // checked by check_usage
  aiding::AidedOptions aided;
  MakeAidedOptions(a, spp, aided);
  options.tracker.sdm = aided.sdm;
  options.tracker.memory_s = a.memory_s;
  options.los_probability = aided.los_probability;
  options.satellites = aided.satellites;
  options.calibrate_cn0 = !a.no_cn0_calibration;
  const fusion::SdmFgoRun run = fusion::SolveObservationsSdmFgo(
      scene, options, obs, nav, gnss::SignalPreferences::SingleFrequencyDefaults(), progress);
  AidedSolveOutput out;
  int factors = 0, fell_back = 0, multimodal = 0;
  for (const fusion::SdmFgoEpoch& e : run.epochs) {
    out.solutions.push_back(e.result.solution);
    factors += e.has_position_factor;
    fell_back += e.result.solution.integrity == gnss::Integrity::kFellBack;
    multimodal += e.sdm.modes.size() > 1;
  }
  out.info.push_back("sdm-fgo   : " + a.fgo.mode + " graph, shadow matching memory " +
                     Format("%g s", a.memory_s) + ", C/N0 levels " +
                     Format("%.1f..%.1f dB-Hz", run.levels.nlos_cn0_dbhz, run.levels.los_cn0_dbhz) +
                     (run.calibrated ? " (calibrated from this file)" : " (as given)"));
  out.summary = Format("sdm-fgo (%s): %d of %zu epochs with a shadow-matching position factor, ",
                       a.fgo.mode.c_str(),
                       factors,
                       run.epochs.size()) +
                Format("%d with more than one mode, %d fell back to fgo; C/N0 levels ",
                       multimodal,
                       fell_back) +
                Format("%.1f..%.1f dB-Hz %s",
                       run.levels.nlos_cn0_dbhz,
                       run.levels.los_cn0_dbhz,
                       run.calibrated ? "calibrated" : "as given");
  return out;
}

// canyon solve --method fgo.
AidedSolveOutput SolveFgo(const AidedSolveArgs& a,
                          const gnss::SppOptions& spp,
                          const gnss::ObsData& obs,
                          const gnss::NavData& nav,
                          const std::function<void(std::size_t, std::size_t)>& progress) {
  fusion::FgoOptions options;
  MakeFgoOptions(a.fgo, spp, options);  // checked by check_usage
  const std::vector<fusion::FgoEpochResult> epochs = fusion::SolveObservationsFgo(
      options, obs, nav, gnss::SignalPreferences::SingleFrequencyDefaults(), progress);
  AidedSolveOutput out;
  int solved = 0, predicted = 0;
  long long pseudoranges = 0, downweighted = 0;
  for (const fusion::FgoEpochResult& e : epochs) {
    out.solutions.push_back(e.solution);
    solved += e.status == fusion::FgoStatus::kSolved;
    predicted += e.status == fusion::FgoStatus::kPredicted;
    pseudoranges += e.num_pseudoranges;
    downweighted += e.num_downweighted;
  }
  out.info.push_back("fgo       : " + a.fgo.mode +
                     (options.mode == fusion::FgoMode::kWindow
                          ? Format(" (%g s)", options.window_s)
                          : std::string()) +
                     ", " + a.fgo.loss + Format(" loss at %g sigma", a.fgo.loss_scale) +
                     Format(", Doppler sigma %g m/s", options.spp.velocity.doppler_sigma_mps));
  out.summary = Format("fgo (%s): %d epochs solved, %d predicted; ", a.fgo.mode.c_str(), solved,
                       predicted) +
                Format("%.1f %% of the pseudoranges down-weighted by the %s loss",
                       pseudoranges ? 100.0 * static_cast<double>(downweighted) /
                                          static_cast<double>(pseudoranges)
                                    : 0.0,
                       a.fgo.loss.c_str());
  return out;
}

}  // namespace

AidedSolveHooks CityAidedSolveHooks() {
  auto state = std::make_shared<CityState>();
  AidedSolveHooks hooks;
  hooks.check_usage = [](const AidedSolveArgs& a) -> std::string {
    if (a.method == "fgo" || a.method == "sdm-fgo") {
      fusion::FgoOptions f;
      if (const std::string e = MakeFgoOptions(a.fgo, gnss::SppOptions{}, f); !e.empty()) return e;
      if (a.method == "fgo") return "";
    }
    if (!citymodels::UpAxisFromString(a.up)) return "--up: expected z or y, got '" + a.up + "'";
    if (!a.origin.empty()) {
      citymodels::LoadOptions load;
      load.origin = gnss::Geodetic{a.origin[0] * kDegToRad, a.origin[1] * kDegToRad, a.origin[2]};
      if (const std::string e = load.Validate(); !e.empty()) return "--origin: " + e;
    }
    aiding::AidedOptions o;
    return MakeAidedOptions(a, gnss::SppOptions{}, o);
  };
  hooks.load_model = [state](const AidedSolveArgs& a) -> std::vector<gnss::Diagnostic> {
    citymodels::LoadOptions load;
    if (!a.origin.empty()) {
      load.origin = gnss::Geodetic{a.origin[0] * kDegToRad, a.origin[1] * kDegToRad, a.origin[2]};
    }
    load.up_axis = *citymodels::UpAxisFromString(a.up);
    load.strict = a.strict;
    auto model = citymodels::LoadCityModel(a.model_path, load);
    PrintWarnings(model.warnings);
    if (!model.ok()) return std::move(model.errors);
    state->mesh = std::move(model.value);
    std::string error;
    state->scene = raytrace::Scene::Build(state->mesh, &error);
    if (!state->scene) return {gnss::Diagnostic{a.model_path, 0, "scene", error}};
    return {};
  };
  hooks.solve = [state](const AidedSolveArgs& a,
                        const gnss::SppOptions& spp,
                        const gnss::ObsData& obs,
                        const gnss::NavData& nav,
                        const std::function<void(std::size_t, std::size_t)>& progress) {
    if (a.method == "fgo") return SolveFgo(a, spp, obs, nav, progress);
    if (a.method == "sdm-fgo") return SolveSdmFgo(a, *state->scene, spp, obs, nav, progress);
    aiding::AidedOptions options;
    MakeAidedOptions(a, spp, options);  // checked by check_usage
    aiding::AidedSolver solver(*state->scene, options);
    const std::vector<aiding::AidedEpoch> epochs = aiding::SolveObservationsAided(
        solver, obs, nav, gnss::SignalPreferences::SingleFrequencyDefaults(), progress);

    AidedSolveOutput out;
    int matched = 0, fell_back = 0, with_fix = 0;
    std::size_t excluded = 0;
    for (const aiding::AidedEpoch& e : epochs) {
      out.solutions.push_back(e.solution);
      with_fix += gnss::HasPosition(e.initial.status);
      matched += e.matched();
      fell_back += e.nlos_fell_back;
      excluded += e.excluded_nlos.size();
    }
    const gnss::Geodetic& origin = state->mesh.origin;
    out.info.push_back("model     : " + a.model_path + " (" +
                       std::to_string(state->mesh.NumTriangles()) + " triangles, origin " +
                       Format("%.7f %.7f %.3f)",
                              origin.lat_rad / kDegToRad,
                              origin.lon_rad / kDegToRad,
                              origin.height_m));
    out.info.push_back(
        "sdm       : " + Format("radius %g m, spacing %g m, ", a.radius_m, a.spacing_m) +
        (a.height_from_fix
             ? std::string("height of the fix")
             : Format("antenna %g m above the ground at %g m", a.height_m, a.ground_m)) +
        ", C/N0 " + Format("%g..%g dB-Hz (", a.cn0_nlos_dbhz, a.cn0_los_dbhz) + a.los_model +
        "), estimate " + a.estimate);
    char line[240];
    std::snprintf(line,
                  sizeof line,
                  "shadow matching: matched %d of %d epochs with a fix (%s); %llu skymasks "
                  "traced, %llu from the cache",
                  matched,
                  with_fix,
                  options.method == aiding::AidedMethod::kSdm
                      ? "the others keep the wls-fde fix"
                      : "the others exclude at the wls-fde fix",
                  static_cast<unsigned long long>(solver.matcher().grid().total_traced()),
                  static_cast<unsigned long long>(solver.matcher().grid().total_reused()));
    out.summary = line;
    if (options.method == aiding::AidedMethod::kSdmNeWls) {
      std::snprintf(line,
                    sizeof line,
                    "; NLOS exclusion: %.1f satellites per epoch, %d epochs fell back to all",
                    with_fix ? static_cast<double>(excluded) / with_fix : 0.0,
                    fell_back);
      out.summary += line;
    }
    return out;
  };
  return hooks;
}

}  // namespace canyon::tools
