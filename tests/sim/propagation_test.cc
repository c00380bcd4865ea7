// Reflection and diffraction coefficients against closed forms and the literature:
//  - Fresnel at normal incidence (1 - sqrt(eta)) / (1 + sqrt(eta)), the Brewster zero of R_TM,
//    metal R_TE = -1 / R_TM = +1, grazing -1, GNSS-RUMS's LHCP maximum 0.37 / -8.7 dB;
//  - double bounces against an independent 3-D vector computation of the field;
//  - the UTD transition function and Fresnel integrals against 25-digit values (mpmath 1.3.0:
//    fresnelc, fresnels, erfc), the half-plane against Sommerfeld's exact solution, the jumps
//    across the shadow and reflection boundaries (GO + diffraction continuous), reciprocity.
#include <cmath>
#include <complex>
#include <cstdio>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"
#include "canyon/sim/propagation.h"

namespace canyon::sim {
namespace {

using cd = std::complex<double>;
using gnss::kDegToRad;
using gnss::kPi;

constexpr double kLambdaL1_m = gnss::kSpeedOfLight_mps / gnss::kGpsL1_hz;

// ---------------------------------------------------------------------------------------------
// Fresnel

TEST(FresnelTest, NormalIncidence) {
  for (cd eta : {cd(4.7, 0.0), cd(5.24, -0.75), cd(15.0, -2.0), cd(1.0, -1e8)}) {
    const FresnelCoefficients f = FresnelReflection(eta, 0.0);
    const cd expected = (1.0 - std::sqrt(eta)) / (1.0 + std::sqrt(eta));
    EXPECT_LT(std::abs(f.te - expected), 1e-14) << eta;
    EXPECT_LT(std::abs(f.tm + expected), 1e-14) << eta;  // R_TM = -R_TE at normal incidence
    const CircularCoefficients c = CircularReflection(f);
    EXPECT_LT(std::abs(c.co_polar), 1e-14);  // normal incidence: purely cross-polar
    EXPECT_LT(std::abs(c.cross_polar + expected), 1e-14);
  }
}

TEST(FresnelTest, BrewsterZeroOfTmForLosslessDielectric) {
  for (double eps : {2.0, 4.7, 6.31, 7.074}) {
    const double brewster = std::atan(std::sqrt(eps));
    EXPECT_LT(std::abs(FresnelReflection(eps, brewster).tm), 1e-14) << eps;
    // Sign change across it (R_TM real, positive before, negative after in this convention).
    EXPECT_GT(FresnelReflection(eps, brewster - 0.01).tm.real(), 0.0);
    EXPECT_LT(FresnelReflection(eps, brewster + 0.01).tm.real(), 0.0);
    EXPECT_LT(FresnelReflection(eps, brewster).te.real(), -0.3);  // TE has no zero
  }
}

TEST(FresnelTest, MetalAndGrazing) {
  const cd metal = ComplexRelativePermittivityOf(citymodels::Material::kMetal, gnss::kGpsL1_hz);
  for (double deg : {0.0, 30.0, 60.0, 80.0}) {
    const FresnelCoefficients f = FresnelReflection(metal, deg * kDegToRad);
    EXPECT_LT(std::abs(f.te + 1.0), 2e-3) << deg;
    EXPECT_LT(std::abs(f.tm - 1.0), 2e-3) << deg;
  }
  const CircularCoefficients c = CircularReflection(FresnelReflection(metal, 0.0));
  EXPECT_LT(std::abs(c.co_polar), 1e-3);       // RHCP becomes purely LHCP on metal
  EXPECT_LT(std::abs(c.cross_polar - 1.0), 1e-3);
  // Grazing incidence: both -1 for any dielectric (the Lloyd's-mirror phase reversal).
  for (cd eta : {cd(4.7, 0.0), cd(5.24, -0.75)}) {
    const FresnelCoefficients f = FresnelReflection(eta, 0.5 * kPi - 1e-9);
    EXPECT_LT(std::abs(f.te + 1.0), 1e-8);
    EXPECT_LT(std::abs(f.tm + 1.0), 1e-8);
  }
}

TEST(FresnelTest, PassiveForLossyMaterials) {
  for (citymodels::Material m :
       {citymodels::Material::kConcrete, citymodels::Material::kBrick, citymodels::Material::kWood,
        citymodels::Material::kGlass, citymodels::Material::kMarble, citymodels::Material::kGround,
        citymodels::Material::kMetal}) {
    const cd eta = ComplexRelativePermittivityOf(m, gnss::kGpsL1_hz);
    for (double deg = 0.0; deg <= 90.0; deg += 1.0) {
      const FresnelCoefficients f = FresnelReflection(eta, deg * kDegToRad);
      EXPECT_LE(std::abs(f.te), 1.0 + 1e-12);
      EXPECT_LE(std::abs(f.tm), 1.0 + 1e-12);
      const CircularCoefficients c = CircularReflection(f);
      EXPECT_LE(std::norm(c.co_polar) + std::norm(c.cross_polar), 1.0 + 1e-12);
    }
  }
}

TEST(FresnelTest, GnssRumsMaximumLhcpCoefficient) {
  // DESIGN.md: (R_v - R_h)/2 with eps_r = 4.7, sigma = 0 is at most 0.37, -8.7 dB.
  double best = 0.0, best_deg = -1.0;
  for (double deg = 0.0; deg <= 90.0; deg += 0.01) {
    const double lhcp = std::abs(CircularReflection(FresnelReflection(4.7, deg * kDegToRad)).cross_polar);
    if (lhcp > best) {
      best = lhcp;
      best_deg = deg;
    }
  }
  std::printf("GNSS-RUMS LHCP coefficient, eps 4.7: max %.4f (%.2f dB) at %.2f deg incidence\n",
              best, 20.0 * std::log10(best), best_deg);
  EXPECT_NEAR(best, (std::sqrt(4.7) - 1.0) / (std::sqrt(4.7) + 1.0), 1e-12);  // 0.3687
  EXPECT_NEAR(best, 0.37, 0.005);
  EXPECT_NEAR(20.0 * std::log10(best), -8.7, 0.05);
  EXPECT_EQ(best_deg, 0.0);
}

// ---------------------------------------------------------------------------------------------
// Reflection paths

raytrace::Bounce MakeBounce(const Eigen::Vector3d& point,
                            const Eigen::Vector3d& normal,
                            const Eigen::Vector3d& k_in,
                            citymodels::Material material) {
  raytrace::Bounce b;
  b.point_enu = point;
  b.normal_enu = normal;
  b.material = material;
  b.incidence_rad = std::acos(std::clamp(-k_in.dot(normal), -1.0, 1.0));
  b.grazing_rad = 0.5 * kPi - b.incidence_rad;
  return b;
}

Eigen::Vector3d Mirror(const Eigen::Vector3d& k, const Eigen::Vector3d& n) {
  return k - 2.0 * k.dot(n) * n;
}

// Independent reference: the complex field vector through the bounces, each splitting E into
// its components along e_perp = k x n / |k x n| and e_par = e_perp x k (ITU-R P.2040-2).
struct VectorField {
  Eigen::Vector3cd e;
  Eigen::Vector3d k;
};
VectorField BounceVector(const VectorField& in, const Eigen::Vector3d& n, cd eta) {
  const Eigen::Vector3d perp = in.k.cross(n).normalized();
  const Eigen::Vector3d par_in = perp.cross(in.k);
  const Eigen::Vector3d k_out = Mirror(in.k, n);
  const Eigen::Vector3d par_out = perp.cross(k_out);
  const double incidence = std::acos(-in.k.dot(n));
  const FresnelCoefficients f = FresnelReflection(eta, incidence);
  const cd e_perp = in.e.dot(perp.cast<cd>());  // Eigen's dot conjugates the first argument:
  const cd e_par = in.e.dot(par_in.cast<cd>());  // real vectors, so conj(E . v); undo below
  VectorField out;
  out.k = k_out;
  out.e = f.te * std::conj(e_perp) * perp.cast<cd>() + f.tm * std::conj(e_par) * par_out.cast<cd>();
  return out;
}
// Circular components of E in the basis (p, q, k): a_R = (E.p + j E.q)/sqrt 2, a_L = (E.p - j
// E.q)/sqrt 2 (for E = a_R (p - j q)/sqrt 2 + a_L (p + j q)/sqrt 2).
CircularField Decompose(const Eigen::Vector3cd& e, const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
  const cd ep = (p.cast<cd>().transpose() * e)(0);
  const cd eq = (q.cast<cd>().transpose() * e)(0);
  return {(ep + cd(0, 1) * eq) / std::sqrt(2.0), (ep - cd(0, 1) * eq) / std::sqrt(2.0)};
}

TEST(ReflectionFieldTest, SingleBounceIsTheCircularCoefficient) {
  raytrace::ReflectionPath path;
  path.order = 1;
  const Eigen::Vector3d k_in = Eigen::Vector3d(-std::cos(0.5), 0.0, -std::sin(0.5));
  path.bounces[0] = MakeBounce({10, 0, 5}, Eigen::Vector3d::UnitX(), k_in, citymodels::Material::kGlass);
  const CircularField f = ReflectionField(path, gnss::kGpsL1_hz);
  const cd eta = ComplexRelativePermittivityOf(citymodels::Material::kGlass, gnss::kGpsL1_hz);
  const CircularCoefficients c = CircularReflection(FresnelReflection(eta, 0.5));
  EXPECT_LT(std::abs(f.rhcp - c.co_polar), 1e-15);
  EXPECT_LT(std::abs(f.lhcp - c.cross_polar), 1e-15);
}

TEST(ReflectionFieldTest, DoubleBounceMatchesVectorPropagation) {
  std::mt19937_64 rng(99);
  std::normal_distribution<double> gauss;  // geometry only, not part of any output
  auto random_unit = [&] {
    return Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized();
  };
  const citymodels::Material m1 = citymodels::Material::kConcrete;
  const citymodels::Material m2 = citymodels::Material::kGlass;
  const cd eta1 = ComplexRelativePermittivityOf(m1, gnss::kGpsL1_hz);
  const cd eta2 = ComplexRelativePermittivityOf(m2, gnss::kGpsL1_hz);
  int checked = 0;
  for (int trial = 0; trial < 2000 && checked < 300; ++trial) {
    const Eigen::Vector3d k_in = random_unit();
    Eigen::Vector3d n1 = random_unit();
    if (n1.dot(k_in) > 0.0) n1 = -n1;
    const Eigen::Vector3d k_mid = Mirror(k_in, n1);
    Eigen::Vector3d n2 = random_unit();
    if (n2.dot(k_mid) > 0.0) n2 = -n2;
    if (std::abs(k_in.cross(n1).norm()) < 1e-3 || std::abs(k_mid.cross(n2).norm()) < 1e-3) continue;
    raytrace::ReflectionPath path;
    path.order = 2;
    path.bounces[0] = MakeBounce({0, 0, 0}, n1, k_in, m1);
    path.bounces[1] = MakeBounce(7.0 * k_mid, n2, k_mid, m2);
    const CircularField got = ReflectionField(path, gnss::kGpsL1_hz);

    // Reference: start RHCP in bounce 1's basis (p = e_par_in, q = e_perp), end in bounce 2's
    // outgoing basis, as ReflectionField documents.
    const Eigen::Vector3d perp1 = k_in.cross(n1).normalized();
    const Eigen::Vector3d p_in = perp1.cross(k_in);
    VectorField v;
    v.k = k_in;
    v.e = (p_in.cast<cd>() - cd(0, 1) * perp1.cast<cd>()) / std::sqrt(2.0);
    v = BounceVector(v, n1, eta1);
    v = BounceVector(v, n2, eta2);
    const Eigen::Vector3d perp2 = k_mid.cross(n2).normalized();
    const CircularField ref = Decompose(v.e, perp2.cross(v.k), perp2);
    EXPECT_LT(std::abs(got.rhcp - ref.rhcp), 1e-12);
    EXPECT_LT(std::abs(got.lhcp - ref.lhcp), 1e-12);
    ++checked;
  }
  EXPECT_EQ(checked, 300);
}

TEST(ReflectionFieldTest, MetalDoubleBounceReturnsToRhcp) {
  // Metal reflects RHCP purely into LHCP at every angle (co-polar ~0), so two bounces give RHCP
  // of unit magnitude whatever the planes of incidence.
  const Eigen::Vector3d k_in = Eigen::Vector3d(-0.6, -0.3, -0.5).normalized();
  const Eigen::Vector3d n1 = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d k_mid = Mirror(k_in, n1);
  const Eigen::Vector3d n2 = Eigen::Vector3d::UnitY();
  raytrace::ReflectionPath path;
  path.order = 2;
  path.bounces[0] = MakeBounce({0, 0, 0}, n1, k_in, citymodels::Material::kMetal);
  path.bounces[1] = MakeBounce(5.0 * k_mid, n2, k_mid, citymodels::Material::kMetal);
  const CircularField f = ReflectionField(path, gnss::kGpsL1_hz);
  EXPECT_NEAR(std::abs(f.rhcp), 1.0, 2e-3);
  EXPECT_LT(std::abs(f.lhcp), 2e-3);
}

TEST(ReflectionRayTest, GnssRumsAndPolarimetricAmplitudes) {
  raytrace::ReflectionPath path;
  path.order = 1;
  path.extra_path_m = 12.5;
  path.arrival_azel = {0.0, 30.0 * kDegToRad};
  const double incidence = 40.0 * kDegToRad;
  path.bounces[0].incidence_rad = incidence;
  path.bounces[0].material = citymodels::Material::kUnknown;
  AntennaModel antenna;  // 12 dB at zenith, 0 at the horizon: 4 dB at 30 deg
  PropagationOptions options;
  options.materials.model = MaterialModel::kGnssRumsConstant;
  options.reflection = ReflectionModel::kGnssRumsLhcp;
  const CircularCoefficients c = CircularReflection(FresnelReflection(4.7, incidence));
  Ray ray = ReflectionRay(path, gnss::kGpsL1_hz, 30.0 * kDegToRad, antenna, options);
  EXPECT_EQ(ray.kind, RayKind::kReflection);
  EXPECT_EQ(ray.delay_m, 12.5);
  EXPECT_LT(std::abs(ray.amplitude - c.cross_polar), 1e-15);
  options.reflection = ReflectionModel::kPolarimetric;
  ray = ReflectionRay(path, gnss::kGpsL1_hz, 30.0 * kDegToRad, antenna, options);
  EXPECT_LT(std::abs(ray.amplitude - (c.co_polar + std::pow(10.0, -4.0 / 20.0) * c.cross_polar)),
            1e-15);
  EXPECT_EQ(ReflectionModelFromString("gnss-rums-lhcp"), ReflectionModel::kGnssRumsLhcp);
  EXPECT_EQ(ReflectionModelFromString(ToString(ReflectionModel::kPolarimetric)),
            ReflectionModel::kPolarimetric);
}

TEST(AntennaTest, RejectionAndPattern) {
  AntennaModel a;
  EXPECT_DOUBLE_EQ(a.LhcpRejection_db(0.5 * kPi), 12.0);
  EXPECT_DOUBLE_EQ(a.LhcpRejection_db(45.0 * kDegToRad), 6.0);
  EXPECT_DOUBLE_EQ(a.LhcpRejection_db(-10.0 * kDegToRad), 0.0);
  EXPECT_EQ(a.RhcpGain_db(0.0), 0.0);  // pattern off
  a.use_elevation_pattern = true;
  EXPECT_NEAR(a.RhcpGain_db(0.5 * kPi), 0.0, 1e-12);
  const double horizon = 10.0 * std::log10(2010.90 / (385.10 * 90.0 + 2010.90));  // -12.61
  EXPECT_NEAR(a.RhcpGain_db(0.0), horizon, 1e-12);
  EXPECT_NEAR(a.RhcpGain_db(-0.5 * kPi), horizon - 10.0, 1e-12);
  // A wall reflection arrives at the satellite's elevation: the pattern ratio is 1.
  EXPECT_EQ(AntennaResponse({1.0, 0.0}, a, 0.3, 0.3), cd(1.0, 0.0));
  EXPECT_EQ(a.Validate(), "");
  a.lhcp_rejection_zenith_db = -1.0;
  EXPECT_EQ(a.Validate(), "AntennaModel::lhcp_rejection_zenith_db = -1, must be finite and >= 0");
}

// ---------------------------------------------------------------------------------------------
// UTD

TEST(UtdTest, FresnelIntegralsAgainstReferenceValues) {
  // mpmath.fresnelc / fresnels (25 digits); A&S table 7.7 for x = 0.5, 1, 2.
  const double table[][3] = {{0.5, 0.49234422587144639, 0.064732432859999278},
                             {1.0, 0.77989340037682283, 0.43825914739035477},
                             {2.0, 0.48825340607534075, 0.34341567836369824},
                             {3.5, 0.53257243502800085, 0.41524801197243752},
                             {5.0, 0.56363118870401223, 0.49919138191711689},
                             {10.0, 0.49989869420551572, 0.46816997858488224}};
  for (const auto& row : table) {
    const cd cs = FresnelIntegrals(row[0]);
    EXPECT_NEAR(cs.real(), row[1], 2e-14) << row[0];
    EXPECT_NEAR(cs.imag(), row[2], 2e-14) << row[0];
    EXPECT_LT(std::abs(FresnelIntegrals(-row[0]) + cs), 1e-15);  // odd
  }
  EXPECT_EQ(FresnelIntegrals(0.0), cd(0.0, 0.0));
}

TEST(UtdTest, TransitionFunctionValuesAndLimits) {
  // F(x) = 2 j sqrt(x) e^{jx} Int_sqrt(x)^inf e^{-j t^2} dt, 16-digit mpmath values.
  const double table[][3] = {{0.01, 0.1242051857737637, 0.1065789737918828},
                             {0.1, 0.368103567800482, 0.234452962292473},
                             {1.0, 0.8095254817474088, 0.2321993900552646},
                             {3.0, 0.9472422587410706, 0.1325782618306265},
                             {10.0, 0.9930411270116263, 0.04835149556165435}};
  for (const auto& row : table) {
    const cd f = UtdTransitionFunction(row[0]);
    EXPECT_NEAR(f.real(), row[1], 1e-13) << row[0];
    EXPECT_NEAR(f.imag(), row[2], 1e-13) << row[0];
  }
  // Large x: F ~ 1 + j/(2x) - 3/(4x^2) (Kouyoumjian & Pathak 1974, eq. 27), error O(x^-3).
  for (double x : {50.0, 200.0, 1e4}) {
    const cd f = UtdTransitionFunction(x);
    EXPECT_LT(std::abs(f - cd(1.0 - 0.75 / (x * x), 0.5 / x)), 2.0 / (x * x * x)) << x;
  }
  // Small x: F ~ [sqrt(pi x) - 2 x e^{j pi/4} - (2/3) x^2 e^{-j pi/4}] e^{j(pi/4 + x)} (eq. 26).
  for (double x : {1e-3, 1e-5}) {
    const cd e4 = std::polar(1.0, 0.25 * kPi);
    const cd approx =
        (std::sqrt(kPi * x) - 2.0 * x * e4 - (2.0 / 3.0) * x * x * std::conj(e4)) *
        std::polar(1.0, 0.25 * kPi + x);
    EXPECT_LT(std::abs(UtdTransitionFunction(x) - approx), 3.0 * std::pow(x, 2.5)) << x;
  }
  EXPECT_EQ(UtdTransitionFunction(0.0), cd(0.0, 0.0));
}

// Sommerfeld's exact half-plane solution (plane wave from phi', 2-D, exp(+j omega t)):
// u = U(phi - phi') -+ U(phi + phi'), U(psi) = exp(j k rho cos psi) G(sqrt(2 k rho) cos(psi/2)),
// G(a) = 1/2 + exp(j pi/4)/sqrt(2) (C(x) - j S(x)), x = a sqrt(2/pi) (Bowman, Senior &
// Uslenghi 1969, "Electromagnetic and acoustic scattering by simple shapes", ch. 8), minus the
// geometric-optics field: the exact diffracted field at the receiver.
cd ExactHalfPlaneDiffracted(double phi, double phi_inc, double k, double rho, bool soft) {
  cd total{0.0, 0.0};
  const double image_sign = soft ? -1.0 : 1.0;
  for (int term = 0; term < 2; ++term) {
    const double psi = term == 0 ? phi - phi_inc : phi + phi_inc;
    const double sign = term == 0 ? 1.0 : image_sign;
    const double a = std::sqrt(2.0 * k * rho) * std::cos(0.5 * psi);
    const cd cs = FresnelIntegrals(a * std::sqrt(2.0 / kPi));
    const cd g = 0.5 + std::polar(1.0, 0.25 * kPi) / std::sqrt(2.0) * std::conj(cs);
    const double go = a > 0.0 ? 1.0 : 0.0;
    total += sign * std::polar(1.0, k * rho * std::cos(psi)) * (g - go);
  }
  return total;
}

TEST(UtdTest, HalfPlaneEqualsSommerfeldExactSolution) {
  const double k = 2.0 * kPi / kLambdaL1_m;
  const double phi_inc = 60.0 * kDegToRad;
  double worst = 0.0;
  for (double rho_lambda : {2.0, 10.0, 100.0}) {
    const double rho = rho_lambda * kLambdaL1_m;
    for (double deg = 5.0; deg < 360.0; deg += 7.3) {
      for (bool soft : {true, false}) {
        UtdGeometry g;
        g.phi_rad = deg * kDegToRad;
        g.phi_incident_rad = phi_inc;
        g.wedge_n = 2.0;
        g.distance_parameter_m = rho;
        const UtdCoefficients d = UtdWedgeCoefficients(g, k);
        const cd utd = (soft ? d.soft : d.hard) * std::polar(1.0, -k * rho) / std::sqrt(rho);
        const cd exact = ExactHalfPlaneDiffracted(g.phi_rad, phi_inc, k, rho, soft);
        const double rel = std::abs(utd - exact) / std::abs(exact);
        worst = std::max(worst, rel);
      }
    }
  }
  std::printf("UTD half-plane vs Sommerfeld exact: worst relative difference %.2e\n", worst);
  // The UTD is exact for a half-plane lit by a plane wave; a few % would already be good.
  EXPECT_LT(worst, 1e-9);
}

cd DiffractedRatio(double phi, double phi_inc, double n, double s, double beta0, bool soft) {
  const double k = 2.0 * kPi / kLambdaL1_m;
  UtdGeometry g;
  g.phi_rad = phi;
  g.phi_incident_rad = phi_inc;
  g.wedge_n = n;
  g.beta0_rad = beta0;
  g.distance_parameter_m = s * std::sin(beta0) * std::sin(beta0);
  const UtdCoefficients d = UtdWedgeCoefficients(g, k);
  return (soft ? d.soft : d.hard) / std::sqrt(s);
}

TEST(UtdTest, ShadowBoundaryJumpCompensatesTheIncidentField) {
  // Across phi = pi + phi' the incident (GO) field of amplitude 1 disappears; the diffracted
  // field jumps by +1, so GO + diffraction is continuous (Kouyoumjian & Pathak 1974).
  for (double n : {1.5, 2.0}) {
    for (double beta0_deg : {90.0, 60.0}) {
      for (bool soft : {true, false}) {
        const double phi_inc = 50.0 * kDegToRad;
        const double isb = kPi + phi_inc;
        const double beta0 = beta0_deg * kDegToRad;
        const cd lit = DiffractedRatio(isb - 1e-8, phi_inc, n, 20.0, beta0, soft);
        const cd shadow = DiffractedRatio(isb + 1e-8, phi_inc, n, 20.0, beta0, soft);
        EXPECT_LT(std::abs((shadow - lit) - 1.0), 1e-6) << n << " " << beta0_deg << " " << soft;
        // Across the 0-face reflection boundary phi = pi - phi' the reflected GO field (-1 soft,
        // +1 hard on a perfect conductor) disappears and the diffraction makes up for it.
        const double rsb = kPi - phi_inc;
        const cd refl_side = DiffractedRatio(rsb - 1e-8, phi_inc, n, 20.0, beta0, soft);
        const cd other = DiffractedRatio(rsb + 1e-8, phi_inc, n, 20.0, beta0, soft);
        EXPECT_LT(std::abs((other - refl_side) - (soft ? -1.0 : 1.0)), 1e-6);
      }
    }
  }
}

TEST(UtdTest, DiffractedFieldIsMinusHalfAtTheShadowBoundary) {
  // Far from the edge (k L large) the other three terms vanish and the lit-side value is -1/2.
  const double phi_inc = 50.0 * kDegToRad;
  const double s = 1e4 * kLambdaL1_m;
  for (double n : {1.5, 2.0}) {
    const cd lit = DiffractedRatio(kPi + phi_inc - 1e-12, phi_inc, n, s, 0.5 * kPi, true);
    std::printf("UTD n = %.1f at the shadow boundary, s = 1e4 lambda: %.4f %+.4fj\n", n, lit.real(),
                lit.imag());
    EXPECT_LT(std::abs(lit + 0.5), 0.01) << n;
    // Exactly on the boundary the lit-side limit is taken.
    const cd on = DiffractedRatio(kPi + phi_inc, phi_inc, n, s, 0.5 * kPi, true);
    EXPECT_LT(std::abs(on - lit), 1e-6);
  }
}

TEST(UtdTest, Reciprocity) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.01, 0.99);
  const double k = 2.0 * kPi / kLambdaL1_m;
  for (int i = 0; i < 500; ++i) {
    UtdGeometry g;
    g.wedge_n = i % 2 ? 1.5 : 2.0;
    g.phi_rad = u(rng) * g.wedge_n * kPi;
    g.phi_incident_rad = u(rng) * g.wedge_n * kPi;
    g.beta0_rad = 0.3 + 2.5 * u(rng);
    g.distance_parameter_m = 1.0 + 50.0 * u(rng);
    UtdGeometry swapped = g;
    std::swap(swapped.phi_rad, swapped.phi_incident_rad);
    const UtdCoefficients a = UtdWedgeCoefficients(g, k);
    const UtdCoefficients b = UtdWedgeCoefficients(swapped, k);
    EXPECT_LT(std::abs(a.soft - b.soft), 1e-12 * (1.0 + std::abs(a.soft)));
    EXPECT_LT(std::abs(a.hard - b.hard), 1e-12 * (1.0 + std::abs(a.hard)));
  }
}

