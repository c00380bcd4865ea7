// `canyon solve --method sdm | sdm-ne-wls` on the real HK TST F9P file with PolyU's TST model,
// read back from the .pos files it writes (the library's figures are checked in
// shadow_matching_realdata_test.cc; this checks the command end to end on real data).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/statistics.h"
#include "rtklib_peer.h"
#include "run_command.h"
#include "shared_datasets.h"
#include "test_paths.h"

namespace canyon {
namespace {

using gnss::kDegToRad;
using testing::Quoted;
using testing::RunCommand;
using testing::SharedDataPath;
namespace fs = std::filesystem;

constexpr char kKml[] = "hk-tst-model/demo_HK_TST_fix.kml";

// Horizontal errors of every solution row of an RTKLIB .pos (latitude/longitude/height form).
std::vector<double> HorizontalErrors(const std::string& pos_text,
                                     const gnss::LocalEnuFrame& truth) {
  std::vector<double> out;
  std::istringstream in(pos_text);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '%') continue;
    std::istringstream row(line);
    std::string date, time;
    double lat_deg = 0, lon_deg = 0, h_m = 0;
    row >> date >> time >> lat_deg >> lon_deg >> h_m;
    const Eigen::Vector3d d =
        truth.EnuFromEcef(gnss::EcefFromGeodetic({lat_deg * kDegToRad, lon_deg * kDegToRad, h_m}));
    out.push_back(std::hypot(d.x(), d.y()));
  }
  return out;
}

TEST(SolveAidedCliRealData, HkTstSdmNeWlsBeatsWlsFdeThroughTheCommand) {
  CANYON_REQUIRE_SHARED_DATA(kKml);
  CANYON_REQUIRE_SHARED_DATA(canyon::testing::kHkTstObs);
  std::string inputs = "--obs " + Quoted(SharedDataPath(canyon::testing::kHkTstObs));
  for (const auto& n : canyon::testing::kHkTstNavs) inputs += " --nav " + Quoted(SharedDataPath(n));
  const fs::path dir = testing::MakeTempDir("aided-cli-tst");
  const gnss::LocalEnuFrame truth(gnss::Geodetic{canyon::testing::kHkTstTruthLatDeg * kDegToRad,
                                                 canyon::testing::kHkTstTruthLonDeg * kDegToRad,
                                                 canyon::testing::kHkTstTruthHeightM});
  double median[3] = {NAN, NAN, NAN};
  const char* methods[3] = {"wls-fde", "sdm", "sdm-ne-wls"};
  for (int m = 0; m < 3; ++m) {
    const fs::path pos = dir / (std::string(methods[m]) + ".pos");
    std::string args =
        "solve -q " + inputs + " --method " + methods[m] + " --out " + Quoted(pos.string());
    // The antenna 4.89 m above the KML's ground (its extrusion base, 0 m ellipsoidal).
    if (m > 0) args += " --model " + Quoted(SharedDataPath(kKml)) + " --sdm-height-m 4.89";
    const auto r = RunCommand(Quoted(testing::CanyonBinary()) + " " + args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::vector<double> errors = HorizontalErrors(testing::ReadWholeFile(pos), truth);
    EXPECT_EQ(errors.size(), 986u) << methods[m];
    median[m] = gnss::Median(errors);
    std::printf("canyon solve --method %s: %zu epochs, horizontal median %.2f m\n",
                methods[m],
                errors.size(),
                median[m]);
  }
  EXPECT_LE(median[1], 5.0);
  EXPECT_LT(median[2], median[0]);
}

}  // namespace
}  // namespace canyon
