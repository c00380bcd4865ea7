// The comma-separated fields of one line, as every CSV reader of canyon takes them (Android
// GnssLogger logs, UrbanNav skymasks, the error map, canyon's own solution CSV): no format it
// reads quotes a field, so every comma separates and a line of n commas has n + 1 fields.
#pragma once

#include <string_view>
#include <vector>

namespace canyon::gnss {

enum class CsvSpaces {
  kKeep,  // the fields as they are
  kTrim,  // spaces, tabs and carriage returns around each field removed
};

// The fields of `line` (views into it); an empty line is one empty field.
std::vector<std::string_view> SplitCsvFields(std::string_view line,
                                             CsvSpaces spaces = CsvSpaces::kKeep);

}  // namespace canyon::gnss
