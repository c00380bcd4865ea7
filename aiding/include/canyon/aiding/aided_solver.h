// The 3D-city-model aided positioning methods of `canyon solve`, epoch by epoch:
//  - sdm:        SPP (the initial solution) -> shadow matching around it; the position is the
//                shadow-matching one;
//  - sdm-ne-wls: the same, then the satellites the skymask predicts NLOS at the
//                shadow-matching position are excluded and WLS with FDE solves with the rest.
// The result of every epoch carries an SppSolution so that the same writers (.pos, NMEA, CSV)
// serve every method.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "canyon/aiding/nlos_exclusion.h"
#include "canyon/aiding/sdm_tracker.h"
#include "canyon/aiding/shadow_matching.h"
#include "canyon/aiding/visibility.h"
#include "canyon/gnss/measurement.h"
#include "canyon/gnss/observation.h"
#include "canyon/gnss/spp.h"
#include "canyon/raytrace/scene.h"

namespace canyon::aiding {

enum class AidedMethod { kSdm, kSdmNeWls };
std::string_view ToString(AidedMethod method);  // "sdm", "sdm-ne-wls"
std::optional<AidedMethod> AidedMethodFromString(std::string_view name);

// The integrity check of an aided solution: its horizontal distance from the initial (robust)
// fix against that fix's protection level (gnss::HorizontalProtectionLevel_m); beyond it, or
// when sdm-ne-wls's own chi-square test fails, the solution falls back to the initial fix,
// flagged gnss::Integrity::kFellBack.
struct IntegrityOptions {
  bool enabled = true;
  double k_h = 6.18;               // RTCA DO-229's horizontal multiplier
  // A protection level below this counts as this (m): the default search radius of shadow
  // matching, so that the corrections it exists for (a fix 20-40 m off in a canyon, with
  // residuals consistent enough to give a small level) pass and blow-ups do not.
  double min_protection_m = 40.0;

  // "" or the first invalid member with its value.
  std::string Validate() const;
};

struct AidedOptions {
  AidedMethod method = AidedMethod::kSdmNeWls;
  // The initial solution, and the final solve of sdm-ne-wls (wls-fde by default).
  gnss::SppOptions spp;
  ShadowMatchingOptions sdm;
  LosProbabilityOptions los_probability;
  // Which satellites shadow matching scores; its `systems` are replaced by spp.systems.
  EpochSatellitesOptions satellites;
  NlosExclusionOptions nlos;
  // Shadow matching carried across epochs (sdm_tracker.h) with this memory (s), the motion
  // from the initial fix's Doppler velocity and the search centred on the last match carried
  // forward (while within the search radius of the fix); 0: every epoch on its own (the
  // paper's snapshot, ShadowMatcher).
  double sdm_memory_s = 0.0;
  IntegrityOptions integrity;

  std::string Validate()
      const;  // "" or the first invalid member, e.g. "ShadowMatchingOptions::..."
};

struct AidedEpoch {
  gnss::SppSolution initial;  // the SPP solution the search is centred on
  ShadowMatchingResult sdm;
  std::vector<ObservedSatellite> satellites;  // as scored
  // sdm-ne-wls: the satellites removed as NLOS, and whether the solve fell back to all of them
  // (no position without them).
  std::vector<gnss::SatId> excluded_nlos;
  bool nlos_fell_back = false;
  std::string nlos_fallback_reason;
  // With sdm_memory_s > 0: the tracker's modes (sdm holds the chosen one).
  std::vector<SdmMode> modes;
  // The integrity check (IntegrityOptions): kPassed or kFellBack (solution = initial), with the
  // distance and the protection level.
  gnss::Integrity integrity = gnss::Integrity::kNotChecked;
  double integrity_distance_m = 0.0, protection_level_m = 0.0;
  // The method's fix, in the form the solution writers take.
  //  sdm: the shadow-matching position with the initial solution's clocks, satellites, status
  //       and vertical variance; its horizontal covariance is the spread of the best
  //       candidates (ShadowMatchingResult::spread_en).
  //  sdm-ne-wls: the WLS solution after the exclusion.
  // Without a match (no initial fix, too few satellites, no outdoor candidate) sdm returns the
  // initial solution, and sdm-ne-wls excludes at the initial solution's position (at the
  // candidates' height).
  gnss::SppSolution solution;
  bool matched() const { return sdm.status == ShadowMatchingStatus::kMatched; }
};

class AidedSolver {
 public:
  // scene must outlive the solver; options must be valid (asserted).
  AidedSolver(const raytrace::Scene& scene, const AidedOptions& options);

  AidedEpoch Solve(const gnss::GpsTime& rx_time,
                   std::span<const gnss::CodeMeasurement> measurements,
                   const gnss::NavData& nav,
                   const std::optional<Eigen::Vector3d>& start_ecef = std::nullopt);

  const AidedOptions& options() const { return options_; }
  ShadowMatcher& matcher() { return matcher_; }
  const ShadowMatcher& matcher() const { return matcher_; }
  // Sets EpochSatellitesOptions::trackable (any order; sorted here).
  void SetTrackableSatellites(std::vector<gnss::SatId> satellites);

 private:
  // The epoch's shadow matching: snapshot or tracked.
  ShadowMatchingResult Match(const gnss::GpsTime& rx_time, AidedEpoch& e);
  void CheckIntegrity(AidedEpoch& e) const;

  const raytrace::Scene& scene_;
  AidedOptions options_;
  gnss::SppSolver spp_;
  ShadowMatcher matcher_;
  std::optional<SdmTracker> tracker_;
  std::optional<Eigen::Vector3d> last_match_ecef_;
  std::optional<gnss::GpsTime> last_match_time_;
};

// Every observation epoch of a file in order (flags 0 and 1), each SPP starting from the
// previous initial solution, as gnss::SolveObservations does; with stride n only every n-th
// observation epoch is solved. When the solver scores untracked satellites, only those the
// file tracks at least once count (SetTrackableSatellites). `progress`, when set, gets
// (epochs done, epochs total).
std::vector<AidedEpoch> SolveObservationsAided(
    AidedSolver& solver,
    const gnss::ObsData& obs,
    const gnss::NavData& nav,
    const gnss::SignalPreferences& preferences,
    const std::function<void(std::size_t, std::size_t)>& progress = {},
    int stride = 1);

}  // namespace canyon::aiding
