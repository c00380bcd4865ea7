// One observation value of decoded data, for the decoder tests (tests/gnss/*_test.cc).
#pragma once

#include <cstddef>
#include <limits>

#include "canyon/gnss/observation.h"

namespace canyon::testing {

// The value of `code` of `sat` at an epoch; an absent one (present = false, NaN) rather than
// nullptr, so that a missing value fails the comparison instead of the test binary.
inline const gnss::ObsValue* ObsValueAt(const gnss::ObsData& obs,
                                        std::size_t epoch,
                                        gnss::SatId sat,
                                        const char* code) {
  static const gnss::ObsValue kAbsent{std::numeric_limits<double>::quiet_NaN(), false, 0, 0};
  const auto parsed = gnss::ObsCode::Parse(code);
  if (epoch >= obs.epochs.size()) return &kAbsent;
  for (const gnss::SatObservation& s : obs.epochs[epoch].sats) {
    if (s.sat == sat) {
      const gnss::ObsValue* v = obs.Find(s, *parsed);
      return v ? v : &kAbsent;
    }
  }
  return &kAbsent;
}

}  // namespace canyon::testing
