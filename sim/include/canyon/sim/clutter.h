// What a city model leaves out: the signboards, trees, vehicles, footbridges and podium details
// that LoD1 blocks do not hold (or, with no city model at all, the whole street) as a stochastic
// shadowing of the signals near the antenna. The two-state land-mobile-satellite channel of
// Lutz et al. (1991, "The land mobile satellite communication channel — recording, statistics,
// and channel model", IEEE Trans. Veh. Technol. 40(2)): a signal is either clear or shadowed;
// the shadowed share depends on the elevation (ITU-R P.681-11, section 6, gives the same two
// states with elevation-dependent probabilities for urban and suburban areas); a shadowed
// signal loses a log-normal power, i.e. a normal loss in dB (Loo 1985; Lutz 1991 eq. 5).
//
// In the simulator (docs/simulator.md, "Clutter"): the state and loss of a satellite's signal
// are a pure function of (seed, satellite, the receiver's ground cell of `cell_m`, the time
// block of `time_block_s`): objects are fixed in space, so two receivers in one cell share
// them and a moving receiver draws a new state every cell; a static one every time block
// (traffic, pedestrians, the satellite moving behind another object). The loss applies to every
// ray of the signal (the object is at the antenna), before tracking, so a deep loss loses lock.
//
// FitClutterModel estimates the model, and the receiver's installation offset, from a real
// file: per satellite visible at the reference trajectory, its C/N0 loss against the
// receiver model's open-sky curve, or "not tracked"; a maximum-likelihood fit of the two-state
// mixture with the untracked signals censored at the tracking threshold.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "canyon/gnss/frames.h"
#include "canyon/gnss/sat_id.h"

namespace canyon::sim {

struct ClutterModel {
  // The shadowed share by elevation band: band i holds from elevation_from_rad[i] (ascending)
  // up to the next; below the first, the first band's share. Empty: the model is off (no
  // signal is touched).
  std::vector<double> elevation_from_rad;
  std::vector<double> shadowed_probability;  // one per band, in [0, 1]
  // The loss of a shadowed signal, dB: normal, clipped at 0.
  double loss_mean_db = 0.0;
  double loss_sd_db = 0.0;
  // Every signal's C/N0 also spreads about its open-sky curve, clear or not (multipath from the
  // ground and the vehicle's body, the antenna's azimuth pattern, the loss of thin foliage):
  // normal, dB, one draw per cell and time block.
  double clear_sd_db = 0.0;
  // Correlation of the state: one state per ground cell of this side (E/N, metres) and time
  // block (seconds).
  double cell_m = 25.0;
  double time_block_s = 60.0;

  bool enabled() const { return !elevation_from_rad.empty(); }
  double ShadowedProbability(double elevation_rad) const;
  // The loss (dB) of the signal of `sat` at a receiver at `rx`, `elapsed_s` into the
  // simulation, the satellite at `elevation_rad`: the clear spread's draw (of either sign) plus,
  // when shadowed, the shadowed loss; 0 when the model is off.
  double Loss_db(std::uint64_t seed,
                 const gnss::SatId& sat,
                 const gnss::Geodetic& rx,
                 double elapsed_s,
                 double elevation_rad) const;

  // "" or a message naming the first invalid member and its value.
  std::string Validate() const;
};

// The built-in models: "none" (off) and "hk-urban" (fitted on the Kowloon F9P drive of
// ../shared/data/hk-kowloon-f9p-rtk-2021, open sky otherwise: the whole street; docs/simulator.md,
// "Clutter", has the fit and the check on another drive).
std::optional<ClutterModel> ClutterModelByName(std::string_view name);
std::vector<std::string> ClutterModelNames();

// One satellite visible at the reference position of one epoch of a real file.
struct ClutterSample {
  double elevation_rad = 0.0;
  // The receiver model's open-sky C/N0 at that elevation (without an installation offset)
  // minus the C/N0 recorded, dB; nullopt when the receiver did not track the satellite.
  std::optional<double> loss_db;
  // The loss above which the receiver cannot track the signal: open-sky C/N0 minus the
  // tracking threshold, dB.
  double max_trackable_loss_db = 0.0;
};

struct ClutterFit {
  // The bands' lower edges, the clear spread fitted, cell_m and time_block_s as given.
  ClutterModel model;
  // The installation's C/N0 offset to add to the receiver model (the scenario's
  // cn0_offset_dbhz), dB.
  double cn0_offset_db = 0.0;
  double log_likelihood = 0.0;
  std::size_t num_samples = 0, num_untracked = 0;
};

// Maximum likelihood over the clear-state offset and spread, the shadowed loss's mean and
// spread and one shadowed share per elevation band (edges in radians, ascending; a sample
// outside every band is left out), by coordinate-wise golden-section search from a fixed start
// (deterministic). The clear state: loss ~ N(-cn0_offset, clear_sd); shadowed: loss ~
// N(-cn0_offset + loss_mean, sqrt(clear_sd^2 + loss_sd^2)); an untracked sample contributes
// the probability that its loss exceeds max_trackable_loss_db. Bands without samples get the
// share of their neighbour.
ClutterFit FitClutterModel(const std::vector<ClutterSample>& samples,
                           const std::vector<double>& band_edges_rad,
                           double cell_m = 25.0,
                           double time_block_s = 60.0);

// The installation offset alone, the model held: what a receiver on another vehicle needs
// before a model fitted elsewhere is carried over to it (maximum likelihood, golden section).
double FitCn0Offset(const std::vector<ClutterSample>& samples, const ClutterModel& model);

}  // namespace canyon::sim
