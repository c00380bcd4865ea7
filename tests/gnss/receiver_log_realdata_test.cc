// Damaged copies of every receiver log of ../shared/data/receiver-formats (NOTES.md there):
// truncated, bit-flipped and spliced, each read without a crash, every skip counted and located,
// what precedes the damage decoded as in the clean copy (corrupted_inputs.h). Each log is taken
// to its last whole frame within its first 192 KiB to keep the run short. Skips with a message
// when the shared data is absent.
#include <gtest/gtest.h>

#include <string>

#include "canyon/gnss/receiver_log.h"
#include "canyon/gnss/time.h"
#include "corrupted_inputs.h"
#include "shared_datasets.h"
#include "test_paths.h"

namespace canyon::gnss {
namespace {

constexpr std::size_t kWindowBytes = 192 * 1024;

void CheckSamples(const std::vector<testing::ReceiverSample>& samples, ReceiverFormat format) {
  std::vector<testing::Bytes> windows;
  std::vector<const testing::ReceiverSample*> used;
  for (const testing::ReceiverSample& s : samples) {
    if (s.gzipped) continue;  // the same decoder; the .gz is read by the realdata comparisons
    if (!testing::SharedDataPresent(s.rel)) continue;
    windows.push_back(
        testing::Window(testing::ReadBytes(testing::SharedDataPath(s.rel)), format, kWindowBytes));
    used.push_back(&s);
  }
  if (windows.empty())
    GTEST_SKIP() << "no receiver-formats logs under " << testing::SharedDataPath("");
  for (std::size_t i = 0; i < windows.size(); ++i) {
    ReceiverReadOptions options;
    options.format = format;
    options.date = ParseCivilTime(used[i]->date + " 00:00:00");
    // Another log of the format for the splices.
    const testing::Bytes& other = windows[(i + 1) % windows.size()];
    const auto n = testing::CheckDamagedCopies(windows[i], other, used[i]->stem, options);
    std::printf("%-32s %7zu bytes: %d truncations, %d bit-flip copies, %d splices\n",
                used[i]->stem.c_str(),
                windows[i].size(),
                n.truncations,
                n.flips,
                n.splices);
  }
}

TEST(ReceiverLogDamagedRealData, EveryUbxLog) {
  CANYON_REQUIRE_SHARED_DATA("receiver-formats");
  CheckSamples(testing::UbxSamples(), ReceiverFormat::kUbx);
}

TEST(ReceiverLogDamagedRealData, EveryRtcm3Log) {
  CANYON_REQUIRE_SHARED_DATA("receiver-formats");
  CheckSamples(testing::RtcmSamples(), ReceiverFormat::kRtcm3);
}

TEST(ReceiverLogDamagedRealData, BothGnssLoggerLogs) {
  CANYON_REQUIRE_SHARED_DATA("receiver-formats");
  std::vector<testing::ReceiverSample> logs = {
      {testing::kPixel4Log, "Pixel4_GnssLog", "", "", "2020-05-14"},
      {testing::kPixel7Log, "pixel7pro_gnss_log", "", "", "2023-09-07"}};
  CheckSamples(logs, ReceiverFormat::kAndroid);
}

}  // namespace
}  // namespace canyon::gnss
