#include "canyon/sim/clutter.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <sstream>

#include "canyon/gnss/constants.h"
#include "canyon/sim/random.h"
#include "canyon/sim/streams.h"

namespace canyon::sim {

using gnss::kDegToRad;

double ClutterModel::ShadowedProbability(double elevation_rad) const {
  if (!enabled()) return 0.0;
  const auto it =
      std::upper_bound(elevation_from_rad.begin(), elevation_from_rad.end(), elevation_rad);
  const std::size_t band =
      it == elevation_from_rad.begin() ? 0 : static_cast<std::size_t>(it - elevation_from_rad.begin()) - 1;
  return shadowed_probability[band];
}

double ClutterModel::Loss_db(std::uint64_t seed,
                             const gnss::SatId& sat,
                             const gnss::Geodetic& rx,
                             double elapsed_s,
                             double elevation_rad) const {
  if (!enabled()) return 0.0;
  // The ground cell: northing and easting on the sphere of the WGS-84 semi-major axis, cut in
  // squares of cell_m; the time block of time_block_s.
  constexpr double kRadius_m = 6378137.0;
  const auto cell = [&](double metres) {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(metres / cell_m)));
  };
  const std::uint64_t north = cell(rx.lat_rad * kRadius_m);
  const std::uint64_t east = cell(rx.lon_rad * kRadius_m * std::cos(rx.lat_rad));
  const std::uint64_t block =
      static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(elapsed_s / time_block_s)));
  const std::uint64_t key = Mix64(Mix64(Mix64(north) ^ east) ^ block);
  // Not keyed by receiver: the objects of a cell are the same for every receiver in it.
  const std::uint64_t stream = StreamSeed(seed, "", sat, StreamPurpose::kClutter, key);
  std::mt19937_64 rng(Mix64(stream + 1));
  const double clear_db = clear_sd_db * BitStableStandardNormal(rng);
  if (!(HashUniform(stream, 0) < ShadowedProbability(elevation_rad))) return clear_db;
  return clear_db + std::max(0.0, loss_mean_db + loss_sd_db * BitStableStandardNormal(rng));
}

std::string ClutterModel::Validate() const {
  std::ostringstream out;
  if (elevation_from_rad.size() != shadowed_probability.size()) {
    out << "ClutterModel: " << elevation_from_rad.size() << " elevation bands but "
        << shadowed_probability.size() << " shadowed probabilities";
    return out.str();
  }
  for (std::size_t i = 0; i < elevation_from_rad.size(); ++i) {
    const double el = elevation_from_rad[i];
    if (!(el >= 0.0 && el <= gnss::kPi / 2) || (i > 0 && !(el > elevation_from_rad[i - 1]))) {
      out << "ClutterModel::elevation_from_rad[" << i << "] = " << el
          << ", must increase within [0, pi/2]";
      return out.str();
    }
    const double p = shadowed_probability[i];
    if (!(p >= 0.0 && p <= 1.0)) {
      out << "ClutterModel::shadowed_probability[" << i << "] = " << p << ", must be in [0, 1]";
      return out.str();
    }
  }
  if (!(loss_mean_db >= 0.0 && loss_mean_db <= 60.0)) {
    out << "ClutterModel::loss_mean_db = " << loss_mean_db << ", must be in [0, 60]";
  } else if (!(loss_sd_db >= 0.0 && loss_sd_db <= 30.0)) {
    out << "ClutterModel::loss_sd_db = " << loss_sd_db << ", must be in [0, 30]";
  } else if (!(clear_sd_db >= 0.0 && clear_sd_db <= 30.0)) {
    out << "ClutterModel::clear_sd_db = " << clear_sd_db << ", must be in [0, 30]";
  } else if (!(cell_m > 0.0 && cell_m <= 10000.0)) {
    out << "ClutterModel::cell_m = " << cell_m << ", must be in (0, 10000]";
  } else if (!(time_block_s > 0.0 && time_block_s <= 86400.0)) {
    out << "ClutterModel::time_block_s = " << time_block_s << ", must be in (0, 86400]";
  }
  return out.str();
}

std::optional<ClutterModel> ClutterModelByName(std::string_view name) {
  if (name == "none") return ClutterModel{};
  if (name == "hk-urban") {
    // FitClutterModel on the Kowloon F9P drive against ublox-f9p (GPS L1, satellites above 5
    // deg at the reference trajectory, bands 5-15-30-45-60-90 deg):
    // tests/scenarios/drive_realism_realdata_test.cc, FitOnKowloonReproducesTheBuiltInModel,
    // refits it and checks these values; the installation offset it found (the scenario's
    // cn0_offset_dbhz) is part of that drive, not of the model.
    ClutterModel m;
    m.elevation_from_rad = {5.0 * kDegToRad, 15.0 * kDegToRad, 30.0 * kDegToRad,
                            45.0 * kDegToRad, 60.0 * kDegToRad};
    m.shadowed_probability = {1.000, 0.706, 0.347, 0.071, 0.121};
    m.loss_mean_db = 15.15;
    m.loss_sd_db = 2.56;
    m.clear_sd_db = 4.35;
    return m;
  }
  return std::nullopt;
}

std::vector<std::string> ClutterModelNames() { return {"none", "hk-urban"}; }

namespace {

constexpr double kSqrt2 = 1.41421356237309504880;

double NormalLogPdf(double z, double sd) {
  return -0.5 * z * z - std::log(sd) - 0.91893853320467274178;  // ln sqrt(2 pi)
}
double UpperTail(double z) { return 0.5 * std::erfc(z / kSqrt2); }

// Minimises f on [lo, hi] by golden-section search (60 steps: the bracket shrinks by 0.618^60).
double GoldenMin(const std::function<double(double)>& f, double lo, double hi) {
  constexpr double kInvPhi = 0.61803398874989484820;
  double a = lo, b = hi;
  double c = b - kInvPhi * (b - a), d = a + kInvPhi * (b - a);
  double fc = f(c), fd = f(d);
  for (int i = 0; i < 60; ++i) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - kInvPhi * (b - a);
      fc = f(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + kInvPhi * (b - a);
      fd = f(d);
    }
  }
  return 0.5 * (a + b);
}

