// The formats real receivers speak, read into the types of the RINEX readers: u-blox UBX
// (ubx.h), RTCM 3.x (rtcm3.h) and Android GnssLogger text logs (android_log.h), found from the
// content, alongside RINEX observation files themselves. Each log becomes an ObsData (the
// observations, as a RINEX 3.04 file would hold them), a NavData (the ephemerides the log
// carries) and the receiver's own fixes for comparison, so that everything downstream (SPP,
// fgo, the DDS agent's replay, the RINEX writers) works unchanged. docs/formats.md lists what
// is read and what is not, per format.
//
// Diagnostics of binary logs are located by byte: `file:byte OFFSET: field: message` (the
// offset of the frame's first byte, from 0). Bad frames (checksum, CRC), bytes that belong to no
// frame and a frame cut by the end of the input are skipped, counted in DecodeStats and
// reported as warnings (docs/formats.md, "Deviations"); `strict` makes them errors. Bytes of
// other protocols a receiver interleaves on purpose (NMEA sentences, UBX in an RTCM stream,
// RTCM in a UBX log, a text header) are counted, not warned about.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "canyon/gnss/diagnostic.h"
#include "canyon/gnss/ephemeris.h"
#include "canyon/gnss/observation.h"
#include "canyon/gnss/time.h"

namespace canyon::gnss {

enum class ReceiverFormat { kUnknown, kRinex, kUbx, kRtcm3, kAndroid };
// "unknown", "rinex", "ubx", "rtcm3", "android"
std::string_view ToString(ReceiverFormat format);
std::optional<ReceiverFormat> ReceiverFormatFromString(std::string_view name);

// The format of a file from its first bytes (the caller passes up to 64 KiB): a RINEX
// observation header ("RINEX VERSION / TYPE" in columns 61-80 of the first line, type 'O'),
// an Android GnssLogger log ("# Raw," / "Raw," / "# Version: v" lines), or the binary protocol
// with the most bytes in valid frames (UBX: Fletcher checksum; RTCM 3: CRC-24Q). kUnknown when
// none matches.
ReceiverFormat DetectReceiverFormat(std::span<const std::uint8_t> head);

// The receiver's own position solution (UBX NAV-PVT, an Android Fix row), for comparison.
struct ReceiverFix {
  GpsTime time;
  bool valid = false;  // the receiver calls it a fix (NAV-PVT gnssFixOK with a 2D/3D fix type)
  double lat_deg = 0.0, lon_deg = 0.0, height_m = 0.0;  // WGS-84, ellipsoidal height
  Eigen::Vector3d pos_ecef = Eigen::Vector3d::Zero();
  double horizontal_accuracy_m = 0.0;  // the receiver's estimate (0 when not given)
  double vertical_accuracy_m = 0.0;
  int num_sats = 0;
  int fix_type = 0;    // NAV-PVT fixType (0 none .. 5 time only); Android: 3
  std::string source;  // "UBX-NAV-PVT", "Android Fix gps", "Android Fix fused", ...
};

// Measurement-quality fields a RINEX file cannot carry, per signal and epoch.
struct SignalQuality {
  std::size_t epoch = 0;  // index into ObsData::epochs
  SatId sat;
  char band = '1', attribute = 'C';  // the RINEX signal (ObsCode band and attribute)
  double lock_time_s = -1.0;          // carrier lock time (UBX locktime, RTCM lock indicator
                                      // minimum, Android none: -1 when unknown)
  double pseudorange_std_m = -1.0;    // the receiver's estimate; -1 when unknown
  double phase_std_cycles = -1.0;
  double doppler_std_hz = -1.0;
};

struct DecodeStats {
  std::size_t bytes = 0;               // input size
  std::size_t frames = 0;              // valid frames (or Raw rows) of the format
  std::size_t other_protocol_bytes = 0;  // NMEA, text, frames of another protocol
  std::size_t skipped_bytes = 0;       // bytes in no frame of any protocol (warned)
  std::size_t bad_frames = 0;          // checksum / CRC failures (warned)
  std::size_t truncated_bytes = 0;     // a frame cut by the end of the input (warned)
  std::size_t epochs = 0;              // observation epochs produced
  std::size_t observations = 0;        // signals with at least one value
  std::map<std::string, std::size_t> messages;     // decoded, per message name
  std::map<std::string, std::size_t> not_decoded;  // valid frames of kinds not decoded
  std::map<std::string, std::size_t> rejected;     // dropped contents, per reason
  // "u-blox UBX: 1200 frames (RXM-RAWX 75, RXM-SFRBX 1125), 0 bad, ..."
  std::string Summary() const;
};

struct ReceiverLog {
  ReceiverFormat format = ReceiverFormat::kUnknown;
  ObsData obs;
  NavData nav;
  std::vector<ReceiverFix> fixes;
  std::vector<SignalQuality> quality;
  DecodeStats stats;
};

struct ReceiverReadOptions {
  // kUnknown: found from the content (DetectReceiverFormat).
  ReceiverFormat format = ReceiverFormat::kUnknown;
  // Any instant of the log's first day (GPST), for what the log does not date itself: RTCM MSM
  // carry only a time of week (or of day). Without it the week comes from the log's
  // ephemerides (1019/1042/1044/1045/1046), GLONASS days (1020), 1013 or a UBX NAV-PVT in the
  // stream.
  std::optional<GpsTime> date;
  // Every repaired deviation is an error (the CLI's --strict).
  bool strict = false;
  // At most this many diagnostics of one kind are listed; the rest are counted in one more.
  int max_diagnostics_per_kind = 20;
  // Keep ReceiverLog::quality (one entry per signal and epoch).
  bool keep_quality = true;

  // "" or the first invalid member.
  std::string Validate() const;
};

// Reads a RINEX observation file, a UBX, RTCM 3 or GnssLogger log: the format from the
// content unless options.format names it. RINEX files go through ReadRinexObsFile (no
// navigation data, no fixes). A missing or unreadable file is one error.
Parsed<ReceiverLog> ReadReceiverFile(const std::string& path,
                                     const ReceiverReadOptions& options = {});
// The same on bytes in memory; `name` is the file in diagnostics.
Parsed<ReceiverLog> ReadReceiverLog(std::span<const std::uint8_t> bytes,
                                    const std::string& name,
                                    const ReceiverReadOptions& options = {});

}  // namespace canyon::gnss
