// `canyon skymask` on the PolyU TST model of ../shared/data (hk-tst-model/tst_enu.obj), against
// the AAE6102 course skymask of the same model (docs/validation.md). Skipped with a message
// when the shared data is absent.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "run_command.h"
#include "test_paths.h"

namespace canyon {
namespace {

using testing::Canyon;
using testing::Quoted;
using testing::ReadWholeFile;
using testing::RunCommand;
namespace fs = std::filesystem;

TEST(SkymaskCliRealData, TstModelAgainstTheCourseSkymask) {
  const std::string model = "hk-tst-model/tst_enu.obj";
  const std::string course = "hk-tst-model/skymask_TST_AAE6102_2413d9d.csv";
  CANYON_REQUIRE_SHARED_DATA(model);
  CANYON_REQUIRE_SHARED_DATA(course);
  const fs::path dir =
      fs::temp_directory_path() / ("canyon-skymask-cli-realdata-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path out = dir / "tst.csv";
  // The point of the AAE6102 course skymask, from the OBJ conversion of the TST KML, whose
  // header names its origin.
  const auto r = RunCommand(Canyon("skymask --model " + Quoted(testing::SharedDataPath(model)) +
                                   " --lat 22.2998974 --lon 114.1777367 --height-m 4.89 --out " +
                                   Quoted(out.string())));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::vector<std::string>> rows = testing::CsvRows(out);
  ASSERT_EQ(rows.size(), 2u);  // the header and the point
  ASSERT_EQ(rows[1].size(), 3u + 361u);
  std::vector<double> el_deg;
  for (std::size_t k = 3; k < rows[1].size(); ++k) el_deg.push_back(std::stod(rows[1][k]));
  // A dense canyon: blocked at most azimuths (a street opens to the south-east), never to the
  // zenith.
  int blocked = 0;
  for (std::size_t k = 0; k < el_deg.size(); ++k) {
    EXPECT_GE(el_deg[k], 0.0) << k;
    EXPECT_LT(el_deg[k], 85.0) << k;
    blocked += el_deg[k] > 5.0;
  }
  EXPECT_GT(blocked, 300);
  // Against the course skymask (two-column CSV): the median absolute difference over the 361
  // azimuths (a few azimuths on building corners differ by tens of degrees, where a 1 deg
  // sample falls on either side of an edge).
  std::istringstream in(ReadWholeFile(testing::SharedDataPath(course)));
  std::string line;
  std::getline(in, line);
  std::vector<double> course_el_deg;
  while (std::getline(in, line)) course_el_deg.push_back(std::stod(line.substr(line.find(',') + 1)));
  ASSERT_EQ(course_el_deg.size(), el_deg.size());
  std::vector<double> differences;
  for (std::size_t k = 0; k < el_deg.size(); ++k) {
    differences.push_back(std::abs(course_el_deg[k] - el_deg[k]));
  }
  std::sort(differences.begin(), differences.end());
  std::cout << "TST skymask vs the AAE6102 course skymask: median |difference| " << differences[180]
            << " deg, max " << differences.back() << " deg\n";
  EXPECT_LE(differences[180], 0.5);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace canyon
