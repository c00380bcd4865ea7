// The scenario files of scenarios/files that read nothing outside the repository
// (scenario_file_checks.h; those that read ../shared/data: scenario_files_realdata_test.cc).
#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "scenario_file_checks.h"

namespace canyon::scenarios {
namespace {

class ScenarioFileTest : public ::testing::TestWithParam<std::string> {};

TEST_P(ScenarioFileTest, LoadsPreparesAndTracks) { CheckScenarioFile(GetParam()); }

INSTANTIATE_TEST_SUITE_P(Files,
                         ScenarioFileTest,
                         ::testing::ValuesIn(ScenarioFileNames(/*reading_shared_data=*/false)),
                         TestName);

TEST(ScenarioFiles, TheRepositoryHasItsScenarios) {
  const std::vector<std::string> names = ScenarioFileNames();
  for (const char* expected : {"open-sky.yaml",
                               "five-receivers.yaml",
                               "five-receivers-tst.yaml",
                               "hk-f9p-static.yaml",
                               "urban-drive.yaml"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
  }
  // The split between this file and scenario_files_realdata_test.cc.
  EXPECT_TRUE(ReadsSharedData("five-receivers-tst.yaml"));
  EXPECT_TRUE(ReadsSharedData("hk-f9p-static.yaml"));
  EXPECT_FALSE(ReadsSharedData("five-receivers.yaml"));
  EXPECT_FALSE(ReadsSharedData("open-sky.yaml"));
}

}  // namespace
}  // namespace canyon::scenarios
