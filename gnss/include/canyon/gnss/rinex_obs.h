// RINEX observation files: read versions 2.00-2.11, 3.00-3.05 and 4.00-4.02; write 3.04.
// Reference: RINEX 2.11 (Gurtner & Estey 2007), RINEX 3.04 and 3.05 (IGS/RTCM-SC104), RINEX 4.00.
// What is read, the RINEX 2 -> 3 code mapping, what is written and the error format: docs/rinex.md.
#pragma once

#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>

#include "canyon/gnss/diagnostic.h"
#include "canyon/gnss/observation.h"

namespace canyon::gnss {

struct RinexObsReadOptions {
  // Stop collecting after this many errors (the rest of the file is still read; one last
  // diagnostic, on line 0, says how many more errors were found).
  int max_errors = 100;
  // Repaired deviations from the format (docs/rinex.md, "Deviations") are warnings; with
  // `strict` each is an error with the same text.
  bool strict = false;

  // "" or "RinexObsReadOptions::max_errors = 0, must be >= 1" (every failed read names at least
  // one located error).
  std::string Validate() const;
};

// The RINEX 3 code a RINEX 2 observation type ("C1", "P2", "L5", ...) of constellation `c` is read
// as (docs/rinex.md has the table), or nullopt when the type has no meaning for that system
// (its column is then dropped for that system). Chosen so that RTKLIB's rnx2rtkp selects the same
// signals in canyon's RINEX 3.04 output as in the RINEX 2 original.
std::optional<ObsCode> ObsCodeFromRinex2(Constellation c, std::string_view rinex2_type);

// Reads a whole file. On any problem `errors` says where and what; `value` keeps what was read;
// `warnings` lists the deviations repaired (docs/rinex.md, "Deviations"). Options must be valid
// (assert).
Parsed<ObsData> ReadRinexObsFile(const std::string& path, const RinexObsReadOptions& options = {});
// The same on text already in memory; `name` is used as the file in diagnostics.
Parsed<ObsData> ReadRinexObs(std::string_view text,
                             const std::string& name,
                             const RinexObsReadOptions& options = {});

struct RinexObsWriteOptions {
  std::string program = "canyon";
  std::string run_by;
  std::string date;  // "yyyymmdd hhmmss UTC"; empty: the current time
};

// Writes RINEX 3.04 that RTKLIB's rnx2rtkp reads. Returns "" or a message.
std::string WriteRinexObs(const ObsData& data,
                          std::ostream& out,
                          const RinexObsWriteOptions& options = {});
std::string WriteRinexObsFile(const ObsData& data,
                              const std::string& path,
                              const RinexObsWriteOptions& options = {});

}  // namespace canyon::gnss
