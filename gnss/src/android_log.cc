// Android GnssLogger logs into ObsData and the phone's fixes. The fields and their meaning:
// developer.android.com/reference/android/location/GnssMeasurement (getState, the STATE_*
// and ADR_STATE_* constants, getReceivedSvTimeNanos per constellation) and GnssClock
// (getTimeNanos, getFullBiasNanos, getBiasNanos); the pseudorange as in Google's "Using GNSS
// Raw Measurements on Android Devices" (GSA white paper, 2017), section 2.4.
#include "canyon/gnss/android_log.h"

#include <charconv>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/csv.h"
#include "canyon/gnss/frames.h"
#include "obs_builder.h"

namespace canyon::gnss {
namespace {

// GnssMeasurement.STATE_* (API 24-30).
constexpr std::uint32_t kStateCodeLock = 1;
constexpr std::uint32_t kStateTowDecoded = 8;
constexpr std::uint32_t kStateGloTodDecoded = 128;
constexpr std::uint32_t kStateGalE1c2ndCodeLock = 2048;
constexpr std::uint32_t kStateTowKnown = 16384;
constexpr std::uint32_t kStateGloTodKnown = 32768;
// GnssMeasurement.ADR_STATE_*.
constexpr std::uint32_t kAdrValid = 1;
constexpr std::uint32_t kAdrReset = 2;
constexpr std::uint32_t kAdrCycleSlip = 4;
constexpr std::uint32_t kAdrHalfCycleResolved = 8;
constexpr std::uint32_t kAdrHalfCycleReported = 16;

constexpr std::int64_t kNsPerDay = 86400 * kNsPerSecond;
constexpr std::int64_t kNsPer100Ms = 100'000'000;

// The receiver's GPS time TimeNanos - FullBiasNanos (ns since 1980-01-06), or nullopt when the
// difference overflows or lies outside weeks 0 to kMaxLogWeek (corrupted fields).
std::optional<std::int64_t> GpsNanos(const AndroidRaw& r) {
  std::int64_t gps_ns = 0;
  if (__builtin_sub_overflow(r.time_nanos, r.full_bias_nanos, &gps_ns)) return std::nullopt;
  if (gps_ns < 0 || gps_ns > static_cast<std::int64_t>(kMaxLogWeek) * kNsPerWeek) return std::nullopt;
  return gps_ns;
}

// GnssStatus.CONSTELLATION_* as a canyon constellation.
std::optional<Constellation> AndroidConstellation(int type) {
  switch (type) {
    case 1: return Constellation::kGps;
    case 2: return Constellation::kSbas;
    case 3: return Constellation::kGlonass;
    case 4: return Constellation::kQzss;
    case 5: return Constellation::kBeidou;
    case 6: return Constellation::kGalileo;
    case 7: return Constellation::kIrnss;
    default: return std::nullopt;
  }
}

// The satellite of a measurement: Android's svid is the PRN (GPS, Galileo, BeiDou, NavIC),
// 193-200 for QZSS, 120-192 for SBAS, the slot 1-24 for GLONASS (93-106 = frequency + 100 when
// the slot is unknown: not usable).
std::optional<SatId> AndroidSat(Constellation c, int svid) {
  switch (c) {
    case Constellation::kGps:
      return svid >= 1 && svid <= 32 ? std::optional<SatId>(SatId{c, svid}) : std::nullopt;
    case Constellation::kGlonass:
      return svid >= 1 && svid <= 24 ? std::optional<SatId>(SatId{c, svid}) : std::nullopt;
    case Constellation::kGalileo:
      return svid >= 1 && svid <= 36 ? std::optional<SatId>(SatId{c, svid}) : std::nullopt;
    case Constellation::kBeidou:
      return svid >= 1 && svid <= 63 ? std::optional<SatId>(SatId{c, svid}) : std::nullopt;
    case Constellation::kQzss:
      return svid >= 193 && svid <= 202 ? std::optional<SatId>(SatId{c, svid - 192}) : std::nullopt;
    case Constellation::kSbas:
      return svid >= 120 && svid <= 158 ? std::optional<SatId>(SatId{c, svid - 100}) : std::nullopt;
    case Constellation::kIrnss:
      return svid >= 1 && svid <= 14 ? std::optional<SatId>(SatId{c, svid}) : std::nullopt;
  }
  return std::nullopt;
}

// The RINEX band and attribute of a measurement: from its carrier frequency, the attribute
// from getCodeType when the log has it, else the signal phones track on that band.
std::optional<std::pair<char, char>> AndroidSignal(Constellation c, double freq_hz,
                                                   const std::string& code_type) {
  const auto near = [freq_hz](double f) { return std::abs(freq_hz - f) < 2e6; };
  char band = 0, attribute = 0;
  switch (c) {
    case Constellation::kGps:
    case Constellation::kQzss:
    case Constellation::kSbas:
      if (near(kGpsL1_hz)) band = '1', attribute = 'C';
      else if (near(kGpsL5_hz)) band = '5', attribute = 'Q';
      else if (near(kGpsL2_hz)) band = '2', attribute = 'L';
      break;
    case Constellation::kGalileo:
      if (near(kGpsL1_hz)) band = '1', attribute = 'C';
      else if (near(kGpsL5_hz)) band = '5', attribute = 'Q';
      else if (near(kGalileoE5b_hz)) band = '7', attribute = 'Q';
      break;
    case Constellation::kBeidou:
      if (near(kBeidouB1I_hz)) band = '2', attribute = 'I';
      else if (near(kGpsL1_hz)) band = '1', attribute = 'P';
      else if (near(kGpsL5_hz)) band = '5', attribute = 'P';
      break;
    case Constellation::kGlonass:
      if (freq_hz > 1590e6 && freq_hz < 1615e6) band = '1', attribute = 'C';
      else if (freq_hz > 1235e6 && freq_hz < 1255e6) band = '2', attribute = 'C';
      break;
    case Constellation::kIrnss:
      if (near(kGpsL5_hz)) band = '5', attribute = 'A';
      break;
  }
  if (band == 0) return std::nullopt;
  if (code_type.size() == 1 && code_type[0] >= 'A' && code_type[0] <= 'Z') attribute = code_type[0];
  return std::make_pair(band, attribute);
}

template <typename T>
bool ParseNumber(std::string_view token, T& value) {
  while (!token.empty() && (token.back() == ' ' || token.back() == '\r')) token.remove_suffix(1);
  while (!token.empty() && token.front() == ' ') token.remove_prefix(1);
  if (token.empty()) return false;
  if (token.front() == '+') token.remove_prefix(1);
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if constexpr (std::is_floating_point_v<T>) {
    if (ec == std::errc() && ptr == token.data() + token.size() && !std::isfinite(value)) return false;
  }
  return ec == std::errc() && ptr == token.data() + token.size();
}

// Columns of one row type, by name, from its "# Type,col,col,..." header line.
struct Columns {
  std::map<std::string, std::size_t, std::less<>> index;
  std::optional<std::size_t> Find(std::string_view name) const {
    const auto it = index.find(name);
    if (it == index.end()) return std::nullopt;
    return it->second;
  }
};

class AndroidDecoder {
 public:
  AndroidDecoder(std::string_view text, const std::string& name, const ReceiverReadOptions& options)
      : text_(text),
        options_(options),
        sink_(name, options.strict) {}

