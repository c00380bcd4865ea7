#include "canyon/sim/correlator.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <numeric>
#include <optional>
#include <sstream>
#include <vector>

#include "canyon/gnss/constants.h"

namespace canyon::sim {

using cd = std::complex<double>;
using gnss::kPi;
using gnss::kSpeedOfLight_mps;

std::string_view ToString(RayKind kind) {
  switch (kind) {
    case RayKind::kDirect:
      return "direct";
    case RayKind::kReflection:
      return "reflection";
    case RayKind::kDiffraction:
      return "diffraction";
  }
  return "?";
}

std::string_view ToString(CorrelationShape shape) {
  switch (shape) {
    case CorrelationShape::kBpsk:
      return "bpsk";
    case CorrelationShape::kBoc11:
      return "boc11";
  }
  return "?";
}

double Autocorrelation(CorrelationShape shape, double offset_chips) {
  const double x = std::abs(offset_chips);
  if (x >= 1.0) return 0.0;
  if (shape == CorrelationShape::kBpsk) return 1.0 - x;
  // BOC(1,1) sine-phased (Betz 2001): two half-chip subcarrier periods per chip.
  return x <= 0.5 ? 1.0 - 3.0 * x : x - 1.0;
}

double SignalSpec::wavelength_m() const { return kSpeedOfLight_mps / carrier_hz; }

std::string SignalSpec::Validate() const {
  std::ostringstream out;
  if (!(chip_length_m > 0.0 && std::isfinite(chip_length_m))) {
    out << "SignalSpec::chip_length_m = " << chip_length_m << ", must be finite and > 0";
  } else if (!(carrier_hz > 0.0 && std::isfinite(carrier_hz))) {
    out << "SignalSpec::carrier_hz = " << carrier_hz << ", must be finite and > 0";
  }
  return out.str();
}

SignalSpec GpsL1CaSignal() {
  return {kSpeedOfLight_mps / 1.023e6, gnss::kGpsL1_hz, CorrelationShape::kBpsk};
}
SignalSpec GalileoE1Signal() {
  return {kSpeedOfLight_mps / 1.023e6, gnss::kGpsL1_hz, CorrelationShape::kBoc11};
}
SignalSpec BeidouB1ISignal() {
  return {kSpeedOfLight_mps / 2.046e6, gnss::kBeidouB1I_hz, CorrelationShape::kBpsk};
}
SignalSpec GlonassG1Signal(int frequency_channel) {
  return {kSpeedOfLight_mps / 0.511e6,
          gnss::kGlonassG1Base_hz + gnss::kGlonassG1Step_hz * frequency_channel,
          CorrelationShape::kBpsk};
}
SignalSpec SimulatedSignal(gnss::Constellation constellation, int glonass_channel) {
  switch (constellation) {
    case gnss::Constellation::kGlonass:
      return GlonassG1Signal(glonass_channel);
    case gnss::Constellation::kGalileo:
      return GalileoE1Signal();
    case gnss::Constellation::kBeidou:
      return BeidouB1ISignal();
    default:
      return GpsL1CaSignal();
  }
}

std::string_view ToString(RayCombination combination) {
  switch (combination) {
    case RayCombination::kCoherentAll:
      return "coherent-all";
    case RayCombination::kCoherentShortest:
      return "coherent-shortest";
    case RayCombination::kPowerSum:
      return "power-sum";
  }
  return "?";
}

std::optional<RayCombination> RayCombinationFromString(std::string_view name) {
  if (name == "coherent-all") return RayCombination::kCoherentAll;
  if (name == "coherent-shortest") return RayCombination::kCoherentShortest;
  if (name == "power-sum") return RayCombination::kPowerSum;
  return std::nullopt;
}

std::string_view ToString(DllDiscriminator discriminator) {
  switch (discriminator) {
    case DllDiscriminator::kCoherent:
      return "coherent";
    case DllDiscriminator::kCoherentDirectPhase:
      return "coherent-direct";
    case DllDiscriminator::kNonCoherentPower:
      return "noncoherent-power";
  }
  return "?";
}

std::optional<DllDiscriminator> DllDiscriminatorFromString(std::string_view name) {
  if (name == "coherent") return DllDiscriminator::kCoherent;
  if (name == "coherent-direct") return DllDiscriminator::kCoherentDirectPhase;
  if (name == "noncoherent-power") return DllDiscriminator::kNonCoherentPower;
  return std::nullopt;
}

std::string_view ToString(CorrelationStatus status) {
  switch (status) {
    case CorrelationStatus::kTracked:
      return "tracked";
    case CorrelationStatus::kNoSignal:
      return "no-signal";
    case CorrelationStatus::kNoZeroCrossing:
      return "no-zero-crossing";
  }
  return "?";
}

std::string CorrelatorOptions::Validate() const {
  std::ostringstream out;
  if (!(early_late_spacing_chips > 0.0 && early_late_spacing_chips <= 1.0)) {
    out << "CorrelatorOptions::early_late_spacing_chips = " << early_late_spacing_chips
        << ", must be in (0, 1]";
  } else if (!(boc11_early_late_spacing_chips > 0.0 && boc11_early_late_spacing_chips <= 0.5)) {
    out << "CorrelatorOptions::boc11_early_late_spacing_chips = " << boc11_early_late_spacing_chips
        << ", must be in (0, 0.5]";
  } else if (combination == RayCombination::kCoherentShortest && !(num_shortest >= 1)) {
    out << "CorrelatorOptions::num_shortest = " << num_shortest << ", must be >= 1";
  } else if (!(search_margin_chips > 0.0 && std::isfinite(search_margin_chips))) {
    out << "CorrelatorOptions::search_margin_chips = " << search_margin_chips
        << ", must be finite and > 0";
  } else if (!(prune_below_strongest_db > 0.0)) {
    out << "CorrelatorOptions::prune_below_strongest_db = " << prune_below_strongest_db
        << ", must be > 0 (inf keeps every ray)";
  } else if (!(max_rays >= 1)) {
    out << "CorrelatorOptions::max_rays = " << max_rays << ", must be >= 1";
  } else if (!(root_tolerance_chips > 0.0 && root_tolerance_chips < 0.01)) {
    out << "CorrelatorOptions::root_tolerance_chips = " << root_tolerance_chips
        << ", must be in (0, 0.01)";
  }
  return out.str();
}

namespace {

// The rays as the correlators see them: carrier phasors and delays in chips.
struct Components {
  std::vector<cd> phasors;
  std::vector<double> delays_chips;
  bool incoherent = false;  // kPowerSum
};

cd Correlate(const Components& c, double x, CorrelationShape shape) {
  cd sum{0.0, 0.0};
  for (std::size_t i = 0; i < c.phasors.size(); ++i) {
    sum += c.phasors[i] * Autocorrelation(shape, x - c.delays_chips[i]);
  }
  return sum;
}

// sum_i |c_i|^2 Lambda(x - tau_i)^2: the expected prompt power with random phases.
double IncoherentPower(const Components& c, double x, CorrelationShape shape) {
  double sum = 0.0;
  for (std::size_t i = 0; i < c.phasors.size(); ++i) {
    const double l = Autocorrelation(shape, x - c.delays_chips[i]);
    sum += std::norm(c.phasors[i]) * l * l;
  }
  return sum;
}

double Discriminator(const Components& c,
                     double x,
                     CorrelationShape shape,
                     const CorrelatorOptions& options) {
  const double half = 0.5 * options.SpacingFor(shape);
  if (c.incoherent) {
    // E|E|^2 - E|L|^2 over independent uniform phases.
    return IncoherentPower(c, x - half, shape) - IncoherentPower(c, x + half, shape);
  }
  const cd early = Correlate(c, x - half, shape);
  const cd late = Correlate(c, x + half, shape);
  switch (options.discriminator) {
    case DllDiscriminator::kCoherent: {
      const cd prompt = Correlate(c, x, shape);
      return std::real((early - late) * std::conj(prompt));
    }
    case DllDiscriminator::kCoherentDirectPhase: {
      // The carrier locked to the first ray (the direct one when present).
      const cd reference = c.phasors.front() / std::abs(c.phasors.front());
      return std::real((early - late) * std::conj(reference));
    }
    case DllDiscriminator::kNonCoherentPower:
      return std::norm(early) - std::norm(late);
  }
  return 0.0;
}

// Stable zero crossings (D increasing through 0) of the discriminator in [lo, hi]. Between the
// breakpoints tau_i + {0, +-d/2} + (the shape's corners) the correlators are linear in x, so D
// is a polynomial of degree <= 2 there: it is interpolated through three points and its roots
// are taken exactly, then polished by bisection on D itself.
std::vector<double> StableRoots(const Components& c,
                                double lo,
                                double hi,
                                CorrelationShape shape,
                                const CorrelatorOptions& options) {
  const double half = 0.5 * options.SpacingFor(shape);
  static constexpr std::array<double, 5> kBpskCorners = {-1.0, 0.0, 1.0, 0.0, 0.0};
  static constexpr std::array<double, 5> kBocCorners = {-1.0, -0.5, 0.0, 0.5, 1.0};
  const auto& corners = shape == CorrelationShape::kBpsk ? kBpskCorners : kBocCorners;
  const int num_corners = shape == CorrelationShape::kBpsk ? 3 : 5;
  std::vector<double> breaks = {lo, hi};
  for (double tau : c.delays_chips) {
    for (double offset : {-half, 0.0, half}) {
      for (int k = 0; k < num_corners; ++k) {
        const double b = tau + offset + corners[static_cast<std::size_t>(k)];
        if (b > lo && b < hi) breaks.push_back(b);
      }
    }
  }
  std::sort(breaks.begin(), breaks.end());
  breaks.erase(std::unique(breaks.begin(), breaks.end()), breaks.end());

  auto d_of = [&](double x) { return Discriminator(c, x, shape, options); };
  // Re{(E - L) conj(P)} also vanishes where the prompt does (rays in exact anti-phase): no
  // carrier lock is possible there, so such points are no tracking points.
  double amplitude_sum = 0.0;
  for (const cd& p : c.phasors) amplitude_sum += std::abs(p);
  const bool prompt_weighted =
      !c.incoherent && options.discriminator == DllDiscriminator::kCoherent;
  auto prompt_vanishes = [&](double x) {
    return prompt_weighted && std::abs(Correlate(c, x, shape)) < 1e-9 * amplitude_sum;
  };
  std::vector<double> roots;
  auto add_root = [&](double r) {
    for (double existing : roots) {
      if (std::abs(existing - r) < 1e-9) return;
    }
    roots.push_back(r);
  };
  for (std::size_t i = 0; i + 1 < breaks.size(); ++i) {
    const double a = breaks[i];
    const double b = breaks[i + 1];
    const double h = b - a;
    if (!(h > 1e-15)) continue;
    const double f0 = d_of(a);
    const double fm = d_of(a + 0.5 * h);
    const double f1 = d_of(b);
    const double scale = std::max({std::abs(f0), std::abs(fm), std::abs(f1)});
    if (!(scale > 0.0)) continue;  // D = 0 over the whole piece (no signal there)
    // q(t) = qa t^2 + qb t + qc on t in [0, 1].
    const double qa = 2.0 * (f1 + f0 - 2.0 * fm);
    const double qb = f1 - f0 - qa;
    const double qc = f0;
    std::array<double, 2> ts{};
    int num_t = 0;
    if (std::abs(qa) <= 1e-13 * scale) {
      if (std::abs(qb) > 1e-13 * scale) ts[num_t++] = -qc / qb;
    } else {
      const double disc = qb * qb - 4.0 * qa * qc;
      if (disc >= 0.0) {
        // Numerically stable quadratic roots.
        const double sq = std::sqrt(disc);
        const double qq = -0.5 * (qb + (qb >= 0.0 ? sq : -sq));
        ts[num_t++] = qq / qa;
        if (qq != 0.0) ts[num_t++] = qc / qq;
      }
    }
    for (int k = 0; k < num_t; ++k) {
      const double t = ts[static_cast<std::size_t>(k)];
      if (!(t >= -1e-12 && t <= 1.0 + 1e-12)) continue;
      const double slope = 2.0 * qa * t + qb;  // dD/dt
      if (!(slope > 1e-12 * scale)) continue;   // unstable or touching: the loop leaves it
      double r = a + std::clamp(t, 0.0, 1.0) * h;
      // Polish on D itself (guards against the rounding of the interpolation).
      double left = std::max(a, r - 1e-6 * h - options.root_tolerance_chips);
      double right = std::min(b, r + 1e-6 * h + options.root_tolerance_chips);
      if (d_of(left) < 0.0 && d_of(right) > 0.0) {
        while (right - left > options.root_tolerance_chips) {
          const double mid = 0.5 * (left + right);
          (d_of(mid) > 0.0 ? right : left) = mid;
        }
        r = 0.5 * (left + right);
      }
      if (!prompt_vanishes(r)) add_root(r);
    }
  }
  return roots;
}

double ToDb10(double power) {
  return power > 0.0 ? 10.0 * std::log10(power) : -std::numeric_limits<double>::infinity();
}

}  // namespace

double DllDiscriminatorValue(std::span<const std::complex<double>> phasors,
                             std::span<const double> delays_chips,
                             double offset_chips,
                             CorrelationShape shape,
                             const CorrelatorOptions& options) {
  assert(phasors.size() == delays_chips.size() && !phasors.empty());
  Components c;
  c.phasors.assign(phasors.begin(), phasors.end());
  c.delays_chips.assign(delays_chips.begin(), delays_chips.end());
  c.incoherent = options.combination == RayCombination::kPowerSum;
  return Discriminator(c, offset_chips, shape, options);
}

namespace {

// The prompt correlator, the C/N0 and the carrier at the tracking point x (chips) of the rays
// c, whose first (smallest delay) is at first_m metres; phasor_power is the brief formula's
// |sum c_i|^2 (coherent) or sum |c_i|^2 (power sum) over the same rays.
void FinishAt(const Components& c,
              double x,
              double phasor_power,
              double first_m,
              const SignalSpec& signal,
              const CorrelatorOptions& options,
              CombinedSignal& out) {
  const double lambda = signal.wavelength_m();
  out.code_error_m = x * signal.chip_length_m;
  cd prompt{0.0, 0.0};
  double prompt_power = 0.0;
  if (c.incoherent) {
    prompt_power = IncoherentPower(c, x, signal.shape);
    prompt = c.phasors.front() * Autocorrelation(signal.shape, x - c.delays_chips.front());
  } else {
    prompt = Correlate(c, x, signal.shape);
    prompt_power = std::norm(prompt);
  }
  out.prompt_gain_db = ToDb10(prompt_power);
  out.cn0_gain_db = ToDb10(options.cn0_from_prompt ? prompt_power : phasor_power);
  if (out.cn0_gain_db == -std::numeric_limits<double>::infinity()) {
    out.status = CorrelationStatus::kNoSignal;
  }
  // Carrier: -lambda/2pi arg(P), unwrapped about the first ray's own delay.
  const cd rotated = prompt * std::polar(1.0, 2.0 * kPi * std::fmod(first_m, lambda) / lambda);
  const double phase = std::norm(rotated) > 0.0 ? std::arg(rotated) : 0.0;
  out.carrier_error_m = first_m - lambda * phase / (2.0 * kPi);
}

double PhasorPower(const Components& c) {
  if (c.incoherent) {
    double sum = 0.0;
    for (const cd& p : c.phasors) sum += std::norm(p);
    return sum;
  }
  cd sum{0.0, 0.0};
  for (const cd& p : c.phasors) sum += p;
  return std::norm(sum);
}

// Carrier phasor at the receiver of a ray: its amplitude times exp(-j 2 pi delay / lambda).
cd PhasorOf(const Ray& r, double lambda) {
  return r.amplitude * std::polar(1.0, -2.0 * kPi * std::fmod(r.delay_m, lambda) / lambda);
}

// The stable root nearest `to`, or nullopt.
std::optional<double> NearestRoot(const std::vector<double>& roots, double to) {
  if (roots.empty()) return std::nullopt;
  return *std::min_element(roots.begin(), roots.end(), [&](double a, double b) {
    return std::abs(a - to) < std::abs(b - to);
  });
}

// follow_acquired_peak = false: every ray used, the root nearest the first ray.
CombinedSignal CombineAll(std::span<const Ray> rays,
                          const std::vector<std::size_t>& used,
                          const SignalSpec& signal,
                          const CorrelatorOptions& options) {
  CombinedSignal out;
  out.num_rays_used = static_cast<int>(used.size());
  double strongest = -1.0;
  for (std::size_t i : used) {
    if (rays[i].kind == RayKind::kDirect) out.direct = true;
    if (std::abs(rays[i].amplitude) > strongest) {
      strongest = std::abs(rays[i].amplitude);
      out.strongest_ray = static_cast<int>(i);
    }
  }
  const double lambda = signal.wavelength_m();
  Components c;
  c.incoherent = options.combination == RayCombination::kPowerSum;
  for (std::size_t i : used) {
    c.phasors.push_back(PhasorOf(rays[i], lambda));
    c.delays_chips.push_back(rays[i].delay_m / signal.chip_length_m);
  }
  const double phasor_power = PhasorPower(c);
  // The first ray with a non-zero amplitude is the reference of the search and the carrier.
  std::size_t first = 0;
  while (first < c.phasors.size() && std::norm(c.phasors[first]) == 0.0) ++first;
  if (first == c.phasors.size()) return out;  // kNoSignal: nothing arrives
  c.phasors.erase(c.phasors.begin(), c.phasors.begin() + static_cast<std::ptrdiff_t>(first));
  c.delays_chips.erase(c.delays_chips.begin(),
                       c.delays_chips.begin() + static_cast<std::ptrdiff_t>(first));
  out.first_delay_m = rays[used[first]].delay_m;
  out.last_delay_m = rays[used.back()].delay_m;
  out.acquired_delay_m = out.first_delay_m;

  // DLL: the stable root nearest the first ray, searched near it first, then over every ray.
  const double tau_first = c.delays_chips.front();
  const double tau_last = *std::max_element(c.delays_chips.begin(), c.delays_chips.end());
  const double margin = options.search_margin_chips;
  std::vector<double> roots =
      StableRoots(c, tau_first - margin, tau_first + margin, signal.shape, options);
  if (roots.empty() && tau_last > tau_first + margin) {
    roots = StableRoots(c, tau_first - margin, tau_last + margin, signal.shape, options);
  }
  const std::optional<double> root = NearestRoot(roots, tau_first);
  out.status = root ? CorrelationStatus::kTracked : CorrelationStatus::kNoZeroCrossing;
  FinishAt(c, root.value_or(tau_first), phasor_power, out.first_delay_m, signal, options, out);
  return out;
}

// follow_acquired_peak: prune, acquire, follow the rays within reach (correlator.h).
CombinedSignal CombineAcquired(std::span<const Ray> rays,
                               std::vector<std::size_t> used,
                               const SignalSpec& signal,
                               const CorrelatorOptions& options) {
  CombinedSignal out;
  const double chip_m = signal.chip_length_m;
  const double reach = options.ReachChips(signal.shape);
  out.reach_m = reach * chip_m;
  // Pruning: by amplitude relative to the strongest, then by count (the strongest kept).
  double max_amplitude = 0.0;
  for (std::size_t i : used) max_amplitude = std::max(max_amplitude, std::abs(rays[i].amplitude));
  if (!(max_amplitude > 0.0)) return out;  // kNoSignal: nothing arrives
  const double min_amplitude =
      max_amplitude * std::pow(10.0, -options.prune_below_strongest_db / 20.0);
  std::vector<std::size_t> kept;
  for (std::size_t i : used) {
    const double a = std::abs(rays[i].amplitude);
    if (a > 0.0 && a >= min_amplitude) kept.push_back(i);
  }
  if (kept.size() > static_cast<std::size_t>(options.max_rays)) {
    std::stable_sort(kept.begin(), kept.end(), [&](std::size_t a, std::size_t b) {
      return std::abs(rays[a].amplitude) > std::abs(rays[b].amplitude);
    });
    kept.resize(static_cast<std::size_t>(options.max_rays));
    std::stable_sort(kept.begin(), kept.end(), [&](std::size_t a, std::size_t b) {
      return rays[a].delay_m < rays[b].delay_m;
    });
  }
  out.num_rays_pruned = static_cast<int>(used.size() - kept.size());

  const double lambda = signal.wavelength_m();
  Components all;
  all.incoherent = options.combination == RayCombination::kPowerSum;
  for (std::size_t i : kept) {
    all.phasors.push_back(PhasorOf(rays[i], lambda));
    all.delays_chips.push_back(rays[i].delay_m / chip_m);
  }
  // Acquisition: the delay of largest composite correlation power among the rays' own delays
  // (the peaks of a sum of triangles lie at or between them; a search cell of the acquisition
  // is half a chip wide, and the DLL pulls in from there), the earliest on a tie.
  const auto power_at = [&](double x) {
    return all.incoherent ? IncoherentPower(all, x, signal.shape)
                          : std::norm(Correlate(all, x, signal.shape));
  };
  double x_acq = all.delays_chips.front();
  double best_power = -1.0;
  for (double tau : all.delays_chips) {
    const double p = power_at(tau);
    if (p > best_power * (1.0 + 1e-9)) {  // equal powers (to rounding): the earlier
      best_power = p;
      x_acq = tau;
    }
  }
  out.acquired_delay_m = x_acq * chip_m;

  // The rays within reach of the acquired peak.
  Components c;
  c.incoherent = all.incoherent;
  std::vector<std::size_t> followed;
  for (std::size_t k = 0; k < kept.size(); ++k) {
    if (std::abs(all.delays_chips[k] - x_acq) < reach) {
      followed.push_back(kept[k]);
      c.phasors.push_back(all.phasors[k]);
      c.delays_chips.push_back(all.delays_chips[k]);
    }
  }
  out.num_rays_out_of_reach = static_cast<int>(kept.size() - followed.size());
  out.num_rays_used = static_cast<int>(followed.size());
  double strongest = -1.0;
  for (std::size_t i : followed) {
    if (rays[i].kind == RayKind::kDirect) out.direct = true;
    if (std::abs(rays[i].amplitude) > strongest) {
      strongest = std::abs(rays[i].amplitude);
      out.strongest_ray = static_cast<int>(i);
    }
  }
  out.first_delay_m = rays[followed.front()].delay_m;
  out.last_delay_m = rays[followed.back()].delay_m;

  const std::vector<double> roots =
      StableRoots(c, x_acq - reach, x_acq + reach, signal.shape, options);
  const std::optional<double> root = NearestRoot(roots, x_acq);
  out.status = root ? CorrelationStatus::kTracked : CorrelationStatus::kNoZeroCrossing;
  FinishAt(c, root.value_or(x_acq), PhasorPower(c), out.first_delay_m, signal, options, out);
  return out;
}

}  // namespace

CombinedSignal CombineRays(std::span<const Ray> rays,
                           const SignalSpec& signal,
                           const CorrelatorOptions& options) {
  assert(options.Validate().empty());
  assert(signal.Validate().empty());
  if (rays.empty()) return {};
  // Rays by delay (stable: equal delays keep their order), then the combination's selection.
  std::vector<std::size_t> used(rays.size());
  std::iota(used.begin(), used.end(), std::size_t{0});
  std::stable_sort(used.begin(), used.end(), [&](std::size_t a, std::size_t b) {
    return rays[a].delay_m < rays[b].delay_m;
  });
  if (options.combination == RayCombination::kCoherentShortest &&
      used.size() > static_cast<std::size_t>(options.num_shortest)) {
    used.resize(static_cast<std::size_t>(options.num_shortest));
  }
  for ([[maybe_unused]] std::size_t i : used) assert(rays[i].delay_m >= 0.0);
  return options.follow_acquired_peak ? CombineAcquired(rays, std::move(used), signal, options)
                                      : CombineAll(rays, used, signal, options);
}

}  // namespace canyon::sim
