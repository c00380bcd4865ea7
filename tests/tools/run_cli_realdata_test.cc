// `canyon run` on real recordings: the two GEONET stations of RTKLIB's test data (0759 and
// 3040, 3.3 km apart, GPS, 30 s; ../shared/data/geonet-baseline-2005, NOTES.md), named by a
// scenario the test writes, with their own broadcast ephemerides, no city (an open sky). Nothing
// is simulated; every method runs, and wls-fde is metre-level at both stations.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "rtklib_peer.h"
#include "run_command.h"
#include "test_paths.h"

namespace canyon {
namespace {

using testing::CanyonBinary;
using testing::Quoted;
using testing::ReadWholeFile;
using testing::RunCommand;
namespace fs = std::filesystem;

constexpr char kGeonet[] = "geonet-baseline-2005";

// A scenario naming the two GEONET recordings, written into `dir`. The true positions
// (NOTES.md): 3040 as RTKLIB's tests use it, 0759 its header's approximate position (about a
// metre from its surveyed point).
fs::path WriteGeonetScenario(const fs::path& dir) {
  const std::string data = testing::SharedDataPath(kGeonet);
  std::ofstream(dir / "geonet.yaml")
      << "name: geonet-baseline\n"
         "description: GEONET 0759 and 3040 (RTKLIB test data), GPS, 2005-04-02\n"
         "constellations: [G]\n"
         "ephemeris: {source: rinex, files: ["
      << data << "/07590920.05n, " << data << "/30400920.05n]}\n"
      << "receivers:\n"
         "  - {id: \"0759\", description: GEONET station, model: geodetic, observations: "
      << data << "/07590920.05o, lat_deg: 35.160875, lon_deg: 139.6138373, height_m: 70.15}\n"
      << "  - {id: \"3040\", description: GEONET station, model: geodetic, observations: " << data
      << "/30400920.05o, lat_deg: 35.1320571, lon_deg: 139.6243066, height_m: 73.908}\n";
  return dir / "geonet.yaml";
}

TEST(RunCliRealData, GeonetStationsRecordedUnderAnOpenSky) {
  CANYON_REQUIRE_SHARED_DATA(std::string(kGeonet) + "/07590920.05o");
  const fs::path dir = testing::MakeTempDir("run-geonet");
  WriteGeonetScenario(dir);
  const fs::path out = dir / "out";
  // The first 15 minutes: 31 epochs at 30 s.
  const auto r =
      RunCommand(Quoted(CanyonBinary()) + " run " + Quoted((dir / "geonet.yaml").string()) +
                 " --out " + Quoted(out.string()) + " --duration-s 900 --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::printf("%s", r.out.c_str());
  EXPECT_FALSE(fs::exists(out / "sim"));  // nothing simulated
  std::ifstream csv(out / "results.csv");
  std::string line;
  std::getline(csv, line);
  ASSERT_EQ(line, "receiver,method,epochs,availability,mean_m,std_m,median_m,p95_m,class");
  int rows = 0, wls_fde = 0;
  while (std::getline(csv, line)) {
    ++rows;
    const std::vector<std::string> f = testing::SplitFields(line);
    ASSERT_EQ(f.size(), 9u) << line;
    if (f[1] != "wls-fde") continue;
    ++wls_fde;
    EXPECT_EQ(f[2], "31") << line;
    EXPECT_EQ(f[3], "1.000") << line;
    EXPECT_LT(std::stod(f[4]), 3.0) << line;  // mean
    EXPECT_LT(std::stod(f[6]), 3.0) << line;  // median
  }
  EXPECT_EQ(rows, 12);
  EXPECT_EQ(wls_fde, 2);
  EXPECT_TRUE(fs::exists(out / "0759-cp-dd2cc.pos"));
  EXPECT_NE(ReadWholeFile(out / "report.md").find("0 simulated, 2 recorded"), std::string::npos);
}

// canyon errormap on a scenario whose receivers are all recorded: the epoch comes from their
// files (the scenario has no `time`), so the open sky around them is good everywhere.
TEST(RunCliRealData, ErrormapOfARecordedScenarioTakesTheTimeFromItsFiles) {
  CANYON_REQUIRE_SHARED_DATA(std::string(kGeonet) + "/07590920.05o");
  const fs::path dir = testing::MakeTempDir("errormap-geonet");
  const fs::path yaml = WriteGeonetScenario(dir);
  const auto r = RunCommand(Quoted(CanyonBinary()) + " errormap -q --scenario " +
                            Quoted(yaml.string()) + " --area -50 -50 50 50 --spacing-m 25 --out " +
                            Quoted((dir / "map").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream csv(dir / "map" / "errormap.csv");
  std::string line;
  std::getline(csv, line);  // header
  int points = 0;
  while (std::getline(csv, line)) {
    if (line.empty() || line[0] == '#') continue;
    ++points;
    EXPECT_NE(line.find(",good,"), std::string::npos) << line;
  }
  EXPECT_EQ(points, 16);
}

}  // namespace
}  // namespace canyon