  Parsed<ReceiverLog> Run() {
    log_.format = ReceiverFormat::kAndroid;
    log_.stats.bytes = text_.size();
    std::size_t pos = 0;
    int line_number = 0;
    while (pos < text_.size()) {
      const std::size_t end = std::min(text_.find('\n', pos), text_.size());
      std::string_view line = text_.substr(pos, end - pos);
      ++line_number;
      const bool last_without_newline = end == text_.size() && !line.empty();
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      Line(line, line_number, last_without_newline);
      pos = end + 1;
    }
    FlushEpoch();
    Finish();
    return DecoderResult(std::move(log_), sink_);
  }

 private:
  void Warn(const std::string& kind, int line, std::string field, std::string message) {
    // Text logs are located by line (Diagnostic::line), not by byte.
    auto& n = counts_[kind];
    if (n++ < options_.max_diagnostics_per_kind) {
      sink_.Warn(line, std::move(field), std::move(message));
    }
  }

  void Line(std::string_view line, int number, bool last_without_newline) {
    while (!line.empty() && (line.back() == ' ' || line.back() == '\t')) line.remove_suffix(1);
    if (line.empty()) return;
    if (line.starts_with("#")) return Header(line);
    const std::vector<std::string_view> f = SplitCsvFields(line);
    const std::string_view type = f[0];
    const auto columns = columns_.find(type);
    if (columns == columns_.end()) {
      ++log_.stats.not_decoded[std::string(type.substr(0, 24)) + " rows"];
      return;
    }
    if (f.size() < columns->second.index.size()) {
      ++log_.stats.rejected[std::string(type) + " row with too few fields"];
      Warn("short row",
           number,
           std::string(type),
           std::to_string(f.size()) + " fields, the header announces " +
               std::to_string(columns->second.index.size()) +
               (last_without_newline ? " (the log ends inside this row)" : "") + ": row skipped");
      return;
    }
    if (type == "Raw") return RawRow(f, columns->second, number);
    if (type == "Fix") return FixRow(f, columns->second, number);
    if (type == "Status") {
      ++log_.stats.messages["Status rows"];
      return;
    }
    ++log_.stats.not_decoded[std::string(type) + " rows"];
  }

