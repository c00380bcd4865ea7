// Electrical properties of building and ground materials at GNSS frequencies: the relative
// permittivity and conductivity of ITU-R P.2040-2 (2021) table 3, and the complex relative
// permittivity the Fresnel coefficients take (propagation.h). docs/simulator.md, "Materials and
// reflection", lists the values and what GNSS-RUMS uses instead.
#pragma once

#include <complex>
#include <optional>
#include <string>
#include <string_view>

#include "canyon/citymodels/city_mesh.h"

namespace canyon::sim {

// Vacuum permittivity, F/m (CODATA 2018: 8.8541878128e-12).
inline constexpr double kVacuumPermittivity_f_per_m = 8.8541878128e-12;

// Which table the material parameters come from.
enum class MaterialModel {
  // ITU-R P.2040-2 (2021) table 3: eps_r = a f_GHz^b, sigma = c f_GHz^d S/m, per material.
  kItuP2040,
  // GNSS-RUMS (Zhang et al. 2021): every surface eps_r = 4.7, sigma = 0 (lossless dielectric).
  kGnssRumsConstant,
};
std::string_view ToString(MaterialModel model);  // "itu-p2040", "gnss-rums"
std::optional<MaterialModel> MaterialModelFromString(std::string_view name);

// Relative permittivity (real part) and conductivity of a non-magnetic medium.
struct MaterialProperties {
  double relative_permittivity = 1.0;  // eps_r, dimensionless
  double conductivity_s_per_m = 0.0;   // sigma
};

// The Rayleigh roughness factor of the specular reflection off a surface whose height has the
// standard deviation roughness_m, for a wave incident at cos_incidence (from the normal):
// rho_s = exp(-8 (pi roughness_m cos_incidence / lambda)^2) (Ament 1953, "Toward a theory of
// reflection by a rough surface", Proc. IRE 41(1); used on building walls by Landron,
// Feuerstein & Rappaport 1996, IEEE Trans. AP 44(3), eq. 6). 1 for a smooth surface and at
// grazing incidence; a near-normal reflection at L1 (lambda 0.19 m) keeps 0.80 of its field at
// 1 cm, 0.42 at 2 cm, 0.004 at 5 cm.
double RoughnessFactor(double roughness_m, double cos_incidence, double frequency_hz);

// The ITU-R P.2040-2 table 3 row of a material: eps_r = a f^b, sigma = c f^d, f in GHz, valid
// for frequencies in [min_frequency_ghz, max_frequency_ghz].
struct ItuMaterialCoefficients {
  double a = 1.0;
  double b = 0.0;
  double c = 0.0;
  double d = 0.0;
  double min_frequency_ghz = 0.0;
  double max_frequency_ghz = 0.0;
};

// The table 3 row used for each canyon material: concrete, brick, wood, glass (0.1-100 GHz
// row), metal, marble as in the table; kGround is "medium dry ground"; kUnknown has no row
// (nullopt).
std::optional<ItuMaterialCoefficients> ItuCoefficients(citymodels::Material material);

struct MaterialOptions {
  MaterialModel model = MaterialModel::kItuP2040;
  // The material assumed for surfaces whose material is kUnknown (most city models carry none):
  // concrete, the usual facade and structure of Hong Kong high-rises.
  citymodels::Material unknown_as = citymodels::Material::kConcrete;
  // GNSS-RUMS's constant (MaterialModel::kGnssRumsConstant).
  double gnss_rums_relative_permittivity = 4.7;
  // Standard deviation of a building surface's height about its plane (windows, balconies,
  // signboards, ribs of the facade an LoD1 block leaves out), metres. The specular part of a
  // reflection off such a surface is the smooth one times the Rayleigh roughness factor
  // (RoughnessFactor), on the reflections and on the reflection-boundary terms of the UTD
  // (propagation.h). 0: smooth (the default; issue 16 has not fitted it yet). Ground is not
  // a building surface and stays smooth.
  double facade_roughness_m = 0.0;

  // "" or a message naming the first invalid member.
  std::string Validate() const;
};

// eps_r and sigma of `material` at frequency_hz (> 0). With kItuP2040 the table 3 formulas are
// evaluated at frequency_hz even outside their validity range (every GNSS band, 1.16-1.61 GHz,
// lies inside the ranges of the six building materials and of ground; ItuFrequencyInRange
// says). Options must be valid (asserted).
MaterialProperties MaterialPropertiesAt(citymodels::Material material,
                                        double frequency_hz,
                                        const MaterialOptions& options = {});

// True when frequency_hz lies in the table 3 validity range of the material's row (kUnknown:
// the row of options.unknown_as is not consulted; false).
bool ItuFrequencyInRange(citymodels::Material material, double frequency_hz);

// Complex relative permittivity eta = eps_r - j sigma / (2 pi f eps0) (ITU-R P.2040-2 eq. 9b,
// time dependence exp(+j omega t); with f in GHz the imaginary part is 17.98 sigma / f).
std::complex<double> ComplexRelativePermittivity(const MaterialProperties& properties,
                                                 double frequency_hz);

// ComplexRelativePermittivity(MaterialPropertiesAt(material, frequency_hz, options)).
std::complex<double> ComplexRelativePermittivityOf(citymodels::Material material,
                                                   double frequency_hz,
                                                   const MaterialOptions& options = {});

}  // namespace canyon::sim
