// The scenario files of scenarios/files that read ../shared/data (the TST model and the HK
// broadcast files): the checks of scenario_file_checks.h. Skipped with a message when the
// shared data is absent.
#include <string>

#include <gtest/gtest.h>

#include "scenario_file_checks.h"

namespace canyon::scenarios {
namespace {

class ScenarioFileRealData : public ::testing::TestWithParam<std::string> {};

TEST_P(ScenarioFileRealData, LoadsPreparesAndTracks) { CheckScenarioFile(GetParam()); }

INSTANTIATE_TEST_SUITE_P(Files,
                         ScenarioFileRealData,
                         ::testing::ValuesIn(ScenarioFileNames(/*reading_shared_data=*/true)),
                         TestName);

}  // namespace
}  // namespace canyon::scenarios
