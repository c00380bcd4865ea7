// Assembling decoded receiver measurements into ObsData: epochs in time order, one value per
// RINEX 3 observation code, the header's code lists built from the signals present. Internal to
// the gnss library (the UBX, RTCM 3 and Android decoders).
#pragma once

#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "canyon/gnss/observation.h"
#include "canyon/gnss/receiver_log.h"

namespace canyon::gnss {

// The GPS weeks a log may carry: up to week 9999 (the year 2171), far beyond any receiver in
// service and well inside GpsTime's 64-bit nanoseconds (about 15 250 weeks). A corrupted week
// field beyond it is bad content, not a time.
inline constexpr int kMaxLogWeek = 9999;

// One signal of one satellite at one epoch. Absent values are nullopt.
struct SignalMeasurement {
  SatId sat;
  char band = '1';
  char attribute = 'C';
  std::optional<double> pseudorange_m;
  std::optional<double> phase_cycles;
  std::optional<double> doppler_hz;
  std::optional<double> cn0_dbhz;
  std::uint8_t phase_lli = 0;  // RINEX 3.04 5.3: bit 0 loss of lock, bit 1 half-cycle ambiguity
  // A later measurement of the same signal at the same epoch replaces this one only when its
  // priority is at least as high (RTCM MSM7 over MSM6 over MSM5 over MSM4).
  int priority = 0;
  SignalQuality quality;  // sat/band/attribute/epoch filled in by the builder
};

class ObsBuilder {
 public:
  // Adds a measurement to the epoch at `t` (created when new; equal times are one epoch).
  void Add(const GpsTime& t, const SignalMeasurement& m);
  // An epoch with no measurements (kept only when `keep_empty`).
  void Touch(const GpsTime& t);
  void SetGlonassFrequency(int slot, int k) { glonass_k_[slot] = k; }
  const std::map<int, int>& glonass_frequencies() const { return glonass_k_; }
  std::size_t size() const { return epochs_.size(); }

  // The observations with `header` as template (its codes, glonass slots, first/last obs and
  // interval are filled in); fills `quality` (when not null) and the counts of `stats`.
  ObsData Build(const ObsHeader& header, std::vector<SignalQuality>* quality, DecodeStats& stats);

 private:
  struct Epoch {
    GpsTime time;
    std::map<SatId, std::vector<SignalMeasurement>> sats;
  };
  Epoch& EpochAt(const GpsTime& t);

  std::vector<Epoch> epochs_;
  std::map<int, int> glonass_k_;
};

// A decoder's result: the log with the errors and warnings its sink collected.
inline Parsed<ReceiverLog> DecoderResult(ReceiverLog log, DiagnosticSink& sink) {
  Parsed<ReceiverLog> out;
  out.value = std::move(log);
  out.errors = sink.Take();
  out.warnings = sink.TakeWarnings();
  return out;
}

}  // namespace canyon::gnss