  void Header(std::string_view line) {
    std::string_view body = line.substr(1);
    while (!body.empty() && body.front() == ' ') body.remove_prefix(1);
    if (body.starts_with("Version:")) {
      // "# Version: v2.0.4.2 Platform: 10 Manufacturer: Google Model: Pixel 4": each value runs
      // to the next key.
      static constexpr std::string_view kKeys[] = {"Version:", "Platform:", "Manufacturer:",
                                                   "Model:"};
      const auto value_of = [&body](std::string_view key) -> std::string {
        const std::size_t at = body.find(key);
        if (at == std::string_view::npos) return "";
        std::size_t stop = body.size();
        for (const std::string_view other : kKeys) {
          const std::size_t next = body.find(other, at + key.size());
          if (next != std::string_view::npos) stop = std::min(stop, next);
        }
        std::string_view v = body.substr(at + key.size(), stop - at - key.size());
        while (!v.empty() && v.front() == ' ') v.remove_prefix(1);
        while (!v.empty() && (v.back() == ' ' || v.back() == '\r')) v.remove_suffix(1);
        return std::string(v);
      };
      logger_version_ = value_of("Version:");
      manufacturer_ = value_of("Manufacturer:");
      model_ = value_of("Model:");
      return;
    }
    const std::vector<std::string_view> f = SplitCsvFields(body);
    if (f.size() < 2 || f[0].empty() || f[0].find(' ') != std::string_view::npos) return;
    Columns c;
    for (std::size_t i = 0; i < f.size(); ++i) {
      std::string_view name = f[i];
      while (!name.empty() && (name.back() == ' ' || name.back() == '\r')) name.remove_suffix(1);
      c.index.emplace(std::string(name), i);
    }
    columns_[std::string(f[0])] = std::move(c);
  }

  // A field by column name: absent column or empty field -> nullopt; text that is not a
  // number -> a warning (the row is skipped by the caller).
  template <typename T>
  std::optional<T> Field(const std::vector<std::string_view>& f, const Columns& c,
                         std::string_view name, int line, bool& bad) {
    const auto i = c.Find(name);
    if (!i || *i >= f.size()) return std::nullopt;
    std::string_view token = f[*i];
    while (!token.empty() && (token.back() == ' ' || token.back() == '\r')) token.remove_suffix(1);
    if (token.empty()) return std::nullopt;
    T value{};
    if (!ParseNumber(token, value)) {
      bad = true;
      Warn("bad number", line, std::string(name),
           "expected a number, got " + std::string("'") + std::string(token.substr(0, 40)) +
               "': row skipped");
      return std::nullopt;
    }
    return value;
  }

