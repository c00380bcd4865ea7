// RTKLIB's convbin (2.4.3, Debian `rtklib`) as a peer in tests: run it on a receiver log into a
// temporary folder (always with -o and -n, never next to the input), read its RINEX with
// canyon's reader, and compare observations epoch by epoch, satellite by satellite, signal by
// signal, and ephemerides by the satellite positions they give.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "canyon/gnss/observation.h"
#include "canyon/gnss/orbit.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/rinex_obs.h"
#include "canyon/gnss/receiver_log.h"
#include "rtklib_peer.h"
#include "shared_datasets.h"
#include "test_paths.h"

namespace canyon::testing {

inline constexpr const char* kConvbin = "/usr/bin/convbin";

inline bool ConvbinAvailable() { return std::filesystem::exists(kConvbin); }

struct ConvbinRun {
  std::filesystem::path obs, nav;
  bool has_nav = false;  // convbin writes no navigation file when it has nothing to write
};

// convbin -r FORMAT -v 3.04 -od -os [-tr "DATE TIME"] -o DIR/STEM.obs -n DIR/STEM.nav INPUT, the
// commands of receiver-formats/NOTES.md. nullopt when it fails or writes no observation file.
inline std::optional<ConvbinRun> RunConvbin(const std::string& format,
                                            const std::string& input,
                                            const std::filesystem::path& dir,
                                            const std::string& stem,
                                            const std::string& tr = "") {
  ConvbinRun run;
  run.obs = dir / (stem + ".obs");
  run.nav = dir / (stem + ".nav");
  std::string cmd = std::string(kConvbin) + " -r " + format + " -v 3.04 -od -os";
  if (!tr.empty()) cmd += " -tr " + tr;
  cmd += " -o '" + run.obs.string() + "' -n '" + run.nav.string() + "' '" + input + "'";
  cmd += " >/dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0 || !std::filesystem::exists(run.obs)) return std::nullopt;
  run.has_nav = std::filesystem::exists(run.nav);
  return run;
}

// The readable path of a sample: the shared file itself, or a gunzipped copy in `dir`.
inline std::string SampleInput(const ReceiverSample& sample, const std::filesystem::path& dir) {
  if (!sample.gzipped) return SharedDataPath(sample.rel);
  const auto out = dir / (sample.stem + ".raw");
  const std::string cmd =
      "gzip -dc '" + SharedDataPath(sample.rel) + "' > '" + out.string() + "' 2>/dev/null";
  if (std::system(cmd.c_str()) != 0) return "";
  return out.string();
}

// The quality fields of a decoded log by (time, satellite, band, attribute).
using QualityKey = std::tuple<std::int64_t, gnss::SatId, char, char>;
inline std::map<QualityKey, gnss::SignalQuality> QualityIndex(const gnss::ReceiverLog& log) {
  std::map<QualityKey, gnss::SignalQuality> out;
  for (const gnss::SignalQuality& q : log.quality) {
    out[{log.obs.epochs[q.epoch].time.ns(), q.sat, q.band, q.attribute}] = q;
  }
  return out;
}

// ---- Observations ----------------------------------------------------------------------------

struct ObsCompareOptions {
  // Applied to convbin's epoch times per constellation before matching (s): GMSD7's BeiDou
  // MSM carry GPST, which RTKLIB reads as BDT, so its BeiDou epochs are 14 s late.
  std::array<double, gnss::kNumConstellations> convbin_shift_s{};
  // Largest difference counted as equal, per type, in the units of the file (F14.3 both sides:
  // one unit of the last digit).
  double tolerance = 0.001 + 1e-7;
  // RTKLIB 2.4.3's MSM decoder adds 3 to the loss-of-lock indicator for an unresolved half
  // cycle (`lossoflock + (half ? 3 : 0)`): 3 is a half cycle without a loss of lock, 4 a loss of
  // lock with a half cycle (5 with the flag convbin adds to a first phase), 1 a loss of lock.
  // Read that way when set.
  bool convbin_lli_sum = false;
};

// One phase of one side, for the loss-of-lock analysis.
struct PhaseEntry {
  double value = 0.0;
  std::uint8_t lli = 0;
  bool previous_epoch_had_phase = false;  // this side's previous epoch has the same signal
  bool first_in_log = false;              // no earlier phase of the signal on this side
};

struct LliDifference {
  gnss::GpsTime time;
  gnss::SatId sat;
  std::string code;
  PhaseEntry canyon, convbin;
  bool canyon_slip = false, convbin_slip = false, canyon_half = false, convbin_half = false;
};

struct ValueDifference {
  gnss::GpsTime time;
  gnss::SatId sat;
  std::string code;  // "C1C", ...
  double canyon = 0.0, convbin = 0.0;
};

struct OneSided {
  gnss::GpsTime time;
  gnss::SatId sat;
  std::string code;
};

struct ObsComparison {
  std::size_t canyon_epochs = 0, convbin_epochs = 0, common_epochs = 0;
  std::vector<gnss::GpsTime> canyon_only_epochs, convbin_only_epochs;
  std::set<gnss::SatId> canyon_sats, convbin_sats;
  std::set<std::string> canyon_signals, convbin_signals;  // "G1C", ...
  std::map<char, std::size_t> compared;                   // per type C L D S
  std::map<char, double> max_abs_diff;
  std::vector<ValueDifference> over_tolerance;
  std::vector<OneSided> canyon_only, convbin_only;        // values one side has
  std::map<std::string, std::size_t> canyon_only_by_code, convbin_only_by_code;  // "GL1C"
  std::size_t lli_compared = 0;
  std::vector<LliDifference> lli_differences;