// The negative log-likelihood of one sample: the clear state's mean loss a_, spread sc; the
// shadowed state's extra mean m and spread ss; the shadowed share p.
double SampleNll(const ClutterSample& s, double a_, double sc, double m, double ss, double p) {
  const double s_sh = std::sqrt(sc * sc + ss * ss);
  if (s.loss_db) {
    const double lc = std::log1p(-p) + NormalLogPdf((*s.loss_db - a_) / sc, sc);
    const double ls = std::log(p) + NormalLogPdf((*s.loss_db - a_ - m) / s_sh, s_sh);
    const double hi = std::max(lc, ls);
    return -(hi + std::log(std::exp(lc - hi) + std::exp(ls - hi)));
  }
  const double c = s.max_trackable_loss_db;
  return -std::log((1.0 - p) * UpperTail((c - a_) / sc) + p * UpperTail((c - a_ - m) / s_sh) +
                   1e-300);
}

constexpr double kMinShare = 1e-4, kMaxShare = 1.0 - 1e-4;

}  // namespace

double FitCn0Offset(const std::vector<ClutterSample>& samples, const ClutterModel& model) {
  const auto nll = [&](double a_) {
    double sum = 0.0;
    for (const ClutterSample& s : samples) {
      const double p =
          std::clamp(model.ShadowedProbability(s.elevation_rad), kMinShare, kMaxShare);
      sum += SampleNll(s, a_, std::max(model.clear_sd_db, 0.3), model.loss_mean_db,
                       std::max(model.loss_sd_db, 0.3), p);
    }
    return sum;
  };
  return -GoldenMin(nll, -25.0, 25.0);
}

ClutterFit FitClutterModel(const std::vector<ClutterSample>& samples,
                           const std::vector<double>& band_edges_rad,
                           double cell_m,
                           double time_block_s) {
  const std::size_t num_bands = band_edges_rad.size() < 2 ? 0 : band_edges_rad.size() - 1;
  std::vector<std::vector<const ClutterSample*>> by_band(num_bands);
  ClutterFit fit;
  for (const ClutterSample& s : samples) {
    for (std::size_t b = 0; b < num_bands; ++b) {
      if (s.elevation_rad >= band_edges_rad[b] && s.elevation_rad < band_edges_rad[b + 1]) {
        by_band[b].push_back(&s);
        ++fit.num_samples;
        fit.num_untracked += !s.loss_db.has_value();
        break;
      }
    }
  }
  // The parameters: a = -offset (the clear state's mean loss), its spread, the shadowed
  // state's extra mean loss and spread, and the shadowed share per band.
  double a = 0.0, sd_clear = 2.0, mu = 10.0, sd_shadow = 5.0;
  std::vector<double> share(num_bands, 0.3);
  const auto band_nll = [&](std::size_t b, double a_, double sc, double m, double ss, double p) {
    double nll = 0.0;
    for (const ClutterSample* s : by_band[b]) nll += SampleNll(*s, a_, sc, m, ss, p);
    return nll;
  };
  const auto total_nll = [&](double a_, double sc, double m, double ss) {
    double nll = 0.0;
    for (std::size_t b = 0; b < num_bands; ++b) nll += band_nll(b, a_, sc, m, ss, share[b]);
    return nll;
  };
  for (int sweep = 0; sweep < 25; ++sweep) {
    a = GoldenMin([&](double v) { return total_nll(v, sd_clear, mu, sd_shadow); }, -25.0, 25.0);
    sd_clear = GoldenMin([&](double v) { return total_nll(a, v, mu, sd_shadow); }, 0.3, 10.0);
    mu = GoldenMin([&](double v) { return total_nll(a, sd_clear, v, sd_shadow); }, 2.0, 45.0);
    sd_shadow = GoldenMin([&](double v) { return total_nll(a, sd_clear, mu, v); }, 0.3, 25.0);
    for (std::size_t b = 0; b < num_bands; ++b) {
      if (by_band[b].empty()) continue;
      share[b] = GoldenMin([&](double v) { return band_nll(b, a, sd_clear, mu, sd_shadow, v); },
                           kMinShare, kMaxShare);
    }
  }
  // Empty bands take a neighbour's share (the nearest band with samples below, else above).
  for (std::size_t b = 0; b < num_bands; ++b) {
    if (!by_band[b].empty()) continue;
    for (std::size_t d = 1; d < num_bands; ++d) {
      if (b >= d && !by_band[b - d].empty()) {
        share[b] = share[b - d];
        break;
      }
      if (b + d < num_bands && !by_band[b + d].empty()) {
        share[b] = share[b + d];
        break;
      }
    }
  }
  for (std::size_t b = 0; b < num_bands; ++b) {
    fit.model.elevation_from_rad.push_back(band_edges_rad[b]);
    fit.model.shadowed_probability.push_back(share[b]);
  }
  fit.model.loss_mean_db = mu;
  fit.model.loss_sd_db = sd_shadow;
  fit.model.cell_m = cell_m;
  fit.model.time_block_s = time_block_s;
  fit.model.clear_sd_db = sd_clear;
  fit.cn0_offset_db = -a;
  fit.log_likelihood = -total_nll(a, sd_clear, mu, sd_shadow);
  return fit;
}

}  // namespace canyon::sim