  void RawRow(const std::vector<std::string_view>& f, const Columns& c, int line) {
    bool bad = false;
    AndroidRaw r;
    const auto time_nanos = Field<std::int64_t>(f, c, "TimeNanos", line, bad);
    const auto full_bias = Field<std::int64_t>(f, c, "FullBiasNanos", line, bad);
    const auto bias = Field<double>(f, c, "BiasNanos", line, bad);
    const auto offset = Field<double>(f, c, "TimeOffsetNanos", line, bad);
    const auto discontinuity = Field<int>(f, c, "HardwareClockDiscontinuityCount", line, bad);
    const auto constellation = Field<int>(f, c, "ConstellationType", line, bad);
    const auto svid = Field<int>(f, c, "Svid", line, bad);
    const auto state = Field<std::uint32_t>(f, c, "State", line, bad);
    const auto tx = Field<std::int64_t>(f, c, "ReceivedSvTimeNanos", line, bad);
    const auto tx_unc = Field<std::int64_t>(f, c, "ReceivedSvTimeUncertaintyNanos", line, bad);
    const auto cn0 = Field<double>(f, c, "Cn0DbHz", line, bad);
    const auto prr = Field<double>(f, c, "PseudorangeRateMetersPerSecond", line, bad);
    const auto prr_unc = Field<double>(f, c, "PseudorangeRateUncertaintyMetersPerSecond", line, bad);
    const auto adr_state = Field<std::uint32_t>(f, c, "AccumulatedDeltaRangeState", line, bad);
    const auto adr = Field<double>(f, c, "AccumulatedDeltaRangeMeters", line, bad);
    const auto adr_unc = Field<double>(f, c, "AccumulatedDeltaRangeUncertaintyMeters", line, bad);
    const auto freq = Field<double>(f, c, "CarrierFrequencyHz", line, bad);
    const auto leap = Field<int>(f, c, "LeapSecond", line, bad);
    if (bad) {
      ++log_.stats.rejected["Raw row with a field that is not a number"];
      return;
    }
    ++log_.stats.frames;
    if (!time_nanos || !constellation || !svid || !state || !tx) {
      ++log_.stats.rejected["Raw row without TimeNanos, ConstellationType, Svid, State or "
                            "ReceivedSvTimeNanos"];
      Warn("missing field", line, "Raw", "a required field is empty: row skipped");
      return;
    }
    r.time_nanos = *time_nanos;
    r.has_full_bias = full_bias.has_value();
    r.full_bias_nanos = full_bias.value_or(0);
    r.bias_nanos = bias.value_or(0.0);
    r.time_offset_nanos = offset.value_or(0.0);
    r.hardware_clock_discontinuity = discontinuity.value_or(0);
    r.constellation_type = *constellation;
    r.svid = *svid;
    r.state = *state;
    r.received_sv_time_nanos = *tx;
    r.received_sv_time_uncertainty_nanos = tx_unc.value_or(0);
    r.cn0_dbhz = cn0.value_or(0.0);
    r.pseudorange_rate_mps = prr.value_or(0.0);
    r.pseudorange_rate_uncertainty_mps = prr_unc.value_or(0.0);
    r.adr_state = adr_state.value_or(0);
    r.adr_m = adr.value_or(0.0);
    r.adr_uncertainty_m = adr_unc.value_or(0.0);
    r.carrier_frequency_hz = freq;
    r.has_leap_second = leap.has_value();
    r.leap_second = leap.value_or(0);
    if (const auto i = c.Find("CodeType"); i && *i < f.size()) r.code_type = std::string(f[*i]);
    ++log_.stats.messages["Raw rows"];
    Measurement(r, line);
  }

