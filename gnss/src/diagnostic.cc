#include "canyon/gnss/diagnostic.h"

namespace canyon::gnss {

std::string Diagnostic::ToString() const {
  std::string out = file;
  if (byte >= 0) {
    out += ":byte ";
    out += std::to_string(byte);
  } else if (line > 0) {
    out += ':';
    out += std::to_string(line);  // appended, not "literal" + string: GCC 12 warns on that
  }
  out += ": ";
  if (!field.empty()) out += field + ": ";
  out += message;
  return out;
}

}  // namespace canyon::gnss
