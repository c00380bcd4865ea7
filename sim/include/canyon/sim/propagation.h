// From propagation geometry to the complex amplitude a receiver sees: Fresnel reflection
// coefficients, their circular-polarisation form, uniform-theory-of-diffraction (UTD) wedge
// coefficients, and the complex gain of a raytrace::ReflectionPath or raytrace::DiffractionPath
// relative to the unobstructed direct signal of the same satellite.
//
// Conventions (docs/simulator.md, "Materials and reflection" and "Diffraction"):
//  - time dependence exp(+j omega t); a path longer by L metres lags by exp(-j 2 pi L / lambda);
//  - the incident wave is RHCP (IEEE: rotating counter-clockwise seen from behind, looking along
//    the propagation); circular components are taken in a basis (p, q, k) right-handed with k
//    the propagation direction, RHCP = (p - j q)/sqrt(2), LHCP = (p + j q)/sqrt(2);
//  - Fresnel coefficients in the convention of ITU-R P.2040-2 eqs. (31a,b): R_TE relates the
//    field components perpendicular to the plane of incidence, R_TM the parallel components with
//    the unit vectors e_par = e_perp x k of each ray; normal incidence gives R_TE = -R_TM, a
//    perfect conductor R_TE = -1, R_TM = +1, grazing incidence R_TE = R_TM = -1;
//  - the complex amplitudes returned exclude the carrier phase of the extra path length, which
//    the combination (correlator.h) applies from the ray's delay.
#pragma once

#include <complex>
#include <optional>
#include <string>
#include <string_view>

#include "canyon/citymodels/city_mesh.h"
#include "canyon/gnss/constants.h"
#include "canyon/raytrace/diffraction.h"
#include "canyon/raytrace/reflection.h"
#include "canyon/sim/antenna.h"
#include "canyon/sim/correlator.h"
#include "canyon/sim/materials.h"