TEST(UtdTest, LuebbersWithPerfectFacesIsThePerfectConductor) {
  UtdGeometry g;
  g.phi_rad = 200.0 * kDegToRad;
  g.phi_incident_rad = 40.0 * kDegToRad;
  g.distance_parameter_m = 15.0;
  const double k = 2.0 * kPi / kLambdaL1_m;
  const FresnelCoefficients pec{-1.0, 1.0};
  const UtdCoefficients a = UtdWedgeCoefficients(g, k);
  const UtdCoefficients b = UtdWedgeCoefficients(g, k, pec, pec);
  EXPECT_EQ(a.soft, b.soft);
  EXPECT_EQ(a.hard, b.hard);
}

// Issue 16: facade roughness (materials.h, RoughnessFactor).
TEST(RoughnessTest, RayleighFactorClosedForm) {
  const double lambda = gnss::kSpeedOfLight_mps / gnss::kGpsL1_hz;
  EXPECT_EQ(RoughnessFactor(0.0, 1.0, gnss::kGpsL1_hz), 1.0);
  EXPECT_EQ(RoughnessFactor(0.05, 0.0, gnss::kGpsL1_hz), 1.0);  // grazing
  for (const double sigma : {0.01, 0.02, 0.05}) {
    for (const double c : {1.0, 0.5, 0.1}) {
      const double g = 2.0 * kPi / lambda * sigma * c;  // k sigma cos(theta)
      EXPECT_NEAR(RoughnessFactor(sigma, c, gnss::kGpsL1_hz), std::exp(-2.0 * g * g), 1e-15);
    }
  }
  EXPECT_NEAR(RoughnessFactor(0.02, 1.0, gnss::kGpsL1_hz), 0.42, 0.005);  // the header's figure
}

