// RINEX navigation reader and writer on hand-written samples (tests/data/rinex/nav, see its
// README.md) and on the malformed corpus (tests/data/rinex/bad_nav), plus NavData bookkeeping.
#include "canyon/gnss/rinex_nav.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_paths.h"

namespace canyon::gnss {
namespace {

using ::canyon::testing::TestDataPath;

constexpr std::int64_t kSecond_ns = kNsPerSecond;

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Reads a good sample and insists that it is good.
NavData ReadSample(const std::string& name) {
  const Parsed<NavData> parsed = ReadRinexNavFile(TestDataPath("rinex/nav/" + name));
  for (const Diagnostic& d : parsed.errors) ADD_FAILURE() << d.ToString();
  return parsed.value;
}

const KeplerEphemeris& OnlyKepler(const NavData& nav, SatId sat, std::size_t count = 1) {
  static const KeplerEphemeris kNone;
  const auto it = nav.kepler.find(sat);
  if (it == nav.kepler.end() || it->second.size() != count) {
    ADD_FAILURE() << "expected " << count << " ephemerides of " << sat.ToString();
    return kNone;
  }
  return it->second.front();
}

GpsTime Gpst(int y, int mo, int d, int h, int mi, int s, TimeSystem system = TimeSystem::kGpst) {
  return GpsTimeFromCivil(CivilTime{y, mo, d, h, mi, s * kSecond_ns}, system);
}

constexpr SatId G(int prn) { return SatId{Constellation::kGps, prn}; }
constexpr SatId R(int prn) { return SatId{Constellation::kGlonass, prn}; }
constexpr SatId E(int prn) { return SatId{Constellation::kGalileo, prn}; }
constexpr SatId C(int prn) { return SatId{Constellation::kBeidou, prn}; }
constexpr SatId J(int prn) { return SatId{Constellation::kQzss, prn}; }
constexpr SatId I(int prn) { return SatId{Constellation::kIrnss, prn}; }

// ---------------------------------------------------------------------------------------------
// RINEX 2.10 GPS (gps_v210.05n).

TEST(RinexNavV2, GpsHeader) {
  const NavData nav = ReadSample("gps_v210.05n");
  EXPECT_DOUBLE_EQ(nav.version, 2.10);
  EXPECT_EQ(nav.program, "canyon tests");
  ASSERT_EQ(nav.comments.size(), 1u);
  EXPECT_EQ(nav.comments[0], "hand-written GPS sample (RINEX 2.10), see README.md");
  ASSERT_TRUE(nav.gps_klobuchar.valid);
  EXPECT_EQ(nav.gps_klobuchar.alpha,
            (std::array<double, 4>{0.1118e-07, 0.1490e-07, -0.5960e-07, -0.5960e-07}));
  EXPECT_EQ(nav.gps_klobuchar.beta,
            (std::array<double, 4>{0.8806e+05, 0.1638e+05, -0.1966e+06, -0.1311e+06}));
  EXPECT_FALSE(nav.bds_klobuchar.valid);
  ASSERT_EQ(nav.time_corrections.size(), 1u);
  EXPECT_EQ(nav.time_corrections[0],
            (TimeSystemCorrection{"GPUT", -0.279396772385e-08, -0.532907051820e-14, 61440, 1316}));
  EXPECT_EQ(nav.leap_seconds, 13);
  EXPECT_TRUE(nav.skipped_records.empty());
}

TEST(RinexNavV2, GpsRecordFields) {
  const NavData nav = ReadSample("gps_v210.05n");
  EXPECT_EQ(nav.NumEphemerides(), 2u);
  const KeplerEphemeris& e = OnlyKepler(nav, G(1));
  EXPECT_EQ(e.toc, Gpst(2005, 4, 2, 2, 0, 0));
  EXPECT_EQ(e.toc, GpsTime::FromWeekTow(1316, 525600.0));
  EXPECT_EQ(e.toe, GpsTime::FromWeekTow(1316, 525600.0));
  EXPECT_EQ(e.af0_s, 0.396659597754e-03);
  EXPECT_EQ(e.af1_s_per_s, 0.170530256582e-11);
  EXPECT_EQ(e.af2_s_per_s2, 0.0);
  EXPECT_EQ(e.iode, 140.0);
  EXPECT_EQ(e.crs_m, -0.521875000000e+02);
  EXPECT_EQ(e.delta_n_rad_per_s, 0.402659638965e-08);
  EXPECT_EQ(e.m0_rad, 0.287153499034e+01);
  EXPECT_EQ(e.cuc_rad, -0.267662107944e-05);
  EXPECT_EQ(e.eccentricity, 0.595761800651e-02);
  EXPECT_EQ(e.cus_rad, 0.417418777943e-05);
  EXPECT_EQ(e.sqrt_a_sqrtm, 0.515363647842e+04);
  EXPECT_EQ(e.toe_sow_s, 525600.0);
  EXPECT_EQ(e.cic_rad, 0.106170773506e-06);
  EXPECT_EQ(e.omega0_rad, -0.249318481774e+01);
  EXPECT_EQ(e.cis_rad, -0.931322574615e-07);
  EXPECT_EQ(e.i0_rad, 0.983391914449e+00);
  EXPECT_EQ(e.crc_m, 309.375);
  EXPECT_EQ(e.omega_rad, -0.165049681327e+01);
  EXPECT_EQ(e.omega_dot_rad_per_s, -0.788997134293e-08);
  EXPECT_EQ(e.idot_rad_per_s, -0.857178564240e-11);
  EXPECT_EQ(e.codes_on_l2, 1.0);
  EXPECT_EQ(e.week, 1316.0);
  EXPECT_EQ(e.l2p_data_flag, 0.0);
  EXPECT_EQ(e.accuracy_m, 1.0);
  EXPECT_EQ(e.health, 0.0);
  EXPECT_EQ(e.tgd_s, -0.325962901115e-08);
  EXPECT_EQ(e.tgd2_s, 0.0);
  EXPECT_EQ(e.iodc, 396.0);
  EXPECT_EQ(e.transmission_time_sow_s, 519576.0);
  EXPECT_EQ(e.fit_interval_h, 0.0);  // the last line stops after one field: blank = 0
  EXPECT_EQ(e.source_line, 9);
}

TEST(RinexNavV2, WeekModulo1024ResolvedNearToc) {
  // G12: toc Saturday 2005-04-02 23:59:44, toe 0 s of the next week, week written as 293
  // (= 1317 - 1024). The toe nearest toc is 16 s later, in week 1317.
  const NavData nav = ReadSample("gps_v210.05n");
  const KeplerEphemeris& e = OnlyKepler(nav, G(12));
  EXPECT_EQ(e.toc, Gpst(2005, 4, 2, 23, 59, 44));
  EXPECT_EQ(e.week, 293.0);  // as in the file
  EXPECT_EQ(e.toe, GpsTime::FromWeekTow(1317, 0.0));
  EXPECT_EQ(e.toe - e.toc, 16.0);
  EXPECT_EQ(e.af2_s_per_s2, 0.0);
  EXPECT_TRUE(std::signbit(e.af2_s_per_s2));  // "-0.000000000000D+00"
  EXPECT_EQ(e.fit_interval_h, 4.0);
}

// ---------------------------------------------------------------------------------------------
// RINEX 2.11 GLONASS (glonass_v211.20g).

TEST(RinexNavV2, GlonassRecords) {
  const NavData nav = ReadSample("glonass_v211.20g");
  ASSERT_EQ(nav.glonass.count(R(7)), 1u);
  const std::vector<GlonassEphemeris>& list = nav.glonass.at(R(7));
  ASSERT_EQ(list.size(), 2u);
  const GlonassEphemeris& g = list[0];
  // Epoch 2020-06-03 01:45:00 UTC = 01:45:18 GPST (18 leap seconds).
  EXPECT_EQ(g.toe, Gpst(2020, 6, 3, 1, 45, 0, TimeSystem::kUtc));
  EXPECT_EQ(g.toe, Gpst(2020, 6, 3, 1, 45, 18));
  EXPECT_EQ(g.clock_bias_s, -0.371783971786e-04);  // -TauN as in the file
  EXPECT_EQ(g.gamma_n, 0.909494701773e-12);
  // tk 6300 s of the UTC day (01:45), Wednesday: 3 * 86400 + 6300 s of the UTC week.
  EXPECT_EQ(g.message_frame_time_s, 265500.0);
  EXPECT_EQ(g.pos_ecef_m,
            Eigen::Vector3d(-0.579959423828e+04, 0.167127031250e+05, -0.183181684570e+05) * 1e3);
  EXPECT_EQ(g.vel_ecef_mps,
            Eigen::Vector3d(-0.365722656250e+00, -0.249414443970e+01, -0.215827465057e+01) * 1e3);
  EXPECT_EQ(g.acc_ecef_mps2, Eigen::Vector3d(-0.931322574616e-09, -0.0, 0.279396772385e-08) * 1e3);
  EXPECT_EQ(g.health, 0.0);
  EXPECT_EQ(g.frequency_number, 5);
  EXPECT_EQ(g.age_days, 0.0);
  // The second record, 2020-06-04 00:15 UTC, has tk = 86100 s (23:55) of the previous day.
  const GlonassEphemeris& h = list[1];
  EXPECT_EQ(h.toe, Gpst(2020, 6, 4, 0, 15, 18));
  EXPECT_EQ(h.message_frame_time_s, 3 * 86400.0 + 86100.0);
  EXPECT_EQ(h.age_days, 1.0);
}

TEST(RinexNavV2, GlonassHeader) {
  const NavData nav = ReadSample("glonass_v211.20g");
  ASSERT_EQ(nav.time_corrections.size(), 1u);
  // CORR TO SYSTEM TIME: -TauC, reference date 2020-06-03 (GPS week 2108, 259200 s).
  EXPECT_EQ(nav.time_corrections[0],
            (TimeSystemCorrection{"GLUT", 0.465661287308e-09, 0.0, 259200, 2108}));
  EXPECT_EQ(nav.leap_seconds, 18);
  EXPECT_FALSE(nav.gps_klobuchar.valid);
}

// ---------------------------------------------------------------------------------------------
// RINEX 3.02, one system per file as the HKSC files are (inline snippets).

constexpr char kHeaderV302Bds[] =
    "     3.02           N: GNSS NAV DATA    C: BEIDOU           RINEX VERSION / TYPE\n"
    "snippet             canyon              20200603 030439 UTC PGM / RUN BY / DATE\n"
    "BDSA   6.5193D-09  1.1921D-07 -8.3447D-07  1.3709D-06       IONOSPHERIC CORR\n"
    "BDSB   1.2493D+05 -6.7174D+05  6.2259D+06 -6.1604D+06       IONOSPHERIC CORR\n"
    "BDUT -3.7252902985D-09 0.000000000D+00 269585  752          TIME SYSTEM CORR\n"
    "     4     4   573     6                                    LEAP SECONDS\n"
    "                                                            END OF HEADER\n";
// C01 (GEO) as HKSC writes it: CRLF, blank spares in the middle, 80-column lines.
constexpr char kRecordV302Bds[] =
    "C01 2020 06 03 01 00 00-4.545237170532D-04 3.553779492904D-11 0.000000000000D+00\r\n"
    "     0.000000000000D+00 7.234687500000D+02 2.480103233893D-09-2.778642568405D+00\r\n"
    "     2.388143911958D-05 5.525798769668D-04 9.291339665651D-06 6.493336914063D+03\r\n"
    "     2.628000000000D+05 5.122274160385D-09-2.955072049698D+00-1.084990799427D-07\r\n"
    "     7.222540957536D-02-2.867812500000D+02 2.285250918696D+00-1.516134551238D-09\r\n"
    "     5.021637550229D-10                    7.520000000000D+02                   \r\n"
    "     2.000000000000D+00 0.000000000000D+00-5.199999986161D-09-1.019999995577D-08\r\n"
    "     2.628004000000D+05 0.000000000000D+00                                      \r\n";

TEST(RinexNavV3, BeidouTimesAndFields) {
  const Parsed<NavData> parsed =
      ReadRinexNav(std::string(kHeaderV302Bds) + kRecordV302Bds, "hksc155c.20b");
  ASSERT_TRUE(parsed.ok()) << parsed.errors[0].ToString();
  const NavData& nav = parsed.value;
  const KeplerEphemeris& e = OnlyKepler(nav, C(1));
  // toc label 2020-06-03 01:00:00 BDT = 01:00:14 GPST.
  EXPECT_EQ(e.toc, Gpst(2020, 6, 3, 1, 0, 14));
  EXPECT_EQ(e.toc, Gpst(2020, 6, 3, 1, 0, 0, TimeSystem::kBdt));
  // toe: BDT week 752, 262800 s (Wednesday 01:00 BDT) -> the same instant.
  EXPECT_EQ(e.toe, GpsTimeFromBdsWeekSow(752, 262800.0));
  EXPECT_EQ(e.toe, e.toc);
  EXPECT_EQ(e.week, 752.0);
  EXPECT_EQ(e.iode, 0.0);  // AODE
  EXPECT_EQ(e.idot_rad_per_s, 5.021637550229e-10);
  EXPECT_EQ(e.codes_on_l2, 0.0);  // blank spare
  EXPECT_EQ(e.accuracy_m, 2.0);
  EXPECT_EQ(e.health, 0.0);                  // SatH1
  EXPECT_EQ(e.tgd_s, -5.199999986161e-09);   // TGD1 B1/B3
  EXPECT_EQ(e.tgd2_s, -1.019999995577e-08);  // TGD2 B2/B3
  EXPECT_EQ(e.transmission_time_sow_s, 2.628004000000e+05);
  EXPECT_EQ(e.iodc, 0.0);  // AODC
  EXPECT_EQ(e.fit_interval_h, 0.0);
  EXPECT_TRUE(IsBeidouGeo(e.sat));
  // Header: BeiDou Klobuchar, BDUT, and LEAP SECONDS given as BDT - UTC = 4 s -> GPST - UTC.
  ASSERT_TRUE(nav.bds_klobuchar.valid);
  EXPECT_EQ(nav.bds_klobuchar.alpha[3], 1.3709e-06);
  EXPECT_EQ(nav.bds_klobuchar.beta[0], 1.2493e+05);
  EXPECT_FALSE(nav.gps_klobuchar.valid);
  ASSERT_EQ(nav.time_corrections.size(), 1u);
  EXPECT_EQ(nav.time_corrections[0],
            (TimeSystemCorrection{"BDUT", -3.7252902985e-09, 0.0, 269585, 752}));
  EXPECT_EQ(nav.leap_seconds, 18);
}

TEST(RinexNavV3, GalileoFields) {
  const std::string text =
      "     3.02           N: GNSS NAV DATA    E: GALILEO          RINEX VERSION / TYPE\n"
      "GAL    4.8250D+01 -1.1719D-02  7.5684D-03  0.0000D+00       IONOSPHERIC CORR\n"
      "GAUT  9.3132257462D-10 0.000000000D+00 259200 2108          TIME SYSTEM CORR\n"
      "GPGA  1.1641532183D-09 0.000000000D+00 259200 2108          TIME SYSTEM CORR\n"
      "                                                            END OF HEADER\n"
      "E02 2020 06 03 01 40 00 1.377395819873D-04 2.572164703452D-12 0.000000000000D+00\n"
      "     5.800000000000D+01 1.649375000000D+02 2.998339132532D-09 2.211814359243D+00\n"
      "     7.590278983116D-06 1.749964430928D-04 3.652647137642D-06 5.440604143143D+03\n"
      "     2.652000000000D+05 3.725290298462D-09 5.837213975849D-01 3.166496753693D-08\n"
      "     9.829733326249D-01 2.722500000000D+02 3.906885699757D-01-5.832385799422D-09\n"
      "     3.232277501208D-10 5.170000000000D+02 2.108000000000D+03 0.000000000000D+00\n"
      "     3.120000000000D+00 0.000000000000D+00-3.259629011154D-09-4.423782229424D-09\n"
      "     2.658550000000D+05\n";
  const Parsed<NavData> parsed = ReadRinexNav(text, "e.20l");
  ASSERT_TRUE(parsed.ok()) << parsed.errors[0].ToString();
  const KeplerEphemeris& e = OnlyKepler(parsed.value, E(2));
  EXPECT_EQ(e.toc, Gpst(2020, 6, 3, 1, 40, 0));  // GST = GPST
  EXPECT_EQ(e.toe, GpsTime::FromWeekTow(2108, 265200.0));
  EXPECT_EQ(e.iode, 58.0);          // IODnav
  EXPECT_EQ(e.codes_on_l2, 517.0);  // data sources: I/NAV E1-B, E5b, clock for E5b/E1
  EXPECT_EQ(static_cast<int>(e.codes_on_l2) & kGalileoInavE1B, kGalileoInavE1B);
  EXPECT_EQ(static_cast<int>(e.codes_on_l2) & kGalileoClockE5b, kGalileoClockE5b);
  EXPECT_EQ(e.accuracy_m, 3.12);             // SISA
  EXPECT_EQ(e.tgd_s, -3.259629011154e-09);   // BGD E5a/E1
  EXPECT_EQ(e.tgd2_s, -4.423782229424e-09);  // BGD E5b/E1
  EXPECT_EQ(e.iodc, 0.0);
  EXPECT_EQ(e.transmission_time_sow_s, 265855.0);
  ASSERT_TRUE(parsed.value.galileo_nequick_ai);
  EXPECT_EQ(*parsed.value.galileo_nequick_ai,
            (std::array<double, 3>{48.25, -1.1719e-02, 7.5684e-03}));
  ASSERT_EQ(parsed.value.time_corrections.size(), 2u);
  EXPECT_EQ(parsed.value.time_corrections[1].type, "GPGA");
}

TEST(RinexNavV3, GpsAndGlonassFields) {
  const std::string text =
      "     3.02           N: GNSS NAV DATA    M: MIXED            RINEX VERSION / TYPE\n"
      "GPSA   6.5193D-09  2.2352D-08 -5.9605D-08 -1.1921D-07       IONOSPHERIC CORR\n"
      "GPSB   8.6016D+04  9.8304D+04 -6.5536D+04 -5.2429D+05       IONOSPHERIC CORR\n"
      "    18    18  1929     7                                    LEAP SECONDS\n"
      "                                                            END OF HEADER\n"
      "G01 2020 06 03 01 59 44-3.874986432493D-04-2.046363078989D-12 0.000000000000D+00\n"
      "     1.500000000000D+01-1.981250000000D+01 3.938021020389D-09-1.189473051150D+00\n"
      "    -9.033828973770D-07 9.922643424943D-03 1.144036650658D-05 5.153627862930D+03\n"
      "     2.663840000000D+05 2.011656761169D-07 2.949059940618D+00 6.705522537231D-08\n"
      "     9.806272743078D-01 1.677187500000D+02 7.839507215285D-01-7.684605840552D-09\n"
      "     4.478757920090D-10 1.000000000000D+00 2.108000000000D+03 0.000000000000D+00\n"
      "     2.000000000000D+00 0.000000000000D+00 5.122274160385D-09 1.500000000000D+01\n"
      "     2.591100000000D+05                   \n"
      "R02 2020 06 03 01 45 00 4.297532141209D-04 9.094947017729D-13 2.646000000000D+05\n"
      "     1.822708349609D+04 7.259874343872D-01-2.793967723846D-09 0.000000000000D+00\n"
      "     1.644482324219D+04 6.109828948975D-01-0.000000000000D+00-4.000000000000D+00\n"
      "     6.873319824219D+03-3.414318084717D+00-0.000000000000D+00 0.000000000000D+00\n";
  const Parsed<NavData> parsed = ReadRinexNav(text, "m.20p");
  ASSERT_TRUE(parsed.ok()) << parsed.errors[0].ToString();
  const KeplerEphemeris& e = OnlyKepler(parsed.value, G(1));
  EXPECT_EQ(e.toc, Gpst(2020, 6, 3, 1, 59, 44));
  EXPECT_EQ(e.toe, GpsTime::FromWeekTow(2108, 266384.0));
  EXPECT_EQ(e.sqrt_a_sqrtm, 5.153627862930e+03);
  EXPECT_EQ(e.iodc, 15.0);
  EXPECT_EQ(e.fit_interval_h, 0.0);  // blank
  const GlonassEphemeris& g = parsed.value.glonass.at(R(2)).at(0);
  EXPECT_EQ(g.toe, Gpst(2020, 6, 3, 1, 45, 18));
  EXPECT_EQ(g.message_frame_time_s, 264600.0);  // RINEX 3: already seconds of the UTC week
  EXPECT_EQ(g.frequency_number, -4);
  EXPECT_EQ(g.pos_ecef_m.z(), 6.873319824219e+03 * 1e3);
  EXPECT_EQ(g.vel_ecef_mps.y(), 6.109828948975e-01 * 1e3);
  EXPECT_EQ(parsed.value.leap_seconds, 18);
  EXPECT_EQ(parsed.value.gps_klobuchar.beta[3], -5.2429e+05);
}

TEST(RinexNavV3, CrlfAndLfReadTheSame) {
  const std::string lf = Slurp(TestDataPath("rinex/nav/mixed_v304.rnx"));
  std::string crlf;
  for (char c : lf) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  const Parsed<NavData> a = ReadRinexNav(lf, "lf");
  const Parsed<NavData> b = ReadRinexNav(crlf, "crlf");
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a.value.kepler, b.value.kepler);
  EXPECT_EQ(a.value.glonass, b.value.glonass);
  EXPECT_EQ(a.value.NumEphemerides(), 6u);
}

// ---------------------------------------------------------------------------------------------
// RINEX 3.04 mixed (mixed_v304.rnx) and 3.05 GLONASS (glonass_v305.rnx).

TEST(RinexNavV3, MixedV304Content) {
  const NavData nav = ReadSample("mixed_v304.rnx");
  EXPECT_DOUBLE_EQ(nav.version, 3.04);
  // G05, R07, E11, C08, J01, I03 stored; the SBAS record is counted.
  EXPECT_EQ(nav.NumEphemerides(), 6u);
  EXPECT_EQ(nav.kepler.size(), 5u);
  EXPECT_EQ(nav.skipped_records, (std::map<std::string, int>{{"EPH S SBAS", 1}}));
  // Header.
  EXPECT_EQ(nav.gps_klobuchar.alpha[0], 6.5193e-09);
  EXPECT_EQ(nav.qzss_klobuchar.alpha,
            (std::array<double, 4>{2.7940e-08, -1.4900e-08, -4.1720e-07, 6.5570e-07}));
  EXPECT_EQ(nav.qzss_klobuchar.beta[3], -4.5880e+05);
  EXPECT_TRUE(nav.qzss_klobuchar.valid);
  EXPECT_TRUE(nav.bds_klobuchar.valid);  // the 3.04 time mark / satellite columns are read past
  EXPECT_EQ(nav.bds_klobuchar.beta[2], 6.2259e+06);
  EXPECT_EQ(nav.leap_seconds, 18);
  ASSERT_EQ(nav.time_corrections.size(), 2u);
  EXPECT_EQ(nav.time_corrections[0],
            (TimeSystemCorrection{"GPUT", -2.7939677238e-09, -7.993605777e-15, 503808, 2108}));

  const KeplerEphemeris& g = OnlyKepler(nav, G(5));
  EXPECT_EQ(g.toc, Gpst(2020, 6, 3, 2, 0, 0));
  EXPECT_EQ(g.toe, g.toc);
  EXPECT_EQ(g.sqrt_a_sqrtm, 5153.6);
  EXPECT_EQ(g.iode, 45.0);
  EXPECT_EQ(g.fit_interval_h, 4.0);
  EXPECT_EQ(g.source_line, 15);

  // Galileo: the spare after the week is left out and the last line holds only one field.
  const KeplerEphemeris& e = OnlyKepler(nav, E(11));
  EXPECT_EQ(e.toe, GpsTime::FromWeekTow(2108, 265200.0));
  EXPECT_EQ(e.transmission_time_sow_s, 265855.0);
  EXPECT_EQ(e.tgd2_s, -2.095475792885e-09);

  // BeiDou IGSO C08: BDT toc, AODC from the last line.
  const KeplerEphemeris& c = OnlyKepler(nav, C(8));
  EXPECT_EQ(c.toc, Gpst(2020, 6, 3, 1, 0, 14));
  EXPECT_EQ(c.toe, c.toc);
  EXPECT_EQ(c.iodc, 1.0);
  EXPECT_EQ(c.i0_rad, 0.9522540957536);
  EXPECT_FALSE(IsBeidouGeo(c.sat));

  // QZSS: GPS layout, QZSST = GPST.
  const KeplerEphemeris& q = OnlyKepler(nav, J(1));
  EXPECT_EQ(q.toc, Gpst(2020, 6, 3, 1, 0, 0));
  EXPECT_EQ(q.iodc, 888.0);
  EXPECT_EQ(q.tgd_s, -4.656612873077e-09);
  EXPECT_EQ(q.transmission_time_sow_s, 259218.0);

  // IRNSS: IODEC in iode, TGD, IRN week GPS-aligned.
  const KeplerEphemeris& n = OnlyKepler(nav, I(3));
  EXPECT_EQ(n.toc, Gpst(2020, 6, 3, 0, 0, 0));
  EXPECT_EQ(n.toe, GpsTime::FromWeekTow(2108, 259200.0));
  EXPECT_EQ(n.iode, 12.0);
  EXPECT_EQ(n.tgd_s, -1.5e-09);
  EXPECT_EQ(n.transmission_time_sow_s, 258000.0);

  const GlonassEphemeris& r = nav.glonass.at(R(7)).at(0);
  EXPECT_EQ(r.toe, Gpst(2020, 6, 3, 1, 45, 18));
  EXPECT_EQ(r.age_days, 3.0);
  EXPECT_EQ(r.message_frame_time_s, 264600.0);
}

TEST(RinexNavV3, GlonassFifthLineOfV305) {
  const NavData nav = ReadSample("glonass_v305.rnx");
  ASSERT_EQ(nav.glonass.size(), 2u);
  const GlonassEphemeris& r7 = nav.glonass.at(R(7)).at(0);  // 5 lines
  const GlonassEphemeris& r8 = nav.glonass.at(R(8)).at(0);  // 4 lines
  EXPECT_EQ(r7.age_days, 3.0);
  EXPECT_EQ(r7.source_line, 6);
  EXPECT_EQ(r8.source_line, 11);
  EXPECT_EQ(r8.frequency_number, 6);
  EXPECT_EQ(r8.pos_ecef_m.x(), -4.602070312500e+02 * 1e3);
  EXPECT_EQ(nav.time_corrections.at(0).type, "GLUT");
}

// ---------------------------------------------------------------------------------------------
// RINEX 4.00 (mixed_v400.rnx).

TEST(RinexNavV4, EphemerisIonosphereAndSkippedRecords) {
  const NavData nav = ReadSample("mixed_v400.rnx");
  EXPECT_DOUBLE_EQ(nav.version, 4.00);
  // LNAV, INAV, D1 and FDMA become ephemerides.
  EXPECT_EQ(nav.NumEphemerides(), 4u);
  EXPECT_EQ(OnlyKepler(nav, G(5)).sqrt_a_sqrtm, 5153.6);
  EXPECT_EQ(OnlyKepler(nav, E(11)).codes_on_l2, 517.0);
  EXPECT_EQ(OnlyKepler(nav, C(8)).toc, Gpst(2020, 6, 3, 1, 0, 14));
  EXPECT_EQ(nav.glonass.at(R(7)).at(0).toe, Gpst(2020, 6, 3, 1, 45, 18));
  // Everything else is counted by kind.
  EXPECT_EQ(nav.skipped_records,
            (std::map<std::string, int>{
                {"EOP G CNVX", 1}, {"EPH G CNAV", 1}, {"EPH S SBAS", 1}, {"STO G LNAV", 1}}));
  // ION records: GPS LNAV and BeiDou D1D2 Klobuchar, Galileo IFNV NeQuick-G.
  ASSERT_TRUE(nav.gps_klobuchar.valid);
  EXPECT_EQ(nav.gps_klobuchar.alpha,
            (std::array<double, 4>{
                6.519258022308e-09, 2.235174179077e-08, -5.960464477539e-08, -1.192092895508e-07}));
  EXPECT_EQ(nav.gps_klobuchar.beta,
            (std::array<double, 4>{
                8.601600000000e+04, 9.830400000000e+04, -6.553600000000e+04, -5.242880000000e+05}));
  ASSERT_TRUE(nav.bds_klobuchar.valid);
  EXPECT_EQ(nav.bds_klobuchar.alpha[3], 1.370906829834e-06);
  EXPECT_EQ(nav.bds_klobuchar.beta[3], -6.160384000000e+06);
  EXPECT_FALSE(nav.qzss_klobuchar.valid);
  ASSERT_TRUE(nav.galileo_nequick_ai);
  EXPECT_EQ(*nav.galileo_nequick_ai,
            (std::array<double, 3>{48.25, -1.171875e-02, 7.568359375e-03}));
  EXPECT_EQ(nav.leap_seconds, 18);
}

TEST(RinexNavV4, SameEphemeridesAsRinex3) {
  // The RINEX 4 EPH records carry the same sets as the 3.04 sample: equal field by field.
  const NavData v3 = ReadSample("mixed_v304.rnx");
  const NavData v4 = ReadSample("mixed_v400.rnx");
  for (const SatId sat : {G(5), E(11), C(8)}) {
    EXPECT_EQ(v3.kepler.at(sat), v4.kepler.at(sat)) << sat.ToString();
  }
  EXPECT_EQ(v3.glonass.at(R(7)), v4.glonass.at(R(7)));
  EXPECT_NE(v3.kepler.at(G(5))[0].source_line, v4.kepler.at(G(5))[0].source_line);
}

TEST(RinexNavV4, LaterIonRecordsAreCounted) {
  std::string text = Slurp(TestDataPath("rinex/nav/mixed_v400.rnx"));
  text +=
      "> ION G05 LNAV\n"
      "    2020 06 03 04 00 00 1.000000000000E-08 2.000000000000E-08 3.000000000000E-08\n"
      "     4.000000000000E-08 5.000000000000E+04 6.000000000000E+04 7.000000000000E+04\n"
      "     8.000000000000E+04\n";
  const Parsed<NavData> parsed = ReadRinexNav(text, "v4");
  ASSERT_TRUE(parsed.ok()) << parsed.errors[0].ToString();
  EXPECT_EQ(parsed.value.gps_klobuchar.alpha[0], 6.519258022308e-09);  // the first set is kept
  EXPECT_EQ(parsed.value.skipped_records.at("ION G LNAV"), 1);
}

// ---------------------------------------------------------------------------------------------
// Malformed input: the corpus in tests/data/rinex/bad_nav (README.md describes each file).

struct BadCase {
  const char* file;
  const char* first_error;  // Diagnostic::ToString() of the first error
  std::size_t num_errors;
  std::size_t num_ephemerides;  // what was still read
};

const std::vector<BadCase>& BadCases() {
  static const std::vector<BadCase> kCases = {
      {"bad_glonass_frequency.rnx",
       "bad_glonass_frequency.rnx:17: frequency number of R07: expected a whole number in "
       "[-7, 13], got 25",
       1,
       0},
      {"bad_header_values.05n",
       "bad_header_values.05n:3: ION ALPHA: expected a number, got '0.1490D-O7'",
       2,
       2},
      {"bad_number.20n",
       "bad_number.20n:6: sqrt(A) of G05: expected a number, got '5.1536D+O3'",
       1,
       1},
      {"bad_satellite_id.rnx",
       "bad_satellite_id.rnx:15: satellite id: expected a system letter G, R, E, C, J, S or I "
       "and a number, got 'X05'",
       2,
       1},
      {"binary_garbage.rnx",
       "binary_garbage.rnx:12: record: expected a record starting with a satellite id, got "
       "'\\x00\\x01\\x02\\xff\\xfe\\x89PNG' (4 lines skipped)",
       1,
       2},
      {"empty.rnx", "empty.rnx: empty file, expected a RINEX navigation header", 1, 0},
      {"glonass_in_gps.05n",
       "glonass_in_gps.05n:9: ephemeris of G07: truncated record: 4 of the 8 lines of a GPS "
       "ephemeris, line 13 starts another record (a GLONASS record in a GPS navigation file?)",
       1,
       2},
      {"gps_in_glonass.20g",
       "gps_in_glonass.20g:9: frequency number of R01: expected a whole number in [-7, 13], "
       "got 5153.63647842",
       2,
       2},
      {"header_only.rnx",
       "header_only.rnx:3: END OF HEADER: missing: the file ends inside the header",
       1,
       0},
      {"invalid_epoch.rnx",
       "invalid_epoch.rnx:15: epoch of G05: invalid date and time 2020-06-31 02:00:00",
       3,
       0},
      {"missing_end_of_header.rnx",
       "missing_end_of_header.rnx:3: END OF HEADER: missing before the first record",
       1,
       1},
      {"multiple_errors.rnx",
       "multiple_errors.rnx:16: IODE of G05: expected a number, got '4.5000000000x0D+01'",
       4,
       1},
      {"nan_inf.rnx", "nan_inf.rnx:4: af0 of G05: expected a finite number, got 'NaN'", 2, 0},
      {"not_rinex.txt",
       "not_rinex.txt:1: RINEX VERSION / TYPE: expected on the first line of a RINEX file, got "
       "'Hello, this is a shopping list, not a RI'...",
       1,
       0},
      {"observation_file.20o",
       "observation_file.20o:1: RINEX VERSION / TYPE: expected a navigation file, got an "
       "observation file (type 'O')",
       1,
       0},
      {"truncated_record.rnx",
       "truncated_record.rnx:4: ephemeris of G05: truncated record: 5 of the 8 lines of a GPS "
       "ephemeris, line 9 starts another record",
       2,
       1},
      {"unknown_version.rnx",
       "unknown_version.rnx:1: RINEX VERSION / TYPE: unknown version '5.00', expected 2.xx, "
       "3.xx or 4.xx",
       1,
       0},
      {"v4_bad_records.rnx",
       "v4_bad_records.rnx:6: record type: expected EPH, STO, EOP or ION after '>', got "
       "'> XYZ G05 LNAV'",
       3,
       1},
  };
  return kCases;
}

class RinexNavBadFile : public ::testing::TestWithParam<BadCase> {};

TEST_P(RinexNavBadFile, FirstDiagnosticAndCount) {
  const BadCase& c = GetParam();
  const std::string text = Slurp(TestDataPath(std::string("rinex/bad_nav/") + c.file));
  const Parsed<NavData> parsed = ReadRinexNav(text, c.file);
  ASSERT_FALSE(parsed.ok());
  EXPECT_EQ(parsed.errors.front().ToString(), c.first_error);
  EXPECT_EQ(parsed.errors.size(), c.num_errors);
  for (const Diagnostic& d : parsed.errors) EXPECT_EQ(d.file, c.file);
  EXPECT_EQ(parsed.value.NumEphemerides(), c.num_ephemerides);
}

INSTANTIATE_TEST_SUITE_P(Corpus,
                         RinexNavBadFile,
                         ::testing::ValuesIn(BadCases()),
                         [](const ::testing::TestParamInfo<BadCase>& info) {
                           std::string name = info.param.file;
                           for (char& ch : name) {
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           }
                           return name;
                         });

TEST(RinexNavBadFiles, EveryCorpusFileHasACase) {
  std::set<std::string> listed;
  for (const BadCase& c : BadCases()) listed.insert(c.file);
  std::set<std::string> present;
  for (const auto& entry : std::filesystem::directory_iterator(TestDataPath("rinex/bad_nav"))) {
    const std::string name = entry.path().filename().string();
    if (name != "README.md") present.insert(name);
  }
  EXPECT_EQ(listed, present);
  EXPECT_GE(present.size(), 10u);
}

TEST(RinexNavBadFiles, MultipleErrorsAreAllReported) {
  const std::string name = "multiple_errors.rnx";
  const Parsed<NavData> parsed = ReadRinexNav(Slurp(TestDataPath("rinex/bad_nav/" + name)), name);
  std::vector<std::string> messages;
  for (const Diagnostic& d : parsed.errors) messages.push_back(d.ToString());
  EXPECT_EQ(
      messages,
      (std::vector<std::string>{
          "multiple_errors.rnx:16: IODE of G05: expected a number, got '4.5000000000x0D+01'",
          "multiple_errors.rnx:26: toe of E11: expected seconds of week in [0, 604800), got 700000",
          "multiple_errors.rnx:36: BDT week of C08: expected a whole week number, got 752.5",
          "multiple_errors.rnx:50: spare of G09: expected a number, got 'extra'"}));
  // The one good record (R08) is kept, the four bad ones are not.
  EXPECT_EQ(parsed.value.glonass.count(R(8)), 1u);
  EXPECT_EQ(parsed.value.NumEphemerides(), 1u);
}

TEST(RinexNavBadFiles, MaxErrorsStopsReading) {
  const std::string text = Slurp(TestDataPath("rinex/bad_nav/multiple_errors.rnx"));
  RinexNavReadOptions options;
  options.max_errors = 2;
  const Parsed<NavData> parsed = ReadRinexNav(text, "m.rnx", options);
  ASSERT_EQ(parsed.errors.size(), 3u);
  EXPECT_EQ(parsed.errors[2].ToString(),
            "m.rnx:26: too many errors (max_errors = 2), stopped reading");
}

TEST(RinexNavBadFiles, OptionsNameTheInvalidMember) {
  EXPECT_EQ(RinexNavReadOptions{}.Validate(), "");
  RinexNavReadOptions o;
  o.max_errors = -5;
  EXPECT_EQ(o.Validate(), "RinexNavReadOptions::max_errors = -5, must be >= 1");
}

TEST(RinexNavBadFiles, FileErrorsCarryThePath) {
  const std::string path = TestDataPath("rinex/bad_nav/bad_number.20n");
  const Parsed<NavData> parsed = ReadRinexNavFile(path);
  ASSERT_EQ(parsed.errors.size(), 1u);
  EXPECT_EQ(parsed.errors[0].ToString(),
            path + ":6: sqrt(A) of G05: expected a number, got '5.1536D+O3'");

  const Parsed<NavData> missing = ReadRinexNavFile("/nonexistent/brdc.20n");
  ASSERT_EQ(missing.errors.size(), 1u);
  EXPECT_EQ(missing.errors[0].ToString(),
            "/nonexistent/brdc.20n: cannot open the file: No such file or directory");
}

TEST(RinexNavBadFiles, OutOfRangeNumberAndUnknownHeaderLabel) {
  std::string text = Slurp(TestDataPath("rinex/nav/mixed_v304.rnx"));
  const std::string marker =
      "                                                            END OF HEADER";
  text.replace(text.find(marker),
               0,
               "STATION X                                                   MARKER NAME\n");
  text.replace(text.find(" 5.153600000000D+03"), 19, " 5.153600000000D+99");
  text.replace(text.find("-1.193750000000D+01"), 19, "    1.0000000D+9999");
  const Parsed<NavData> parsed = ReadRinexNav(text, "x.rnx");
  ASSERT_EQ(parsed.errors.size(), 1u);
  EXPECT_EQ(parsed.errors[0].ToString(),
            "x.rnx:17: Crs of G05: expected a number within the range of a double, got "
            "'1.0000000D+9999'");
  EXPECT_EQ(parsed.value.skipped_records.at("header MARKER NAME"), 1);
}

// ---------------------------------------------------------------------------------------------
// Several files.

TEST(RinexNavFiles, MergedFromSeveralFiles) {
  const Parsed<NavData> parsed = ReadRinexNavFiles({TestDataPath("rinex/nav/gps_v210.05n"),
                                                    TestDataPath("rinex/nav/mixed_v304.rnx"),
                                                    TestDataPath("rinex/nav/mixed_v400.rnx"),
                                                    TestDataPath("rinex/bad_nav/bad_number.20n")});
  ASSERT_EQ(parsed.errors.size(), 1u);
  EXPECT_EQ(parsed.errors[0].line, 6);
  const NavData& nav = parsed.value;
  // 2 (2.10) + 6 (3.04) + 0 new of 4 (4.00 repeats 3.04) + 1 (E12 of bad_number.20n).
  EXPECT_EQ(nav.NumEphemerides(), 9u);
  EXPECT_DOUBLE_EQ(nav.version, 2.10);  // the first header is kept
  EXPECT_EQ(nav.gps_klobuchar.alpha[0], 0.1118e-07);
  EXPECT_EQ(nav.leap_seconds, 13);
  EXPECT_EQ(nav.comments.size(), 3u);
  EXPECT_EQ(nav.skipped_records.at("EPH S SBAS"), 2);  // one from 3.04, one from 4.00
  EXPECT_EQ(nav.skipped_records.at("EPH G CNAV"), 1);
  EXPECT_EQ(nav.time_corrections.size(), 2u);  // GPUT (from 2.10), BDUT
  EXPECT_EQ(nav.time_corrections[0].reference_week, 1316);
}

// ---------------------------------------------------------------------------------------------
// NavData methods.

KeplerEphemeris MakeKepler(SatId sat, int tow_s, double af0) {
  KeplerEphemeris e;
  e.sat = sat;
  e.toe = GpsTime::FromWeekTow(2108, tow_s);
  e.toc = e.toe;
  e.toe_sow_s = tow_s;
  e.week = 2108;
  e.af0_s = af0;
  return e;
}

TEST(NavData, EqualityIgnoresSourceLineOnly) {
  KeplerEphemeris a = MakeKepler(G(3), 7200, 1e-4);
  KeplerEphemeris b = a;
  b.source_line = 99;
  EXPECT_EQ(a, b);
  b.fit_interval_h = 4.0;
  EXPECT_FALSE(a == b);
  GlonassEphemeris g;
  g.sat = R(1);
  GlonassEphemeris h = g;
  h.source_line = 5;
  EXPECT_EQ(g, h);
  h.acc_ecef_mps2.z() = 1e-6;
  EXPECT_FALSE(g == h);
  h = g;
  h.frequency_number = -7;
  EXPECT_FALSE(g == h);
}

TEST(NavData, NormalizeSortsByToeAndRemovesExactDuplicates) {
  NavData nav;
  const KeplerEphemeris late = MakeKepler(G(3), 14400, 3e-4);
  const KeplerEphemeris early = MakeKepler(G(3), 7200, 1e-4);
  KeplerEphemeris early_other = early;  // same toe, different set (like Galileo I/NAV + F/NAV)
  early_other.codes_on_l2 = 258;
  KeplerEphemeris early_copy = early;
  early_copy.source_line = 42;
  nav.kepler[G(3)] = {late, early, early_other, early_copy, late};
  nav.Normalize();
  const auto& list = nav.kepler[G(3)];
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[0], early);
  EXPECT_EQ(list[1], early_other);
  EXPECT_EQ(list[2], late);
  EXPECT_EQ(nav.NumEphemerides(), 3u);
}

