// `canyon plot errors` run as a user runs it, on small .pos files written here: the printed
// statistics against values computed in the test, the figures written (deterministically),
// each truth option, and the exit codes with located messages on bad input.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "run_command.h"
#include "test_paths.h"

namespace canyon {
namespace {

using gnss::kDegToRad;
using gnss::kRadToDeg;
using testing::CanyonBinary;
using testing::Quoted;
using testing::ReadWholeFile;
using testing::RunCommand;
namespace fs = std::filesystem;

using testing::Canyon;

// The HK TST surveyed point.
const gnss::Geodetic kTruth{22.299915404 * kDegToRad, 114.177707462 * kDegToRad, 4.890};

struct Stats {
  std::size_t epochs = 0;
  double mean = 0, median = 0, p95 = 0, max = 0;
};

// The statistics as the command defines them (docs/cli.md): mean, median (mean of the middle
// two), nearest-rank 95th percentile, maximum.
Stats Expected(std::vector<double> v) {
  Stats s;
  s.epochs = v.size();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  for (const double x : v) s.mean += x / static_cast<double>(n);
  s.median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  s.p95 = v[static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(n))) - 1];
  s.max = v.back();
  return s;
}

// The table's row of a series: label, epochs, mean, median, p95, max, file.
std::map<std::string, Stats> Table(const std::string& out) {
  std::map<std::string, Stats> rows;
  const std::regex row(R"((\S+)\s+(\d+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+\S+)");
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (!std::regex_match(line, m, row)) continue;
    rows[m[1]] =
        Stats{std::stoul(m[2]), std::stod(m[3]), std::stod(m[4]), std::stod(m[5]), std::stod(m[6])};
  }
  return rows;
}

void ExpectStats(const Stats& got, const Stats& want, const std::string& what) {
  EXPECT_EQ(got.epochs, want.epochs) << what;
  // Printed with 3 decimals.
  EXPECT_NEAR(got.mean, want.mean, 6e-4) << what;
  EXPECT_NEAR(got.median, want.median, 6e-4) << what;
  EXPECT_NEAR(got.p95, want.p95, 6e-4) << what;
  EXPECT_NEAR(got.max, want.max, 6e-4) << what;
}

class PlotErrorsCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("canyon-plot-cli-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Q(const std::string& name) const { return Quoted(Path(name)); }

  // A .pos of epochs 1 s apart from 2020/06/03 03:02:27 GPST at the given east/north/up
  // offsets from the truth (m); returns the horizontal errors of the rows as written (after
  // the 9-decimal rounding of the degrees).
  std::vector<double> WritePos(const std::string& name,
                               const std::vector<Eigen::Vector3d>& offsets_enu,
                               const gnss::Geodetic& truth = kTruth) {
    const gnss::LocalEnuFrame frame(truth);
    std::ofstream out(Path(name));
    out << "% program   : plot_cli_test\n"
           "%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)\n";
    std::vector<double> errors;
    for (std::size_t i = 0; i < offsets_enu.size(); ++i) {
      const gnss::Geodetic g = gnss::GeodeticFromEcef(frame.EcefFromEnu(offsets_enu[i]));
      char line[200];
      std::snprintf(line,
                    sizeof line,
                    "2020/06/03 03:%02zu:%02zu.000 %14.9f %14.9f %10.4f   5  12   1.0000\n",
                    2 + (27 + i) / 60,
                    (27 + i) % 60,
                    g.lat_rad * kRadToDeg,
                    g.lon_rad * kRadToDeg,
                    g.height_m);
      out << line;
      // Read back the degrees as written.
      std::istringstream row(line);
      std::string date, time;
      double lat = 0, lon = 0, h = 0;
      row >> date >> time >> lat >> lon >> h;
      const Eigen::Vector3d d =
          frame.EnuFromEcef(gnss::EcefFromGeodetic({lat * kDegToRad, lon * kDegToRad, h}));
      errors.push_back(std::hypot(d.x(), d.y()));
    }
    return errors;
  }

  fs::path dir_;
};

// Offsets with a known spread: east 0..n-1 m scaled, north alternating, some up.
std::vector<Eigen::Vector3d> Offsets(int n, double scale) {
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < n; ++i) {
    v.emplace_back(scale * (i % 7 - 3), scale * ((i * 5) % 11 - 5) * 0.5, 2.0 * (i % 3));
  }
  return v;
}

