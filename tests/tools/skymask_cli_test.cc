// `canyon skymask` run as a user runs it: outputs against closed forms, grid against single
// points, and exit codes with located messages on bad input. The TST model of the shared data:
// skymask_cli_realdata_test.cc.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "box_obj.h"
#include "canyon/gnss/constants.h"
#include "run_command.h"
#include "test_paths.h"

namespace canyon {
namespace {

using testing::CanyonBinary;
using testing::Quoted;
using testing::ReadWholeFile;
using testing::RunCommand;
namespace fs = std::filesystem;

using gnss::kDegToRad;
using gnss::kRadToDeg;

using testing::Canyon;

// The data lines of an UrbanNav CSV (header checked and dropped), split into numbers.
std::vector<std::vector<double>> ReadCsv(const fs::path& path) {
  std::istringstream in(ReadWholeFile(path));
  std::string line;
  std::vector<std::vector<double>> rows;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("lat_deg,lon_deg,height_m,el_deg_az0,el_deg_az1,", 0), 0u) << line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream fields(line);
    std::string field;
    while (std::getline(fields, field, ',')) row.push_back(std::stod(field));
    rows.push_back(row);
  }
  return rows;
}

class SkymaskCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("canyon-skymask-cli-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    // A box 10 m east of the origin (west face x = 10, y in [-50, 50]), 30 m high.
    testing::WriteBoxObj(dir_ / "box.obj");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return Quoted((dir_ / name).string()); }

  fs::path dir_;
};

TEST_F(SkymaskCli, PointSkymaskMatchesTheClosedFormAndDrawsAPng) {
  const auto r = RunCommand(Canyon("skymask --model " + Path("box.obj") +
                                   " --lat 22.3 --lon 114.17 --height-m 1.5 --out " +
                                   Path("one.csv") + " --png " + Path("one.png")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("1 point(s), 10 triangles"), std::string::npos) << r.err;
  const auto rows = ReadCsv(dir_ / "one.csv");
  ASSERT_EQ(rows.size(), 1u);
  ASSERT_EQ(rows[0].size(), 3u + 361u);
  EXPECT_NEAR(rows[0][0], 22.3, 1e-9);
  EXPECT_NEAR(rows[0][1], 114.17, 1e-9);
  EXPECT_NEAR(rows[0][2], 1.5, 1e-9);
  // Azimuth 90 faces the wall: atan((30 - 1.5) / 10); azimuth 270 is open.
  EXPECT_NEAR(rows[0][3 + 90], std::atan(28.5 / 10.0) * kRadToDeg, 0.05);
  EXPECT_NEAR(
      rows[0][3 + 60], std::atan(28.5 * std::sin(60.0 * kDegToRad) / 10.0) * kRadToDeg, 0.05);
  EXPECT_EQ(rows[0][3 + 270], 0.0);
  EXPECT_EQ(rows[0][3], rows[0][3 + 360]);
  const std::string png = ReadWholeFile(dir_ / "one.png");
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(0, 4), "\x89PNG");
}

TEST_F(SkymaskCli, GridLinesEqualSinglePoints) {
  const auto grid = RunCommand(Canyon("skymask -q --model " + Path("box.obj") +
                                      " --enu-area -5 -5 5 5 --spacing-m 5 --height-m 1.5"
                                      " --threads 2 --out " +
                                      Path("grid.csv")));
  ASSERT_EQ(grid.exit_code, 0) << grid.err;
  EXPECT_EQ(grid.err, "");
  const auto rows = ReadCsv(dir_ / "grid.csv");
  ASSERT_EQ(rows.size(), 9u);  // 3 x 3, rows south to north, west to east
  const auto single =
      RunCommand(Canyon("skymask -q --model " + Path("box.obj") +
                        " --lat 22.3 --lon 114.17 --height-m 1.5 --out " + Path("centre.csv")));
  ASSERT_EQ(single.exit_code, 0) << single.err;
  const auto centre = ReadCsv(dir_ / "centre.csv");
  ASSERT_EQ(centre.size(), 1u);
  EXPECT_EQ(rows[4], centre[0]);  // (0, 0) is the origin itself
  // Closer to the wall, higher boundary: east column above the west column at azimuth 90.
  EXPECT_GT(rows[5][3 + 90], rows[4][3 + 90]);
  EXPECT_GT(rows[4][3 + 90], rows[3][3 + 90]);
  EXPECT_NEAR(rows[5][3 + 90], std::atan(28.5 / 5.0) * kRadToDeg, 0.05);
  // The geographic form over the same area gives the same number of points.
  const auto area = RunCommand(Canyon("skymask -q --model " + Path("box.obj") +
                                      " --area 22.29995 114.16995 22.30005 114.17005"
                                      " --spacing-m 5 --height-m 1.5 --out " +
                                      Path("area.csv")));
  ASSERT_EQ(area.exit_code, 0) << area.err;
  // 0.0001 deg is 11.1 m of latitude and 10.3 m of longitude here: 3 x 3 points.
  EXPECT_EQ(ReadCsv(dir_ / "area.csv").size(), 9u);
}