TEST(NavData, MergeKeepsFirstHeaderAndDeduplicates) {
  NavData a;
  a.program = "first";
  a.kepler[G(3)] = {MakeKepler(G(3), 7200, 1e-4)};
  a.time_corrections = {{"GPUT", 1e-9, 0.0, 0, 2108}};
  a.skipped_records["EPH S SBAS"] = 2;
  NavData b;
  b.program = "second";
  b.kepler[G(3)] = {MakeKepler(G(3), 7200, 1e-4), MakeKepler(G(3), 0, 5e-5)};
  b.kepler[E(1)] = {MakeKepler(E(1), 600, 2e-4)};
  GlonassEphemeris g;
  g.sat = R(9);
  b.glonass[R(9)] = {g, g};
  b.gps_klobuchar.valid = true;
  b.gps_klobuchar.alpha[0] = 1e-8;
  b.leap_seconds = 18;
  b.time_corrections = {{"GPUT", 2e-9, 0.0, 0, 2108}, {"GAUT", 3e-9, 0.0, 0, 2108}};
  b.skipped_records["EPH S SBAS"] = 1;
  b.skipped_records["STO G LNAV"] = 4;
  b.comments = {"from b"};
  a.Merge(b);
  EXPECT_EQ(a.program, "first");
  EXPECT_EQ(a.NumEphemerides(), 4u);  // G03 x2, E01, R09 once
  EXPECT_EQ(a.kepler[G(3)][0].toe_sow_s, 0.0);
  EXPECT_EQ(a.kepler[G(3)][1].toe_sow_s, 7200.0);
  EXPECT_EQ(a.glonass[R(9)].size(), 1u);
  EXPECT_TRUE(a.gps_klobuchar.valid);  // taken from b, a had none
  EXPECT_EQ(a.leap_seconds, 18);
  ASSERT_EQ(a.time_corrections.size(), 2u);
  EXPECT_EQ(a.time_corrections[0].a0_s, 1e-9);  // a's GPUT kept
  EXPECT_EQ(a.time_corrections[1].type, "GAUT");
  EXPECT_EQ(a.skipped_records, (std::map<std::string, int>{{"EPH S SBAS", 3}, {"STO G LNAV", 4}}));
  EXPECT_EQ(a.comments, std::vector<std::string>{"from b"});
}