TEST_F(PlotErrorsCli, PrintsTheStatisticsOfEachFileAndWritesBothFigures) {
  const std::vector<double> a = WritePos("wls.pos", Offsets(40, 1.0));
  const std::vector<double> b = WritePos("sdm.pos", Offsets(23, 0.3));
  const std::string args = "plot errors --truth-llh 22.299915404 114.177707462 4.890 " +
                           Q("wls.pos") + " " + Q("sdm.pos") +
                           " --label 'WLS FDE' --label SDM --out " + Q("errors.png") +
                           " --scatter " + Q("scatter.png") + " --title 'Test'";
  const auto r = RunCommand(Canyon(args));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto table = Table(r.out);
  // "WLS FDE" has a blank, so Table() (one word per label) leaves it to the regex below.
  ASSERT_EQ(table.count("SDM"), 1u) << r.out;
  ExpectStats(table.at("SDM"), Expected(b), "sdm");
  const std::regex wls(R"(WLS FDE\s+40\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+))");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, wls)) << r.out;
  ExpectStats(Stats{40, std::stod(m[1]), std::stod(m[2]), std::stod(m[3]), std::stod(m[4])},
              Expected(a),
              "wls");
  EXPECT_EQ(r.out.substr(0, 6), "series");
  for (const std::string png : {"errors.png", "scatter.png"}) {
    const std::string bytes = ReadWholeFile(Path(png));
    ASSERT_GT(bytes.size(), 1000u) << png;
    EXPECT_EQ(bytes.substr(1, 3), "PNG") << png;
    EXPECT_LT(bytes.size(), 300'000u) << png;
  }
  EXPECT_NE(r.err.find("wrote " + Path("errors.png")), std::string::npos) << r.err;
  // The same inputs give the same bytes.
  const std::string first = ReadWholeFile(Path("errors.png"));
  const std::string first_scatter = ReadWholeFile(Path("scatter.png"));
  ASSERT_EQ(RunCommand(Canyon(args + " -q")).exit_code, 0);
  EXPECT_EQ(ReadWholeFile(Path("errors.png")), first);
  EXPECT_EQ(ReadWholeFile(Path("scatter.png")), first_scatter);
}