  void Measurement(const AndroidRaw& r, int line) {
    const auto system = AndroidConstellation(r.constellation_type);
    if (!system) return Reject("Raw row of an unknown constellation type");
    const auto sat = AndroidSat(*system, r.svid);
    if (!sat) return Reject("Raw row of a satellite number outside its system's range");
    const double freq_hz = r.carrier_frequency_hz.value_or(
        *system == Constellation::kGlonass ? 0.0 : kGpsL1_hz);  // L1 when not given (API < 26)
    const auto signal = AndroidSignal(*system, freq_hz, r.code_type);
    if (!signal) return Reject("Raw row of a carrier frequency without a RINEX band");
    if (!r.has_full_bias) return Reject("Raw row without FullBiasNanos (no GPS time)");
    if (!GpsNanos(r)) return Reject("Raw row whose TimeNanos - FullBiasNanos is no GPS time of 1980-2171");

    // The epoch: the receiver's GPS time TimeNanos - (FullBiasNanos + BiasNanos), tagged to the
    // nanosecond (the sub-nanosecond rest is a receiver-clock offset common to the epoch).
    const std::int64_t gps_ns = *GpsNanos(r);
    if (!(std::abs(r.bias_nanos) < 1e9)) return Reject("Raw row with |BiasNanos| of a second or more");
    const auto tag = GpsTime::FromNs(gps_ns - static_cast<std::int64_t>(std::llround(r.bias_nanos)));
    if (epoch_nanos_ && *epoch_nanos_ != r.time_nanos) FlushEpoch();
    if (!epoch_nanos_) {
      epoch_nanos_ = r.time_nanos;
      epoch_tag_ = tag;
      // A hardware clock discontinuity breaks every carrier phase.
      clock_break_ = last_discontinuity_ && *last_discontinuity_ != r.hardware_clock_discontinuity;
      last_discontinuity_ = r.hardware_clock_discontinuity;
    }
    const double lambda_m = freq_hz > 0.0 ? kSpeedOfLight_mps / freq_hz : 0.0;
    SignalMeasurement m;
    m.sat = *sat;
    m.band = signal->first;
    m.attribute = signal->second;
    std::string why;
    if (const auto pr = AndroidPseudorange_m(r, &why)) {
      m.pseudorange_m = *pr;
    } else {
      Reject("Raw pseudorange not valid: " + why);
    }
    if (lambda_m > 0.0) {
      m.doppler_hz = -r.pseudorange_rate_mps / lambda_m;
      // ADR: valid and not reset (ADR_STATE_VALID, !ADR_STATE_RESET); a reset or a cycle slip
      // sets the loss-of-lock bit; a half cycle reported but not resolved the half-cycle bit.
      if ((r.adr_state & kAdrValid) != 0 && (r.adr_state & kAdrReset) == 0 && r.adr_m != 0.0) {
        m.phase_cycles = r.adr_m / lambda_m;
        const bool first = phase_seen_.insert(std::make_tuple(*sat, m.band, m.attribute)).second;
        const bool slip = (r.adr_state & kAdrCycleSlip) != 0 || clock_break_ || first;
        const bool half = (r.adr_state & kAdrHalfCycleReported) != 0 &&
                          (r.adr_state & kAdrHalfCycleResolved) == 0;
        m.phase_lli = static_cast<std::uint8_t>((slip ? 1 : 0) | (half ? 2 : 0));
      } else {
        phase_seen_.erase(std::make_tuple(*sat, m.band, m.attribute));
      }
    }
    if (r.cn0_dbhz > 0.0) m.cn0_dbhz = r.cn0_dbhz;
    if (*system == Constellation::kGlonass && r.carrier_frequency_hz) {
      const double k = (freq_hz - kGlonassG1Base_hz) / kGlonassG1Step_hz;
      if (m.band == '1' && std::abs(k - std::round(k)) < 0.05) {
        builder_.SetGlonassFrequency(sat->prn, static_cast<int>(std::lround(k)));
      }
    }
    m.quality.pseudorange_std_m = r.received_sv_time_uncertainty_nanos * 1e-9 * kSpeedOfLight_mps;
    m.quality.doppler_std_hz = lambda_m > 0.0 ? r.pseudorange_rate_uncertainty_mps / lambda_m : -1.0;
    m.quality.phase_std_cycles = lambda_m > 0.0 && m.phase_cycles ? r.adr_uncertainty_m / lambda_m : -1.0;
    (void)line;
    epoch_.push_back(m);
  }

  void FlushEpoch() {
    if (!epoch_nanos_) return;
    for (const SignalMeasurement& m : epoch_) builder_.Add(*epoch_tag_, m);
    epoch_.clear();
    epoch_nanos_.reset();
  }