// ---------------------------------------------------------------------------------------------
// Writer.

std::string WriteToString(const NavData& nav) {
  std::ostringstream out;
  RinexNavWriteOptions options;
  options.program = "canyon-test";
  options.run_by = "tests";
  options.date = "20240101 000000 UTC";
  const std::string error = WriteRinexNav(nav, out, options);
  EXPECT_EQ(error, "");
  return out.str();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(RinexNavWrite, HeaderLayout) {
  const std::vector<std::string> lines = Lines(WriteToString(ReadSample("mixed_v304.rnx")));
  const std::vector<std::string> expected = {
      "     3.04           N: GNSS NAV DATA    M: MIXED            RINEX VERSION / TYPE",
      "canyon-test         tests               20240101 000000 UTC PGM / RUN BY / DATE",
      "hand-written mixed sample (RINEX 3.04), see README.md       COMMENT",
      "GAL    4.8250E+01 -1.1719E-02  7.5684E-03  0.0000E+00       IONOSPHERIC CORR",
      "GPSA   6.5193E-09  2.2352E-08 -5.9605E-08 -1.1921E-07       IONOSPHERIC CORR",
      "GPSB   8.6016E+04  9.8304E+04 -6.5536E+04 -5.2429E+05       IONOSPHERIC CORR",
      "QZSA   2.7940E-08 -1.4900E-08 -4.1720E-07  6.5570E-07       IONOSPHERIC CORR",
      "QZSB   1.3720E+05 -1.6380E+05  1.3110E+05 -4.5880E+05       IONOSPHERIC CORR",
      "BDSA   6.5193E-09  1.1921E-07 -8.3447E-07  1.3709E-06       IONOSPHERIC CORR",
      "BDSB   1.2493E+05 -6.7174E+05  6.2259E+06 -6.1604E+06       IONOSPHERIC CORR",
      "GPUT -2.7939677238E-09-7.993605777E-15 503808 2108          TIME SYSTEM CORR",
      "BDUT -3.7252902985E-09 0.000000000E+00 269585  752          TIME SYSTEM CORR",
      "    18                                                      LEAP SECONDS",
      "                                                            END OF HEADER",
  };
  ASSERT_GT(lines.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(lines[i], expected[i]) << i;
}

TEST(RinexNavWrite, RecordLayoutAndTimeScales) {
  const std::vector<std::string> lines = Lines(WriteToString(ReadSample("mixed_v304.rnx")));
  const auto find = [&](const std::string& prefix) -> std::size_t {
    for (std::size_t i = 0; i < lines.size(); ++i) {
      if (lines[i].rfind(prefix, 0) == 0) return i;
    }
    ADD_FAILURE() << "no line starting with " << prefix;
    return 0;
  };
  // GPS: 8 lines, D19.12 with E, 4 per line after 4 columns.
  const std::size_t g = find("G05 ");
  EXPECT_EQ(lines[g],
            "G05 2020 06 03 02 00 00 1.234567890123E-04-2.273736754432E-12 0.000000000000E+00");
  EXPECT_EQ(lines[g + 3],
            "     2.664000000000E+05 1.000000000000E-07-2.000000000000E+00-3.000000000000E-08");
  EXPECT_EQ(lines[g + 5],
            "     2.000000000000E-10 1.000000000000E+00 2.108000000000E+03 0.000000000000E+00");
  EXPECT_EQ(lines[g + 7], "     2.592000000000E+05 4.000000000000E+00");
  // GLONASS: the epoch is the UTC label of tb, positions back in km.
  const std::size_t r = find("R07 ");
  EXPECT_EQ(lines[r],
            "R07 2020 06 03 01 45 00-3.717839717865E-05 9.094947017729E-13 2.646000000000E+05");
  EXPECT_EQ(lines[r + 1],
            "    -5.799594238281E+03-3.657226562500E-01-9.313225746155E-10 0.000000000000E+00");
  EXPECT_EQ(lines[r + 2],
            "     1.671270312500E+04-2.494144439697E+00 0.000000000000E+00 5.000000000000E+00");
  // BeiDou: the epoch is the BDT label (GPST - 14 s), the week a BDT week.
  const std::size_t c = find("C08 ");
  EXPECT_EQ(lines[c],
            "C08 2020 06 03 01 00 00-4.545237170532E-04 3.553779492904E-11 0.000000000000E+00");
  EXPECT_EQ(lines[c + 5],
            "     5.021637550229E-10 0.000000000000E+00 7.520000000000E+02 0.000000000000E+00");
  EXPECT_EQ(lines[c + 7], "     2.628004000000E+05 1.000000000000E+00");
  // Galileo: the last line holds the transmission time only.
  const std::size_t e = find("E11 ");
  EXPECT_EQ(lines[e + 5], "     2.196520049180E-10 5.170000000000E+02 2.108000000000E+03");
  EXPECT_EQ(lines[e + 7], "     2.658550000000E+05");
  // Order: GPS, GLONASS, Galileo, BeiDou, QZSS, IRNSS; no SBAS.
  EXPECT_LT(g, r);
  EXPECT_LT(r, e);
  EXPECT_LT(e, c);
  EXPECT_LT(c, find("J01 "));
  EXPECT_LT(find("J01 "), find("I03 "));
  EXPECT_EQ(lines.size(), 14u + 8 * 5 + 4);
}

// |a - b| <= rel * |b|: a value written with a limited number of significant digits.
void ExpectRelNear(double a, double b, double rel, const std::string& what) {
  EXPECT_LE(std::abs(a - b), rel * std::abs(b)) << what << ": " << a << " vs " << b;
}

// Header values go through the RINEX 3.04 header formats: IONOSPHERIC CORR D12.4 (5
// significant digits), TIME SYSTEM CORR D17.10 and D16.9 (11 and 10 digits). Values read from
// RINEX 2/3 headers already have at most those digits and come back exactly; those of RINEX 4
// ION records (D19.12) or RINEX 2 DELTA-UTC (D19.12) are rounded to them.
void ExpectHeaderRoundTrip(const NavData& back, const NavData& original) {
  const auto klobuchar = [&](const KlobucharParams& b, const KlobucharParams& o, const char* name) {
    EXPECT_EQ(b.valid, o.valid) << name;
    for (int k = 0; k < 4; ++k) {
      ExpectRelNear(b.alpha[k], o.alpha[k], 5e-5, std::string(name) + " alpha");
      ExpectRelNear(b.beta[k], o.beta[k], 5e-5, std::string(name) + " beta");
    }
  };
  klobuchar(back.gps_klobuchar, original.gps_klobuchar, "GPS");
  klobuchar(back.bds_klobuchar, original.bds_klobuchar, "BDS");
  klobuchar(back.qzss_klobuchar, original.qzss_klobuchar, "QZSS");
  ASSERT_EQ(back.galileo_nequick_ai.has_value(), original.galileo_nequick_ai.has_value());
  if (original.galileo_nequick_ai) {
    for (int k = 0; k < 3; ++k) {
      ExpectRelNear((*back.galileo_nequick_ai)[k], (*original.galileo_nequick_ai)[k], 5e-5, "ai");
    }
  }
  ASSERT_EQ(back.time_corrections.size(), original.time_corrections.size());
  for (std::size_t i = 0; i < original.time_corrections.size(); ++i) {
    const TimeSystemCorrection& b = back.time_corrections[i];
    const TimeSystemCorrection& o = original.time_corrections[i];
    EXPECT_EQ(b.type, o.type);
    ExpectRelNear(b.a0_s, o.a0_s, 5e-11, o.type + " a0");
    ExpectRelNear(b.a1_s_per_s, o.a1_s_per_s, 5e-10, o.type + " a1");
    EXPECT_EQ(b.reference_sow, o.reference_sow);
    EXPECT_EQ(b.reference_week, o.reference_week);
  }
  EXPECT_EQ(back.leap_seconds, original.leap_seconds);
  EXPECT_EQ(back.comments, original.comments);
}

// Ephemerides come back exactly: D19.12 carries 13 significant digits, as many as the files
// that were read.
void ExpectRoundTrip(const NavData& original) {
  const std::string text = WriteToString(original);
  const Parsed<NavData> back = ReadRinexNav(text, "written.rnx");
  for (const Diagnostic& d : back.errors) ADD_FAILURE() << d.ToString();
  EXPECT_EQ(back.value.kepler, original.kepler);
  EXPECT_EQ(back.value.glonass, original.glonass);
  ExpectHeaderRoundTrip(back.value, original);
}

TEST(RinexNavWrite, RoundTripOfSamples) {
  ExpectRoundTrip(ReadSample("mixed_v304.rnx"));
  ExpectRoundTrip(ReadSample("glonass_v305.rnx"));
  ExpectRoundTrip(ReadSample("mixed_v400.rnx"));
  ExpectRoundTrip(ReadSample("glonass_v211.20g"));  // tk already converted to the UTC week
}

TEST(RinexNavWrite, HeaderOfRinex3ComesBackExactly) {
  const NavData original = ReadSample("mixed_v304.rnx");
  const Parsed<NavData> back = ReadRinexNav(WriteToString(original), "w.rnx");
  EXPECT_EQ(back.value.gps_klobuchar, original.gps_klobuchar);
  EXPECT_EQ(back.value.bds_klobuchar, original.bds_klobuchar);
  EXPECT_EQ(back.value.qzss_klobuchar, original.qzss_klobuchar);
  EXPECT_EQ(back.value.galileo_nequick_ai, original.galileo_nequick_ai);
  EXPECT_EQ(back.value.time_corrections, original.time_corrections);
}

TEST(RinexNavWrite, WeekModulo1024IsWrittenContinuous) {
  const NavData v2 = ReadSample("gps_v210.05n");
  const std::string text = WriteToString(v2);
  const Parsed<NavData> back = ReadRinexNav(text, "w.rnx");
  ASSERT_TRUE(back.ok());
  const KeplerEphemeris& e = OnlyKepler(back.value, G(12));
  EXPECT_EQ(e.week, 1317.0);  // written from the toe, not the 293 of the RINEX 2 file
  EXPECT_EQ(e.toe, OnlyKepler(v2, G(12)).toe);
  EXPECT_EQ(e.toc, OnlyKepler(v2, G(12)).toc);
  EXPECT_EQ(OnlyKepler(back.value, G(1)), OnlyKepler(v2, G(1)));
}

TEST(RinexNavWrite, ValuesThatDoNotFit) {
  NavData nav;
  KeplerEphemeris e = MakeKepler(G(7), 7200, 1e-120);  // below D19.12's two exponent digits
  nav.kepler[G(7)] = {e};
  const std::string text = WriteToString(nav);
  EXPECT_NE(text.find("G07 2020 05 31 02 00 00 0.000000000000E+00"), std::string::npos) << text;
  nav.kepler[G(7)][0].crs_m = 1e150;
  std::ostringstream out;
  EXPECT_EQ(WriteRinexNav(nav, out), "a value of G07 (1.000000000000E+150) does not fit in D19.12");
  EXPECT_EQ(out.str(), "");  // nothing written
}

TEST(RinexNavWrite, FileWriteAndDefaultDate) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "canyon_rinex_nav_test.rnx").string();
  const NavData nav = ReadSample("mixed_v304.rnx");
  ASSERT_EQ(WriteRinexNavFile(nav, path), "");
  const Parsed<NavData> back = ReadRinexNavFile(path);
  EXPECT_TRUE(back.ok());
  EXPECT_EQ(back.value.NumEphemerides(), nav.NumEphemerides());
  EXPECT_EQ(back.value.program, "canyon");
  EXPECT_EQ(back.value.date.size(), std::string("20240101 000000 UTC").size());
  std::filesystem::remove(path);
  EXPECT_EQ(WriteRinexNavFile(nav, "/nonexistent/dir/x.rnx"),
            "/nonexistent/dir/x.rnx: cannot open for writing: No such file or directory");
}

}  // namespace
}  // namespace canyon::gnss