  std::string Summary(const std::string& name) const {
    std::ostringstream s;
    s << name << ": epochs canyon " << canyon_epochs << " convbin " << convbin_epochs << " common "
      << common_epochs << "; satellites " << canyon_sats.size() << " / " << convbin_sats.size()
      << "; signals " << canyon_signals.size() << " / " << convbin_signals.size() << "\n";
    for (const auto& [type, n] : compared) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "  %c: %zu compared, max |canyon - convbin| %.4f\n", type, n,
                    max_abs_diff.count(type) ? max_abs_diff.at(type) : 0.0);
      s << buf;
    }
    s << "  LLI: " << lli_compared << " phases compared, " << lli_differences.size() << " differ\n";
    for (const auto& [code, n] : canyon_only_by_code) s << "  only canyon " << code << ": " << n << "\n";
    for (const auto& [code, n] : convbin_only_by_code) s << "  only convbin " << code << ": " << n << "\n";
    return s.str();
  }
};

namespace internal {

using SignalKey = std::tuple<std::int64_t, gnss::SatId, std::string>;  // time, sat, code

struct Side {
  std::map<SignalKey, double> values;  // every present value
  std::map<SignalKey, PhaseEntry> phases;
  std::set<std::int64_t> epochs;
};

inline Side Index(const gnss::ObsData& data,
                  const std::array<double, gnss::kNumConstellations>& shift_s) {
  Side side;
  for (const gnss::ObsEpoch& e : data.epochs) {
    if (!e.IsObservation()) continue;
    for (const gnss::SatObservation& s : e.sats) {
      const auto c = gnss::Index(s.sat.constellation);
      const std::int64_t t = (e.time + shift_s[c]).ns();
      side.epochs.insert(t);
      const auto& codes = data.header.codes[c];
      for (std::size_t k = 0; k < s.values.size() && k < codes.size(); ++k) {
        if (!s.values[k].present) continue;
        const std::string code = codes[k].ToString();
        side.values[{t, s.sat, code}] = s.values[k].value;
      }
    }
  }
  // Phases in time order, with what the previous epoch had.
  std::vector<std::int64_t> times(side.epochs.begin(), side.epochs.end());
  std::map<std::int64_t, std::size_t> position;
  for (std::size_t i = 0; i < times.size(); ++i) position[times[i]] = i;
  std::map<std::pair<gnss::SatId, std::string>, std::size_t> last_index;
  std::vector<std::tuple<std::int64_t, gnss::SatId, std::string, double, std::uint8_t>> phases;
  for (const gnss::ObsEpoch& e : data.epochs) {
    if (!e.IsObservation()) continue;
    for (const gnss::SatObservation& s : e.sats) {
      const auto c = gnss::Index(s.sat.constellation);
      const std::int64_t t = (e.time + shift_s[c]).ns();
      const auto& codes = data.header.codes[c];
      for (std::size_t k = 0; k < s.values.size() && k < codes.size(); ++k) {
        if (!s.values[k].present || codes[k].type != 'L') continue;
        phases.emplace_back(t, s.sat, codes[k].ToString(), s.values[k].value, s.values[k].lli);
      }
    }
  }
  std::sort(phases.begin(), phases.end(), [](const auto& a, const auto& b) {
    return std::get<0>(a) < std::get<0>(b);
  });
  for (const auto& [t, sat, code, value, lli] : phases) {
    PhaseEntry p;
    p.value = value;
    p.lli = lli;
    const std::size_t here = position[t];
    const auto it = last_index.find({sat, code});
    p.first_in_log = it == last_index.end();
    p.previous_epoch_had_phase = it != last_index.end() && here > 0 && it->second == here - 1;
    last_index[{sat, code}] = here;
    side.phases[{t, sat, code}] = p;
  }
  return side;
}

}  // namespace internal

