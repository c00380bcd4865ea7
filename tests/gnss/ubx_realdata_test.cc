// The UBX decoder on the real u-blox logs of ../shared/data/receiver-formats/ubx, with RTKLIB
// 2.4.3's convbin run on the same file in the same test (NOTES.md commands): observations equal
// epoch by epoch, satellite by satellite, signal by signal; every difference named with who is
// right and why; the ephemerides give the same satellite positions as convbin's navigation file;
// the Galileo I/NAV ephemerides convbin does not write position the receiver.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "canyon/gnss/frames.h"
#include "canyon/gnss/receiver_log.h"
#include "canyon/gnss/spp.h"
#include "canyon/gnss/statistics.h"
#include "canyon/gnss/ubx.h"
#include "convbin_peer.h"
#include "shared_datasets.h"
#include "test_paths.h"

namespace canyon::gnss {
namespace {

using testing::CompareObs;
using testing::ReceiverSample;

struct Decoded {
  ReceiverLog log;
  std::vector<Diagnostic> warnings;
  testing::ConvbinRun convbin;
  ObsData convbin_obs;
  NavData convbin_nav;
};

std::optional<Decoded> Prepare(const ReceiverSample& sample, const std::filesystem::path& dir) {
  const std::string input = testing::SampleInput(sample, dir);
  if (input.empty()) return std::nullopt;
  Decoded d;
  auto log = ReadReceiverFile(input);
  EXPECT_TRUE(log.ok()) << sample.stem << ": " << log.errors.front().ToString();
  EXPECT_EQ(log.value.format, ReceiverFormat::kUbx) << sample.stem;
  d.log = std::move(log.value);
  d.warnings = std::move(log.warnings);
  const auto run = testing::RunConvbin("ubx", input, dir, sample.stem);
  if (!run) {
    ADD_FAILURE() << "convbin failed on " << input;
    return std::nullopt;
  }
  d.convbin = *run;
  auto obs = ReadRinexObsFile(run->obs.string());
  EXPECT_TRUE(obs.ok()) << run->obs;
  d.convbin_obs = std::move(obs.value);
  if (run->has_nav) {
    auto nav = ReadRinexNavFile(run->nav.string());
    EXPECT_TRUE(nav.ok()) << run->nav;
    d.convbin_nav = std::move(nav.value);
  }
  return d;
}

// Who is right where canyon and convbin differ, for UBX:
//  - a phase canyon has and convbin not: RTKLIB 2.4.3 drops carrier phases whose cpStdev
//    exceeds 5 (0.020 cycles, its CPSTD_VALID); the ZED-F9P interface description calls the
//    phase valid whenever trkStat's cpValid bit is set and gives cpStdev as its accuracy
//    (0x0F alone meaning "invalid"), so canyon keeps it (ReceiverLog::quality carries the
//    standard deviation for whoever wants a cut);
//  - BeiDou B1C (sigId 5, RINEX C1P/L1P/D1P/S1P): RTKLIB 2.4.3 has no code for it and drops the
//    measurements;
//  - the loss-of-lock bit: both set it on the first phase of a signal; a phase convbin dropped
//    (above) makes the next one "first" for convbin; canyon also flags a lock time that grew by
//    less than the time since the previous epoch (the carrier was re-acquired in between), which
//    RTKLIB misses when the lock time did not decrease.
struct Explained {
  std::size_t phase_above_cpstd = 0, beidou_b1c = 0, other = 0;
  std::size_t lli_convbin_new_phase = 0, lli_canyon_reacquired = 0, lli_convbin_later_start = 0,
              lli_other = 0;
};

Explained Explain(const testing::ObsComparison& c, const ReceiverLog& log,
                  const std::string& name) {
  Explained e;
  const auto quality = testing::QualityIndex(log);
  for (const testing::OneSided& o : c.canyon_only) {
    const auto q = quality.find({o.time.ns(), o.sat, o.code[1], o.code[2]});
    if (o.sat.constellation == Constellation::kBeidou && o.code[1] == '1' &&
        (o.code[2] == 'P' || o.code[2] == 'D')) {
      ++e.beidou_b1c;
    } else if (o.code[0] == 'L' && q != quality.end() &&
               (q->second.phase_std_cycles > 0.020 || q->second.phase_std_cycles < 0.0)) {
      // cpStdev 6..14 (0.024-0.056 cycles) or 15 (the receiver gives no accuracy).
      ++e.phase_above_cpstd;
    } else {
      ++e.other;
      if (e.other <= 5) {
        ADD_FAILURE() << name << ": unexplained value only canyon has: " << o.sat.ToString() << " "
                      << o.code << " at " << o.time.Tow_s();
      }
    }
  }
  std::map<std::tuple<SatId, char, char>, std::vector<std::pair<std::int64_t, double>>> locks;
  for (const SignalQuality& q : log.quality) {
    locks[{q.sat, q.band, q.attribute}].emplace_back(log.obs.epochs[q.epoch].time.ns(),
                                                     q.lock_time_s);
  }
  for (const testing::LliDifference& d : c.lli_differences) {
    if (d.canyon_half != d.convbin_half) {
      ++e.lli_other;
      ADD_FAILURE() << name << ": half-cycle bits differ at " << d.sat.ToString() << " " << d.code;
      continue;
    }
    if (d.convbin_slip && !d.canyon_slip && d.canyon.previous_epoch_had_phase &&
        (d.convbin.first_in_log || !d.convbin.previous_epoch_had_phase)) {
      ++(d.convbin.first_in_log && !d.canyon.first_in_log ? e.lli_convbin_later_start
                                                          : e.lli_convbin_new_phase);
      continue;
    }
    if (d.canyon_slip && !d.convbin_slip) {
      // The lock time at this epoch and the previous one of the signal.
      const auto& series = locks[{d.sat, d.code[1], d.code[2]}];
      const auto it = std::find_if(series.begin(), series.end(),
                                   [&](const auto& p) { return p.first == d.time.ns(); });
      if (it != series.end() && it != series.begin()) {
        const auto prev = std::prev(it);
        const double elapsed_s = static_cast<double>(it->first - prev->first) * 1e-9;
        if (it->second + 1e-3 < std::min(prev->second + elapsed_s, 64.5)) {
          ++e.lli_canyon_reacquired;
          continue;
        }
      }
    }
    ++e.lli_other;
    if (e.lli_other <= 5) {
      ADD_FAILURE() << name << ": unexplained LLI difference at " << d.sat.ToString() << " "
                    << d.code << " t " << d.time.Tow_s() << ": canyon " << int(d.canyon.lli)
                    << " convbin " << int(d.convbin.lli);
    }
  }
  return e;
}

TEST(UbxRealData, ObservationsEqualConvbinSignalBySignal) {
  if (!testing::ConvbinAvailable()) GTEST_SKIP() << "convbin not installed (apt-get install rtklib)";
  std::printf("%-34s %6s %6s %5s %9s %9s %9s %7s %5s %5s  %s\n", "file", "epochs", "common",
              "sats", "max dC m", "max dL cy", "max dD Hz", "max dS", "LLI", "diff", "only canyon");
  for (const ReceiverSample& sample : testing::UbxSamples()) {
    SCOPED_TRACE(sample.stem);
    if (!testing::SharedDataPresent(sample.rel)) {
      GTEST_SKIP() << "real data not found: " << testing::SharedDataPath(sample.rel);
    }
    const auto dir = testing::MakeTempDir("ubx-" + sample.stem);
    const auto d = Prepare(sample, dir);
    ASSERT_TRUE(d);
    const auto c = CompareObs(d->log.obs, d->convbin_obs);
    std::printf("%-34s %6zu %6zu %5zu %9.4f %9.4f %9.4f %7.3f %5zu %5zu  %zu\n",
                sample.stem.c_str(), c.canyon_epochs, c.common_epochs, c.canyon_sats.size(),
                c.max_abs_diff.count('C') ? c.max_abs_diff.at('C') : 0.0,
                c.max_abs_diff.count('L') ? c.max_abs_diff.at('L') : 0.0,
                c.max_abs_diff.count('D') ? c.max_abs_diff.at('D') : 0.0,
                c.max_abs_diff.count('S') ? c.max_abs_diff.at('S') : 0.0, c.lli_compared,
                c.lli_differences.size(), c.canyon_only.size());
    std::printf("%s", c.Summary(sample.stem).c_str());
    // Every epoch of convbin is canyon's, and every value equal to the last digit of F14.3.
    EXPECT_TRUE(c.convbin_only_epochs.empty());
    EXPECT_TRUE(c.over_tolerance.empty())
        << c.over_tolerance.size() << " values differ, first "
        << (c.over_tolerance.empty() ? "" : c.over_tolerance[0].sat.ToString() + " " +
                                                c.over_tolerance[0].code);
    EXPECT_TRUE(c.convbin_only.empty()) << c.convbin_only.size() << " values only convbin has";
    if (sample.stem == "ubx_20080526") {
      // convbin starts at the sixth RXM-RAW (05:59:29.999, the epoch before the first GPS
      // subframe); the first five are whole measurements (mesQI 7, the receiver's own LLI 0):
      // canyon keeps them.
      EXPECT_EQ(c.canyon_only_epochs.size(), 5u);
    } else {
      EXPECT_TRUE(c.canyon_only_epochs.empty());
    }
    const Explained e = Explain(c, d->log, sample.stem);
    std::printf("  explained: %zu phases with cpStdev > 5, %zu BeiDou B1C values; LLI: %zu where "
                "convbin's phase follows one it dropped, %zu re-acquisitions canyon flags, %zu "
                "first phases of convbin that are not canyon's first\n",
                e.phase_above_cpstd, e.beidou_b1c, e.lli_convbin_new_phase,
                e.lli_canyon_reacquired, e.lli_convbin_later_start);
    EXPECT_EQ(e.other, 0u);
    EXPECT_EQ(e.lli_other, 0u);
    if (sample.stem == "F9T-L2-5min") {
      EXPECT_EQ(e.beidou_b1c, 4u * 2533u - 224u);  // NOTES.md: 2533 B1C measurements
    }
  }
}

TEST(UbxRealData, EphemeridesGiveConvbinsSatellitePositions) {
  if (!testing::ConvbinAvailable()) GTEST_SKIP() << "convbin not installed (apt-get install rtklib)";
  for (const ReceiverSample& sample : testing::UbxSamples()) {
    SCOPED_TRACE(sample.stem);
    if (!testing::SharedDataPresent(sample.rel)) GTEST_SKIP() << "real data not found";
    const auto dir = testing::MakeTempDir("ubx-nav-" + sample.stem);
    const auto d = Prepare(sample, dir);
    ASSERT_TRUE(d);
    if (!d->convbin.has_nav) {
      EXPECT_EQ(d->log.nav.NumEphemerides(), 0u) << "no subframes, no ephemerides";
      continue;
    }
    const auto n = testing::CompareNav(d->log.nav, d->convbin_nav);
    std::size_t galileo = 0;
    for (const auto& [sat, list] : d->log.nav.kepler) {
      if (sat.constellation == Constellation::kGalileo) galileo += list.size();
    }
    std::printf("%s: convbin %zu ephemerides, canyon %zu (%zu Galileo I/NAV convbin does not "
                "write); %zu matched, largest position difference %.2e m, clock %.2e m over %zu "
                "evaluations\n",
                sample.stem.c_str(), n.convbin_records, d->log.nav.NumEphemerides(), galileo,
                n.matched, n.max_position_diff_m, n.max_clock_diff_m, n.evaluations);
    EXPECT_EQ(n.matched, n.convbin_records);
    EXPECT_TRUE(n.unmatched.empty()) << n.unmatched.front();
    EXPECT_LT(n.max_position_diff_m, 0.01);  // RINEX's 12-digit mantissas: below a millimetre
    EXPECT_LT(n.max_clock_diff_m, 0.01);
  }
}

// The Galileo ephemerides of SFRBX (which convbin does not write) checked by what they do: a
// Galileo-only fix of the cold-start log lands on the receiver's own NAV-PVT position.
TEST(UbxRealData, GalileoInavEphemeridesPositionTheReceiver) {
  const ReceiverSample& sample = testing::UbxSamples()[3];
  ASSERT_EQ(sample.stem, "16dBatt_no_interference_coldstart");
  CANYON_REQUIRE_SHARED_DATA(sample.rel);
  const auto dir = testing::MakeTempDir("ubx-galileo");
  auto log = ReadReceiverFile(testing::SampleInput(sample, dir));
  ASSERT_TRUE(log.ok());
  std::size_t galileo = 0;
  for (const auto& [sat, list] : log.value.nav.kepler) {
    if (sat.constellation == Constellation::kGalileo) galileo += list.size();
  }
  ASSERT_GE(galileo, 10u);
  // The receiver's own fix, averaged over its 3D fixes (a static antenna).
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int n = 0;
  for (const ReceiverFix& f : log.value.fixes) {
    if (f.valid && f.fix_type == 3) {
      mean += f.pos_ecef;
      ++n;
    }
  }
  ASSERT_GT(n, 100);
  mean /= n;
  const LocalEnuFrame frame = LocalEnuFrame::AtEcef(mean);
  for (const char* systems : {"E", "G"}) {
    SppOptions o;
    o.systems = *ParseConstellationSet(systems);
    const auto sols = SolveObservations(SppSolver(o), log.value.obs, log.value.nav,
                                        SignalPreferences::SingleFrequencyDefaults());
    std::vector<double> errors;
    for (const auto& s : sols) {
      if (!HasPosition(s.status)) continue;
      const Eigen::Vector3d e = frame.EnuFromEcef(s.rx_pos_ecef);
      errors.push_back(std::hypot(e.x(), e.y()));
    }
    ASSERT_GT(errors.size(), 100u) << systems;
    const double median = Median(errors);
    std::printf("cold start, %s only with canyon's ephemerides: %zu of %zu epochs solved, "
                "horizontal median %.2f m from the receiver's mean NAV-PVT fix\n",
                systems, errors.size(), sols.size(), median);
    EXPECT_LT(median, 5.0) << systems;
  }
}

TEST(UbxRealData, FixesAndHeaderFromTheLog) {
  const ReceiverSample& sample = testing::UbxSamples()[2];
  ASSERT_EQ(sample.stem, "F9T-L2-5min");
  CANYON_REQUIRE_SHARED_DATA(sample.rel);
  const auto log = ReadReceiverFile(testing::SharedDataPath(sample.rel));
  ASSERT_TRUE(log.ok());
  // NOTES.md: 644 bytes of gpsd JSON before the first frame, then UBX only; 299 NAV-PVT with a
  // 3D fix at about 44.07 N, 121.31 W, 1110 m.
  EXPECT_EQ(log.value.stats.other_protocol_bytes, 644u);
  EXPECT_EQ(log.value.stats.skipped_bytes, 0u);
  EXPECT_TRUE(log.warnings.empty());
  ASSERT_EQ(log.value.fixes.size(), 299u);
  for (const ReceiverFix& f : log.value.fixes) {
    EXPECT_TRUE(f.valid);
    EXPECT_EQ(f.fix_type, 3);
    EXPECT_NEAR(f.lat_deg, 44.07, 0.01);
    EXPECT_NEAR(f.lon_deg, -121.31, 0.01);
  }
  EXPECT_EQ(log.value.stats.messages.at("RXM-RAWX"), 299u);
  ASSERT_TRUE(log.value.obs.header.approx_pos_ecef);
}

}  // namespace
}  // namespace canyon::gnss
