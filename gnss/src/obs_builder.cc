#include "obs_builder.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <string_view>
#include <tuple>

namespace canyon::gnss {
namespace {

// Order of the bands in the header: RINEX numeric order, BeiDou by its frequencies
// (B1I 2, B2I/B2b 7, B3I 6, then B1C 1, B2a 5, B2 8) as convbin writes them.
int BandRank(Constellation c, char band) {
  static constexpr std::string_view kDefault = "1256789";
  static constexpr std::string_view kBeidou = "2761589";
  const std::string_view order = c == Constellation::kBeidou ? kBeidou : kDefault;
  const std::size_t i = order.find(band);
  return i == std::string_view::npos ? 99 : static_cast<int>(i);
}
int AttributeRank(char attribute) {
  static constexpr std::string_view kOrder = "CSLXPWYMNIQDZABE";
  const std::size_t i = kOrder.find(attribute);
  return i == std::string_view::npos ? 99 : static_cast<int>(i);
}

struct SignalKey {
  char band, attribute;
  friend bool operator<(const SignalKey& a, const SignalKey& b) {
    return std::tie(a.band, a.attribute) < std::tie(b.band, b.attribute);
  }
};

}  // namespace

ObsBuilder::Epoch& ObsBuilder::EpochAt(const GpsTime& t) {
  // Decoders add in time order almost always: look from the back.
  for (auto it = epochs_.rbegin(); it != epochs_.rend() && it - epochs_.rbegin() < 8; ++it) {
    if (it->time == t) return *it;
    if (it->time < t) break;
  }
  auto pos = std::lower_bound(epochs_.begin(), epochs_.end(), t, [](const Epoch& e, const GpsTime& x) {
    return e.time < x;
  });
  if (pos != epochs_.end() && pos->time == t) return *pos;
  pos = epochs_.insert(pos, Epoch{t, {}});
  return *pos;
}

void ObsBuilder::Touch(const GpsTime& t) { EpochAt(t); }

void ObsBuilder::Add(const GpsTime& t, const SignalMeasurement& m) {
  std::vector<SignalMeasurement>& signals = EpochAt(t).sats[m.sat];
  for (SignalMeasurement& s : signals) {
    if (s.band == m.band && s.attribute == m.attribute) {
      if (m.priority >= s.priority) s = m;
      return;
    }
  }
  signals.push_back(m);
}

ObsData ObsBuilder::Build(const ObsHeader& header,
                          std::vector<SignalQuality>* quality,
                          DecodeStats& stats) {
  ObsData data;
  data.header = header;
  // Which observation types each signal of each system has anywhere in the log.
  std::array<std::map<SignalKey, std::array<bool, 4>>, kNumConstellations> present;
  for (const Epoch& e : epochs_) {
    for (const auto& [sat, signals] : e.sats) {
      for (const SignalMeasurement& s : signals) {
        auto& types = present[Index(sat.constellation)][SignalKey{s.band, s.attribute}];
        types[0] = types[0] || s.pseudorange_m.has_value();
        types[1] = types[1] || s.phase_cycles.has_value();
        types[2] = types[2] || s.doppler_hz.has_value();
        types[3] = types[3] || s.cn0_dbhz.has_value();
      }
    }
  }
  // The codes, and where each signal's four types go.
  std::array<std::map<SignalKey, std::array<int, 4>>, kNumConstellations> slot;
  for (const Constellation c : kAllConstellations) {
    std::vector<SignalKey> keys;
    for (const auto& [key, types] : present[Index(c)]) keys.push_back(key);
    std::sort(keys.begin(), keys.end(), [c](const SignalKey& a, const SignalKey& b) {
      const int ra = BandRank(c, a.band), rb = BandRank(c, b.band);
      if (ra != rb) return ra < rb;
      return AttributeRank(a.attribute) < AttributeRank(b.attribute);
    });
    std::vector<ObsCode>& codes = data.header.codes[Index(c)];
    codes.clear();
    for (const SignalKey& key : keys) {
      const auto& types = present[Index(c)][key];
      std::array<int, 4> where{-1, -1, -1, -1};
      static constexpr char kTypes[] = {'C', 'L', 'D', 'S'};
      for (int t = 0; t < 4; ++t) {
        if (!types[t]) continue;
        where[t] = static_cast<int>(codes.size());
        codes.push_back(ObsCode{kTypes[t], key.band, key.attribute});
      }
      slot[Index(c)][key] = where;
    }
  }
  data.epochs.reserve(epochs_.size());
  if (quality) quality->clear();
  for (const Epoch& e : epochs_) {
    ObsEpoch epoch;
    epoch.time = e.time;
    for (const auto& [sat, signals] : e.sats) {
      SatObservation so;
      so.sat = sat;
      so.values.resize(data.header.codes[Index(sat.constellation)].size());
      bool any = false;
      for (const SignalMeasurement& s : signals) {
        const auto& where = slot[Index(sat.constellation)][SignalKey{s.band, s.attribute}];
        const std::array<const std::optional<double>*, 4> values = {
            &s.pseudorange_m, &s.phase_cycles, &s.doppler_hz, &s.cn0_dbhz};
        bool signal_any = false;
        for (int t = 0; t < 4; ++t) {
          if (where[t] < 0 || !values[t]->has_value()) continue;
          ObsValue& v = so.values[static_cast<std::size_t>(where[t])];
          v.value = **values[t];
          v.present = true;
          if (t == 1) v.lli = s.phase_lli;
          signal_any = true;
        }
        if (!signal_any) continue;
        any = true;
        ++stats.observations;
        if (quality) {
          SignalQuality q = s.quality;
          q.epoch = data.epochs.size();
          q.sat = sat;
          q.band = s.band;
          q.attribute = s.attribute;
          quality->push_back(q);
        }
      }
      if (any) epoch.sats.push_back(std::move(so));
    }
    if (epoch.sats.empty()) continue;
    data.epochs.push_back(std::move(epoch));
  }
  stats.epochs = data.epochs.size();
  if (!data.epochs.empty()) {
    data.header.first_obs = data.epochs.front().time;
    data.header.last_obs = data.epochs.back().time;
  }
  // The interval: the most frequent spacing of consecutive epochs, to the millisecond.
  std::map<std::int64_t, int> spacing;
  for (std::size_t i = 1; i < data.epochs.size(); ++i) {
    const std::int64_t ms =
        (data.epochs[i].time.ns() - data.epochs[i - 1].time.ns() + 500'000) / 1'000'000;
    ++spacing[ms];
  }
  if (!spacing.empty()) {
    const auto best = std::max_element(spacing.begin(), spacing.end(), [](const auto& a, const auto& b) {
      return a.second < b.second;
    });
    if (best->first > 0) data.header.interval_s = static_cast<double>(best->first) * 1e-3;
  }
  data.header.glonass_slots.clear();
  for (const auto& [slot_number, k] : glonass_k_) {
    data.header.glonass_slots.emplace_back(SatId{Constellation::kGlonass, slot_number}, k);
  }
  data.header.signal_strength_unit = "DBHZ";
  return data;
}

}  // namespace canyon::gnss