namespace canyon::sim {

// ---------------------------------------------------------------------------------------------
// Reflection

// Fresnel reflection coefficients of a smooth half-space (ITU-R P.2040-2 eqs. 31a, 31b):
//   R_TE = (cos t - sqrt(eta - sin^2 t)) / (cos t + sqrt(eta - sin^2 t))
//   R_TM = (eta cos t - sqrt(eta - sin^2 t)) / (eta cos t + sqrt(eta - sin^2 t))
// t the incidence angle from the surface normal, eta the complex relative permittivity
// (materials.h; Im eta <= 0). te is the perpendicular ("horizontal", s) coefficient, tm the
// parallel ("vertical", p) one.
struct FresnelCoefficients {
  std::complex<double> te;
  std::complex<double> tm;
};
FresnelCoefficients FresnelReflection(std::complex<double> relative_permittivity,
                                      double incidence_rad);

// An RHCP wave reflects into co-polar RHCP (R_TM + R_TE)/2 and cross-polar LHCP
// (R_TM - R_TE)/2; an LHCP wave the same way with the roles swapped (the 2x2 matrix
// [[co, cross], [cross, co]] acting on (RHCP, LHCP) amplitudes). At normal incidence co = 0:
// the reflection is purely LHCP (cross = 1 on metal).
struct CircularCoefficients {
  std::complex<double> co_polar;     // RHCP -> RHCP (and LHCP -> LHCP)
  std::complex<double> cross_polar;  // RHCP -> LHCP (and LHCP -> RHCP)
};
CircularCoefficients CircularReflection(const FresnelCoefficients& fresnel);

// RHCP and LHCP content of a wave at the receiver, for an RHCP incident wave of unit amplitude
// (the direct signal's amplitude at the receiver), in the ray-fixed basis described in the
// function that returns it. Spreading and diffraction coefficients included; the carrier phase
// of the extra path excluded.
struct CircularField {
  std::complex<double> rhcp{1.0, 0.0};
  std::complex<double> lhcp{0.0, 0.0};
};

// How a reflection's amplitude is computed.
enum class ReflectionModel {
  // The full polarisation state through every bounce (2x2 circular matrices, with the rotation
  // between successive planes of incidence), then the antenna: RHCP + LHCP * 10^(-rejection/20).
  kPolarimetric,
  // GNSS-RUMS: the LHCP coefficient (R_v - R_h)/2 of each bounce (single bounces), no antenna
  // polarisation rejection.
  kGnssRumsLhcp,
};
std::string_view ToString(ReflectionModel model);  // "polarimetric", "gnss-rums-lhcp"
std::optional<ReflectionModel> ReflectionModelFromString(std::string_view name);

// The wave after the bounces of `path` (for an RHCP plane wave of unit amplitude incident on
// the first bounce), in the basis of the last bounce: p = e_perp x k, q = e_perp with
// e_perp = k_in x n / |k_in x n| of the last bounce and k its outgoing direction (so a grazing
// bounce has co-polar -1: the reflected wave is the negative of the incident, continuous with
// the direct wave). Double bounces multiply the matrices, rotating the circular components by
// exp(-+j psi) between the planes of incidence. Materials per bounce from `materials`.
CircularField ReflectionField(const raytrace::ReflectionPath& path,
                              double frequency_hz,
                              const MaterialOptions& materials = {});

// ---------------------------------------------------------------------------------------------
// Diffraction

// Transition function of the UTD (Kouyoumjian & Pathak 1974, eq. 25):
//   F(x) = 2 j sqrt(x) exp(j x) Integral_{sqrt(x)}^{inf} exp(-j tau^2) d tau,   x >= 0,
// computed as sqrt(pi x) exp(j pi/4) erfcx(sqrt(x) exp(j pi/4)) (erfcx(z) = exp(z^2) erfc(z)),
// from a power series for small |z| and Laplace's continued fraction otherwise (relative error
// < 1e-12). F(0) = 0, F(x) -> 1 + j/(2x) as x -> inf.
std::complex<double> UtdTransitionFunction(double x);

// Fresnel integrals C(x) = Integral_0^x cos(pi t^2 / 2) dt and S(x) (sin), returned as
// C + j S (Abramowitz & Stegun 7.3.1-2), from the same erfc evaluation.
std::complex<double> FresnelIntegrals(double x);

// The angles and distance of one UTD evaluation (raytrace::DiffractionPath has them):
// phi and phi' in [0, n pi] measured from the 0-face, beta0 in (0, pi) the angle of the rays to
// the edge, n the wedge index (exterior angle / pi, in [1, 2]), L the distance parameter
// (s sin^2 beta0 for plane-wave incidence, s the edge-to-receiver distance).
struct UtdGeometry {
  double phi_rad = 0.0;
  double phi_incident_rad = 0.0;
  double beta0_rad = 0.5 * gnss::kPi;
  double wedge_n = 1.5;
  double distance_parameter_m = 1.0;  // L
};

// Soft (Dirichlet: the field component along beta0_hat, E_parallel-to-edge at beta0 = 90 deg)
// and hard (Neumann: the phi_hat component) diffraction coefficients, metres^(1/2).
struct UtdCoefficients {
  std::complex<double> soft;
  std::complex<double> hard;
};

// How the wedge faces reflect inside the UTD coefficient.
enum class DiffractionModel {
  // Perfectly conducting wedge (Kouyoumjian & Pathak 1974, eq. 24): the reflection-boundary
  // terms enter with -1 (soft) and +1 (hard).
  kPerfectConductor,
  // Luebbers' heuristic for lossy wedges (Luebbers 1984, "Finite conductivity uniform GTD versus
  // knife edge diffraction in prediction of propagation path loss", IEEE Trans. AP 32(1)): the
  // reflection-boundary terms weighted by the Fresnel coefficients of the 0-face (at grazing
  // angle phi') and the n-face (at grazing angle n pi - phi): R_TE for soft, R_TM for hard.
  kLuebbersImpedance,
};
std::string_view ToString(DiffractionModel model);  // "pec", "luebbers"
std::optional<DiffractionModel> DiffractionModelFromString(std::string_view name);

// Kouyoumjian & Pathak (1974) eq. 24 with a perfectly conducting wedge:
//   D_s,h = -exp(-j pi/4) / (2 n sqrt(2 pi k) sin beta0)
//           * [ cot((pi + (phi - phi')) / 2n) F(k L a+(phi - phi'))
//             + cot((pi - (phi - phi')) / 2n) F(k L a-(phi - phi'))
//             -+ ( cot((pi + (phi + phi')) / 2n) F(k L a+(phi + phi'))
//                + cot((pi - (phi + phi')) / 2n) F(k L a-(phi + phi')) ) ]
// with a+-(b) = 2 cos^2((2 n pi N+- - b) / 2), N+- the integers nearest to satisfying
// 2 pi n N+- - b = +-pi; each term is evaluated about its own shadow or reflection boundary
// (where the cotangent is singular and F vanishes) so the product stays finite; exactly on a
// boundary the limit from the side where the geometric-optics ray exists is taken.
// wavenumber k = 2 pi / lambda (rad/m).
UtdCoefficients UtdWedgeCoefficients(const UtdGeometry& geometry, double wavenumber_rad_per_m);

// Luebbers' form: the reflection terms multiplied by the given face coefficients instead of
// -1 / +1 (r0 for the 0-face, rn for the n-face; .te for soft, .tm for hard).
UtdCoefficients UtdWedgeCoefficients(const UtdGeometry& geometry,
                                     double wavenumber_rad_per_m,
                                     const FresnelCoefficients& zero_face,
                                     const FresnelCoefficients& n_face);

struct DiffractionFieldOptions {
  DiffractionModel model = DiffractionModel::kPerfectConductor;
  // kLuebbersImpedance: the wedge's material (a DiffractionPath carries none; the generator may
  // look it up from the building) and how it is turned into a permittivity.
  citymodels::Material material = citymodels::Material::kUnknown;
  MaterialOptions materials;

