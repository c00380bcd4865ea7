// Android GnssLogger text logs: "Raw" rows (android.location.GnssMeasurement and GnssClock
// fields), "Fix" rows (the phone's own location) and "Status" rows (GnssStatus per signal);
// the column order of each row type is taken from its "# Raw,..." header line, so logs of any
// GnssLogger version read. Pseudoranges, carrier phases and Dopplers are derived as Android's
// documentation defines the fields (developer.android.com/reference/android/location/
// GnssMeasurement and GnssClock; Google, "Using GNSS Raw Measurements on Android Devices",
// GSA white paper, 2017): docs/formats.md, "Android GnssLogger".
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "canyon/gnss/receiver_log.h"

namespace canyon::gnss {

// One GnssMeasurement with the GnssClock of its epoch, as a Raw row holds them.
struct AndroidRaw {
  std::int64_t time_nanos = 0;         // GnssClock.getTimeNanos (receiver clock, ns)
  double time_offset_nanos = 0.0;      // GnssMeasurement.getTimeOffsetNanos
  std::int64_t full_bias_nanos = 0;    // GnssClock.getFullBiasNanos (GPS time = TimeNanos - this)
  double bias_nanos = 0.0;             // GnssClock.getBiasNanos (sub-ns part)
  bool has_full_bias = false;
  int hardware_clock_discontinuity = 0;
  int constellation_type = 0;          // GnssStatus.CONSTELLATION_*: 1 GPS, 2 SBAS, 3 GLONASS,
                                       // 4 QZSS, 5 BEIDOU, 6 GALILEO, 7 IRNSS
  int svid = 0;
  std::uint32_t state = 0;             // GnssMeasurement.STATE_* bits
  std::int64_t received_sv_time_nanos = 0;
  std::int64_t received_sv_time_uncertainty_nanos = 0;
  double cn0_dbhz = 0.0;
  double pseudorange_rate_mps = 0.0;
  double pseudorange_rate_uncertainty_mps = 0.0;
  std::uint32_t adr_state = 0;         // ADR_STATE_* bits
  double adr_m = 0.0;                  // accumulated delta range
  double adr_uncertainty_m = 0.0;
  std::optional<double> carrier_frequency_hz;
  std::string code_type;               // GnssMeasurement.getCodeType ("C", "Q", ...), may be empty
  int leap_second = 0;
  bool has_leap_second = false;
};

// The pseudorange of a measurement (m): (t_rx - t_tx) c, t_rx the receiver's GPS time
// TimeNanos + TimeOffsetNanos - (FullBiasNanos + BiasNanos) taken in the constellation's time
// scale and period (GPS/QZSS/Galileo week, BeiDou week in BDT, GLONASS day in GLONASS time,
// Galileo E1C 100 ms when only the secondary code is locked), t_tx = ReceivedSvTimeNanos.
// nullopt with the reason in `why` when the state does not make the time valid
// (STATE_TOW_DECODED / TOW_KNOWN, STATE_GLO_TOD_DECODED / TOD_KNOWN, ...), when the clock has
// no full bias, or when the time uncertainty exceeds `max_time_uncertainty_ns`.
std::optional<double> AndroidPseudorange_m(const AndroidRaw& raw,
                                           std::string* why = nullptr,
                                           double max_time_uncertainty_ns = 500.0);

Parsed<ReceiverLog> DecodeAndroidGnssLog(std::string_view text,
                                         const std::string& name,
                                         const ReceiverReadOptions& options = {});

}  // namespace canyon::gnss
