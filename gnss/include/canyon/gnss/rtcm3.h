// RTCM 3.x streams (RTCM 10403.3, "RTCM Standard for Differential GNSS Services, Version 3",
// with amendments to 2016): Multiple Signal Messages MSM4, MSM5, MSM6 and MSM7 of GPS (1074-1077),
// GLONASS (1084-1087), Galileo (1094-1097), SBAS (1104-1107), QZSS (1114-1117) and BeiDou
// (1124-1127); ephemerides 1019 (GPS), 1020 (GLONASS), 1042 (BeiDou), 1044 (QZSS), 1045
// (Galileo F/NAV), 1046 (Galileo I/NAV); station and antenna 1005, 1006, 1033; system
// parameters 1013 (its date dates the stream). Every frame's CRC-24Q is checked.
//
// MSM carry a time of week (GPS, Galileo, QZSS, SBAS: GPST; BeiDou: BDT; GLONASS: day of week
// and time of day in GLONASS time); the week comes from ReceiverReadOptions::date or, without
// it, from the stream (docs/formats.md, "RTCM 3: the week"). Epochs are assembled from the
// MSMs of one time, the multiple-message bit (DF393) saying when an epoch is complete.
#pragma once

#include <span>
#include <string>

#include "canyon/gnss/receiver_log.h"

namespace canyon::gnss {

Parsed<ReceiverLog> DecodeRtcm3(std::span<const std::uint8_t> bytes,
                                const std::string& name,
                                const ReceiverReadOptions& options = {});

// RTCM 10403.3 DF402 (MSM4/MSM5 lock time indicator, table 3.5-74) and DF407 (MSM6/MSM7
// extended lock time indicator, table 3.5-75): the minimum lock time (ms) the indicator
// stands for, and the time below which the next indicator value starts (the upper bound;
// -1 when open-ended).
struct LockTimeRange {
  double min_ms = 0.0;
  double max_ms = -1.0;
};
LockTimeRange MsmLockTime(int indicator, bool extended);

}  // namespace canyon::gnss