  // "" or a message naming the first invalid member.
  std::string Validate() const;
};

// The diffracted wave at the receiver for an RHCP plane wave of unit amplitude at the edge:
// E_d = D . E_i sqrt(1/s) (a straight edge lit by a plane wave: the spreading factor of
// Kouyoumjian & Pathak 1974 eq. 21 with rho = inf), D = -beta0_hat' beta0_hat D_s
// - phi_hat' phi_hat D_h (raytrace/diffraction.h). Circular components in the basis
// p = -beta0_hat, q = -phi_hat at the receiver, which equals the incident basis
// (beta0_hat', phi_hat') across the incident shadow boundary, so that there co-polar = the
// UTD term -+1/2 and GO + diffraction is continuous:
//   rhcp = (D_s + D_h) / (2 sqrt(s)),   lhcp = (D_s - D_h) / (2 sqrt(s)).
CircularField DiffractionField(const raytrace::DiffractionPath& path,
                               double frequency_hz,
                               const DiffractionFieldOptions& options = {});

// ---------------------------------------------------------------------------------------------
// Rays for the combination (correlator.h)

struct PropagationOptions {
  MaterialOptions materials;
  ReflectionModel reflection = ReflectionModel::kPolarimetric;
  DiffractionFieldOptions diffraction;

  // "" or a message naming the first invalid member.
  std::string Validate() const;
};

// The complex amplitude an RHCP antenna delivers for a wave `field` arriving at
// arrival_elevation_rad from a satellite at satellite_elevation_rad, relative to the direct
// signal: sqrt(G(el_arr) / G(el_sat)) (1 without the pattern) times
// (rhcp + lhcp 10^(-rejection(el_arr)/20)) — the antenna's LHCP response taken in phase with
// its RHCP response in the ray's basis (the antenna's own phase pattern is not modelled).
std::complex<double> AntennaResponse(const CircularField& field,
                                     const AntennaModel& antenna,
                                     double arrival_elevation_rad,
                                     double satellite_elevation_rad);

// The direct ray: delay 0, amplitude 1.
Ray DirectRay();

// A reflection as a Ray: delay = path.extra_path_m, amplitude from ReflectionField (or the
// GNSS-RUMS LHCP coefficient) and AntennaResponse at path.arrival_azel.
Ray ReflectionRay(const raytrace::ReflectionPath& path,
                  double frequency_hz,
                  double satellite_elevation_rad,
                  const AntennaModel& antenna,
                  const PropagationOptions& options = {});

// A diffraction as a Ray: delay = path.extra_path_m, amplitude from DiffractionField and
// AntennaResponse at path.arrival_azel.
Ray DiffractionRay(const raytrace::DiffractionPath& path,
                   double frequency_hz,
                   double satellite_elevation_rad,
                   const AntennaModel& antenna,
                   const PropagationOptions& options = {});

}  // namespace canyon::sim
