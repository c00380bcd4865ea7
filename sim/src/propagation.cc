#include "canyon/sim/propagation.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <sstream>

#include <Eigen/Geometry>

#include "canyon/gnss/constants.h"

namespace canyon::sim {

using cd = std::complex<double>;
using gnss::kPi;

namespace {

constexpr cd kJ{0.0, 1.0};
const double kSqrtPi = std::sqrt(kPi);

// exp(j pi / 4).
cd EighthTurn() { return std::polar(1.0, 0.25 * kPi); }

// erfcx(z) = exp(z^2) erfc(z) for Re z >= 0 (used on the ray arg z = pi/4). Below |z| = 2 the
// Maclaurin series of erf (Abramowitz & Stegun 7.1.5) converges without much cancellation
// (|exp(z^2)| = 1 on that ray); above, Laplace's continued fraction
// erfc(z) = exp(-z^2)/sqrt(pi) * 1/(z + (1/2)/(z + 1/(z + (3/2)/(z + ...)))) (A&S 7.1.14),
// evaluated backwards from 80 levels. Both agree with 30-digit references to < 2e-15 (relative)
// on the ray; tests/sim/propagation_test.cc checks the Fresnel integrals built on it.
cd ScaledErfc(cd z) {
  if (std::abs(z) < 2.0) {
    const cd z2 = z * z;
    cd term = z;
    cd sum = z;
    for (int n = 1; n < 200; ++n) {
      term *= -z2 / static_cast<double>(n);
      const cd add = term / static_cast<double>(2 * n + 1);
      sum += add;
      if (std::abs(add) < 1e-17 * std::abs(sum)) break;
    }
    return std::exp(z2) * (1.0 - 2.0 / kSqrtPi * sum);
  }
  cd t = z;
  for (int k = 80; k >= 1; --k) t = z + (0.5 * k) / t;
  return 1.0 / (t * kSqrtPi);
}

// A unit vector perpendicular to k (for a plane of incidence left undefined by normal
// incidence).
Eigen::Vector3d AnyPerpendicular(const Eigen::Vector3d& k) {
  const Eigen::Vector3d axis =
      std::abs(k.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  return k.cross(axis).normalized();
}

// e_perp of a bounce: k_in x n normalised (ITU-R P.2040-2 figure 5 / section 3.1: the unit
// vector normal to the plane of incidence).
Eigen::Vector3d PerpendicularUnit(const Eigen::Vector3d& k_in, const Eigen::Vector3d& normal) {
  const Eigen::Vector3d c = k_in.cross(normal);
  const double norm = c.norm();
  return norm > 1e-12 ? Eigen::Vector3d(c / norm) : AnyPerpendicular(k_in);
}

Eigen::Vector3d Mirror(const Eigen::Vector3d& k, const Eigen::Vector3d& normal) {
  return k - 2.0 * k.dot(normal) * normal;
}

// (RHCP, LHCP) amplitudes through one bounce (propagation.h, CircularReflection).
CircularField Bounce(const CircularField& in, const CircularCoefficients& c) {
  return {c.co_polar * in.rhcp + c.cross_polar * in.lhcp,
          c.cross_polar * in.rhcp + c.co_polar * in.lhcp};
}

// One of the four UTD terms, cot((pi + s) / 2n) F(k L a+(s)), about its own singularity: with
// N the integer nearest (pi + s) / (2 pi n) and eps = pi + s - 2 pi n N (the signed distance
// from the shadow or reflection boundary), cot((pi + s)/2n) = cot(eps/2n) and
// a+(s) = 2 cos^2((2 pi n N - s)/2) = 2 sin^2(eps/2). Near eps = 0 the product tends to
// n sqrt(2 pi k L) exp(j pi/4) sign(eps) (F(x) ~ sqrt(pi x) exp(j pi/4)); exactly at 0 the
// limit from eps > 0, the side where the geometric-optics ray exists, is taken.
cd UtdTerm(double s, double n, double kl) {
  const double big_n = std::round((kPi + s) / (2.0 * kPi * n));
  const double eps = kPi + s - 2.0 * kPi * n * big_n;
  if (std::abs(eps) < 1e-9) {
    const double sign = eps < 0.0 ? -1.0 : 1.0;
    return n * std::sqrt(2.0 * kPi * kl) * EighthTurn() * sign;
  }
  const double sin_half = std::sin(0.5 * eps);
  return UtdTransitionFunction(2.0 * kl * sin_half * sin_half) / std::tan(eps / (2.0 * n));
}

UtdCoefficients UtdFromFaces(const UtdGeometry& g, double k, cd r0_soft, cd rn_soft, cd r0_hard,
                             cd rn_hard) {
  assert(g.wedge_n >= 1.0 && g.wedge_n <= 2.0);
  assert(g.distance_parameter_m > 0.0 && k > 0.0);
  const double n = g.wedge_n;
  const double kl = k * g.distance_parameter_m;
  const double beta_minus = g.phi_rad - g.phi_incident_rad;
  const double beta_plus = g.phi_rad + g.phi_incident_rad;
  // Kouyoumjian & Pathak (1974) eq. 24 (Luebbers 1984 eq. 6 for the face weights).
  const cd factor = -std::conj(EighthTurn()) /
                    (2.0 * n * std::sqrt(2.0 * kPi * k) * std::sin(g.beta0_rad));
  const cd incident = UtdTerm(beta_minus, n, kl) + UtdTerm(-beta_minus, n, kl);
  const cd zero_face = UtdTerm(-beta_plus, n, kl);  // singular on the 0-face RSB, phi = pi - phi'
  const cd n_face = UtdTerm(beta_plus, n, kl);      // on the n-face RSB, phi = (2n-1) pi - phi'
  return {factor * (incident + r0_soft * zero_face + rn_soft * n_face),
          factor * (incident + r0_hard * zero_face + rn_hard * n_face)};
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Reflection

FresnelCoefficients FresnelReflection(cd eta, double incidence_rad) {
  // ITU-R P.2040-2 eqs. (31a), (31b), non-magnetic media.
  const double cos_t = std::cos(incidence_rad);
  const double sin_t = std::sin(incidence_rad);
  const cd root = std::sqrt(eta - sin_t * sin_t);  // principal branch: Re >= 0, Im <= 0
  return {(cos_t - root) / (cos_t + root), (eta * cos_t - root) / (eta * cos_t + root)};
}

CircularCoefficients CircularReflection(const FresnelCoefficients& f) {
  // An RHCP wave (p - j q)/sqrt(2) with p = e_par, q = e_perp: E_p = R_TM E_p, E_q = R_TE E_q,
  // decomposed again into (p' -+ j q')/sqrt(2) (docs/simulator.md derives it).
  return {0.5 * (f.tm + f.te), 0.5 * (f.tm - f.te)};
}

std::string_view ToString(ReflectionModel model) {
  switch (model) {
    case ReflectionModel::kPolarimetric:
      return "polarimetric";
    case ReflectionModel::kGnssRumsLhcp:
      return "gnss-rums-lhcp";
  }
  return "?";
}

std::optional<ReflectionModel> ReflectionModelFromString(std::string_view name) {
  if (name == "polarimetric") return ReflectionModel::kPolarimetric;
  if (name == "gnss-rums-lhcp") return ReflectionModel::kGnssRumsLhcp;
  return std::nullopt;
}

CircularField ReflectionField(const raytrace::ReflectionPath& path,
                              double frequency_hz,
                              const MaterialOptions& materials) {
  assert(path.order >= 1 && path.order <= raytrace::kMaxReflectionOrder);
  auto coefficients = [&](const raytrace::Bounce& b) {
    const cd eta = ComplexRelativePermittivityOf(b.material, frequency_hz, materials);
    FresnelCoefficients f = FresnelReflection(eta, b.incidence_rad);
    if (materials.facade_roughness_m > 0.0 && b.material != citymodels::Material::kGround) {
      const double rho =
          RoughnessFactor(materials.facade_roughness_m, std::cos(b.incidence_rad), frequency_hz);
      f.te *= rho;
      f.tm *= rho;
    }
    return CircularReflection(f);
  };
  CircularField field{1.0, 0.0};
  field = Bounce(field, coefficients(path.bounces[0]));
  if (path.order == 1) return field;

  // Double bounce: the leg between the bounce points carries the wave from the first plane of
  // incidence to the second; the circular components turn by exp(-+j psi) with psi the angle
  // from the first bounce's output basis vector p1 to the second's input p2, about k.
  const raytrace::Bounce& b1 = path.bounces[0];
  const raytrace::Bounce& b2 = path.bounces[1];
  const Eigen::Vector3d leg = b2.point_enu - b1.point_enu;
  const Eigen::Vector3d k_mid = leg.norm() > 0.0 ? Eigen::Vector3d(leg.normalized())
                                                 : Eigen::Vector3d(-b1.normal_enu);
  const Eigen::Vector3d k_in1 = Mirror(k_mid, b1.normal_enu);
  const Eigen::Vector3d perp1 = PerpendicularUnit(k_in1, b1.normal_enu);
  const Eigen::Vector3d p1 = perp1.cross(k_mid);  // e_par of bounce 1's outgoing ray
  const Eigen::Vector3d q1 = perp1;
  const Eigen::Vector3d perp2 = PerpendicularUnit(k_mid, b2.normal_enu);
  const Eigen::Vector3d p2 = perp2.cross(k_mid);  // e_par of bounce 2's incoming ray
  const double psi = std::atan2(p2.dot(q1), p2.dot(p1));
  field.rhcp *= std::polar(1.0, -psi);
  field.lhcp *= std::polar(1.0, psi);
  return Bounce(field, coefficients(b2));
}

// ---------------------------------------------------------------------------------------------
// Diffraction

std::complex<double> UtdTransitionFunction(double x) {
  assert(x >= 0.0);
  if (x == 0.0) return {0.0, 0.0};
  // F(x) = 2 j sqrt(x) e^{jx} Int_{sqrt x}^inf e^{-j t^2} dt; with t = u e^{-j pi/4} the
  // integral is e^{-j pi/4} (sqrt(pi)/2) erfc(sqrt(x) e^{j pi/4}), and e^{jx} erfc(z) =
  // erfcx(z) for z^2 = j x.
  const double r = std::sqrt(x);
  return std::sqrt(kPi * x) * EighthTurn() * ScaledErfc(r * EighthTurn());
}

std::complex<double> FresnelIntegrals(double x) {
  // C(x) - j S(x) = Int_0^x e^{-j pi t^2/2} dt = (1 - j)/2 - Int_x^inf e^{-j pi t^2/2} dt, and
  // with t = sqrt(2/pi) tau the tail is sqrt(2/pi) e^{-j pi/4} (sqrt(pi)/2) erfc(u e^{j pi/4}),
  // u = x sqrt(pi/2). Odd in x.
  if (x == 0.0) return {0.0, 0.0};
  const double ax = std::abs(x);
  const double u = ax * std::sqrt(0.5 * kPi);
  const cd z = u * EighthTurn();
  const cd erfc = ScaledErfc(z) * std::exp(-z * z);
  const cd tail = std::sqrt(2.0 / kPi) * std::conj(EighthTurn()) * (0.5 * kSqrtPi) * erfc;
  const cd c_minus_js = cd(0.5, -0.5) - tail;
  const cd c_plus_js = std::conj(c_minus_js);
  return x < 0.0 ? -c_plus_js : c_plus_js;
}

std::string_view ToString(DiffractionModel model) {
  switch (model) {
    case DiffractionModel::kPerfectConductor:
      return "pec";
    case DiffractionModel::kLuebbersImpedance:
      return "luebbers";
  }
  return "?";
}

std::optional<DiffractionModel> DiffractionModelFromString(std::string_view name) {
  if (name == "pec") return DiffractionModel::kPerfectConductor;
  if (name == "luebbers") return DiffractionModel::kLuebbersImpedance;
  return std::nullopt;
}

UtdCoefficients UtdWedgeCoefficients(const UtdGeometry& geometry, double wavenumber_rad_per_m) {
  return UtdFromFaces(geometry, wavenumber_rad_per_m, -1.0, -1.0, 1.0, 1.0);
}

UtdCoefficients UtdWedgeCoefficients(const UtdGeometry& geometry,
                                     double wavenumber_rad_per_m,
                                     const FresnelCoefficients& zero_face,
                                     const FresnelCoefficients& n_face) {
  return UtdFromFaces(geometry, wavenumber_rad_per_m, zero_face.te, n_face.te, zero_face.tm,
                      n_face.tm);
}

std::string DiffractionFieldOptions::Validate() const {
  return materials.Validate();
}

CircularField DiffractionField(const raytrace::DiffractionPath& path,
                               double frequency_hz,
                               const DiffractionFieldOptions& options) {
  assert(options.Validate().empty());
  assert(path.distance_m > 0.0);
  const double k = 2.0 * kPi * frequency_hz / gnss::kSpeedOfLight_mps;
  const double sin_beta0 = std::sin(path.beta0_rad);
  UtdGeometry g;
  g.phi_rad = path.phi_rad;
  g.phi_incident_rad = path.phi_incident_rad;
  g.beta0_rad = path.beta0_rad;
  g.wedge_n = path.wedge_n;
  g.distance_parameter_m = path.distance_m * sin_beta0 * sin_beta0;  // plane wave: L = s sin^2
  UtdCoefficients d;
  // Each face's reflection at the incidence angle of the ray it reflects (0-face: the incident
  // ray at phi'; n-face: the ray towards the receiver, at n pi - phi from that face);
  // cos(incidence) = sin(beta0) |sin(angle from the face)|.
  const double cos0 = std::min(1.0, sin_beta0 * std::abs(std::sin(path.phi_incident_rad)));
  const double cosn =
      std::min(1.0, sin_beta0 * std::abs(std::sin(path.wedge_n * kPi - path.phi_rad)));
  const double roughness_m = options.material == citymodels::Material::kGround
                                 ? 0.0
                                 : options.materials.facade_roughness_m;
  if (options.model == DiffractionModel::kPerfectConductor && !(roughness_m > 0.0)) {
    d = UtdWedgeCoefficients(g, k);
  } else {
    // Luebbers (1984): the Fresnel coefficients of each face (a perfect conductor's -1 / +1
    // with kPerfectConductor), times the face's roughness factor (materials.h): the
    // reflection-boundary terms continue the reflected field across its boundary, so they lose
    // what the specular reflection loses.
    FresnelCoefficients r0{-1.0, 1.0}, rn{-1.0, 1.0};
    if (options.model == DiffractionModel::kLuebbersImpedance) {
      const cd eta =
          ComplexRelativePermittivityOf(options.material, frequency_hz, options.materials);
      r0 = FresnelReflection(eta, std::acos(cos0));
      rn = FresnelReflection(eta, std::acos(cosn));
    }
    if (roughness_m > 0.0) {
      const double rho0 = RoughnessFactor(roughness_m, cos0, frequency_hz);
      const double rhon = RoughnessFactor(roughness_m, cosn, frequency_hz);
      r0.te *= rho0;
      r0.tm *= rho0;
      rn.te *= rhon;
      rn.tm *= rhon;
    }
    d = UtdWedgeCoefficients(g, k, r0, rn);
  }
  const double spreading = 1.0 / std::sqrt(path.distance_m);  // plane wave, straight edge
  return {0.5 * (d.soft + d.hard) * spreading, 0.5 * (d.soft - d.hard) * spreading};
}

// ---------------------------------------------------------------------------------------------
// Rays

std::string PropagationOptions::Validate() const {
  if (std::string e = materials.Validate(); !e.empty()) return e;
  return diffraction.Validate();
}

std::complex<double> AntennaResponse(const CircularField& field,
                                     const AntennaModel& antenna,
                                     double arrival_elevation_rad,
                                     double satellite_elevation_rad) {
  const double lhcp_gain = std::pow(10.0, -antenna.LhcpRejection_db(arrival_elevation_rad) / 20.0);
  const double pattern = std::pow(
      10.0,
      (antenna.RhcpGain_db(arrival_elevation_rad) - antenna.RhcpGain_db(satellite_elevation_rad)) /
          20.0);
  return pattern * (field.rhcp + lhcp_gain * field.lhcp);
}

Ray DirectRay() { return Ray{RayKind::kDirect, 0.0, {1.0, 0.0}}; }

Ray ReflectionRay(const raytrace::ReflectionPath& path,
                  double frequency_hz,
                  double satellite_elevation_rad,
                  const AntennaModel& antenna,
                  const PropagationOptions& options) {
  assert(options.Validate().empty());
  Ray ray;
  ray.kind = RayKind::kReflection;
  ray.delay_m = path.extra_path_m;
  const double el_arrival = path.arrival_azel.elevation_rad;
  if (options.reflection == ReflectionModel::kGnssRumsLhcp) {
    // GNSS-RUMS: the product of the bounces' LHCP coefficients (R_v - R_h)/2, received as is.
    cd gain{1.0, 0.0};
    for (int i = 0; i < path.order; ++i) {
      const raytrace::Bounce& b = path.bounces[static_cast<std::size_t>(i)];
      const cd eta = ComplexRelativePermittivityOf(b.material, frequency_hz, options.materials);
      gain *= CircularReflection(FresnelReflection(eta, b.incidence_rad)).cross_polar;
    }
    const double pattern = std::pow(
        10.0, (antenna.RhcpGain_db(el_arrival) - antenna.RhcpGain_db(satellite_elevation_rad)) / 20.0);
    ray.amplitude = pattern * gain;
    return ray;
  }
  ray.amplitude = AntennaResponse(ReflectionField(path, frequency_hz, options.materials), antenna,
                                  el_arrival, satellite_elevation_rad);
  return ray;
}

Ray DiffractionRay(const raytrace::DiffractionPath& path,
                   double frequency_hz,
                   double satellite_elevation_rad,
                   const AntennaModel& antenna,
                   const PropagationOptions& options) {
  assert(options.Validate().empty());
  Ray ray;
  ray.kind = RayKind::kDiffraction;
  ray.delay_m = path.extra_path_m;
  ray.amplitude = AntennaResponse(DiffractionField(path, frequency_hz, options.diffraction),
                                  antenna, path.arrival_azel.elevation_rad,
                                  satellite_elevation_rad);
  return ray;
}

}  // namespace canyon::sim