TEST(RoughnessTest, ReflectionsAndTheReflectionBoundaryTermsLoseTheSpecularPart) {
  // A single bounce on concrete at 30 deg from the normal: both circular coefficients scale by
  // the factor; ground stays smooth.
  raytrace::ReflectionPath path;
  path.order = 1;
  const double incidence = 30.0 * kDegToRad;
  const Eigen::Vector3d k_in(-std::cos(incidence), 0.0, -std::sin(incidence));
  path.bounces[0] = MakeBounce({10, 0, 5}, Eigen::Vector3d::UnitX(), k_in, citymodels::Material::kConcrete);
  MaterialOptions rough;
  rough.facade_roughness_m = 0.02;
  const double rho = RoughnessFactor(0.02, std::cos(incidence), gnss::kGpsL1_hz);
  const CircularField smooth_f = ReflectionField(path, gnss::kGpsL1_hz);
  const CircularField rough_f = ReflectionField(path, gnss::kGpsL1_hz, rough);
  EXPECT_LT(std::abs(rough_f.rhcp - rho * smooth_f.rhcp), 1e-15);
  EXPECT_LT(std::abs(rough_f.lhcp - rho * smooth_f.lhcp), 1e-15);
  path.bounces[0].material = citymodels::Material::kGround;
  EXPECT_LT(std::abs(ReflectionField(path, gnss::kGpsL1_hz, rough).lhcp -
                     ReflectionField(path, gnss::kGpsL1_hz).lhcp),
            1e-15);

  // Diffraction: a vanishing roughness takes the face-weighted form with a perfect conductor's
  // faces, which equals the perfect conductor; a rough facade weakens the field by little at
  // the incident shadow boundary (the incident terms) and by the factor's order at the
  // 0-face's reflection boundary, where the field continues the reflection.
  raytrace::DiffractionPath d;
  d.phi_incident_rad = 60.0 * kDegToRad;
  d.beta0_rad = 0.5 * kPi;
  d.wedge_n = 1.5;
  d.distance_m = 150.0;
  DiffractionFieldOptions smooth_options, rough_options, tiny_options;
  rough_options.materials.facade_roughness_m = 0.02;
  tiny_options.materials.facade_roughness_m = 1e-12;
  for (const double phi_deg : {100.0, 119.0, 121.0, 200.0, 239.0, 241.0}) {
    d.phi_rad = phi_deg * kDegToRad;
    const CircularField s = DiffractionField(d, gnss::kGpsL1_hz, smooth_options);
    const CircularField t = DiffractionField(d, gnss::kGpsL1_hz, tiny_options);
    EXPECT_LT(std::abs(s.rhcp - t.rhcp), 1e-12) << phi_deg;
    EXPECT_LT(std::abs(s.lhcp - t.lhcp), 1e-12) << phi_deg;
  }
  const auto magnitude = [&](double phi_deg, const DiffractionFieldOptions& o) {
    d.phi_rad = phi_deg * kDegToRad;
    const CircularField f = DiffractionField(d, gnss::kGpsL1_hz, o);
    return std::hypot(std::abs(f.rhcp), std::abs(f.lhcp));
  };
  // 0-face RSB at pi - phi' = 120 deg, ISB at pi + phi' = 240 deg.
  const double rho0 = RoughnessFactor(0.02, std::sin(d.phi_incident_rad), gnss::kGpsL1_hz);
  EXPECT_NEAR(magnitude(120.5, rough_options) / magnitude(120.5, smooth_options), rho0, 0.1);
  EXPECT_GT(magnitude(240.5, rough_options) / magnitude(240.5, smooth_options), 0.9);
}