inline ObsComparison CompareObs(const gnss::ObsData& canyon,
                                const gnss::ObsData& convbin,
                                const ObsCompareOptions& options = {}) {
  ObsComparison r;
  const internal::Side a = internal::Index(canyon, {});
  const internal::Side b = internal::Index(convbin, options.convbin_shift_s);
  r.canyon_epochs = a.epochs.size();
  r.convbin_epochs = b.epochs.size();
  for (const auto t : a.epochs) {
    if (b.epochs.count(t)) ++r.common_epochs;
    else r.canyon_only_epochs.push_back(gnss::GpsTime::FromNs(t));
  }
  for (const auto t : b.epochs) {
    if (!a.epochs.count(t)) r.convbin_only_epochs.push_back(gnss::GpsTime::FromNs(t));
  }
  const auto letter = [](const gnss::SatId& s) { return std::string(1, gnss::ToRinexLetter(s.constellation)); };
  for (const auto& [key, value] : a.values) {
    const auto& [t, sat, code] = key;
    r.canyon_sats.insert(sat);
    r.canyon_signals.insert(letter(sat) + code.substr(1));
    if (!b.epochs.count(t)) continue;  // epochs of one side only are counted above
    const auto it = b.values.find(key);
    if (it == b.values.end()) {
      r.canyon_only.push_back({gnss::GpsTime::FromNs(t), sat, code});
      ++r.canyon_only_by_code[letter(sat) + code];
      continue;
    }
    const double d = std::abs(value - it->second);
    ++r.compared[code[0]];
    r.max_abs_diff[code[0]] = std::max(r.max_abs_diff[code[0]], d);
    if (d > options.tolerance) {
      r.over_tolerance.push_back({gnss::GpsTime::FromNs(t), sat, code, value, it->second});
    }
  }
  for (const auto& [key, value] : b.values) {
    const auto& [t, sat, code] = key;
    r.convbin_sats.insert(sat);
    r.convbin_signals.insert(letter(sat) + code.substr(1));
    if (!a.epochs.count(t)) continue;
    if (!a.values.count(key)) {
      r.convbin_only.push_back({gnss::GpsTime::FromNs(t), sat, code});
      ++r.convbin_only_by_code[letter(sat) + code];
    }
  }
  for (const auto& [key, pa] : a.phases) {
    const auto it = b.phases.find(key);
    if (it == b.phases.end()) continue;
    const PhaseEntry& pb = it->second;
    ++r.lli_compared;
    LliDifference d;
    d.time = gnss::GpsTime::FromNs(std::get<0>(key));
    d.sat = std::get<1>(key);
    d.code = std::get<2>(key);
    d.canyon = pa;
    d.convbin = pb;
    d.canyon_slip = (pa.lli & 1) != 0;
    d.canyon_half = (pa.lli & 2) != 0;
    d.convbin_slip = (pb.lli & 1) != 0;
    d.convbin_half = (pb.lli & 2) != 0;
    if (options.convbin_lli_sum) {
      d.convbin_half = pb.lli >= 3;
      d.convbin_slip = pb.lli == 1 || pb.lli >= 4;
    }
    if (d.canyon_slip != d.convbin_slip || d.canyon_half != d.convbin_half) {
      r.lli_differences.push_back(d);
    }
  }
  return r;
}