  void FixRow(const std::vector<std::string_view>& f, const Columns& c, int line) {
    bool bad = false;
    const auto lat = Field<double>(f, c, "LatitudeDegrees", line, bad);
    const auto lon = Field<double>(f, c, "LongitudeDegrees", line, bad);
    const auto alt = Field<double>(f, c, "AltitudeMeters", line, bad);
    const auto acc = Field<double>(f, c, "AccuracyMeters", line, bad);
    const auto vacc = Field<double>(f, c, "VerticalAccuracyMeters", line, bad);
    auto unix_ms = Field<std::int64_t>(f, c, "UnixTimeMillis", line, bad);
    if (!unix_ms) unix_ms = Field<std::int64_t>(f, c, "utcTimeMillis", line, bad);
    if (bad) {
      ++log_.stats.rejected["Fix row with a field that is not a number"];
      return;
    }
    if (!lat || !lon || !unix_ms) return Reject("Fix row without a position or time");
    if (!(std::abs(*lat) <= 90.0 && std::abs(*lon) <= 180.0)) {
      Warn("fix range", line, "Fix", "latitude or longitude out of range: row skipped");
      return Reject("Fix row with a position out of range");
    }
    ReceiverFix fix;
    // UnixTimeMillis is UTC; GPST = UTC + leap seconds. 1980-01-06 to 2150 (a corrupted field
    // beyond is no time).
    if (!(*unix_ms >= 315964800000LL && *unix_ms <= 5'680'000'000'000LL)) {
      Warn("fix range", line, "Fix", "UnixTimeMillis outside 1980-2150: row skipped");
      return Reject("Fix row with a time out of range");
    }
    fix.time = GpsTimeFromUnixNs(*unix_ms * 1'000'000);
    fix.valid = true;
    fix.lat_deg = *lat;
    fix.lon_deg = *lon;
    fix.height_m = alt.value_or(0.0);  // Location.getAltitude: above the WGS-84 ellipsoid
    fix.horizontal_accuracy_m = acc.value_or(0.0);
    fix.vertical_accuracy_m = vacc.value_or(0.0);
    fix.fix_type = alt ? 3 : 2;
    std::string provider;
    if (const auto i = c.Find("Provider"); i && *i < f.size()) provider = std::string(f[*i]);
    fix.source = "Android Fix " + provider;
    fix.pos_ecef = EcefFromGeodetic(Geodetic{fix.lat_deg * kDegToRad, fix.lon_deg * kDegToRad,
                                             fix.height_m});
    ++log_.stats.messages["Fix rows"];
    log_.fixes.push_back(fix);
  }

  void Reject(const std::string& reason) { ++log_.stats.rejected[reason]; }

  void Finish() {
    ObsHeader header;
    header.program = "canyon";
    header.comments.push_back("format: Android GnssLogger" +
                              (logger_version_.empty() ? "" : " " + logger_version_));
    header.receiver_type = "Android";
    if (!manufacturer_.empty() && manufacturer_ != "null") header.receiver_type += " " + manufacturer_;
    if (!model_.empty() && model_ != "null") header.receiver_type += " " + model_;
    for (const ReceiverFix& fix : log_.fixes) {
      if (fix.source == "Android Fix GPS" || fix.source == "Android Fix gps") {
        header.approx_pos_ecef = fix.pos_ecef;
        break;
      }
    }
    log_.obs = builder_.Build(header, options_.keep_quality ? &log_.quality : nullptr, log_.stats);
    for (const auto& [kind, n] : counts_) {
      if (n > options_.max_diagnostics_per_kind) {
        sink_.Warn(0, kind, std::to_string(n - options_.max_diagnostics_per_kind) +
                                " more of this kind not listed; " + std::to_string(n) + " in all");
      }
    }
  }

