// The figures of docs/validation.md, "Issue 5": `canyon solve` with wls-fde, sdm and
// sdm-ne-wls on the real HK TST F9P file with PolyU's TST model (its OBJ conversion at its own
// origin), then `canyon plot errors` against the surveyed point. Prints the table of the
// document, checks the command's statistics against the .pos files read here, and asserts
// the bounds next to the table.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/solution_io.h"
#include "rtklib_peer.h"
#include "run_command.h"
#include "shared_datasets.h"
#include "test_paths.h"

namespace canyon {
namespace {

using gnss::kDegToRad;
using testing::Quoted;
using testing::RunCommand;
namespace fs = std::filesystem;

constexpr char kObj[] = "hk-tst-model/tst_enu.obj";

struct Row {
  std::size_t epochs = 0;
  double mean = NAN, median = NAN, p95 = NAN, max = NAN;
};

Row Summarise(std::vector<double> v) {
  Row s;
  s.epochs = v.size();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  double sum = 0.0;
  for (const double x : v) sum += x;
  s.mean = sum / static_cast<double>(n);
  s.median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  s.p95 = v[static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(n))) - 1];
  s.max = v.back();
  return s;
}

TEST(PlotErrorsRealData, HkTstF9pSdmFigures) {
  CANYON_REQUIRE_SHARED_DATA(kObj);
  CANYON_REQUIRE_SHARED_DATA(testing::kHkTstObs);
  std::string inputs = "--obs " + Quoted(testing::SharedDataPath(testing::kHkTstObs));
  for (const auto& n : testing::kHkTstNavs)
    inputs += " --nav " + Quoted(testing::SharedDataPath(n));
  const fs::path dir = testing::MakeTempDir("plot-realdata");
  const char* methods[3] = {"wls-fde", "sdm", "sdm-ne-wls"};
  std::string files;
  for (const char* m : methods) {
    const fs::path pos = dir / (std::string(m) + ".pos");
    std::string args = "solve -q " + inputs + " --method " + m + " --out " + Quoted(pos.string());
    // The model's ground is 0 m ellipsoidal; the antenna 4.89 m above it (the surveyed height).
    if (std::string(m) != "wls-fde") {
      args += " --model " + Quoted(testing::SharedDataPath(kObj)) +
              " --origin 22.2998 114.1782 0 --sdm-height-m 4.89";
    }
    const auto r = RunCommand(Quoted(testing::CanyonBinary()) + " " + args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    files += ' ';
    files += Quoted(pos.string());
  }
  const auto r = RunCommand(Quoted(testing::CanyonBinary()) +
                            " plot errors -q --truth-llh 22.299915404 114.177707462 4.890" + files +
                            " --out " + Quoted((dir / "errors.png").string()) + " --scatter " +
                            Quoted((dir / "scatter.png").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::printf("%s", r.out.c_str());

  // The command's table against the .pos files read and compared here.
  const gnss::LocalEnuFrame truth(gnss::Geodetic{testing::kHkTstTruthLatDeg * kDegToRad,
                                                 testing::kHkTstTruthLonDeg * kDegToRad,
                                                 testing::kHkTstTruthHeightM});
  const std::regex row(R"((\S+)\s+(\d+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+\S+)");
  std::map<std::string, Row> table;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (!std::regex_match(line, m, row)) continue;
    table[m[1]] =
        Row{std::stoul(m[2]), std::stod(m[3]), std::stod(m[4]), std::stod(m[5]), std::stod(m[6])};
  }
  std::map<std::string, Row> own;
  for (const char* m : methods) {
    const auto pos = gnss::ReadPosFile((dir / (std::string(m) + ".pos")).string());
    ASSERT_TRUE(pos.ok());
    std::vector<double> errors;
    for (const gnss::PosRecord& rec : pos.value.records) {
      const Eigen::Vector3d d = truth.EnuFromEcef(rec.rx_pos_ecef);
      errors.push_back(std::hypot(d.x(), d.y()));
    }
    own[m] = Summarise(errors);
    ASSERT_EQ(table.count(m), 1u) << r.out;
    const Row& t = table.at(m);
    EXPECT_EQ(t.epochs, own[m].epochs) << m;
    EXPECT_NEAR(t.mean, own[m].mean, 6e-4) << m;
    EXPECT_NEAR(t.median, own[m].median, 6e-4) << m;
    EXPECT_NEAR(t.p95, own[m].p95, 6e-4) << m;
    EXPECT_NEAR(t.max, own[m].max, 6e-4) << m;
  }
  std::printf(
      "| method | epochs | mean (m) | median (m) | p95 (m) | max (m) |\n"
      "|---|---|---|---|---|---|\n");
  for (const char* m : methods) {
    std::printf("| %s | %zu | %.2f | %.2f | %.2f | %.2f |\n",
                m,
                own[m].epochs,
                own[m].mean,
                own[m].median,
                own[m].p95,
                own[m].max);
  }
  // Bounds (docs/validation.md): every epoch; SDM within 5 m median; NLOS exclusion at the SDM
  // position better than wls-fde in median, mean and p95.
  for (const char* m : methods) EXPECT_EQ(own[m].epochs, 986u) << m;
  EXPECT_LE(own["sdm"].median, 5.0);
  EXPECT_LT(own["sdm-ne-wls"].median, own["wls-fde"].median);
  EXPECT_LT(own["sdm-ne-wls"].mean, own["wls-fde"].mean);
  EXPECT_LT(own["sdm-ne-wls"].p95, own["wls-fde"].p95);
  // The figures are modest.
  for (const char* png : {"errors.png", "scatter.png"}) {
    EXPECT_LT(fs::file_size(dir / png), 300'000u) << png;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace canyon
