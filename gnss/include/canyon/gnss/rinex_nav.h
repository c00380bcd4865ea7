// RINEX navigation files: read 2.x (GPS ".n", GLONASS ".g"), 3.x and 4.00 (GPS, GLONASS,
// Galileo, BeiDou, QZSS, mixed); write 3.04.
#pragma once

#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "canyon/gnss/diagnostic.h"
#include "canyon/gnss/ephemeris.h"

namespace canyon::gnss {

struct RinexNavReadOptions {
  int max_errors = 100;
  // Repaired deviations from the format (docs/rinex.md, "Deviations") are warnings; with
  // `strict` each is an error with the same text.
  bool strict = false;

  // "" or "RinexNavReadOptions::max_errors = 0, must be >= 1".
  std::string Validate() const;
};

// Options must be valid (assert).
Parsed<NavData> ReadRinexNavFile(const std::string& path, const RinexNavReadOptions& options = {});
// Several files merged into one NavData (errors and warnings of every file collected).
Parsed<NavData> ReadRinexNavFiles(const std::vector<std::string>& paths,
                                  const RinexNavReadOptions& options = {});
Parsed<NavData> ReadRinexNav(std::string_view text,
                             const std::string& name,
                             const RinexNavReadOptions& options = {});

struct RinexNavWriteOptions {
  std::string program = "canyon";
  std::string run_by;
  std::string date;  // empty: the current time
};

// Writes one mixed RINEX 3.04 navigation file that rnx2rtkp reads. Returns "" or a message.
std::string WriteRinexNav(const NavData& nav,
                          std::ostream& out,
                          const RinexNavWriteOptions& options = {});
std::string WriteRinexNavFile(const NavData& nav,
                              const std::string& path,
                              const RinexNavWriteOptions& options = {});

}  // namespace canyon::gnss