TEST(DiffractionFieldTest, CircularCombinationOfThePath) {
  raytrace::DiffractionPath path;
  path.phi_incident_rad = 50.0 * kDegToRad;
  path.phi_rad = 250.0 * kDegToRad;  // 20 deg into the shadow of a 90 deg building edge
  path.beta0_rad = 70.0 * kDegToRad;
  path.wedge_n = 1.5;
  path.distance_m = 25.0;
  path.extra_path_m = 3.0;
  path.arrival_azel = {1.0, 20.0 * kDegToRad};
  const CircularField f = DiffractionField(path, gnss::kGpsL1_hz);
  UtdGeometry g;
  g.phi_rad = path.phi_rad;
  g.phi_incident_rad = path.phi_incident_rad;
  g.beta0_rad = path.beta0_rad;
  g.wedge_n = 1.5;
  g.distance_parameter_m = 25.0 * std::pow(std::sin(path.beta0_rad), 2);
  const UtdCoefficients d = UtdWedgeCoefficients(g, 2.0 * kPi / kLambdaL1_m);
  EXPECT_LT(std::abs(f.rhcp - (d.soft + d.hard) / (2.0 * 5.0)), 1e-15);
  EXPECT_LT(std::abs(f.lhcp - (d.soft - d.hard) / (2.0 * 5.0)), 1e-15);
  std::printf("Diffraction 20 deg into the shadow of a 90 deg edge at 25 m: RHCP %.1f dB, LHCP %.1f dB\n",
              20.0 * std::log10(std::abs(f.rhcp)), 20.0 * std::log10(std::abs(f.lhcp)));
  EXPECT_LT(std::abs(f.rhcp), 0.1);  // well below the direct signal (-20 dB)

  AntennaModel antenna;
  PropagationOptions options;
  const Ray ray = DiffractionRay(path, gnss::kGpsL1_hz, 40.0 * kDegToRad, antenna, options);
  EXPECT_EQ(ray.kind, RayKind::kDiffraction);
  EXPECT_EQ(ray.delay_m, 3.0);
  EXPECT_LT(std::abs(ray.amplitude - AntennaResponse(f, antenna, 20.0 * kDegToRad, 40.0 * kDegToRad)),
            1e-15);

  // At the shadow boundary the diffracted wave is co-polar (the cross-polar part comes from the
  // reflection terms only).
  path.phi_rad = kPi + path.phi_incident_rad - 1e-9;
  path.beta0_rad = 0.5 * kPi;
  path.distance_m = 1e4 * kLambdaL1_m;
  const CircularField b = DiffractionField(path, gnss::kGpsL1_hz);
  EXPECT_LT(std::abs(b.rhcp + 0.5), 0.01);
  EXPECT_LT(std::abs(b.lhcp), 0.01);

  DiffractionFieldOptions luebbers;
  luebbers.model = DiffractionModel::kLuebbersImpedance;
  luebbers.material = citymodels::Material::kConcrete;
  const CircularField l = DiffractionField(path, gnss::kGpsL1_hz, luebbers);
  EXPECT_LT(std::abs(l.rhcp + 0.5), 0.02);  // the incident-boundary term does not depend on faces
  EXPECT_EQ(DiffractionModelFromString("luebbers"), DiffractionModel::kLuebbersImpedance);
}

}  // namespace
}  // namespace canyon::sim
