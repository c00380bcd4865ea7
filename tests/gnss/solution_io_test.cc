#include "canyon/gnss/solution_io.h"

#include <sstream>

#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"

namespace canyon::gnss {
namespace {

SppSolution Sample() {
  SppSolution s;
  s.status = SppStatus::kConverged;
  s.time = GpsTimeFromCivil(CivilTime{2021, 4, 28, 19, 0, 30'000'000'000LL});
  s.rx_pos_ecef = EcefFromGeodetic({37.416514 * kDegToRad, -122.2042489 * kDegToRad, 64.21});
  // An ENU covariance with known standard deviations (e 2, n 3, u 5 m) and one correlation.
  Eigen::Matrix3d q_enu = Eigen::Vector3d(4.0, 9.0, 25.0).asDiagonal();
  q_enu(0, 1) = q_enu(1, 0) = -1.0;
  const Geodetic g = GeodeticFromEcef(s.rx_pos_ecef);
  const Eigen::Matrix3d r = EnuFromEcefRotation(g.lat_rad, g.lon_rad);
  s.pos_cov_ecef = r.transpose() * q_enu * r;
  s.used = {SatId{Constellation::kGps, 3},
            SatId{Constellation::kGps, 7},
            SatId{Constellation::kGalileo, 11},
            SatId{Constellation::kGps, 8},
            SatId{Constellation::kGps, 20}};
  s.excluded = {SatId{Constellation::kGps, 30}};
  s.dops = Dops{2.5, 2.0, 1.2, 1.6};
  s.rx_clock_bias_m[Index(Constellation::kGps)] = 1234.5;
  return s;
}

TEST(PosWriter, RtklibColumns) {
  std::ostringstream out;
  PosWriter w(out);
  w.Write(Sample());
  std::istringstream in(out.str());
  std::string date, time;
  double lat, lon, h, sdn, sde, sdu, sdne, sdeu, sdun, age, ratio;
  int q, ns;
  in >> date >> time >> lat >> lon >> h >> q >> ns >> sdn >> sde >> sdu >> sdne >> sdeu >> sdun >>
      age >> ratio;
  ASSERT_TRUE(in);
  EXPECT_EQ(date, "2021/04/28");
  EXPECT_EQ(time, "19:00:30.000");
  EXPECT_NEAR(lat, 37.416514, 1e-9);
  EXPECT_NEAR(lon, -122.2042489, 1e-9);
  EXPECT_NEAR(h, 64.21, 1e-4);
  EXPECT_EQ(q, 5);
  EXPECT_EQ(ns, 5);
  EXPECT_NEAR(sdn, 3.0, 1e-4);
  EXPECT_NEAR(sde, 2.0, 1e-4);
  EXPECT_NEAR(sdu, 5.0, 1e-4);
  EXPECT_NEAR(sdne, -1.0, 1e-4);  // sign(c) sqrt(|c|)
  EXPECT_NEAR(sdeu, 0.0, 1e-3);
}

TEST(PosWriter, WeekTowFormatAndNoPositionNoLine) {
  std::ostringstream out;
  PosWriter w(out, PosTimeFormat::kWeekTow);
  w.Write(Sample());
  EXPECT_EQ(out.str().substr(0, 15), "2155 327630.000");
  SppSolution none = Sample();
  none.status = SppStatus::kTooFewSatellites;
  std::ostringstream out2;
  PosWriter(out2).Write(none);
  EXPECT_EQ(out2.str(), "");
}

TEST(Nmea, ChecksumOfTheClassicExample) {
  // The GGA example of the NMEA 0183 documentation, checksum 47.
  EXPECT_EQ(NmeaChecksum("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"), "*47");
}

TEST(Nmea, GgaFields) {
  const std::string gga = NmeaGga(Sample());
  // 19:00:30 GPST is 19:00:12 UTC (18 leap seconds); Galileo in use: talker GN.
  EXPECT_EQ(gga.substr(0, 17), "$GNGGA,190012.00,");
  EXPECT_NE(gga.find(",3724.9908400,N,12212.2549340,W,1,05,1.2,64.210,M,0.0,M,,*"),
            std::string::npos)
      << gga;
  const std::size_t star = gga.find('*');
  EXPECT_EQ(gga.substr(star), NmeaChecksum(gga.substr(1, star - 1)));
}

TEST(Csv, HeaderAndRowHaveTheSameColumns) {
  std::ostringstream out;
  CsvWriter w(out);
  w.WriteHeader();
  w.Write(Sample());
  SppSolution none = Sample();
  none.status = SppStatus::kTooFewSatellites;
  w.Write(none);
  std::istringstream in(out.str());
  std::string header, row, row2;
  std::getline(in, header);
  std::getline(in, row);
  std::getline(in, row2);
  const auto count = [](const std::string& s) { return std::count(s.begin(), s.end(), ','); };
  EXPECT_EQ(count(header), count(row));
  EXPECT_EQ(count(header), count(row2));
  EXPECT_NE(row.find(",converged,37.416514000,"), std::string::npos) << row;
  EXPECT_NE(row.find(",G03 G07 E11 G08 G20,G30"), std::string::npos) << row;
  EXPECT_NE(row2.find(",too-few-satellites,,"), std::string::npos) << row2;
}

// ---------------------------------------------------------------------------------------------
// Reading .pos files.

// Lines of a file (header and rows) joined with newlines.
std::string Lines(std::initializer_list<const char*> lines) {
  std::string out;
  for (const char* l : lines) out += std::string(l) + "\n";
  return out;
}

TEST(PosReader, ReadsWhatPosWriterWritesInBothTimeFormats) {
  for (const PosTimeFormat format : {PosTimeFormat::kCalendar, PosTimeFormat::kWeekTow}) {
    std::ostringstream out;
    PosWriter w(out, format);
    w.WriteHeader({"program   : test"});
    std::vector<SppSolution> written;
    for (int i = 0; i < 5; ++i) {
      SppSolution s = Sample();
      s.time = s.time + 0.25 * i;  // fractions of a second survive at the millisecond
      s.rx_pos_ecef += Eigen::Vector3d(1.5 * i, -2.0 * i, 0.7 * i);
      written.push_back(s);
      w.Write(s);
    }
    const Parsed<PosFile> read = ParsePos(out.str(), "written.pos");
    ASSERT_TRUE(read.ok()) << read.errors.front().ToString();
    EXPECT_EQ(read.value.form, PosPositionForm::kLatLonHeightDeg);
    EXPECT_EQ(read.value.time_system, TimeSystem::kGpst);
    EXPECT_EQ(read.value.comments.front(), "program   : test");
    ASSERT_EQ(read.value.records.size(), written.size());
    for (std::size_t i = 0; i < written.size(); ++i) {
      const PosRecord& r = read.value.records[i];
      EXPECT_EQ(r.time, written[i].time) << i;
      // 1e-9 deg is 0.1 mm; heights have 4 decimals.
      EXPECT_LT((r.rx_pos_ecef - written[i].rx_pos_ecef).norm(), 2e-4) << i;
      EXPECT_EQ(r.quality, 5);
      EXPECT_EQ(r.num_satellites, 5);
      EXPECT_EQ(r.line, 5 + static_cast<int>(i));  // after the four header lines
    }
  }
}

// One epoch of the SLAC file as RTKLIB 2.4.3 b34 rnx2rtkp -p 0 writes it in each form (its
// default week/tow with latitude/longitude, -e, -t, -t -u, -t -g).
const std::string kRtklibLlh = Lines(
    {"% program   : RTKLIB ver.2.4.3 b34",
     "%  GPST          latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)"
     "  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio",
     "2155 327630.000   37.416531347 -122.204266350    71.7127   5   9   5.2618   3.8773  13.0545"
     "   1.6923  -3.5239  -6.0957   0.00    0.0"});
const std::string kRtklibEcef =
    Lines({"%  GPST              x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)   sdy(m)"
           "   sdz(m)  sdxy(m)  sdyz(m)  sdzx(m) age(s)  ratio",
           "2155 327630.000  -2703119.1245  -4291771.5713   3854254.0421   5   9   8.0530  10.1868"
           "   6.6722   8.2154  -6.8738  -5.9990   0.00    0.0"});
const std::string kRtklibCalendar = Lines(
    {"%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)"
     "   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio",
     "2021/04/28 19:00:30.000   37.416531347 -122.204266350    71.7127   5   9   5.2618   3.8773"
     "  13.0545   1.6923  -3.5239  -6.0957   0.00    0.0"});
const std::string kRtklibUtc = Lines(
    {"%  UTC                   latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)"
     "   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio",
     "2021/04/28 19:00:12.000   37.416531347 -122.204266350    71.7127   5   9   5.2618   3.8773"
     "  13.0545   1.6923  -3.5239  -6.0957   0.00    0.0"});
const std::string kRtklibDms =
    Lines({"%  GPST                    latitude(d'\")   longitude(d'\")  height(m)   Q  ns   sdn(m)"
           "   sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdue(m) age(s)  ratio",
           "2021/04/28 19:00:30.000   37 24 59.51285 -122 12 15.35886    71.7127   5   9   5.2618"
           "   3.8773  13.0545   1.6923  -3.5239  -6.0957   0.00    0.0"});

TEST(PosReader, EveryRtklibFormGivesTheSameEpoch) {
  const GpsTime t = GpsTime::FromWeekTow(2155, 327630.0);
  const Eigen::Vector3d ecef(-2703119.1245, -4291771.5713, 3854254.0421);
  const std::pair<const std::string*, PosPositionForm> forms[] = {
      {&kRtklibLlh, PosPositionForm::kLatLonHeightDeg},
      {&kRtklibEcef, PosPositionForm::kEcef},
      {&kRtklibCalendar, PosPositionForm::kLatLonHeightDeg},
      {&kRtklibUtc, PosPositionForm::kLatLonHeightDeg},
      {&kRtklibDms, PosPositionForm::kLatLonHeightDms}};
  for (const auto& [text, form] : forms) {
    const Parsed<PosFile> read = ParsePos(*text, "rtklib.pos");
    ASSERT_TRUE(read.ok()) << read.errors.front().ToString();
    EXPECT_EQ(read.value.form, form);
    ASSERT_EQ(read.value.records.size(), 1u);
    EXPECT_EQ(read.value.records[0].time, t) << *text;
    // 1e-9 deg (0.1 mm), 1e-5 arcsec (0.3 mm) and RTKLIB's own rounding between the forms.
    EXPECT_LT((read.value.records[0].rx_pos_ecef - ecef).norm(), 1e-3) << *text;
    EXPECT_EQ(read.value.records[0].num_satellites, 9);
  }
  EXPECT_EQ(ParsePos(kRtklibUtc, "u.pos").value.time_system, TimeSystem::kUtc);
}

TEST(PosReader, JapaneseStandardTimeAndSignsOfSmallAngles) {
  // JST = UTC + 9 h; the sign of a d-m-s angle under one degree written apart from it.
  const std::string text =
      Lines({"%  JST                     latitude(d'\")   longitude(d'\")  height(m)   Q  ns",
             "2021/04/29 04:00:12.000   -  0 30 00.00000 -  0 15 00.00000    10.0000   1  12"});
  const Parsed<PosFile> read = ParsePos(text, "jst.pos");
  ASSERT_TRUE(read.ok()) << read.errors.front().ToString();
  ASSERT_EQ(read.value.records.size(), 1u);
  EXPECT_EQ(read.value.records[0].time, GpsTime::FromWeekTow(2155, 327630.0));
  const Geodetic g = GeodeticFromEcef(read.value.records[0].rx_pos_ecef);
  EXPECT_NEAR(g.lat_rad * kRadToDeg, -0.5, 1e-12);
  EXPECT_NEAR(g.lon_rad * kRadToDeg, -0.25, 1e-12);
  EXPECT_NEAR(g.height_m, 10.0, 1e-6);
  EXPECT_EQ(read.value.records[0].quality, 1);
}

TEST(PosReader, WithoutAColumnHeaderRowsAreGpstDegrees) {
  const Parsed<PosFile> read =
      ParsePos("2155 327630.000 37.416531347 -122.204266350 71.7127 5 9\n", "bare.pos");
  ASSERT_TRUE(read.ok());
  ASSERT_EQ(read.value.records.size(), 1u);
  EXPECT_EQ(read.value.records[0].time, GpsTime::FromWeekTow(2155, 327630.0));
}

TEST(PosReader, EveryBadRowIsReportedWithItsLineAndColumn) {
  const std::string text =
      Lines({"%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)",
             "2021/04/28 19:00:30.000   37.416531347 -122.204266350    71.7127   5   9   5.2618",
             "2021/13/28 19:00:31.000   37.416531347 -122.204266350    71.7127   5   9   5.2618",
             "2021/04/28 19:00:32.000   37.41x -122.204266350    71.7127   5   9   5.2618",
             "2021/04/28 19:00:33.000   37.416531347 -122.204266350    71.7127   9   9   5.2618",
             "2021/04/28 19:00:34.000   37.416531347",
             "2021/04/28 19:00:35.000   37.416531347 -122.204266350    71.7127   5   9   abc",
             "2021/04/28 19:00:36.000   97.4 -122.204266350    71.7127   5   9   5.2618",
             "",
             "2021/04/28 19:00:37.000   37.416531347 -122.204266350    71.7127   5   9   5.2618"});
  const Parsed<PosFile> read = ParsePos(text, "bad.pos");
  std::vector<std::string> messages;
  for (const Diagnostic& d : read.errors) messages.push_back(d.ToString());
  EXPECT_EQ(messages,
            (std::vector<std::string>{
                "bad.pos:3: time: expected yyyy/mm/dd hh:mm:ss.sss or week tow, got "
                "'2021/13/28 19:00:31.000'",
                "bad.pos:4: latitude(deg): expected a number, got '37.41x'",
                "bad.pos:5: Q: expected 1 (fix) to 6 (PPP), got '9'",
                "bad.pos:6: row: expected at least 7 columns (time, position, Q, ns), got 3",
                "bad.pos:7: sdn(m): expected a number, got 'abc'",
                "bad.pos:8: latitude(deg): must be in [-90, 90] degrees, got 97.4"}));
  // The good rows are read all the same.
  ASSERT_EQ(read.value.records.size(), 2u);
  EXPECT_EQ(read.value.records[0].line, 2);
  EXPECT_EQ(read.value.records[1].line, 10);
}

TEST(PosReader, EnuBaselinesAndUnknownScalesAreErrors) {
  const Parsed<PosFile> enu =
      ParsePos(Lines({"%  GPST          e-baseline(m)  n-baseline(m)  u-baseline(m)   Q  ns",
                      "2155 327630.000        1.0000        2.0000        3.0000   2   9"}),
               "enu.pos");
  ASSERT_EQ(enu.errors.size(), 1u);
  EXPECT_EQ(enu.errors[0].ToString(),
            "enu.pos:1: column header: ENU baselines (e/n/u-baseline) are not supported: write the "
            "solution as latitude/longitude/height or ECEF (rnx2rtkp without -a)");
  EXPECT_TRUE(enu.value.records.empty());
  const Parsed<PosFile> gst =
      ParsePos(Lines({"%  GST  latitude(deg) longitude(deg)  height(m)   Q  ns"}), "gst.pos");
  ASSERT_EQ(gst.errors.size(), 1u);
  EXPECT_EQ(gst.errors[0].ToString(),
            "gst.pos:1: column header: expected the time scale GPST, UTC or JST, got 'GST'");
}

TEST(PosReader, MissingFileIsOneError) {
  const Parsed<PosFile> read = ReadPosFile("/nonexistent/x.pos");
  ASSERT_EQ(read.errors.size(), 1u);
  EXPECT_EQ(read.errors[0].file, "/nonexistent/x.pos");
  EXPECT_EQ(read.errors[0].line, 0);
}

}  // namespace
}  // namespace canyon::gnss
