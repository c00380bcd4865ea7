// Tests of the RINEX observation reader and writer (gnss/src/rinex_obs_*.cc) on hand-written
// samples of every version read (tests/data/rinex/README.md) and on the malformed corpus in
// tests/data/rinex/bad/.
#include <charconv>
#include <cmath>
#include <filesystem>
#include <ostream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/gnss/rinex_obs.h"
#include "test_paths.h"

namespace canyon::gnss {
namespace {

using canyon::testing::TestDataPath;

constexpr Constellation kG = Constellation::kGps;
constexpr Constellation kR = Constellation::kGlonass;
constexpr Constellation kE = Constellation::kGalileo;
constexpr Constellation kC = Constellation::kBeidou;
constexpr Constellation kJ = Constellation::kQzss;
constexpr Constellation kS = Constellation::kSbas;
constexpr Constellation kI = Constellation::kIrnss;

ObsCode Code(const char* text) { return *ObsCode::Parse(text); }

std::vector<ObsCode> Codes(std::initializer_list<const char*> texts) {
  std::vector<ObsCode> out;
  for (const char* t : texts) out.push_back(Code(t));
  return out;
}

GpsTime Gpst(int y, int mo, int d, int h, int mi, std::int64_t second_ns) {
  return GpsTimeFromCivil(CivilTime{y, mo, d, h, mi, second_ns}, TimeSystem::kGpst);
}

std::string ErrorsText(const std::vector<Diagnostic>& errors) {
  std::string out;
  for (const Diagnostic& d : errors) out += d.ToString() + "\n";
  return out;
}

ObsData ReadSample(const std::string& name) {
  const Parsed<ObsData> parsed = ReadRinexObsFile(TestDataPath("rinex/" + name));
  EXPECT_TRUE(parsed.ok()) << ErrorsText(parsed.errors);
  return parsed.value;
}

// The value of `code` of `sat` in an epoch; fails the test when the satellite is missing.
ObsValue ValueOf(const ObsData& data, const ObsEpoch& epoch, const char* sat, const char* code) {
  const SatId id = *SatId::Parse(sat);
  for (const SatObservation& s : epoch.sats) {
    if (s.sat != id) continue;
    const int index = data.header.IndexOf(id.constellation, Code(code));
    EXPECT_GE(index, 0) << code << " not in the header of " << sat;
    if (index < 0 || index >= static_cast<int>(s.values.size())) return {};
    return s.values[static_cast<std::size_t>(index)];
  }
  ADD_FAILURE() << sat << " not in the epoch at line " << epoch.source_line;
  return {};
}

std::vector<std::string> SatNames(const ObsEpoch& epoch) {
  std::vector<std::string> out;
  for (const SatObservation& s : epoch.sats) out.push_back(s.sat.ToString());
  return out;
}

ObsValue Present(double value, int lli = 0, int ssi = 0) {
  return ObsValue{value, true, static_cast<std::uint8_t>(lli), static_cast<std::uint8_t>(ssi)};
}

// ------------------------------------------------------------------ RINEX 2 -> 3 code mapping

TEST(ObsCodeFromRinex2, GpsFollowsWhatRinex2ReceiversTracked) {
  const std::vector<std::pair<const char*, const char*>> expected = {
      {"C1", "C1C"},
      {"P1", "C1W"},
      {"L1", "L1C"},
      {"D1", "D1C"},
      {"S1", "S1C"},
      {"C2", "C2X"},
      {"P2", "C2W"},
      {"L2", "L2W"},
      {"D2", "D2W"},
      {"S2", "S2W"},
      {"C5", "C5X"},
      {"L5", "L5X"},
      {"D5", "D5X"},
      {"S5", "S5X"},
  };
  for (const auto& [v2, v3] : expected) {
    const auto code = ObsCodeFromRinex2(kG, v2);
    ASSERT_TRUE(code) << v2;
    EXPECT_EQ(code->ToString(), v3) << v2;
  }
  for (const char* none : {"C6", "L7", "C8"}) EXPECT_FALSE(ObsCodeFromRinex2(kG, none)) << none;
}

TEST(ObsCodeFromRinex2, GlonassUsesCaAndP) {
  const std::vector<std::pair<const char*, const char*>> expected = {
      {"C1", "C1C"},
      {"P1", "C1P"},
      {"L1", "L1C"},
      {"D1", "D1C"},
      {"S1", "S1C"},
      {"C2", "C2C"},
      {"P2", "C2P"},
      {"L2", "L2P"},
      {"D2", "D2P"},
      {"S2", "S2P"},
  };
  for (const auto& [v2, v3] : expected) {
    const auto code = ObsCodeFromRinex2(kR, v2);
    ASSERT_TRUE(code) << v2;
    EXPECT_EQ(code->ToString(), v3) << v2;
  }
  for (const char* none : {"C5", "L5", "L7"}) EXPECT_FALSE(ObsCodeFromRinex2(kR, none)) << none;
}

TEST(ObsCodeFromRinex2, OtherSystems) {
  EXPECT_EQ(ObsCodeFromRinex2(kE, "C1")->ToString(), "C1X");
  EXPECT_EQ(ObsCodeFromRinex2(kE, "L1")->ToString(), "L1X");
  EXPECT_EQ(ObsCodeFromRinex2(kE, "C5")->ToString(), "C5X");
  EXPECT_EQ(ObsCodeFromRinex2(kE, "L6")->ToString(), "L6X");
  EXPECT_EQ(ObsCodeFromRinex2(kE, "S7")->ToString(), "S7X");
  EXPECT_EQ(ObsCodeFromRinex2(kE, "D8")->ToString(), "D8X");
  EXPECT_FALSE(ObsCodeFromRinex2(kE, "P1"));
  EXPECT_FALSE(ObsCodeFromRinex2(kE, "C2"));
  EXPECT_EQ(ObsCodeFromRinex2(kS, "C1")->ToString(), "C1C");
  EXPECT_EQ(ObsCodeFromRinex2(kS, "L1")->ToString(), "L1C");
  EXPECT_EQ(ObsCodeFromRinex2(kS, "C5")->ToString(), "C5X");
  EXPECT_FALSE(ObsCodeFromRinex2(kS, "P1"));
  EXPECT_FALSE(ObsCodeFromRinex2(kS, "L2"));
  EXPECT_EQ(ObsCodeFromRinex2(kJ, "C1")->ToString(), "C1C");
  EXPECT_EQ(ObsCodeFromRinex2(kJ, "C2")->ToString(), "C2X");
  EXPECT_EQ(ObsCodeFromRinex2(kJ, "L2")->ToString(), "L2X");
  EXPECT_EQ(ObsCodeFromRinex2(kJ, "L5")->ToString(), "L5X");
  EXPECT_FALSE(ObsCodeFromRinex2(kJ, "P2"));
  EXPECT_EQ(ObsCodeFromRinex2(kC, "C2")->ToString(), "C2I");
  EXPECT_EQ(ObsCodeFromRinex2(kC, "L7")->ToString(), "L7I");
  EXPECT_EQ(ObsCodeFromRinex2(kC, "C6")->ToString(), "C6I");
  EXPECT_FALSE(ObsCodeFromRinex2(kC, "C1"));
  EXPECT_FALSE(ObsCodeFromRinex2(kI, "C5"));
  EXPECT_FALSE(ObsCodeFromRinex2(kG, "X1"));
  EXPECT_FALSE(ObsCodeFromRinex2(kG, "C"));
}

// ------------------------------------------------------------------ RINEX 2.10

TEST(RinexObsRead, V210HeaderAndEvents) {
  const ObsData data = ReadSample("v210_gps_events.99o");
  const ObsHeader& h = data.header;
  EXPECT_DOUBLE_EQ(h.version, 2.10);
  EXPECT_EQ(h.file_system, 'G');
  EXPECT_EQ(h.program, "hand");
  EXPECT_EQ(h.run_by, "canyon tests");
  EXPECT_EQ(h.date, "19990307 120000UTC");
  EXPECT_EQ(h.comments,
            std::vector<std::string>{"RINEX 2.10: events, LLI/SSI, clock offset, 2-digit year 99"});
  EXPECT_EQ(h.marker_name, "TEST");
  EXPECT_EQ(h.marker_number, "12345M001");
  EXPECT_EQ(h.observer, "OBSERVER");
  EXPECT_EQ(h.agency, "AGENCY");
  EXPECT_EQ(h.receiver_number, "RX123");
  EXPECT_EQ(h.receiver_type, "TRIMBLE 4000SSI");
  EXPECT_EQ(h.receiver_version, "7.29");
  EXPECT_EQ(h.antenna_number, "ANT456");
  EXPECT_EQ(h.antenna_type, "TRM22020.00+GP");
  ASSERT_TRUE(h.approx_pos_ecef);
  EXPECT_EQ(*h.approx_pos_ecef, Eigen::Vector3d(4027881.6280, 306998.7260, 4919498.8740));
  EXPECT_EQ(h.antenna_delta_hen_m, Eigen::Vector3d(1.2340, 0.0, 0.0));
  EXPECT_EQ(h.rinex2_types, (std::vector<std::string>{"L1", "C1", "L2", "P2"}));
  // The flag-4 event redefines the types with S1 added: S1C is appended for the later epochs.
  EXPECT_EQ(h.codes[Index(kG)], Codes({"L1C", "C1C", "L2W", "C2W", "S1C"}));
  for (const Constellation c : {kR, kE, kC, kJ, kS, kI}) EXPECT_TRUE(h.codes[Index(c)].empty());
  EXPECT_EQ(h.interval_s, 30.0);
  EXPECT_EQ(h.time_system, TimeSystem::kGpst);
  EXPECT_EQ(h.first_obs, Gpst(1999, 3, 7, 12, 0, 0));  // two-digit 99 is 1999

  ASSERT_EQ(data.epochs.size(), 5u);
  const ObsEpoch& e0 = data.epochs[0];
  EXPECT_EQ(e0.source_line, 17);
  EXPECT_EQ(e0.flag, EpochFlag::kOk);
  EXPECT_EQ(e0.time, Gpst(1999, 3, 7, 12, 0, 0));
  EXPECT_EQ(e0.rx_clock_offset_s, 0.000123456);
  EXPECT_EQ(SatNames(e0), (std::vector<std::string>{"G14", "G18", "G22"}));  // " 22" is GPS
  EXPECT_EQ(ValueOf(data, e0, "G14", "L1C"), Present(110000000.125, 0, 8));
  EXPECT_EQ(ValueOf(data, e0, "G14", "C1C"), Present(20000000.250));
  EXPECT_EQ(ValueOf(data, e0, "G14", "L2W"), Present(85714285.500, 1, 5));
  EXPECT_EQ(ValueOf(data, e0, "G14", "C2W"), Present(20000003.750));
  EXPECT_EQ(ValueOf(data, e0, "G18", "L1C"), Present(120000000.375, 0, 7));
  EXPECT_FALSE(ValueOf(data, e0, "G18", "L2W").present);
  EXPECT_EQ(ValueOf(data, e0, "G22", "L1C"), Present(-1234.567));
  EXPECT_EQ(ValueOf(data, e0, "G22", "L2W"), Present(-961.998, 0, 4));
  EXPECT_FALSE(ValueOf(data, e0, "G22", "S1C").present);  // padded to the grown code list
  EXPECT_EQ(e0.sats[0].values.size(), 5u);

  const ObsEpoch& e1 = data.epochs[1];
  EXPECT_EQ(e1.flag, EpochFlag::kHeaderInfo);
  EXPECT_FALSE(e1.has_time);
  EXPECT_TRUE(e1.sats.empty());
  EXPECT_EQ(
      e1.event_records,
      (std::vector<std::string>{
          "RECEIVER RESTARTED: S1 ADDED                                COMMENT",
          "     5    L1    C1    L2    P2    S1                        # / TYPES OF OBSERV"}));

  const ObsEpoch& e2 = data.epochs[2];
  EXPECT_EQ(e2.time, Gpst(1999, 3, 7, 12, 0, 30 * kNsPerSecond));
  EXPECT_FALSE(e2.rx_clock_offset_s);
  EXPECT_EQ(ValueOf(data, e2, "G14", "S1C"), Present(45.0));
  EXPECT_EQ(ValueOf(data, e2, "G18", "S1C"), Present(38.25));

  const ObsEpoch& e3 = data.epochs[3];
  EXPECT_EQ(e3.flag, EpochFlag::kExternalEvent);
  EXPECT_TRUE(e3.has_time);
  EXPECT_EQ(e3.time, Gpst(1999, 3, 7, 12, 1, 0));
  EXPECT_TRUE(e3.event_records.empty());

  const ObsEpoch& e4 = data.epochs[4];
  EXPECT_EQ(e4.flag, EpochFlag::kCycleSlips);
  EXPECT_FALSE(e4.IsObservation());
  EXPECT_EQ(SatNames(e4), std::vector<std::string>{"G14"});
  EXPECT_EQ(ValueOf(data, e4, "G14", "L1C"), Present(110000100.125, 1, 0));
  EXPECT_EQ(ValueOf(data, e4, "G14", "L2W"), Present(85714360.5, 1, 0));
  EXPECT_FALSE(ValueOf(data, e4, "G14", "C1C").present);
}

// ------------------------------------------------------------------ RINEX 2.11

TEST(RinexObsRead, V211MixedMoreThan12SatellitesAndTypeContinuation) {
  const ObsData data = ReadSample("v211_mixed_14sats.21o");
  const ObsHeader& h = data.header;
  EXPECT_DOUBLE_EQ(h.version, 2.11);
  EXPECT_EQ(h.file_system, 'M');
  EXPECT_EQ(
      h.rinex2_types,
      (std::vector<std::string>{"C1", "P1", "L1", "D1", "S1", "C2", "P2", "L2", "S2", "C5", "L5"}));
  EXPECT_EQ(h.codes[Index(kG)],
            Codes({"C1C", "C1W", "L1C", "D1C", "S1C", "C2X", "C2W", "L2W", "S2W", "C5X", "L5X"}));
  EXPECT_EQ(h.codes[Index(kR)],
            Codes({"C1C", "C1P", "L1C", "D1C", "S1C", "C2C", "C2P", "L2P", "S2P"}));
  EXPECT_EQ(h.codes[Index(kE)], Codes({"C1X", "L1X", "D1X", "S1X", "C5X", "L5X"}));
  EXPECT_EQ(h.codes[Index(kS)], Codes({"C1C", "L1C", "D1C", "S1C", "C5X", "L5X"}));
  // Systems with no satellites in a mixed RINEX 2 file get no codes.
  for (const Constellation c : {kC, kJ, kI}) EXPECT_TRUE(h.codes[Index(c)].empty());

  ASSERT_EQ(data.epochs.size(), 1u);
  const ObsEpoch& e = data.epochs[0];
  EXPECT_EQ(e.time, Gpst(2021, 4, 28, 19, 0, 0));
  EXPECT_EQ(e.rx_clock_offset_s, -0.000012345);
  EXPECT_EQ(SatNames(e),
            (std::vector<std::string>{"G01",
                                      "G02",
                                      "G03",
                                      "G04",
                                      "G05",
                                      "G06",
                                      "R01",
                                      "R02",
                                      "R03",
                                      "E11",
                                      "E12",
                                      "S20",
                                      "S24",
                                      "G32"}));
  // Satellite i has the pseudorange 20000000 + 1000 i; three lines of values each.
  EXPECT_EQ(ValueOf(data, e, "G01", "C1C"), Present(20000000.125));
  EXPECT_EQ(ValueOf(data, e, "G01", "C1W"), Present(20000000.625));
  EXPECT_EQ(ValueOf(data, e, "G01", "L1C"), Present(105000000.5, 0, 7));
  EXPECT_EQ(ValueOf(data, e, "G01", "D1C"), Present(-100.25));
  EXPECT_EQ(ValueOf(data, e, "G01", "L2W"), Present(81800000.75, 4, 6));
  EXPECT_EQ(ValueOf(data, e, "G01", "L5X"), Present(78400000.25));
  EXPECT_EQ(ValueOf(data, e, "G05", "C1C"), Present(20004000.125));
  EXPECT_EQ(ValueOf(data, e, "R02", "C2P"), Present(20007003.5));
  EXPECT_EQ(data.epochs[0].sats[7].values.size(), 9u);  // GLONASS: C5, L5 dropped
  EXPECT_EQ(ValueOf(data, e, "E11", "C1X"), Present(20009000.25));
  EXPECT_EQ(ValueOf(data, e, "E11", "D1X"), Present(300.75));
  EXPECT_EQ(ValueOf(data, e, "E11", "C5X"), Present(20009004.5));
  EXPECT_EQ(data.epochs[0].sats[9].values.size(), 6u);  // Galileo: P1, C2, P2, L2, S2 dropped
  // A value of exactly 0.000 with blank flags is an observation (see docs/rinex.md).
  EXPECT_EQ(ValueOf(data, e, "S20", "D1C"), Present(0.0));
  EXPECT_FALSE(ValueOf(data, e, "S24", "L5X").present);
  EXPECT_EQ(e.sats[11].sat, (SatId{kS, 20}));
  EXPECT_EQ(ValueOf(data, e, "G32", "C1C"), Present(20013000.125));
  EXPECT_EQ(ValueOf(data, e, "G32", "S2W"), Present(35.25));
}

TEST(RinexObsRead, V211GlonassFileTimeTagsAreUtc) {
  const ObsData data = ReadSample("v211_glonass_glo_time.21o");
  EXPECT_EQ(data.header.file_system, 'R');
  EXPECT_EQ(data.header.time_system, TimeSystem::kGlonasst);
  // RINEX 2.11 8.1.1: "GLO" time tags are UTC; GPST = UTC + 18 s in 2021.
  const GpsTime expected = Gpst(2021, 4, 28, 19, 0, 18 * kNsPerSecond);
  EXPECT_EQ(data.header.first_obs, expected);
  ASSERT_EQ(data.epochs.size(), 1u);
  EXPECT_EQ(data.epochs[0].time, expected);
  // A blank system letter is the file's system.
  EXPECT_EQ(SatNames(data.epochs[0]), (std::vector<std::string>{"R01", "R02"}));
  EXPECT_EQ(data.header.codes[Index(kR)], Codes({"C1C", "L1C", "C2P"}));
  EXPECT_EQ(ValueOf(data, data.epochs[0], "R01", "L1C"), Present(101000000.5, 0, 8));
}

// ------------------------------------------------------------------ RINEX 3.02

TEST(RinexObsRead, V302BeidouBand1IsNormalisedToBand2) {
  const ObsData data = ReadSample("v302_mixed_beidou.obs");
  const ObsHeader& h = data.header;
  EXPECT_DOUBLE_EQ(h.version, 3.02);
  EXPECT_TRUE(h.rinex2_types.empty());
  EXPECT_EQ(h.codes[Index(kG)], Codes({"C1C", "L1C", "D1C", "S1C"}));
  EXPECT_EQ(h.codes[Index(kR)], Codes({"C1C", "L1C", "C2P", "L2P"}));
  // RINEX 3.03 release notes: 3.02's C1I/L1I/D1I/S1I are B1I, band 2 from 3.03 on.
  EXPECT_EQ(h.codes[Index(kC)], Codes({"C2I", "L2I", "D2I", "S2I", "C7I", "L7I"}));
  ASSERT_EQ(h.phase_shifts.size(), 2u);
  EXPECT_EQ(h.phase_shifts[0], (PhaseShift{kR, Code("L2P"), 0.25, {}}));
  EXPECT_EQ(h.phase_shifts[1], (PhaseShift{kC, Code("L2I"), -0.5, {SatId{kC, 8}}}));
  EXPECT_EQ(h.phase_shift_unspecified, std::vector<Constellation>{kG});
  ASSERT_EQ(h.glonass_slots.size(), 10u);  // 8 on the first line, 2 on the continuation
  EXPECT_EQ(h.glonass_slots[0], std::make_pair(SatId{kR, 1}, 1));
  EXPECT_EQ(h.glonass_slots[1], std::make_pair(SatId{kR, 2}, -4));
  EXPECT_EQ(h.glonass_slots[9], std::make_pair(SatId{kR, 10}, -7));
  ASSERT_EQ(h.glonass_code_phase_bias_m.size(), 4u);
  EXPECT_EQ(h.glonass_code_phase_bias_m[0], std::make_pair(Code("C1C"), -71.940));
  EXPECT_EQ(h.glonass_code_phase_bias_m[3], std::make_pair(Code("C2P"), -71.940));
  EXPECT_EQ(h.leap_seconds, 18);
  // Seconds are read digit by digit: 27.0040000 is exactly 27.004 s.
  const GpsTime first = Gpst(2020, 6, 3, 3, 2, 27'004'000'000);
  EXPECT_EQ(h.first_obs, first);
  EXPECT_EQ(first.TowNs(), 270147'004'000'000);

  ASSERT_EQ(data.epochs.size(), 2u);
  const ObsEpoch& e0 = data.epochs[0];
  EXPECT_EQ(e0.time, first);
  EXPECT_EQ(SatNames(e0), (std::vector<std::string>{"G07", "R01", "C08"}));  // "G 7" is G07
  EXPECT_EQ(ValueOf(data, e0, "G07", "C1C"), Present(21793914.334, 0, 1));
  EXPECT_EQ(ValueOf(data, e0, "R01", "L1C"), Present(107555666.777, 1, 6));
  EXPECT_EQ(ValueOf(data, e0, "C08", "C2I"), Present(38008476.738, 0, 1));
  EXPECT_EQ(ValueOf(data, e0, "C08", "L7I"), Present(153044367.188));
  const ObsEpoch& e1 = data.epochs[1];
  EXPECT_EQ(e1.time, Gpst(2020, 6, 3, 3, 2, 28'005'000'000));
  EXPECT_EQ(e1.rx_clock_offset_s, 0.000123456789);
  // u-blox via RTKCONV: an SSI without a value; kept as absent with its flag.
  EXPECT_EQ(ValueOf(data, e1, "C08", "L2I"), (ObsValue{0.0, false, 0, 9}));
}

// ------------------------------------------------------------------ RINEX 3.03

TEST(RinexObsRead, V303ScaleFactorsAreApplied) {
  const ObsData data = ReadSample("v303_gps_scale.obs");
  const ObsHeader& h = data.header;
  EXPECT_EQ(h.file_system, 'G');
  EXPECT_EQ(h.marker_type, "GEODETIC");
  EXPECT_EQ(h.codes[Index(kG)],
            Codes({"C1C",
                   "L1C",
                   "D1C",
                   "S1C",
                   "C1W",
                   "L1W",
                   "C2W",
                   "L2W",
                   "D2W",
                   "S2W",
                   "C2L",
                   "L2L",
                   "C5Q",
                   "L5Q"}));
  EXPECT_EQ(h.time_system, TimeSystem::kGpst);  // blank in a GPS file
  EXPECT_TRUE(h.rx_clock_offset_applied);
  ASSERT_EQ(h.phase_shifts.size(), 2u);
  EXPECT_EQ(h.phase_shifts[0].code, Code("L2L"));
  EXPECT_EQ(h.phase_shifts[0].correction_cycles, -0.25);
  ASSERT_EQ(h.phase_shifts[0].sats.size(), 11u);  // 10 + 1 on the continuation line
  EXPECT_EQ(h.phase_shifts[0].sats[10], (SatId{kG, 11}));
  EXPECT_EQ(h.phase_shifts[1], (PhaseShift{kG, Code("L1W"), 0.0, {}}));

  ASSERT_EQ(data.epochs.size(), 1u);
  const ObsEpoch& e = data.epochs[0];
  // SYS / SCALE FACTOR: L1C and L2W were written times 10, D1C times 100.
  EXPECT_EQ(ValueOf(data, e, "G01", "L1C"), Present(110000000.125, 0, 7));
  EXPECT_EQ(ValueOf(data, e, "G01", "L2W"), Present(85714285.5, 0, 6));
  EXPECT_DOUBLE_EQ(ValueOf(data, e, "G01", "D1C").value, -1234.56);
  EXPECT_EQ(ValueOf(data, e, "G01", "C1C"), Present(20000000.125));  // not scaled
  EXPECT_EQ(ValueOf(data, e, "G01", "L5Q"), Present(81985529.125));  // 14th code
  EXPECT_EQ(ValueOf(data, e, "G11", "L1C"), Present(121000000.0));
}

// ------------------------------------------------------------------ RINEX 3.04

TEST(RinexObsRead, V304EveryEpochFlag) {
  const ObsData data = ReadSample("v304_mixed_events.rnx");
  const ObsHeader& h = data.header;
  EXPECT_EQ(h.marker_name, "EV304");  // the flag-3 MARKER NAME is an event record only
  EXPECT_EQ(h.marker_type, "NON_GEODETIC");
  EXPECT_EQ(h.signal_strength_unit, "DBHZ");
  EXPECT_EQ(h.interval_s, 0.5);
  EXPECT_EQ(h.last_obs, Gpst(2022, 1, 1, 0, 0, 2 * kNsPerSecond));
  EXPECT_EQ(h.phase_shift_unspecified, (std::vector<Constellation>{kG, kE}));
  EXPECT_EQ(h.codes[Index(kG)], Codes({"C1C", "L1C", "D1C", "S1C", "C2W"}));
  EXPECT_EQ(h.codes[Index(kE)], Codes({"C1X", "L1X", "C5X", "L5X"}));

  std::vector<EpochFlag> flags;
  for (const ObsEpoch& e : data.epochs) flags.push_back(e.flag);
  using F = EpochFlag;
  EXPECT_EQ(flags,
            (std::vector<EpochFlag>{F::kOk,
                                    F::kStartMoving,
                                    F::kPowerFailure,
                                    F::kExternalEvent,
                                    F::kNewSite,
                                    F::kHeaderInfo,
                                    F::kOk,
                                    F::kCycleSlips}));
  ASSERT_EQ(data.epochs.size(), 8u);
  const auto& ep = data.epochs;
  EXPECT_EQ(ep[0].rx_clock_offset_s, -0.000000123456);
  EXPECT_EQ(ValueOf(data, ep[0], "G01", "L1C"), Present(105000000.25, 2, 7));
  EXPECT_FALSE(ValueOf(data, ep[0], "G01", "C2W").present);
  EXPECT_EQ(ep[0].sats[0].values.size(), 5u);
  EXPECT_EQ(ValueOf(data, ep[0], "E11", "L5X"), Present(94000000.75, 1, 0));
  EXPECT_FALSE(ep[1].has_time);
  EXPECT_TRUE(ep[1].event_records.empty());
  EXPECT_TRUE(ep[2].IsObservation());
  EXPECT_EQ(ep[2].time, Gpst(2022, 1, 1, 0, 0, 1 * kNsPerSecond));
  EXPECT_TRUE(ep[3].has_time);
  EXPECT_EQ(ep[3].time, Gpst(2022, 1, 1, 0, 0, 1'500'000'000));
  EXPECT_FALSE(ep[4].has_time);
  EXPECT_EQ(ep[4].event_records,
            (std::vector<std::string>{
                "EV304-B                                                     MARKER NAME",
                "SITE CHANGED                                                COMMENT"}));
  EXPECT_EQ(ep[5].event_records.size(), 2u);
  EXPECT_EQ(ep[5].source_line, 29);
  EXPECT_EQ(ValueOf(data, ep[6], "G01", "C2W"), Present(20000207.5));
  EXPECT_EQ(ValueOf(data, ep[6], "E11", "C5X"), Present(24000202.25));
  EXPECT_FALSE(ValueOf(data, ep[6], "E11", "L1X").present);
  EXPECT_EQ(ValueOf(data, ep[7], "G01", "L1C"), Present(105001050.25, 1, 0));
  EXPECT_FALSE(ValueOf(data, ep[7], "G01", "C1C").present);
}

// ------------------------------------------------------------------ RINEX 3.05

TEST(RinexObsRead, V305BeidouFileIsInBdtAndKeepsB1c) {
  const ObsData data = ReadSample("v305_beidou_bdt.obs");
  EXPECT_EQ(data.header.time_system, TimeSystem::kBdt);  // default of a BeiDou-only file
  // From 3.03 on band 1 of BeiDou is B1C (C1X stays), band 2 is B1I.
  EXPECT_EQ(data.header.codes[Index(kC)], Codes({"C2I", "L2I", "C1X", "L1X", "C6I", "L6I"}));
  ASSERT_EQ(data.epochs.size(), 1u);
  // BDT = GPST - 14 s.
  EXPECT_EQ(data.epochs[0].time, Gpst(2021, 1, 1, 0, 0, 14 * kNsPerSecond));
  EXPECT_EQ(ValueOf(data, data.epochs[0], "C19", "L1X"), Present(113000000.75));
  EXPECT_EQ(ValueOf(data, data.epochs[0], "C01", "L6I"), Present(150000000.0));
  EXPECT_FALSE(ValueOf(data, data.epochs[0], "C01", "C1X").present);
}

// ------------------------------------------------------------------ RINEX 4.00

TEST(RinexObsRead, V400ReadsTheVersion4Records) {
  const ObsData data = ReadSample("v400_mixed.rnx");
  const ObsHeader& h = data.header;
  EXPECT_DOUBLE_EQ(h.version, 4.00);
  EXPECT_EQ(h.marker_number, "TEST4M001");
  EXPECT_EQ(h.receiver_type, "SEPT POLARX5");
  EXPECT_EQ(h.antenna_type, "SEPCHOKE_B3E6   NONE");
  EXPECT_EQ(h.antenna_delta_hen_m, Eigen::Vector3d(0.1, 0.0, 0.0));
  EXPECT_EQ(h.codes[Index(kI)], Codes({"C5A", "L5A"}));
  EXPECT_EQ(h.codes[Index(kS)], Codes({"C1C", "L1C"}));
  EXPECT_EQ(h.leap_seconds, 18);
  EXPECT_EQ(h.num_satellites, 5);
  EXPECT_EQ(h.phase_shift_unspecified, std::vector<Constellation>{kG});
  ASSERT_EQ(data.epochs.size(), 1u);
  const ObsEpoch& e = data.epochs[0];
  EXPECT_EQ(SatNames(e), (std::vector<std::string>{"G01", "E05", "J01", "I02", "S27"}));
  EXPECT_EQ(ValueOf(data, e, "G01", "D1C"), Present(0.0));
  EXPECT_EQ(ValueOf(data, e, "I02", "L5A"), Present(140000000.5));
  EXPECT_EQ(ValueOf(data, e, "S27", "C1C"), Present(37000000.0));
}

// ------------------------------------------------------------------ details, inline snippets

// A RINEX 3.04 GPS header (6 lines) for inline snippets; epoch records start on line 7.
std::string Header304(const std::string& codes = "G    2 C1C L1C") {
  auto line = [](std::string content, const std::string& label) {
    content.resize(60, ' ');
    return content + label + "\n";
  };
  return line("     3.04           OBSERVATION DATA    G", "RINEX VERSION / TYPE") +
         line("test", "PGM / RUN BY / DATE") + line("INLINE", "MARKER NAME") +
         line(codes, "SYS / # / OBS TYPES") +
         line("  2024     1     1     0     0    0.0000000     GPS", "TIME OF FIRST OBS") +
         line("", "END OF HEADER");
}

TEST(RinexObsRead, EpochSecondsAreExactToTheNanosecond) {
  const std::string text = Header304() +
                           "> 2024 01 01 00 00 27.0040000  0  1\n"
                           "G01  20000000.125\n"
                           "> 2024 01 01 00 00 59.9999999  0  1\n"
                           "G01  20000000.125\n"
                           "> 2024 01 01 00 01  0.1234567  0  1\n"
                           "G01  20000000.125\n";
  const Parsed<ObsData> parsed = ReadRinexObs(text, "seconds.obs");
  ASSERT_TRUE(parsed.ok()) << ErrorsText(parsed.errors);
  ASSERT_EQ(parsed.value.epochs.size(), 3u);
  const GpsTime minute = Gpst(2024, 1, 1, 0, 0, 0);
  EXPECT_EQ(parsed.value.epochs[0].time.ns() - minute.ns(), 27'004'000'000);
  EXPECT_EQ(parsed.value.epochs[1].time.ns() - minute.ns(), 59'999'999'900);
  EXPECT_EQ(parsed.value.epochs[2].time.ns() - minute.ns(), 60'123'456'700);
}

TEST(RinexObsRead, TwoDigitYears) {
  auto read_year = [](const std::string& yy) {
    auto line = [](std::string content, const std::string& label) {
      content.resize(60, ' ');
      return content + label + "\n";
    };
    const std::string text =
        line("     2.11           OBSERVATION DATA    G", "RINEX VERSION / TYPE") +
        line("     1    C1", "# / TYPES OF OBSERV") + line("", "END OF HEADER") + " " + yy +
        "  1  1  0  0  0.0000000  0  1G01\n  20000000.125\n";
    const Parsed<ObsData> parsed = ReadRinexObs(text, "year.obs");
    EXPECT_TRUE(parsed.ok()) << ErrorsText(parsed.errors);
    return parsed.value.epochs.empty() ? 0 : CivilFromGpsTime(parsed.value.epochs[0].time).year;
  };
  EXPECT_EQ(read_year("80"), 1980);
  EXPECT_EQ(read_year("99"), 1999);
  EXPECT_EQ(read_year("00"), 2000);
  EXPECT_EQ(read_year("79"), 2079);
}

// The fast F14.3 path must give the very double std::from_chars gives.
TEST(RinexObsRead, ValuesAreBitIdenticalToFromChars) {
  std::mt19937_64 rng(20240101);
  std::uniform_int_distribution<long long> mantissa(-999'999'999'999, 9'999'999'999'999);
  std::vector<std::string> tokens = {"0.000",
                                     "-0.001",
                                     "9999999999.999",
                                     "-999999999.999",
                                     "1.",
                                     "123",
                                     ".5",
                                     "2.1054E+07",
                                     "1.5D+02"};
  for (int i = 0; i < 2000; ++i) {
    const long long m = mantissa(rng);
    char buf[32];
    std::snprintf(buf,
                  sizeof buf,
                  "%s%lld.%03lld",
                  m < 0 ? "-" : "",
                  std::llabs(m) / 1000,
                  std::llabs(m) % 1000);
    tokens.push_back(buf);
  }
  std::string text = Header304("G    1 C1C");
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    std::string field = tokens[i];
    field.insert(0, 14 - field.size(), ' ');
    text += "> 2024 01 01 00 00  0.0000000  0  1\nG01" + field + "\n";
  }
  const Parsed<ObsData> parsed = ReadRinexObs(text, "values.obs");
  ASSERT_TRUE(parsed.ok()) << ErrorsText(parsed.errors);
  ASSERT_EQ(parsed.value.epochs.size(), tokens.size());
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    std::string token = tokens[i];
    for (char& ch : token) ch = ch == 'D' ? 'E' : ch;
    double expected = 0.0;
    std::from_chars(token.data(), token.data() + token.size(), expected);
    const double got = parsed.value.epochs[i].sats[0].values[0].value;
    EXPECT_EQ(std::signbit(got), std::signbit(expected)) << tokens[i];
    EXPECT_EQ(got, expected) << tokens[i];
  }
}

TEST(RinexObsRead, MalformedEpochCostsOneErrorAndReadingResumes) {
  const std::string text = Header304() +
                           "> 2024 01 01 00 00  0.0000000  0  2\n"
                           "G01  20000000.125\n"
                           "G02  20000001.125\n"
                           "> 2024 01 01 00 0X  1.0000000  0  2\n"  // line 10
                           "G01  20000000.250\n"
                           "G02  20000001.250\n"
                           "> 2024 01 01 00 00  2.0000000  0  1\n"
                           "G01  20000000.375\n";
  const Parsed<ObsData> parsed = ReadRinexObs(text, "resync.obs");
  ASSERT_EQ(parsed.errors.size(), 1u) << ErrorsText(parsed.errors);
  EXPECT_EQ(parsed.errors[0].ToString(),
            "resync.obs:10: epoch time: expected 'yyyy mm dd hh mm ss.sssssss', got "
            "'2024 01 01 00 0X  1.0000000'");
  ASSERT_EQ(parsed.value.epochs.size(), 2u);
  EXPECT_EQ(parsed.value.epochs[1].time, Gpst(2024, 1, 1, 0, 0, 2 * kNsPerSecond));
  EXPECT_EQ(parsed.value.epochs[1].source_line, 13);
}

TEST(RinexObsRead, NonMonotonicTimeIsKept) {
  const std::string text = Header304() +
                           "> 2024 01 01 00 00  5.0000000  0  1\nG01  20000000.125\n"
                           "> 2024 01 01 00 00  1.0000000  0  1\nG01  20000000.250\n";
  const Parsed<ObsData> parsed = ReadRinexObs(text, "backwards.obs");
  ASSERT_TRUE(parsed.ok()) << ErrorsText(parsed.errors);
  ASSERT_EQ(parsed.value.epochs.size(), 2u);
  EXPECT_LT(parsed.value.epochs[1].time, parsed.value.epochs[0].time);
}

TEST(RinexObsRead, MaxErrorsCapsTheListAndSaysHowManyMore) {
  std::string text = Header304();
  for (int i = 0; i < 5; ++i) text += "> 2024 01 01 00 00  0.0000000  0  1\nG01  2000000O.125\n";
  RinexObsReadOptions options;
  options.max_errors = 2;
  const Parsed<ObsData> parsed = ReadRinexObs(text, "many.obs", options);
  ASSERT_EQ(parsed.errors.size(), 3u) << ErrorsText(parsed.errors);
  EXPECT_EQ(parsed.errors[0].ToString(),
            "many.obs:8: C1C of G01: expected a number, got '2000000O.125'");
  EXPECT_EQ(parsed.errors[1].line, 10);
  EXPECT_EQ(parsed.errors[2].ToString(),
            "many.obs: 3 more errors not listed (RinexObsReadOptions::max_errors = 2)");
  EXPECT_EQ(parsed.value.epochs.size(), 5u);  // still read to the end
}

TEST(RinexObsRead, OptionsNameTheInvalidMember) {
  EXPECT_EQ(RinexObsReadOptions{}.Validate(), "");
  RinexObsReadOptions o;
  o.max_errors = 0;
  EXPECT_EQ(o.Validate(), "RinexObsReadOptions::max_errors = 0, must be >= 1");
  o.max_errors = 1;
  EXPECT_EQ(o.Validate(), "");
}

TEST(RinexObsRead, UnknownFileReportsItsPath) {
  const Parsed<ObsData> parsed = ReadRinexObsFile("/nonexistent/rover.obs");
  ASSERT_EQ(parsed.errors.size(), 1u);
  EXPECT_EQ(parsed.errors[0].ToString(),
            "/nonexistent/rover.obs: cannot open the file: No such file or directory");
}

// ------------------------------------------------------------------ malformed corpus

struct BadCase {
  const char* file;
  const char* first_error;  // Diagnostic::ToString() after the path
  std::size_t error_count;
};

const BadCase kBadCases[] = {
    {"bad_clock_offset.obs",
     ":7: receiver clock offset: expected a number, got '0.00000O123456'",
     1},
    {"bad_epoch_flag.obs", ":7: epoch flag: expected 0-6 in column 32, got '7'", 1},
    {"bad_lli.obs",
     ":8: C1C of G07: expected a loss-of-lock indicator 0-7 in column 18, got 'x'",
     1},
    {"bad_number.obs", ":8: C1C of G07: expected a number, got '2.1O54E+07'", 1},
    {"bad_satellite_id.obs", ":8: satellite: expected a satellite such as 'G07', got 'X07'", 1},
    {"binary_garbage.obs",
     ":10: text: non-printable byte '\\x00' in column 1 (binary data in a text file?)",
     1},
    {"empty.obs",
     ": RINEX VERSION / TYPE: the file is empty, expected a RINEX observation file",
     1},
    {"inf_value.obs", ":8: D1C of G07: expected a finite number, got '-inf'", 1},
    {"invalid_date.obs",
     ":7: epoch time: not a valid date and time: '2024 13 01 00 00  0.0000000'",
     1},
    {"missing_end_of_header.obs",
     ":6: END OF HEADER: missing: the header runs into an epoch record without END OF HEADER",
     1},
    {"missing_end_of_header_eof.obs",
     ":5: END OF HEADER: missing: the file ends inside the header",
     1},
    {"missing_obs_types.obs",
     ":5: SYS / # / OBS TYPES: missing: the header lists no observation types",
     1},
    {"nan_value.obs", ":9: L1C of G08: expected a finite number, got 'NaN'", 1},
    {"nav_file_as_obs.obs",
     ":1: RINEX VERSION / TYPE: expected an observation file ('O'), got 'N'",
     1},
    {"not_rinex.obs",
     ":1: RINEX VERSION / TYPE: expected the RINEX VERSION / TYPE record on line 1, got "
     "'tow,lat,lon,h'",
     1},
    {"obs_type_count_mismatch.obs",
     ":4: SYS / # / OBS TYPES: G announces 6 observation types, 4 listed",
     1},
    {"satellite_without_obs_types.obs",
     ":9: satellite: E11: the header has no SYS / # / OBS TYPES record for Galileo",
     1},
    {"several_errors.obs", ":8: C1C of G07: expected a number, got '2.1O54E+07'", 3},
    {"short_header_line.obs",
     ":3: header record: no header label in columns 61-80 (the line has 3 characters)",
     1},
    {"truncated_epoch_eof.obs",
     ":7: number of satellites: the epoch announces 3 satellites, the file ends after 2",
     1},
    {"truncated_epoch_next.obs",
     ":7: number of satellites: the epoch announces 3 satellites, only 2 satellite records "
     "follow",
     1},
    {"unknown_header_label.obs", ":4: header label: unknown header label 'FOO BAR'", 1},
    {"unknown_version.obs",
     ":1: RINEX VERSION / TYPE: unsupported RINEX version 5.01 (canyon reads 2.00-2.11, "
     "3.00-3.05 and 4.00-4.02)",
     1},
    {"v2_invalid_time.11o",
     ":7: epoch time: not a valid date and time: '24  1  1 25  0  0.0000000'",
     1},
    {"v2_missing_sat_continuation.11o",
     ":8: satellite list: the epoch at line 7 announces 13 satellites; expected a continuation "
     "line with 1 more, got ' 110000000.25007  21000000.125    857000'...",
     1},
    {"v2_obs_type_count_mismatch.11o",
     ":4: # / TYPES OF OBSERV: the record announces 5 observation types, 4 listed",
     1},
    {"v2_truncated_epoch.11o",
     ":7: number of satellites: the epoch announces 3 satellites with 4 observation types, an "
     "epoch record follows after 2",
     1},
    {"v2_wrong_obs_count.10o",
     ":8: observations of G01: values beyond the 4 types of # / TYPES OF OBSERV (5 per line)",
     1},
    {"wrong_obs_count.obs",
     ":8: observations of G07: 5 values on the line, SYS / # / OBS TYPES lists 4 for G",
     1},
    {"wrong_sat_count.obs",
     ":9: number of satellites: the epoch at line 7 announces 1 satellite, but more satellite "
     "records follow",
     1},
    {"wrong_version_record.obs",
     ":4: # / TYPES OF OBSERV: not a record of RINEX 3.04 observation files (use SYS / # / OBS "
     "TYPES)",
     1},
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.file; }

class RinexObsBadFile : public ::testing::TestWithParam<BadCase> {};

TEST_P(RinexObsBadFile, FirstErrorIsExact) {
  const BadCase& c = GetParam();
  const std::string path = TestDataPath(std::string("rinex/bad/") + c.file);
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  const Parsed<ObsData> parsed = ReadRinexObsFile(path);
  ASSERT_FALSE(parsed.errors.empty()) << path << " was read without errors";
  EXPECT_EQ(parsed.errors[0].ToString(), path + c.first_error);
  EXPECT_EQ(parsed.errors.size(), c.error_count) << ErrorsText(parsed.errors);
}

INSTANTIATE_TEST_SUITE_P(Corpus,
                         RinexObsBadFile,
                         ::testing::ValuesIn(kBadCases),
                         [](const ::testing::TestParamInfo<BadCase>& info) {
                           std::string name = info.param.file;
                           for (char& ch : name) {
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           }
                           return name;
                         });

// Every file of the corpus has its expectation here (a new file must be added to the table).
TEST(RinexObsBadCorpus, TableCoversEveryFile) {
  std::set<std::string> on_disk, in_table;
  for (const auto& entry : std::filesystem::directory_iterator(TestDataPath("rinex/bad"))) {
    on_disk.insert(entry.path().filename().string());
  }
  for (const BadCase& c : kBadCases) in_table.insert(c.file);
  EXPECT_EQ(on_disk, in_table);
  EXPECT_GE(on_disk.size(), 15u);
}

// The good samples must stay good: each is read without a single diagnostic.
TEST(RinexObsGoodSamples, EveryVersionReadsCleanly) {
  const std::vector<std::pair<std::string, double>> samples = {
      {"v210_gps_events.99o", 2.10},
      {"v211_mixed_14sats.21o", 2.11},
      {"v211_glonass_glo_time.21o", 2.11},
      {"v302_mixed_beidou.obs", 3.02},
      {"v303_gps_scale.obs", 3.03},
      {"v304_mixed_events.rnx", 3.04},
      {"v305_beidou_bdt.obs", 3.05},
      {"v400_mixed.rnx", 4.00},
  };
  for (const auto& [name, version] : samples) {
    const Parsed<ObsData> parsed = ReadRinexObsFile(TestDataPath("rinex/" + name));
    EXPECT_TRUE(parsed.ok()) << name << "\n" << ErrorsText(parsed.errors);
    EXPECT_DOUBLE_EQ(parsed.value.header.version, version) << name;
    EXPECT_FALSE(parsed.value.epochs.empty()) << name;
  }
}

// ------------------------------------------------------------------ writer

RinexObsWriteOptions FixedDate() {
  RinexObsWriteOptions options;
  options.program = "canyon test";
  options.run_by = "ci";
  options.date = "20240101 000000 UTC";
  return options;
}

std::string WriteToString(const ObsData& data) {
  std::ostringstream out;
  const std::string error = WriteRinexObs(data, out, FixedDate());
  EXPECT_EQ(error, "");
  return out.str();
}

TEST(RinexObsWrite, ExactText) {
  ObsData data;
  ObsHeader& h = data.header;
  h.file_system = 'M';
  h.comments = {"written by a test"};
  h.marker_name = "W1";
  h.receiver_type = "RX";
  h.approx_pos_ecef = Eigen::Vector3d(-2418078.8488, 5386070.4273, 2405174.1501);
  h.codes[Index(kG)] = Codes({"C1C", "L1C", "S1C"});
  h.codes[Index(kR)] = Codes({"C1C"});
  h.interval_s = 1.0;
  h.glonass_slots = {{SatId{kR, 1}, 1}, {SatId{kR, 2}, -4}};
  h.glonass_code_phase_bias_m = {{Code("C1C"), -71.94}};
  h.phase_shift_unspecified = {kG, kR};
  h.leap_seconds = 18;
  ObsEpoch e;
  e.time = Gpst(2020, 6, 3, 3, 2, 27'004'000'000);
  e.rx_clock_offset_s = 1.25e-7;
  e.sats = {SatObservation{SatId{kG, 7}, {Present(21793914.334, 0, 1), ObsValue{}, Present(39.0)}},
            SatObservation{SatId{kR, 1}, {Present(-0.001, 1, 9)}}};
  ObsEpoch event;
  event.has_time = false;
  event.flag = EpochFlag::kHeaderInfo;
  event.event_records = {
      "ANTENNA CHANGED                                             COMMENT",
      "     1    C1                                              # / TYPES OF OBSERV"};
  data.epochs = {e, event};

  const std::string expected =
      "     3.04           OBSERVATION DATA    M                   RINEX VERSION / TYPE\n"
      "canyon test         ci                  20240101 000000 UTC PGM / RUN BY / DATE\n"
      "written by a test                                           COMMENT\n"
      "W1                                                          MARKER NAME\n"
      "                                                            OBSERVER / AGENCY\n"
      "                    RX                                      REC # / TYPE / VERS\n"
      "                                                            ANT # / TYPE\n"
      " -2418078.8488  5386070.4273  2405174.1501                  APPROX POSITION XYZ\n"
      "        0.0000        0.0000        0.0000                  ANTENNA: DELTA H/E/N\n"
      "G    3 C1C L1C S1C                                          SYS / # / OBS TYPES\n"
      "R    1 C1C                                                  SYS / # / OBS TYPES\n"
      "     1.000                                                  INTERVAL\n"
      "  2020     6     3     3     2   27.0040000     GPS         TIME OF FIRST OBS\n"
      "G                                                           SYS / PHASE SHIFT\n"
      "R                                                           SYS / PHASE SHIFT\n"
      "  2 R01  1 R02 -4                                           GLONASS SLOT / FRQ #\n"
      " C1C  -71.940                                               GLONASS COD/PHS/BIS\n"
      "    18                                                      LEAP SECONDS\n"
      "                                                            END OF HEADER\n"
      "> 2020 06 03 03 02 27.0040000  0  2       0.000000125000\n"
      "G07  21793914.334 1                        39.000\n"
      "R01        -0.00119\n"
      ">                              4  1\n"
      "ANTENNA CHANGED                                             COMMENT\n";
  EXPECT_EQ(WriteToString(data), expected);
}

TEST(RinexObsWrite, TimesAreWrittenInTheHeaderTimeSystem) {
  for (const char* name : {"v211_glonass_glo_time.21o", "v305_beidou_bdt.obs"}) {
    const ObsData data = ReadSample(name);
    const std::string text = WriteToString(data);
    if (data.header.time_system == TimeSystem::kGlonasst) {
      EXPECT_NE(text.find("  2021     4    28    19     0    0.0000000     GLO         TIME OF "
                          "FIRST OBS\n"),
                std::string::npos);
      EXPECT_NE(text.find("\n> 2021 04 28 19 00  0.0000000  0  2\n"), std::string::npos);
    } else {
      EXPECT_NE(text.find("  2021     1     1     0     0    0.0000000     BDT         TIME OF "
                          "FIRST OBS\n"),
                std::string::npos);
      EXPECT_NE(text.find("\n> 2021 01 01 00 00  0.0000000  0  2\n"), std::string::npos);
    }
  }
}

TEST(RinexObsWrite, FirstObsComesFromTheEpochsWhenAbsent) {
  ObsData data;
  data.header.file_system = 'G';
  data.header.codes[Index(kG)] = Codes({"C1C"});
  ObsEpoch e;
  e.time = Gpst(2024, 2, 29, 23, 59, 59'999'999'960);  // rounds to 0.1 us: next day
  e.sats = {SatObservation{SatId{kG, 1}, {Present(1.0)}}};
  data.epochs = {e};
  const std::string text = WriteToString(data);
  EXPECT_NE(
      text.find("  2024     3     1     0     0    0.0000000     GPS         TIME OF FIRST OBS"),
      std::string::npos)
      << text;
  EXPECT_NE(text.find("> 2024 03 01 00 00  0.0000000  0  1\nG01         1.000\n"),
            std::string::npos)
      << text;
}

TEST(RinexObsWrite, UnwritableDataIsAMessage) {
  ObsData data;
  data.header.file_system = 'G';
  data.header.codes[Index(kG)] = Codes({"C1C"});
  ObsEpoch e;
  e.time = Gpst(2024, 1, 1, 0, 0, 0);
  e.sats = {SatObservation{SatId{kG, 3}, {Present(1e11)}}};
  data.epochs = {e};
  std::ostringstream out;
  EXPECT_EQ(WriteRinexObs(data, out, FixedDate()),
            "C1C of G03: value 100000000000.000000 does not fit F14.3");
  data.epochs[0].sats[0].values = {Present(std::nan(""))};
  EXPECT_EQ(WriteRinexObs(data, out, FixedDate()), "C1C of G03: value nan does not fit F14.3");
  data.epochs[0].sats[0].values = {Present(1.0), Present(2.0)};
  EXPECT_EQ(WriteRinexObs(data, out, FixedDate()),
            "G03 of the epoch at line 0: 2 values, but ObsHeader::codes lists 1 for GPS");
  EXPECT_TRUE(out.str().empty());  // nothing is written when the data are unwritable
  EXPECT_EQ(WriteRinexObsFile(data, "/nonexistent/dir/out.obs", FixedDate()),
            "/nonexistent/dir/out.obs: G03 of the epoch at line 0: 2 values, but "
            "ObsHeader::codes lists 1 for GPS");
  data.epochs[0].sats[0].values = {Present(1.0)};
  EXPECT_EQ(WriteRinexObsFile(data, "/nonexistent/dir/out.obs", FixedDate()),
            "/nonexistent/dir/out.obs: cannot open for writing: No such file or directory");
}

// What the 3.04 file carries of a header: everything but the version, the program record and the
// RINEX 2 type list.
ObsHeader As304(ObsHeader h, const ObsHeader& written) {
  h.version = written.version;
  h.program = written.program;
  h.run_by = written.run_by;
  h.date = written.date;
  h.rinex2_types.clear();
  return h;
}

// Read, write as 3.04, read again: the same data, except the event records that 3.04 has no
// place for (observation-type records after flag 4: the header already has their codes).
TEST(RinexObsWrite, RoundTripOfEverySample) {
  for (const char* name : {"v210_gps_events.99o",
                           "v211_mixed_14sats.21o",
                           "v211_glonass_glo_time.21o",
                           "v302_mixed_beidou.obs",
                           "v303_gps_scale.obs",
                           "v304_mixed_events.rnx",
                           "v305_beidou_bdt.obs",
                           "v400_mixed.rnx"}) {
    SCOPED_TRACE(name);
    const ObsData original = ReadSample(name);
    const std::string text = WriteToString(original);
    const Parsed<ObsData> again = ReadRinexObs(text, "written.rnx");
    ASSERT_TRUE(again.ok()) << ErrorsText(again.errors) << text;
    EXPECT_DOUBLE_EQ(again.value.header.version, 3.04);
    EXPECT_EQ(again.value.header.program, "canyon test");
    EXPECT_EQ(again.value.header, As304(original.header, again.value.header));
    ASSERT_EQ(again.value.epochs.size(), original.epochs.size());
    for (std::size_t i = 0; i < original.epochs.size(); ++i) {
      ObsEpoch expected = original.epochs[i];
      if (expected.flag == EpochFlag::kHeaderInfo) {
        std::erase_if(expected.event_records, [](const std::string& r) {
          return r.find("TYPES OF OBSERV") != std::string::npos ||
                 r.find("SYS / # / OBS TYPES") != std::string::npos;
        });
      }
      EXPECT_EQ(again.value.epochs[i], expected) << "epoch " << i;
    }
  }
}

}  // namespace
}  // namespace canyon::gnss