// ---- Ephemerides -----------------------------------------------------------------------------

struct NavComparison {
  std::size_t convbin_records = 0, matched = 0, evaluations = 0;
  double max_position_diff_m = 0.0, max_clock_diff_m = 0.0;
  std::vector<std::string> unmatched;  // convbin records canyon does not have
};

// Every ephemeris of `convbin` is looked up in `canyon` (same satellite, toe, issue of data and,
// for Galileo, data source) and both are evaluated every 10 minutes over +-1 h (GLONASS: every
// 5 min over +-15 min) of toe.
inline NavComparison CompareNav(const gnss::NavData& canyon, const gnss::NavData& convbin) {
  NavComparison r;
  for (const auto& [sat, list] : convbin.kepler) {
    for (const gnss::KeplerEphemeris& eb : list) {
      ++r.convbin_records;
      const gnss::KeplerEphemeris* ea = nullptr;
      if (const auto it = canyon.kepler.find(sat); it != canyon.kepler.end()) {
        for (const auto& e : it->second) {
          const bool source = sat.constellation != gnss::Constellation::kGalileo ||
                              e.codes_on_l2 == eb.codes_on_l2;
          if (e.toe == eb.toe && e.iode == eb.iode && source) ea = &e;
        }
      }
      if (!ea) {
        r.unmatched.push_back(sat.ToString() + " toe " + std::to_string(eb.toe_sow_s));
        continue;
      }
      ++r.matched;
      for (double dt = -3600.0; dt <= 3600.0; dt += 600.0) {
        const auto sa = gnss::KeplerSatState(*ea, eb.toe + dt);
        const auto sb = gnss::KeplerSatState(eb, eb.toe + dt);
        r.max_position_diff_m = std::max(r.max_position_diff_m, (sa.pos_ecef - sb.pos_ecef).norm());
        r.max_clock_diff_m = std::max(
            r.max_clock_diff_m, std::abs(sa.clock_bias_s - sb.clock_bias_s) * 299792458.0);
        ++r.evaluations;
      }
    }
  }
  for (const auto& [sat, list] : convbin.glonass) {
    for (const gnss::GlonassEphemeris& eb : list) {
      ++r.convbin_records;
      const gnss::GlonassEphemeris* ea = nullptr;
      if (const auto it = canyon.glonass.find(sat); it != canyon.glonass.end()) {
        for (const auto& e : it->second) {
          if (e.toe == eb.toe) ea = &e;
        }
      }
      if (!ea) {
        r.unmatched.push_back(sat.ToString() + " tb " + std::to_string(eb.toe.Tow_s()));
        continue;
      }
      ++r.matched;
      for (double dt = -900.0; dt <= 900.0; dt += 300.0) {
        const auto sa = gnss::GlonassSatState(*ea, eb.toe + dt);
        const auto sb = gnss::GlonassSatState(eb, eb.toe + dt);
        r.max_position_diff_m = std::max(r.max_position_diff_m, (sa.pos_ecef - sb.pos_ecef).norm());
        r.max_clock_diff_m = std::max(
            r.max_clock_diff_m, std::abs(sa.clock_bias_s - sb.clock_bias_s) * 299792458.0);
        ++r.evaluations;
      }
    }
  }
  return r;
}

}  // namespace canyon::testing