TEST_F(PlotErrorsCli, LabelsDefaultToTheFileStemAndEcefTruthEqualsLlh) {
  const std::vector<double> a = WritePos("run-1.pos", Offsets(30, 2.0));
  const Eigen::Vector3d t = gnss::EcefFromGeodetic(kTruth);
  char ecef[128];
  std::snprintf(ecef, sizeof ecef, "--truth-ecef %.4f %.4f %.4f ", t.x(), t.y(), t.z());
  const auto r = RunCommand(
      Canyon("plot errors -q " + std::string(ecef) + Q("run-1.pos") + " --out " + Q("e.png")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const auto table = Table(r.out);
  ASSERT_EQ(table.count("run-1"), 1u) << r.out;
  ExpectStats(table.at("run-1"), Expected(a), "ecef truth");
}

TEST_F(PlotErrorsCli, TruthCsvPerEpochAndReceiver) {
  // The truth of two receivers; the solution belongs to RX2, which moves 1 m east per epoch.
  const gnss::LocalEnuFrame frame(kTruth);
  std::ofstream csv(Path("truth.csv"));
  csv << "gps_week,tow_s,receiver,lat_deg,lon_deg,height_m,x_ecef_m,y_ecef_m,z_ecef_m\n";
  std::vector<Eigen::Vector3d> offsets;
  const int epochs = 12;
  for (int i = 0; i < epochs; ++i) {
    const double tow_s = 270147.0 + i;  // 2020/06/03 03:02:27 GPST onwards
    for (const std::string rx : {"RX1", "RX2"}) {
      const Eigen::Vector3d p_enu(rx == "RX2" ? 1.0 * i : 100.0, 0.0, 0.0);
      const Eigen::Vector3d p = frame.EcefFromEnu(p_enu);
      const gnss::Geodetic g = gnss::GeodeticFromEcef(p);
      char line[256];
      std::snprintf(line,
                    sizeof line,
                    "2108,%.3f,%s,%.9f,%.9f,%.4f,%.4f,%.4f,%.4f\n",
                    tow_s,
                    rx.c_str(),
                    g.lat_rad * kRadToDeg,
                    g.lon_rad * kRadToDeg,
                    g.height_m,
                    p.x(),
                    p.y(),
                    p.z());
      if (!(rx == "RX2" && i == epochs - 1)) csv << line;  // RX2's last epoch has no truth
    }
    // The solution: 3 m north of RX2's true position.
    offsets.emplace_back(1.0 * i, 3.0, 0.0);
  }
  csv.close();
  WritePos("rx2.pos", offsets);

  const std::string base =
      "plot errors --truth-csv " + Q("truth.csv") + " " + Q("rx2.pos") + " --out " + Q("t.png");
  const auto no_receiver = RunCommand(Canyon(base));
  EXPECT_EQ(no_receiver.exit_code, 64);
  EXPECT_EQ(no_receiver.err,
            "canyon plot errors: " + Path("truth.csv") +
                " holds the truth of receivers RX1, RX2: choose one with --receiver ID\n");

  const auto r = RunCommand(Canyon(base + " --receiver RX2"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto table = Table(r.out);
  ASSERT_EQ(table.count("rx2"), 1u) << r.out;
  EXPECT_EQ(table.at("rx2").epochs, static_cast<std::size_t>(epochs - 1));
  EXPECT_NEAR(table.at("rx2").median, 3.0, 2e-3);
  EXPECT_NEAR(table.at("rx2").max, 3.0, 2e-3);
  EXPECT_NE(r.err.find("warning: " + Path("rx2.pos") +
                       ": 1 of 12 epochs have no truth at their time and are left out"),
            std::string::npos)
      << r.err;

  const auto unknown = RunCommand(Canyon(base + " --receiver RX9"));
  EXPECT_EQ(unknown.exit_code, 65);
  EXPECT_NE(unknown.err.find("error: " + Path("truth.csv") +
                             ": receiver: no row of receiver 'RX9'; the file has RX1, RX2\n"),
            std::string::npos)
      << unknown.err;
}

TEST_F(PlotErrorsCli, MalformedPosExits65WithEveryLocatedError) {
  WritePos("good.pos", Offsets(5, 1.0));
  std::ofstream bad(Path("bad.pos"));
  bad << "%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns\n"
         "2020/06/03 03:02:27.000   22.299915404  114.177707462     4.8900   5  12\n"
         "2020/06/03 03:02:28.000   22.29x9915404 114.177707462     4.8900   5  12\n"
         "2020/06/03 03:02:29.000   22.299915404  114.177707462     4.8900   5  twelve\n";
  bad.close();
  const auto r = RunCommand(Canyon("plot errors --truth-llh 22.299915404 114.177707462 4.890 " +
                                   Q("good.pos") + " " + Q("bad.pos") + " --out " + Q("x.png")));
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_EQ(r.err,
            "error: " + Path("bad.pos") +
                ":3: latitude(deg): expected a number, got '22.29x9915404'\n"
                "error: " +
                Path("bad.pos") +
                ":4: ns: expected a number of satellites, got 'twelve'\n"
                "canyon plot errors: 2 input error(s); nothing plotted\n");
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(fs::exists(Path("x.png")));
}

TEST_F(PlotErrorsCli, UsageMissingInputAndOutputErrors) {
  WritePos("a.pos", Offsets(5, 1.0));
  const std::string llh = "--truth-llh 22.299915404 114.177707462 4.890 ";
  const auto no_truth = RunCommand(Canyon("plot errors " + Q("a.pos") + " --out " + Q("x.png")));
  EXPECT_EQ(no_truth.exit_code, 64);
  EXPECT_EQ(no_truth.err,
            "canyon plot errors: give the truth once: --truth-ecef X Y Z, --truth-llh LAT LON H "
            "or --truth-csv FILE\n");
  EXPECT_EQ(RunCommand(Canyon("plot errors " + llh + "--truth-ecef 1 2 3 " + Q("a.pos") +
                              " --out " + Q("x.png")))
                .exit_code,
            64);
  const auto labels = RunCommand(
      Canyon("plot errors " + llh + Q("a.pos") + " --label one --label two --out " + Q("x.png")));
  EXPECT_EQ(labels.exit_code, 64);
  EXPECT_EQ(labels.err,
            "canyon plot errors: --label: given 2 times for 1 files; give one per file, in their "
            "order, or none\n");
  EXPECT_EQ(RunCommand(Canyon("plot errors " + llh + "--receiver RX1 " + Q("a.pos") + " --out " +
                              Q("x.png")))
                .exit_code,
            64);
  EXPECT_EQ(RunCommand(Canyon("plot errors " + llh + Q("a.pos"))).exit_code, 64);  // no --out
  EXPECT_EQ(RunCommand(Canyon("plot " + llh + Q("a.pos") + " --out " + Q("x.png"))).exit_code,
            64);  // no subcommand
  const auto missing =
      RunCommand(Canyon("plot errors " + llh + Q("nope.pos") + " --out " + Q("x.png")));
  EXPECT_EQ(missing.exit_code, 66);
  EXPECT_EQ(missing.err, "error: " + Path("nope.pos") + ": no such file\n");
  const auto unwritable =
      RunCommand(Canyon("plot errors -q " + llh + Q("a.pos") + " --out " + Q("no-such-dir/x.png")));
  EXPECT_EQ(unwritable.exit_code, 73);
  EXPECT_NE(unwritable.err.find("error: " + Path("no-such-dir/x.png") + ": cannot create the file"),
            std::string::npos)
      << unwritable.err;
}

TEST(PlotCli, ListedInTheHelpAndForwardedToCanyonCity) {
  const auto help = RunCommand(Canyon("--help"));
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("plot"), std::string::npos);
  const auto sub = RunCommand(Canyon("plot errors --help"));
  EXPECT_EQ(sub.exit_code, 0);
  EXPECT_NE(sub.out.find("--truth-csv"), std::string::npos) << sub.out;
  EXPECT_NE(sub.out.find("Usage: canyon plot errors"), std::string::npos) << sub.out;
}

}  // namespace
}  // namespace canyon
