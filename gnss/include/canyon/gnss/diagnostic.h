// Bad external input as a value with a location: every reader in canyon returns what it could
// read together with every problem it found, each as `file:line: field: message`.
//
// Two kinds of problem (docs/rinex.md and docs/citymodels.md, "Deviations: the policy"):
//  - errors: what would change a result if it were guessed (a number that does not parse, an
//    epoch whose satellite count is wrong, a ring whose corners cross, ...): the input is
//    refused, the CLI exits 65;
//  - warnings: a deviation from the format that changes no measurement or geometry, or that a
//    well-known reader (RTKLIB, georinex, GDAL/OGR, cjio) repairs in an obvious way; the reader
//    repairs it the same way and says so, located like an error. A reader's `strict` option
//    (the CLI's --strict) makes every warning an error with the same text.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace canyon::gnss {

struct Diagnostic {
  std::string file;     // as given by the caller (path or a name for in-memory text)
  int line = 0;         // 1-based; 0 when the problem is not tied to a line
  std::string field;    // e.g. "C1C of G07", "RINEX VERSION / TYPE", "receivers[2].lat_deg"
  std::string message;  // what was expected and what was found
  // Binary inputs (UBX, RTCM 3): the offset of the frame or byte concerned, from 0; -1 when
  // the input is text (then `line` locates it).
  long long byte = -1;

  // "file:line: field: message" (the line is omitted when 0); binary inputs
  // "file:byte OFFSET: field: message".
  std::string ToString() const;
  friend bool operator==(const Diagnostic&, const Diagnostic&) = default;
};

// A value-or-errors result: `value` holds everything that could be read; `errors` is empty
// exactly when the input was good (possibly after repairs, each of which is in `warnings`).
template <typename T>
struct Parsed {
  T value{};
  std::vector<Diagnostic> errors;
  // Deviations the reader repaired, in the order found (empty with the reader's `strict`
  // option: there each is an error instead).
  std::vector<Diagnostic> warnings;

  bool ok() const { return errors.empty(); }
};

// Collects diagnostics for one input, filling in its name. With `strict`, warnings are errors.
class DiagnosticSink {
 public:
  explicit DiagnosticSink(std::string file, bool strict = false)
      : file_(std::move(file)), strict_(strict) {}
  void Add(int line, std::string field, std::string message) {
    errors_.push_back(Diagnostic{file_, line, std::move(field), std::move(message)});
  }
  // A diagnostic of another input (an included file), kept as it is.
  void Add(Diagnostic diagnostic) { errors_.push_back(std::move(diagnostic)); }
  // A deviation the reader repaired: a warning, or an error when strict.
  void Warn(int line, std::string field, std::string message) {
    Warn(Diagnostic{file_, line, std::move(field), std::move(message)});
  }
  // The same for a binary input, located by byte offset.
  void AddAtByte(long long byte, std::string field, std::string message) {
    errors_.push_back(Diagnostic{file_, 0, std::move(field), std::move(message), byte});
  }
  void WarnAtByte(long long byte, std::string field, std::string message) {
    Warn(Diagnostic{file_, 0, std::move(field), std::move(message), byte});
  }
  void Warn(Diagnostic diagnostic) {
    (strict_ ? errors_ : warnings_).push_back(std::move(diagnostic));
  }
  const std::string& file() const { return file_; }
  bool strict() const { return strict_; }
  bool empty() const { return errors_.empty(); }
  std::size_t size() const { return errors_.size(); }  // errors
  std::vector<Diagnostic> Take() { return std::move(errors_); }
  std::vector<Diagnostic> TakeWarnings() { return std::move(warnings_); }

 private:
  std::string file_;
  bool strict_ = false;
  std::vector<Diagnostic> errors_;
  std::vector<Diagnostic> warnings_;
};

// Appends the warnings of `from` to `to`, as warnings, or as errors when `strict` (for results
// read without a strict option of their own, e.g. a file's diagnostics merged into a scenario's).
inline void AppendWarnings(const std::vector<Diagnostic>& from,
                           bool strict,
                           std::vector<Diagnostic>& to_errors,
                           std::vector<Diagnostic>& to_warnings) {
  (strict ? to_errors : to_warnings).insert((strict ? to_errors : to_warnings).end(),
                                            from.begin(),
                                            from.end());
}

}  // namespace canyon::gnss
