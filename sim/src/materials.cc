#include "canyon/sim/materials.h"

#include <cassert>
#include <cmath>
#include <sstream>

#include "canyon/gnss/constants.h"

namespace canyon::sim {

using citymodels::Material;

std::string_view ToString(MaterialModel model) {
  switch (model) {
    case MaterialModel::kItuP2040:
      return "itu-p2040";
    case MaterialModel::kGnssRumsConstant:
      return "gnss-rums";
  }
  return "?";
}

std::optional<MaterialModel> MaterialModelFromString(std::string_view name) {
  if (name == "itu-p2040") return MaterialModel::kItuP2040;
  if (name == "gnss-rums") return MaterialModel::kGnssRumsConstant;
  return std::nullopt;
}

std::optional<ItuMaterialCoefficients> ItuCoefficients(Material material) {
  // ITU-R P.2040-2 (09/2021), table 3 "Material properties": eps_r = a f^b, sigma = c f^d with
  // f in GHz, valid over the frequency range of each row.
  switch (material) {
    case Material::kConcrete:
      return ItuMaterialCoefficients{5.24, 0.0, 0.0462, 0.7822, 1.0, 100.0};
    case Material::kBrick:
      return ItuMaterialCoefficients{3.91, 0.0, 0.0238, 0.16, 1.0, 40.0};
    case Material::kWood:
      return ItuMaterialCoefficients{1.99, 0.0, 0.0047, 1.0718, 0.001, 100.0};
    case Material::kGlass:  // the 0.1-100 GHz row (the table has another for 220-450 GHz)
      return ItuMaterialCoefficients{6.31, 0.0, 0.0036, 1.3394, 0.1, 100.0};
    case Material::kMetal:  // eps_r = 1, sigma = 1e7 S/m
      return ItuMaterialCoefficients{1.0, 0.0, 1.0e7, 0.0, 1.0, 100.0};
    case Material::kMarble:
      return ItuMaterialCoefficients{7.074, 0.0, 0.0055, 0.9262, 1.0, 60.0};
    case Material::kGround:  // "medium dry ground"
      return ItuMaterialCoefficients{15.0, -0.1, 0.035, 1.63, 1.0, 10.0};
    case Material::kUnknown:
      return std::nullopt;
  }
  return std::nullopt;
}

double RoughnessFactor(double roughness_m, double cos_incidence, double frequency_hz) {
  const double lambda_m = gnss::kSpeedOfLight_mps / frequency_hz;
  const double g = gnss::kPi * roughness_m * cos_incidence / lambda_m;
  return std::exp(-8.0 * g * g);
}

std::string MaterialOptions::Validate() const {
  std::ostringstream out;
  if (unknown_as == Material::kUnknown) {
    return "MaterialOptions::unknown_as = unknown, must be a material";
  }
  if (!(facade_roughness_m >= 0.0 && facade_roughness_m <= 1.0)) {
    out << "MaterialOptions::facade_roughness_m = " << facade_roughness_m << ", must be in [0, 1]";
    return out.str();
  }
  if (!(gnss_rums_relative_permittivity >= 1.0) || !std::isfinite(gnss_rums_relative_permittivity)) {
    out << "MaterialOptions::gnss_rums_relative_permittivity = " << gnss_rums_relative_permittivity
        << ", must be finite and >= 1";
    return out.str();
  }
  return "";
}

MaterialProperties MaterialPropertiesAt(Material material,
                                        double frequency_hz,
                                        const MaterialOptions& options) {
  assert(options.Validate().empty());
  assert(frequency_hz > 0.0);
  if (options.model == MaterialModel::kGnssRumsConstant) {
    return MaterialProperties{options.gnss_rums_relative_permittivity, 0.0};
  }
  const Material used = material == Material::kUnknown ? options.unknown_as : material;
  const ItuMaterialCoefficients k = *ItuCoefficients(used);
  const double f_ghz = frequency_hz * 1e-9;
  // ITU-R P.2040-2 eqs. (28), (29).
  return MaterialProperties{k.a * std::pow(f_ghz, k.b), k.c * std::pow(f_ghz, k.d)};
}

bool ItuFrequencyInRange(Material material, double frequency_hz) {
  const auto k = ItuCoefficients(material);
  if (!k) return false;
  const double f_ghz = frequency_hz * 1e-9;
  return f_ghz >= k->min_frequency_ghz && f_ghz <= k->max_frequency_ghz;
}

std::complex<double> ComplexRelativePermittivity(const MaterialProperties& properties,
                                                 double frequency_hz) {
  assert(frequency_hz > 0.0);
  // ITU-R P.2040-2 eq. (9b): eta = eps_r' - j eps_r'', eps_r'' = sigma / (2 pi f eps0).
  const double loss =
      properties.conductivity_s_per_m / (2.0 * gnss::kPi * frequency_hz * kVacuumPermittivity_f_per_m);
  return {properties.relative_permittivity, -loss};
}

std::complex<double> ComplexRelativePermittivityOf(Material material,
                                                   double frequency_hz,
                                                   const MaterialOptions& options) {
  return ComplexRelativePermittivity(MaterialPropertiesAt(material, frequency_hz, options),
                                     frequency_hz);
}

}  // namespace canyon::sim
