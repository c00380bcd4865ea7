// Reading the observation input of `canyon solve` and `canyon agent` in one place: a RINEX
// observation file or a receiver log (u-blox UBX, RTCM 3, Android GnssLogger, found from the
// content; docs/formats.md), with the RINEX navigation files given and the ephemerides the log
// itself carries merged.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "canyon/gnss/diagnostic.h"
#include "canyon/gnss/ephemeris.h"
#include "canyon/gnss/observation.h"
#include "canyon/gnss/receiver_log.h"

namespace canyon::tools {

struct ObservationInput {
  gnss::ReceiverFormat format = gnss::ReceiverFormat::kUnknown;
  gnss::ObsData obs;
  gnss::NavData nav;  // the files' and the log's ephemerides
  std::vector<gnss::ReceiverFix> fixes;  // the receiver's own fixes (UBX NAV-PVT, Android Fix)
  std::size_t log_ephemerides = 0;       // of them, from the log
  std::string log_summary;               // DecodeStats::Summary() of a receiver log
  std::vector<gnss::Diagnostic> errors;  // every located error (the caller prints them, exits 65)
  std::vector<gnss::Diagnostic> warnings;
};

// Reads `obs_path` (any format) and the RINEX navigation files; `date` (--date) dates RTCM
// streams that carry only times of week. Errors and warnings are collected, not printed.
ObservationInput ReadObservationInput(const std::string& obs_path,
                                      const std::vector<std::string>& nav_paths,
                                      bool strict,
                                      const std::optional<gnss::GpsTime>& date = std::nullopt);

// --date YYYY-MM-DD as the GPST noon of that day; "" on success, else the usage message.
std::string ParseDateOption(const std::string& text, std::optional<gnss::GpsTime>& date);

}  // namespace canyon::tools