  std::string_view text_;
  const ReceiverReadOptions& options_;
  DiagnosticSink sink_;
  ReceiverLog log_;
  std::map<std::string, Columns, std::less<>> columns_;
  std::map<std::string, int> counts_;
  ObsBuilder builder_;
  std::vector<SignalMeasurement> epoch_;
  std::optional<std::int64_t> epoch_nanos_;
  std::optional<GpsTime> epoch_tag_;
  std::optional<int> last_discontinuity_;
  bool clock_break_ = false;
  std::set<std::tuple<SatId, char, char>> phase_seen_;
  std::string logger_version_, manufacturer_, model_;
};

}  // namespace

std::optional<double> AndroidPseudorange_m(const AndroidRaw& r,
                                           std::string* why,
                                           double max_time_uncertainty_ns) {
  const auto fail = [why](const char* reason) -> std::optional<double> {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (!r.has_full_bias) return fail("no FullBiasNanos");
  const auto system = AndroidConstellation(r.constellation_type);
  if (!system) return fail("unknown constellation");
  const bool tow = (r.state & (kStateTowDecoded | kStateTowKnown)) != 0;
  // The receiver's GPS time of the measurement, split into integer nanoseconds and a fraction
  // so that nothing of the nanosecond is lost to doubles of 1e18.
  const auto gps = GpsNanos(r);
  if (!gps) return fail("TimeNanos - FullBiasNanos is no GPS time of 1980-2171");
  const std::int64_t gps_ns = *gps;
  if (r.received_sv_time_nanos < 0 || r.received_sv_time_nanos > kNsPerWeek) {
    return fail("ReceivedSvTimeNanos outside a week");
  }
  const double frac_ns = r.time_offset_nanos - r.bias_nanos;
  std::int64_t period_ns = kNsPerWeek;
  std::int64_t rx_ns = 0;  // receive time in the measurement's time scale, modulo its period
  switch (*system) {
    case Constellation::kGlonass: {
      // Time of day in GLONASS time (UTC(SU) + 3 h): STATE_GLO_TOD_DECODED / TOD_KNOWN.
      if ((r.state & (kStateGloTodDecoded | kStateGloTodKnown)) == 0) {
        return fail("GLONASS time of day not decoded (STATE_GLO_TOD_DECODED / _KNOWN unset)");
      }
      const int leap_s = r.has_leap_second && r.leap_second >= 0 && r.leap_second <= 100
                             ? r.leap_second
                             : GpsMinusUtcSeconds(GpsTime::FromNs(gps_ns));
      period_ns = kNsPerDay;
      rx_ns = gps_ns + (10800 - leap_s) * kNsPerSecond;
      break;
    }
    case Constellation::kBeidou:
      if (!tow) return fail("BeiDou time of week not decoded (STATE_TOW_DECODED / _KNOWN unset)");
      rx_ns = gps_ns + kBdtMinusGpst_s * kNsPerSecond;  // BDT
      break;
    case Constellation::kGalileo:
      if (!tow) {
        // STATE_GAL_E1C_2ND_CODE_LOCK: the time is known modulo the 100-ms secondary code.
        if ((r.state & kStateGalE1c2ndCodeLock) == 0) {
          return fail("Galileo time not decoded (neither TOW nor E1C secondary code lock)");
        }
        period_ns = kNsPer100Ms;
      }
      rx_ns = gps_ns;
      break;
    case Constellation::kSbas:
      return fail("SBAS pseudoranges are not derived");
    default:  // GPS, QZSS, NavIC: GPS time of week
      if ((r.state & kStateCodeLock) == 0) return fail("code not locked (STATE_CODE_LOCK unset)");
      if (!tow) return fail("time of week not decoded (STATE_TOW_DECODED / _KNOWN unset)");
      rx_ns = gps_ns;
      break;
  }
  if (!(static_cast<double>(r.received_sv_time_uncertainty_nanos) <= max_time_uncertainty_ns)) {
    return fail("ReceivedSvTimeUncertaintyNanos above the limit");
  }
  std::int64_t diff_ns = ((rx_ns % period_ns) + period_ns) % period_ns - r.received_sv_time_nanos;
  if (period_ns == kNsPer100Ms) {
    // Galileo E1C secondary code only: the travel time modulo 100 ms (MEO: 78-100 ms).
    diff_ns = ((diff_ns % period_ns) + period_ns) % period_ns;
  } else {
    // A receive time just after a period boundary and a transmission just before it.
    if (diff_ns < -period_ns / 2) diff_ns += period_ns;
    if (diff_ns > period_ns / 2) diff_ns -= period_ns;
  }
  const double tau_ns = static_cast<double>(diff_ns) + frac_ns;
  const double pr_m = tau_ns * 1e-9 * kSpeedOfLight_mps;
  if (!(pr_m > 1.0e7 && pr_m < 5.0e7)) return fail("pseudorange outside 10 000-50 000 km");
  return pr_m;
}

Parsed<ReceiverLog> DecodeAndroidGnssLog(std::string_view text,
                                         const std::string& name,
                                         const ReceiverReadOptions& options) {
  return AndroidDecoder(text, name, options).Run();
}

}  // namespace canyon::gnss
