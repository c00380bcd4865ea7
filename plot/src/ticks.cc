// Nice tick steps and their labels (plot.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "canyon/plot/plot.h"

namespace canyon::plot {
namespace {

// Multiples of the step are computed as k * step, never by accumulating, so that a tick that
// should be 0.3 is the same double wherever it is computed; a tolerance of a millionth of a
// step absorbs the rounding of min / step.
constexpr double kStepTolerance = 1e-6;

}  // namespace

// Heckbert's nicenum.
double NiceNumber(double x, bool round) {
  if (!(x > 0.0) || !std::isfinite(x)) return 1.0;
  const double exponent = std::floor(std::log10(x));
  const double power = std::pow(10.0, exponent);
  const double f = x / power;  // in [1, 10)
  double nice = 10.0;
  if (round) {
    nice = f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0;
  } else {
    nice = f <= 1.0 ? 1.0 : f <= 2.0 ? 2.0 : f <= 5.0 ? 5.0 : 10.0;
  }
  return nice * power;
}

double NiceStep(double range, int target) {
  if (!(range > 0.0) || !std::isfinite(range)) return 1.0;
  const int intervals = std::max(1, target - 1);
  return NiceNumber(NiceNumber(range, false) / intervals, true);
}

Ticks NiceTicks(double min, double max, int target, bool loose) {
  Ticks ticks;
  if (!(max > min)) {
    ticks.values = {min};
    return ticks;
  }
  ticks.step = NiceStep(max - min, target);
  // Loose: the multiples of the step just outside [min, max]; else those just inside.
  const double lo = min / ticks.step, hi = max / ticks.step;
  const double k_begin = loose ? std::floor(lo + kStepTolerance) : std::ceil(lo - kStepTolerance);
  const double k_end = loose ? std::ceil(hi - kStepTolerance) : std::floor(hi + kStepTolerance);
  for (double k = k_begin; k <= k_end; k += 1.0) {
    const double v = k * ticks.step;
    ticks.values.push_back(v == 0.0 ? 0.0 : v);  // no -0
  }
  return ticks;
}

std::string FormatTick(double value, double step) {
  int decimals = 0;
  if (step > 0.0 && std::isfinite(step)) {
    decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
    // Steps that are not one digit times a power of ten (2.5, 0.25) need one more.
    while (decimals < 9) {
      const double scaled = step * std::pow(10.0, decimals);
      if (std::abs(scaled - std::round(scaled)) <= 1e-6 * std::max(1.0, scaled)) break;
      ++decimals;
    }
  }
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  std::string s = buf;
  // "-0", "-0.00": a value that rounds to zero is written without its sign.
  if (s.front() == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

}  // namespace canyon::plot
