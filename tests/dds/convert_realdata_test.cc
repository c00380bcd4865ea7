// The DDS conversions on a real receiver's data: the static u-blox F9P in Tsim Sha Tsui, Hong
// Kong (RINEX 3.02, GPS + GLONASS + Galileo + BeiDou + QZSS), and the HKSC broadcast files
// (../shared/data/hk-tst-f9p-static-2020, NOTES.md there). Every epoch passes validation and
// comes back exact; a solver fed from the messages alone (raw epochs and navigation data, no
// files) gives the same fixes, bit for bit, as one fed from the files.
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "canyon/dds/convert.h"
#include "canyon/dds/validate.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/rinex_obs.h"
#include "canyon/gnss/spp.h"
#include "canyon/msg/NavDataPubSubTypes.h"
#include "canyon/msg/RawEpochPubSubTypes.h"
#include "dds_test_support.h"
#include "shared_datasets.h"
#include "test_paths.h"

namespace canyon::dds {
namespace {

using ::canyon::dds::testing::ThroughCdr;
using ::canyon::testing::SharedDataPath;

TEST(DdsConvertRealData, HongKongF9pEpochsAndNavigationDataThroughMessages) {
  CANYON_REQUIRE_SHARED_DATA(::canyon::testing::kHkTstObs);
  const gnss::Parsed<gnss::ObsData> obs =
      gnss::ReadRinexObsFile(SharedDataPath(::canyon::testing::kHkTstObs));
  ASSERT_TRUE(obs.ok());
  std::vector<std::string> nav_paths;
  for (const std::string& n : ::canyon::testing::kHkTstNavs) nav_paths.push_back(SharedDataPath(n));
  const gnss::Parsed<gnss::NavData> nav_files = gnss::ReadRinexNavFiles(nav_paths);
  ASSERT_TRUE(nav_files.ok());

  // The navigation data, as a server would receive it.
  const Result<msg::NavData> nav_msg = ToNavMessage("hksc", nav_files.value);
  ASSERT_TRUE(nav_msg.ok()) << nav_msg.error;
  const msg::NavData nav_wire = ThroughCdr<msg::NavDataPubSubType>(nav_msg.value);
  EXPECT_EQ(ValidateNavData(nav_wire), "");
  const gnss::NavData nav = NavDataFromMessage(nav_wire);
  EXPECT_EQ(nav.kepler, nav_files.value.kepler);
  EXPECT_EQ(nav.glonass, nav_files.value.glonass);
  EXPECT_EQ(nav.gps_klobuchar, nav_files.value.gps_klobuchar);
  EXPECT_EQ(nav.bds_klobuchar, nav_files.value.bds_klobuchar);

  const gnss::SignalPreferences prefs = gnss::SignalPreferences::SingleFrequencyDefaults();
  const gnss::SppSolver solver(gnss::SppOptions{});
  std::size_t epochs = 0, measurements = 0, max_measurements = 0, fixes = 0;
  std::uint64_t sequence = 0;
  for (const gnss::ObsEpoch& e : obs.value.epochs) {
    if (!e.IsObservation() || !e.has_time) continue;
    const Result<msg::RawEpoch> m =
        ToRawEpochMessage({"tst-f9p", sequence++, "u-blox ZED-F9P"}, obs.value.header, e);
    ASSERT_TRUE(m.ok()) << m.error;
    const msg::RawEpoch wire = ThroughCdr<msg::RawEpochPubSubType>(m.value);
    RawEpochLimits limits;
    limits.reference_time = e.time;
    ASSERT_EQ(ValidateRawEpoch(wire, limits), "") << "epoch of line " << e.source_line;
    const std::vector<gnss::CodeMeasurement> from_file =
        gnss::ExtractCodeMeasurements(obs.value.header, e, prefs);
    const gnss::GpsTime rx_time = FromMessage(wire.rx_time());
    const std::vector<gnss::CodeMeasurement> chosen = CodeMeasurementsFromMessage(wire, prefs);
    ASSERT_EQ(rx_time, e.time);
    ASSERT_EQ(chosen.size(), from_file.size());
    for (std::size_t i = 0; i < from_file.size(); ++i) {
      ASSERT_EQ(chosen[i].sat, from_file[i].sat);
      ASSERT_EQ(chosen[i].code, from_file[i].code);
      ASSERT_EQ(chosen[i].pseudorange_m, from_file[i].pseudorange_m);
      ASSERT_EQ(chosen[i].cn0_dbhz, from_file[i].cn0_dbhz);
    }
    // Every tenth epoch solved both ways.
    if (epochs % 10 == 0) {
      const gnss::SppSolution a = solver.Solve(e.time, from_file, nav_files.value);
      const gnss::SppSolution b = solver.Solve(rx_time, chosen, nav);
      ASSERT_EQ(a.status, b.status);
      ASSERT_EQ(a.rx_pos_ecef, b.rx_pos_ecef);
      fixes += gnss::HasPosition(a.status);
    }
    ++epochs;
    measurements += wire.measurements().size();
    max_measurements = std::max(max_measurements, wire.measurements().size());
  }
  std::printf(
      "%zu epochs, %zu measurements (at most %zu in one epoch), %zu ephemerides in one "
      "navigation message, %zu fixes compared\n",
      epochs,
      measurements,
      max_measurements,
      nav.NumEphemerides(),
      fixes);
  EXPECT_EQ(epochs, 986u);
  EXPECT_GT(fixes, 50u);
}

}  // namespace
}  // namespace canyon::dds