TEST_F(SkymaskCli, UsageErrorsExit64) {
  const std::string model = " --model " + Path("box.obj");
  const std::string out = " --out " + Path("x.csv");
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {model + out, "give a point (--lat, --lon, --height-m) or a grid"},
      {model + " --lat 22.3 --lon 114.17 --height-m 1", "--out is required"},
      {model + out + " --lat 22.3 --lon 114.17 --height-m 1 --az-step-deg 0.7",
       "SkymaskOptions::azimuth_step_rad"},
      {model + out + " --spacing-m 5 --height-m 1 --enu-area 0 0 10 10 --png " + Path("g.png"),
       "--png draws a single point's skymask; not with a grid"},
      {model + out + " --spacing-m 5 --height-m 1", "exactly one of --area and --enu-area"},
      {model + out + " --lat 22.3 --lon 114.17", "--lat: needs --height-m"},
      {model + out + " --lat 95 --lon 114.17 --height-m 1", "--lat: must be in [-90, 90]"},
      {model + out + " --lat 22.3 --lon 114.17 --height-m 1 --up x",
       "--up: expected z or y, got 'x'"},
      {model + out + " --lat 22.3 --lon 114.17 --height-m 1 --search linear",
       "--search: expected bracketed or bisection, got 'linear'"},
  };
  for (const Case& c : cases) {
    const auto r = RunCommand(Canyon("skymask" + c.args));
    EXPECT_EQ(r.exit_code, 64) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
  }
}

TEST_F(SkymaskCli, MissingModelExits66AndBadModelExits65WithLocatedErrors) {
  const auto missing =
      RunCommand(Canyon("skymask --model /nonexistent/city.obj --lat 22.3 --lon "
                        "114.17 --height-m 1 --out " +
                        Path("x.csv")));
  EXPECT_EQ(missing.exit_code, 66);
  EXPECT_EQ(missing.err, "error: /nonexistent/city.obj: no such file\n");

  {
    std::ofstream bad(dir_ / "bad.obj");
    bad << "# local ENU frame: x=East y=North z=Up [m]; origin lat0=22.3 lon0=114.17 h=0 "
           "(WGS84 ellipsoid)\n"
           "v 0 0 0\nv 1 0 0\nv 1 0 1\nf 1 2 9\n";
  }
  const auto bad =
      RunCommand(Canyon("skymask --model " + Path("bad.obj") +
                        " --lat 22.3 --lon 114.17 --height-m 1 --out " + Path("x.csv")));
  EXPECT_EQ(bad.exit_code, 65);
  EXPECT_NE(bad.err.find("bad.obj:5: "), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("error(s) in the model; no skymask"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "x.csv"));
}

TEST_F(SkymaskCli, UnwritableOutputExits73) {
  const auto r =
      RunCommand(Canyon("skymask --model " + Path("box.obj") +
                        " --lat 22.3 --lon 114.17 --height-m 1 --out /nonexistent/dir/x.csv"));
  EXPECT_EQ(r.exit_code, 73);
  EXPECT_NE(r.err.find("/nonexistent/dir/x.csv: cannot create the file"), std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace canyon
