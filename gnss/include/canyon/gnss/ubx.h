// u-blox UBX logs: raw measurements (RXM-RAWX; the legacy RXM-RAW of u-blox 4/5/6 timing
// receivers), broadcast navigation subframes (RXM-SFRBX; legacy RXM-SFRB) decoded into
// ephemerides, the receiver's fixes (NAV-PVT) and its identity (MON-VER).
//
// Reference: u-blox ZED-F9P Interface Description (UBX-18010854; section numbers of R04):
// 5.2 (UBX frame structure), 5.4 (checksum), 5.15.3 UBX-RXM-RAWX, the messages UBX-RXM-SFRBX,
// UBX-NAV-PVT and UBX-MON-VER, and "Satellite numbering" / "Signal identifiers" (gnssId, svId,
// sigId); the u-blox 8 / M8 Receiver Description, "Broadcast navigation data" (the word layout
// of SFRBX per system); the u-blox 6 Receiver Description (GPS.G6-SW-10018) for the legacy
// RXM-RAW and RXM-SFRB. What is read and what is not: docs/formats.md.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "canyon/gnss/receiver_log.h"

namespace canyon::gnss {

// "RXM-RAWX", "NAV-PVT", ... or "UBX 0x27-0x09" for a class and id this decoder does not know.
std::string UbxMessageName(std::uint8_t msg_class, std::uint8_t msg_id);

// The whole log. Observations of RXM-RAWX (or RXM-RAW when a log has no RAWX), ephemerides
// of SFRBX/SFRB, fixes of NAV-PVT; every other valid frame counted by name.
Parsed<ReceiverLog> DecodeUbx(std::span<const std::uint8_t> bytes,
                              const std::string& name,
                              const ReceiverReadOptions& options = {});

// NAV-PVT (0x01 0x07, 92 bytes): the receiver's fix, or nullopt when the payload is short or
// the date is not valid (flag validDate and validTime). The time is GPST (iTOW on the week
// of the UTC date).
std::optional<ReceiverFix> DecodeUbxNavPvt(std::span<const std::uint8_t> payload);

// RXM-RAWX signal identifiers (gnssId, sigId; "Signal identifiers") as RINEX 3.04 band and
// attribute, e.g. (0, 3) -> '2','L'; nullopt for signals RINEX 3.04 has no code for.
struct RinexSignal {
  char band;
  char attribute;
};
std::optional<RinexSignal> UbxSignalToRinex(int gnss_id, int sig_id);

}  // namespace canyon::gnss
