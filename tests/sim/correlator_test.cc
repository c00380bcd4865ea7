// The DLL over a composite correlation function against closed forms derived in
// docs/simulator.md ("Combining paths: C/N0 and multipath"): one reflection of relative
// amplitude a and phase phi at delay delta (chips), early-late spacing d, infinite bandwidth.
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"
#include "canyon/sim/correlator.h"

namespace canyon::sim {
namespace {

using cd = std::complex<double>;
using gnss::kPi;

// A reflection whose carrier phasor at the receiver is a e^{j phi}: the amplitude compensates
// the phase of the extra path, exp(-j 2 pi delay / lambda).
Ray Reflection(const SignalSpec& s, double a, double phi, double delay_chips) {
  const double delay_m = delay_chips * s.chip_length_m;
  return Ray{RayKind::kReflection, delay_m,
             std::polar(a, phi + 2.0 * kPi * std::fmod(delay_m, s.wavelength_m()) / s.wavelength_m())};
}

double ErrorChips(const std::vector<Ray>& rays, const SignalSpec& s, const CorrelatorOptions& o) {
  const CombinedSignal c = CombineRays(rays, s, o);
  EXPECT_EQ(c.status, CorrelationStatus::kTracked);
  return c.code_error_m / s.chip_length_m;
}

CorrelatorOptions Options(DllDiscriminator disc, double d) {
  CorrelatorOptions o;
  o.discriminator = disc;
  o.early_late_spacing_chips = d;
  o.boc11_early_late_spacing_chips = std::min(d, 0.5);
  o.combination = RayCombination::kCoherentAll;
  return o;
}

// Coherent EML with the carrier on the composite prompt: Re{(E - L) conj(P)} = 0 in the region
// |x| < d/2, 0 <= delta - x < d/2, i.e. Re{[x (1 + c) - c delta] conj[(1 - |x|) + c (1 - delta +
// x)]} = 0 with c = a e^{j phi}, k = a cos(phi):
//   x >= 0: (a^2 - 1) x^2 + (1 + 2k + a^2 (1 - 2 delta)) x - delta (k + a^2 (1 - delta)) = 0
//   x < 0:  (1 + 2k + a^2) x^2 + (1 + 2k - 2k delta + a^2 (1 - 2 delta)) x - delta (k + a^2 (1 -
//   delta)) = 0.
double CoherentClosedForm(double a, double phi, double delta) {
  const double k = a * std::cos(phi);
  const double c0 = -delta * (k + a * a * (1.0 - delta));
  double best = NAN;
  for (int branch = 0; branch < 2; ++branch) {
    const double qa = branch == 0 ? a * a - 1.0 : 1.0 + 2.0 * k + a * a;
    const double qb = branch == 0 ? 1.0 + 2.0 * k + a * a * (1.0 - 2.0 * delta)
                                  : 1.0 + 2.0 * k - 2.0 * k * delta + a * a * (1.0 - 2.0 * delta);
    const double disc = qb * qb - 4.0 * qa * c0;
    if (disc < 0.0) continue;
    for (double sign : {-1.0, 1.0}) {
      const double x = (-qb + sign * std::sqrt(disc)) / (2.0 * qa);
      if ((branch == 0) != (x >= 0.0)) continue;
      // Not where the prompt itself vanishes (phi = pi, a (1 - delta + x) = 1 - |x|): the
      // product is zero there without a DLL lock point.
      const std::complex<double> c = std::polar(a, phi);
      if (std::abs((1.0 - std::abs(x)) + c * (1.0 - delta + x)) < 1e-9) continue;
      if (std::isnan(best) || std::abs(x) < std::abs(best)) best = x;
    }
  }
  return best;
}

TEST(CorrelatorTest, SingleLosRayHasNoError) {
  const SignalSpec s = GpsL1CaSignal();
  for (DllDiscriminator disc : {DllDiscriminator::kCoherent, DllDiscriminator::kCoherentDirectPhase,
                                DllDiscriminator::kNonCoherentPower}) {
    const std::vector<Ray> rays = {Ray{}};
    const CombinedSignal c = CombineRays(rays, s, Options(disc, 1.0));
    EXPECT_EQ(c.status, CorrelationStatus::kTracked);
    EXPECT_TRUE(c.direct);
    EXPECT_EQ(c.code_error_m, 0.0);
    EXPECT_EQ(c.carrier_error_m, 0.0);
    EXPECT_EQ(c.cn0_gain_db, 0.0);
    EXPECT_EQ(c.prompt_gain_db, 0.0);
  }
}

TEST(CorrelatorTest, SmallDelayClosedForms) {
  const SignalSpec s = GpsL1CaSignal();
  int n = 0;
  for (double d : {1.0, 0.5, 0.1}) {
    for (double a : {0.2, 0.5, 0.8}) {
      // delta - x < d/2 holds for delta < d (1 - a) / 2; take 80 % of it.
      const double delta = 0.4 * d * (1.0 - a);
      for (double phi_deg = 0.0; phi_deg < 360.0; phi_deg += 15.0) {
        const double phi = phi_deg * gnss::kDegToRad;
        const std::vector<Ray> rays = {Ray{}, Reflection(s, a, phi, delta)};
        const double k = a * std::cos(phi);
        // Carrier on the direct ray: D = 2x + 2k (x - delta) (the classic envelope).
        EXPECT_NEAR(ErrorChips(rays, s, Options(DllDiscriminator::kCoherentDirectPhase, d)),
                    a * delta * std::cos(phi) / (1.0 + k), 1e-9)
            << d << " " << a << " " << phi_deg;
        // Non-coherent power: x (1 + a^2 + 2k) = delta (a^2 + k).
        EXPECT_NEAR(ErrorChips(rays, s, Options(DllDiscriminator::kNonCoherentPower, d)),
                    delta * (a * a + k) / (1.0 + a * a + 2.0 * k), 1e-9)
            << d << " " << a << " " << phi_deg;
        EXPECT_NEAR(ErrorChips(rays, s, Options(DllDiscriminator::kCoherent, d)),
                    CoherentClosedForm(a, phi, delta), 1e-9)
            << d << " " << a << " " << phi_deg;
        ++n;
      }
    }
  }
  EXPECT_EQ(n, 9 * 24);
  // In phase and in anti-phase every discriminator gives a delta / (1 +- a).
  const double a = 0.5, delta = 0.1;
  for (DllDiscriminator disc : {DllDiscriminator::kCoherent, DllDiscriminator::kCoherentDirectPhase,
                                DllDiscriminator::kNonCoherentPower}) {
    EXPECT_NEAR(ErrorChips({Ray{}, Reflection(s, a, 0.0, delta)}, s, Options(disc, 1.0)),
                a * delta / (1.0 + a), 1e-9);
    EXPECT_NEAR(ErrorChips({Ray{}, Reflection(s, a, kPi, delta)}, s, Options(disc, 1.0)),
                -a * delta / (1.0 - a), 1e-9);
  }
}

TEST(CorrelatorTest, EnvelopePlateauAndTail) {
  // In phase (phi = 0) the envelope of the coherent DLL rises as a delta / (1 + a), stays at
  // a d / 2 for d (1 + a) / 2 < delta < 1 - d/2 + a d/2, then falls as a (1 + d/2 - delta) /
  // (2 - a) to 0 at delta = 1 + d/2; in anti-phase -a d/2 and -a (1 + d/2 - delta) / (2 + a).
  const SignalSpec s = GpsL1CaSignal();
  const double a = 0.5;
  for (double d : {1.0, 0.5, 0.2}) {
    for (DllDiscriminator disc :
         {DllDiscriminator::kCoherentDirectPhase, DllDiscriminator::kNonCoherentPower}) {
      const CorrelatorOptions o = Options(disc, d);
      // The plateau exists for d < 1 only (at d = 1 its ends meet at delta = (1 + a) / 2).
      for (double delta : {d * (1.0 + a) / 2.0 + 0.01, 0.5 * (d * (1.0 + a) / 2.0 + 1.0 - d / 2.0)}) {
        if (d == 1.0) continue;
        EXPECT_NEAR(ErrorChips({Ray{}, Reflection(s, a, 0.0, delta)}, s, o), a * d / 2.0, 1e-9)
            << d << " " << delta;
        EXPECT_NEAR(ErrorChips({Ray{}, Reflection(s, a, kPi, delta)}, s, o), -a * d / 2.0, 1e-9)
            << d << " " << delta;
      }
      for (double delta : {1.0 + 0.1 * d, 1.0 + 0.4 * d}) {
        EXPECT_NEAR(ErrorChips({Ray{}, Reflection(s, a, 0.0, delta)}, s, o),
                    a * (1.0 + d / 2.0 - delta) / (2.0 - a), 1e-9)
            << d << " " << delta;
        EXPECT_NEAR(ErrorChips({Ray{}, Reflection(s, a, kPi, delta)}, s, o),
                    -a * (1.0 + d / 2.0 - delta) / (2.0 + a), 1e-9)
            << d << " " << delta;
      }
      // No code multipath once the reflection's triangle misses both correlators.
      EXPECT_EQ(ErrorChips({Ray{}, Reflection(s, a, 0.0, 1.0 + d / 2.0 + 1e-6)}, s, o), 0.0);
      EXPECT_EQ(ErrorChips({Ray{}, Reflection(s, 0.9, 1.0, 1.0 + d / 2.0 + 0.3)}, s, o), 0.0);
      EXPECT_GT(ErrorChips({Ray{}, Reflection(s, a, 0.0, 1.0 + d / 2.0 - 1e-3)}, s, o), 0.0);
    }
  }
}

TEST(CorrelatorTest, ErrorNeverExceedsTheBound) {
  // |x| <= (d/2) a / (1 - a) for one reflection, whatever its delay and phase.
  const SignalSpec s = GpsL1CaSignal();
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst_ratio = 0.0;
  for (int i = 0; i < 3000; ++i) {
    const double d = i % 3 == 0 ? 1.0 : (i % 3 == 1 ? 0.5 : 0.1);
    const double a = 0.95 * u(rng);
    const double delta = 2.0 * u(rng);
    const double phi = 2.0 * kPi * u(rng);
    const DllDiscriminator disc = static_cast<DllDiscriminator>(i % 3);
    const double x = ErrorChips({Ray{}, Reflection(s, a, phi, delta)}, s, Options(disc, d));
    const double bound = 0.5 * d * a / (1.0 - a);
    ASSERT_LE(std::abs(x), bound + 1e-9) << d << " " << a << " " << delta << " " << phi;
    if (bound > 0.0) worst_ratio = std::max(worst_ratio, std::abs(x) / bound);
  }
  std::printf("single reflection: max |error| / ((d/2) a/(1-a)) = %.3f over 3000 cases\n", worst_ratio);
}

TEST(CorrelatorTest, NlosOnlySingleRayErrorIsItsDelay) {
  // (Galileo's BOC(1,1) with its own narrow spacing, CorrelatorOptions::SpacingFor.)
  for (const SignalSpec& s : {GpsL1CaSignal(), BeidouB1ISignal(), GlonassG1Signal(-7), GalileoE1Signal()}) {
    for (DllDiscriminator disc : {DllDiscriminator::kCoherent, DllDiscriminator::kCoherentDirectPhase,
                                  DllDiscriminator::kNonCoherentPower}) {
      const cd a = std::polar(0.3, 2.0);
      const std::vector<Ray> rays = {Ray{RayKind::kReflection, 73.4, a}};
      const CombinedSignal c = CombineRays(rays, s, Options(disc, 1.0));
      EXPECT_FALSE(c.direct);
      EXPECT_NEAR(c.code_error_m, 73.4, 1e-6) << s.chip_length_m << " " << ToString(disc);
      EXPECT_NEAR(c.carrier_error_m, 73.4 - s.wavelength_m() * 2.0 / (2.0 * kPi), 1e-9);
      EXPECT_NEAR(c.cn0_gain_db, 20.0 * std::log10(0.3), 1e-12);
      EXPECT_NEAR(c.first_delay_m, 73.4, 0.0);
    }
  }
}

TEST(CorrelatorTest, CarrierPhaseErrorOfOneReflection) {
  // Carrier on the composite at the tracking point: for a reflection inside the correlator
  // triangle, arg P = atan(a L sin phi / (L0 + a L cos phi)) with L0, L the triangle values at x.
  const SignalSpec s = GpsL1CaSignal();
  const double a = 0.4, phi = 1.1, delta = 0.05;
  const CorrelatorOptions o = Options(DllDiscriminator::kNonCoherentPower, 1.0);
  const CombinedSignal c = CombineRays(std::vector<Ray>{Ray{}, Reflection(s, a, phi, delta)}, s, o);
  const double x = c.code_error_m / s.chip_length_m;
  const double l0 = 1.0 - std::abs(x), l1 = 1.0 - std::abs(x - delta);
  const double phase = std::atan2(a * l1 * std::sin(phi), l0 + a * l1 * std::cos(phi));
  EXPECT_NEAR(c.carrier_error_m, -s.wavelength_m() * phase / (2.0 * kPi), 1e-12);
  EXPECT_LT(std::abs(c.carrier_error_m), s.wavelength_m() / 4.0);  // |phase| < 90 deg for a < 1
}

TEST(CorrelatorTest, CombinationModesAndCn0) {
  const SignalSpec s = GpsL1CaSignal();
  const double lambda = s.wavelength_m();
  const std::vector<Ray> rays = {Reflection(s, 0.5, 0.3, 0.2), Ray{}, Reflection(s, 0.4, 2.0, 0.1),
                                 Reflection(s, 0.3, -1.0, 0.3)};
  CorrelatorOptions o;  // coherent shortest 2: direct + the 0.1-chip reflection
  CombinedSignal c = CombineRays(rays, s, o);
  EXPECT_EQ(c.num_rays_used, 2);
  EXPECT_TRUE(c.direct);
  EXPECT_NEAR(c.cn0_gain_db, 20.0 * std::log10(std::abs(1.0 + std::polar(0.4, 2.0))), 1e-9);
  o.combination = RayCombination::kCoherentAll;
  c = CombineRays(rays, s, o);
  EXPECT_EQ(c.num_rays_used, 4);
  cd sum{0.0, 0.0};
  for (const Ray& r : rays) sum += r.amplitude * std::polar(1.0, -2.0 * kPi * r.delay_m / lambda);
  EXPECT_NEAR(c.cn0_gain_db, 20.0 * std::log10(std::abs(sum)), 1e-9);
  o.combination = RayCombination::kPowerSum;
  c = CombineRays(rays, s, o);
  EXPECT_NEAR(c.cn0_gain_db, 10.0 * std::log10(1.0 + 0.25 + 0.16 + 0.09), 1e-12);
  EXPECT_EQ(c.status, CorrelationStatus::kTracked);
  // Power sum, in-phase-free: the expected non-coherent discriminator of direct + one ray:
  // x = delta a^2 / (1 + a^2) for small delays.
  c = CombineRays(std::vector<Ray>{Ray{}, Reflection(s, 0.5, 0.7, 0.1)}, s, o);
  EXPECT_NEAR(c.code_error_m / s.chip_length_m, 0.1 * 0.25 / 1.25, 1e-9);
  EXPECT_EQ(c.carrier_error_m, 0.0);  // the first ray alone

  // A reflection two chips late no longer correlates: the correlators following the acquired
  // (direct) peak do not see it, nor does the prompt-based C/N0; the brief formula's phasor
  // sum over every ray (the model before issue 16) lets it fade the signal.
  const std::vector<Ray> far = {Ray{}, Reflection(s, 0.5, kPi, 2.0)};
  o = CorrelatorOptions{};
  o.follow_acquired_peak = true;
  c = CombineRays(far, s, o);
  EXPECT_NEAR(c.cn0_gain_db, 0.0, 1e-12);
  EXPECT_EQ(c.num_rays_used, 1);
  EXPECT_EQ(c.num_rays_out_of_reach, 1);
  o.follow_acquired_peak = false;
  EXPECT_NEAR(CombineRays(far, s, o).cn0_gain_db, 20.0 * std::log10(0.5), 1e-9);
  o.cn0_from_prompt = true;
  EXPECT_NEAR(CombineRays(far, s, o).cn0_gain_db, 0.0, 1e-12);
}

// Issue 16: the DLL follows the peak it acquired (correlator.h, follow_acquired_peak).
TEST(CorrelatorTest, AWeakEarlyRayDoesNotHoldTheLoopOffTheStrongPeak) {
  // NLOS: a weak diffraction 0.1 chip late and a strong reflection 3 chips late. Acquisition
  // finds the reflection's peak (power 0.36 against 0.04); the diffraction is 2.9 chips away,
  // beyond the reach of 1.5 chips: the single ray's closed form, error = its delay, C/N0 gain
  // 20 log10 0.6.
  const SignalSpec s = GpsL1CaSignal();
  const std::vector<Ray> rays = {Ray{RayKind::kDiffraction, 0.1 * s.chip_length_m, {0.2, 0.0}},
                                 Reflection(s, 0.6, 0.4, 3.0)};
  for (const RayCombination combination :
       {RayCombination::kCoherentAll, RayCombination::kPowerSum}) {
    CorrelatorOptions o = Options(DllDiscriminator::kNonCoherentPower, 1.0);
    o.follow_acquired_peak = true;
    o.combination = combination;
    CombinedSignal c = CombineRays(rays, s, o);
    EXPECT_EQ(c.status, CorrelationStatus::kTracked);
    EXPECT_NEAR(c.code_error_m, 3.0 * s.chip_length_m, 1e-6);
    EXPECT_NEAR(c.acquired_delay_m, 3.0 * s.chip_length_m, 1e-9);
    EXPECT_NEAR(c.cn0_gain_db, 20.0 * std::log10(0.6), 1e-9);
    EXPECT_EQ(c.num_rays_used, 1);
    EXPECT_EQ(c.num_rays_out_of_reach, 1);
    EXPECT_EQ(c.strongest_ray, 1);
    EXPECT_NEAR(c.reach_m, 1.5 * s.chip_length_m, 1e-9);
    // The model before: the root nearest the first ray, on the weak diffraction.
    o.follow_acquired_peak = false;
    c = CombineRays(rays, s, o);
    EXPECT_NEAR(c.code_error_m, 0.1 * s.chip_length_m, 1e-6);
  }
}

TEST(CorrelatorTest, AChainOfRaysIsFollowedOnlyWithinReachOfTheAcquiredPeak) {
  // Six NLOS rays 1.2 chips apart from 0.05 chip, amplitude 0.3 but the third (2.45 chips)
  // 0.4: acquisition takes the third (the rays' triangles do not overlap at their delays); the
  // rays within the reach of 1.5 chips are its two neighbours, of equal amplitude and 1.2 chips
  // either side, so the early-late power is symmetric about it and stable there (d = 1: each
  // neighbour reaches the nearer correlator at 0.7 chip, slope 2 x 0.3 against the own ray's
  // 2 x 0.5): the loop sits on 2.45 chips exactly, with the power of three rays. The model before
  // took the root nearest the first ray, 2.4 chips before the strongest peak.
  for (const SignalSpec& s : {GpsL1CaSignal(), GlonassG1Signal(1), BeidouB1ISignal()}) {
    std::vector<Ray> rays;
    for (int i = 0; i < 6; ++i) {
      rays.push_back(Ray{RayKind::kDiffraction, (0.05 + 1.2 * i) * s.chip_length_m,
                         {i == 2 ? 0.4 : 0.3, 0.0}});
    }
    CorrelatorOptions o = Options(DllDiscriminator::kNonCoherentPower, 1.0);
    o.follow_acquired_peak = true;
    o.combination = RayCombination::kPowerSum;
    CombinedSignal c = CombineRays(rays, s, o);
    EXPECT_EQ(c.status, CorrelationStatus::kTracked);
    EXPECT_NEAR(c.code_error_m / s.chip_length_m, 2.45, 1e-8);
    EXPECT_EQ(c.num_rays_used, 3);
    EXPECT_EQ(c.num_rays_out_of_reach, 3);
    EXPECT_EQ(c.strongest_ray, 2);
    EXPECT_NEAR(c.first_delay_m / s.chip_length_m, 1.25, 1e-12);
    EXPECT_NEAR(c.last_delay_m / s.chip_length_m, 3.65, 1e-12);
    EXPECT_NEAR(c.cn0_gain_db, 10.0 * std::log10(0.09 + 0.16 + 0.09), 1e-9);
    o.follow_acquired_peak = false;
    c = CombineRays(rays, s, o);
    EXPECT_LT(c.code_error_m / s.chip_length_m, 0.5);
    EXPECT_NEAR(c.cn0_gain_db, 10.0 * std::log10(5 * 0.09 + 0.16), 1e-9);
  }
}

TEST(CorrelatorTest, RaysArePrunedByAmplitudeAndCount) {
  const SignalSpec s = GpsL1CaSignal();
  CorrelatorOptions o = Options(DllDiscriminator::kNonCoherentPower, 1.0);
  o.follow_acquired_peak = true;
  o.combination = RayCombination::kPowerSum;
  // A ray 21 dB below the direct one is dropped: no error, the direct ray's C/N0.
  const double weak = std::pow(10.0, -21.0 / 20.0);
  CombinedSignal c = CombineRays(std::vector<Ray>{Ray{}, Reflection(s, weak, 0.0, 0.3)}, s, o);
  EXPECT_EQ(c.num_rays_pruned, 1);
  EXPECT_EQ(c.code_error_m, 0.0);
  EXPECT_EQ(c.cn0_gain_db, 0.0);
  // At 19 dB it stays: the power-sum closed form x = delta a^2 / (1 + a^2).
  const double kept = std::pow(10.0, -19.0 / 20.0);
  c = CombineRays(std::vector<Ray>{Ray{}, Reflection(s, kept, 0.0, 0.3)}, s, o);
  EXPECT_EQ(c.num_rays_pruned, 0);
  EXPECT_NEAR(c.code_error_m / s.chip_length_m, 0.3 * kept * kept / (1.0 + kept * kept), 1e-9);
  // Count: of ten rays, the eight strongest; the two weakest are the ones dropped, whatever
  // their delays.
  std::vector<Ray> rays = {Ray{}};
  for (int i = 1; i < 10; ++i) rays.push_back(Reflection(s, 0.2 + 0.05 * ((i * 7) % 9), 0.0, 0.1 * i));
  o.max_rays = 8;
  c = CombineRays(rays, s, o);
  EXPECT_EQ(c.num_rays_pruned, 2);
  std::vector<Ray> strongest = rays;
  std::sort(strongest.begin() + 1, strongest.end(),
            [](const Ray& a, const Ray& b) { return std::abs(a.amplitude) > std::abs(b.amplitude); });
  strongest.resize(8);
  o.max_rays = 10;
  EXPECT_NEAR(c.code_error_m, CombineRays(strongest, s, o).code_error_m, 1e-9);
  EXPECT_NEAR(c.cn0_gain_db, CombineRays(strongest, s, o).cn0_gain_db, 1e-12);
}

TEST(CorrelatorTest, TrackedErrorStaysWithinTheReachOfTheRaysFollowed) {
  // The invariant of issue 16 on random ray sets (NLOS and LOS, 1-14 rays over up to 8 chips,
  // every combination, discriminator and shape): a tracked code error lies within the reach of
  // the acquired peak, and so between the first ray followed minus the reach and the last plus
  // it; the C/N0 gain is that of the rays followed alone.
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int tracked = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const SignalSpec s = trial % 3 == 0 ? GalileoE1Signal()
                                        : (trial % 3 == 1 ? GlonassG1Signal(-3) : GpsL1CaSignal());
    std::vector<Ray> rays;
    if (trial % 4 == 0) rays.push_back(Ray{});
    const int n = 1 + static_cast<int>(u(rng) * 14);
    for (int i = 0; i < n; ++i) {
      rays.push_back(Reflection(s, 0.05 + 0.9 * u(rng), 2.0 * kPi * u(rng), 8.0 * u(rng)));
    }
    CorrelatorOptions o = Options(static_cast<DllDiscriminator>(trial % 3), 0.1 + 0.9 * u(rng));
    o.combination = static_cast<RayCombination>((trial / 3) % 3);
    o.follow_acquired_peak = true;
    const CombinedSignal c = CombineRays(rays, s, o);
    if (c.status != CorrelationStatus::kTracked) continue;
    ++tracked;
    const double tol = 1e-6;
    EXPECT_LE(std::abs(c.code_error_m - c.acquired_delay_m), c.reach_m + tol) << trial;
    EXPECT_GE(c.code_error_m, c.first_delay_m - c.reach_m - tol) << trial;
    EXPECT_LE(c.code_error_m, c.last_delay_m + c.reach_m + tol) << trial;
    EXPECT_LE(c.num_rays_used, o.max_rays);
    EXPECT_EQ(c.num_rays_used + c.num_rays_pruned + c.num_rays_out_of_reach,
              std::min<int>(static_cast<int>(rays.size()),
                            o.combination == RayCombination::kCoherentShortest ? o.num_shortest
                                                                               : 1 << 20));
  }
  EXPECT_GT(tracked, 2000);
}

TEST(CorrelatorTest, NothingArrives) {
  const SignalSpec s = GpsL1CaSignal();
  CombinedSignal c = CombineRays(std::vector<Ray>{}, s);
  EXPECT_EQ(c.status, CorrelationStatus::kNoSignal);
  EXPECT_EQ(c.cn0_gain_db, -std::numeric_limits<double>::infinity());
  // Two rays cancelling exactly.
  c = CombineRays(std::vector<Ray>{Ray{}, Ray{RayKind::kReflection, 0.0, {-1.0, 0.0}}}, s);
  EXPECT_EQ(c.status, CorrelationStatus::kNoSignal);
  EXPECT_EQ(c.cn0_gain_db, -std::numeric_limits<double>::infinity());
  c = CombineRays(std::vector<Ray>{Ray{RayKind::kDiffraction, 5.0, {0.0, 0.0}}}, s);
  EXPECT_EQ(c.status, CorrelationStatus::kNoSignal);
}

TEST(CorrelatorTest, Boc11SmallDelayClosedForm) {
  // BOC(1,1): slope 3 near the peak, the same envelope a delta cos(phi) / (1 + a cos(phi)) while
  // every correlator stays within |x| < 1/2 of each ray.
  const SignalSpec s = GalileoE1Signal();
  EXPECT_EQ(Autocorrelation(CorrelationShape::kBoc11, 0.0), 1.0);
  EXPECT_EQ(Autocorrelation(CorrelationShape::kBoc11, 1.0 / 3.0 + 1e-17), 0.0 + (1.0 - 3.0 * (1.0 / 3.0 + 1e-17)));
  EXPECT_EQ(Autocorrelation(CorrelationShape::kBoc11, 0.5), -0.5);
  EXPECT_EQ(Autocorrelation(CorrelationShape::kBoc11, -0.75), -0.25);
  const double d = 0.2, a = 0.5, delta = 0.05;
  for (double phi : {0.0, 1.0, 2.5}) {
    EXPECT_NEAR(ErrorChips({Ray{}, Reflection(s, a, phi, delta)}, s,
                           Options(DllDiscriminator::kCoherentDirectPhase, d)),
                a * delta * std::cos(phi) / (1.0 + a * std::cos(phi)), 1e-9);
  }
  EXPECT_NEAR(ErrorChips({Ray{}}, s, Options(DllDiscriminator::kNonCoherentPower, d)), 0.0, 1e-15);
}

TEST(CorrelatorTest, SignalsAndSCurve) {
  EXPECT_NEAR(GpsL1CaSignal().chip_length_m, 293.052, 1e-3);
  EXPECT_NEAR(BeidouB1ISignal().chip_length_m, 146.526, 1e-3);
  EXPECT_NEAR(GlonassG1Signal(0).chip_length_m, 586.678, 1e-3);
  EXPECT_NEAR(GlonassG1Signal(1).carrier_hz, 1602.5625e6, 1e-3);
  EXPECT_EQ(SimulatedSignal(gnss::Constellation::kGalileo).shape, CorrelationShape::kBoc11);
  EXPECT_EQ(SimulatedSignal(gnss::Constellation::kQzss).carrier_hz, gnss::kGpsL1_hz);
  // Single ray, coherent on its phase: D(x) = 2x inside +-d/2.
  const std::vector<cd> phasors = {1.0};
  const std::vector<double> delays = {0.0};
  const CorrelatorOptions o = Options(DllDiscriminator::kCoherentDirectPhase, 1.0);
  for (double x : {-0.4, -0.1, 0.0, 0.2, 0.45}) {
    EXPECT_NEAR(DllDiscriminatorValue(phasors, delays, x, CorrelationShape::kBpsk, o), 2.0 * x, 1e-15);
  }
  CorrelatorOptions bad;
  bad.early_late_spacing_chips = 1.5;
  EXPECT_EQ(bad.Validate(), "CorrelatorOptions::early_late_spacing_chips = 1.5, must be in (0, 1]");
  bad = {};
  bad.num_shortest = 0;
  EXPECT_EQ(bad.Validate(), "CorrelatorOptions::num_shortest = 0, must be >= 1");
  EXPECT_EQ(RayCombinationFromString("power-sum"), RayCombination::kPowerSum);
  EXPECT_EQ(DllDiscriminatorFromString(ToString(DllDiscriminator::kCoherent)),
            DllDiscriminator::kCoherent);
  EXPECT_FALSE(DllDiscriminatorFromString("eml"));
}

}  // namespace
}  // namespace canyon::sim
