// The checks of the repository's scenario files, shared by scenario_files_test.cc (the files
// that read nothing outside the repository) and scenario_files_realdata_test.cc (those that
// read ../shared/data, labelled realdata).
#pragma once

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "canyon/gnss/frames.h"
#include "canyon/raytrace/los.h"
#include "canyon/scenarios/runner.h"
#include "canyon/scenarios/scenario.h"
#include "scenario_files.h"

namespace canyon::scenarios {

// Every scenario file of scenarios/files, sorted.
inline std::vector<std::string> ScenarioFileNames() {
  std::vector<std::string> names;
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(canyon::testing::ScenarioFile("open-sky.yaml")).parent_path();
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() == ".yaml") names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// The files of a scenario (resolved by the loader) inside the shared-data folder
// (CANYON_SHARED_DATA_DIR, where LoadRepositoryScenario points them) that do not exist.
inline std::vector<std::string> MissingSharedData(const Scenario& s) {
  std::vector<std::string> paths = s.ephemeris.files;
  if (s.city.source == CitySpec::Source::kFile) paths.push_back(s.city.path);
  for (const ReceiverSpec& rx : s.receivers) {
    if (!rx.trajectory_path.empty()) paths.push_back(rx.trajectory_path);
  }
  std::vector<std::string> missing;
  for (const std::string& p : paths) {
    const bool shared = p.rfind(std::string(CANYON_SHARED_DATA_DIR) + "/", 0) == 0 ||
                        p.find("shared/data/") != std::string::npos;
    if (shared && !std::filesystem::exists(p)) {
      missing.push_back(p);
    }
  }
  return missing;
}

// The test of one file: it loads without errors, prepares without warnings (no receiver inside
// a building; for trajectories, at no point of the drive), and a short run of it gives every
// receiver tracked measurements at every epoch. Skips when its shared data is absent.
inline void CheckScenarioFile(const std::string& name) {
  const auto scenario = canyon::testing::LoadRepositoryScenario(name);
  if (const auto missing = MissingSharedData(scenario.value); !missing.empty()) {
    GTEST_SKIP() << name << " needs the shared data folder (../shared/data), absent here: "
                 << missing.front() << (missing.size() > 1 ? " and others" : "");
  }
  for (const gnss::Diagnostic& d : scenario.errors) ADD_FAILURE() << d.ToString();
  ASSERT_TRUE(scenario.ok());
  EXPECT_FALSE(scenario.value.name.empty());

  RunOptions options;
  options.threads = 2;
  options.duration_s = 5.0;
  auto prepared = PrepareScenario(scenario.value, options);
  for (const gnss::Diagnostic& d : prepared.errors) ADD_FAILURE() << d.ToString();
  ASSERT_TRUE(prepared.ok());
  const PreparedScenario& p = prepared.value;
  for (const std::string& w : p.warnings) ADD_FAILURE() << "warning: " << w;
  // A drive must stay out of the buildings all along, not only where it starts.
  if (p.scene) {
    const gnss::LocalEnuFrame frame(p.mesh->origin);
    for (const ReceiverSpec& rx : scenario.value.receivers) {
      for (const TrajectoryPoint& point : rx.trajectory) {
        const Eigen::Vector3d enu = frame.EnuFromEcef(gnss::EcefFromGeodetic(point.position));
        EXPECT_FALSE(raytrace::InsideBuilding(*p.scene, enu))
            << rx.id << " at t_s " << point.t_s << " is inside a building (ENU " << enu.transpose()
            << ")";
      }
    }
  }

  const sim::SimulationResult result = sim::Simulate(p.receivers, p.nav, p.city(), p.options);
  const std::size_t epochs = p.options.NumEpochs();
  EXPECT_EQ(epochs, 6u);
  ASSERT_EQ(result.receivers.size(), scenario.value.receivers.size());
  std::printf("%s (%s): %zu receiver(s), %zu epochs\n",
              name.c_str(),
              p.mesh ? "city" : "open sky",
              result.receivers.size(),
              epochs);
  std::printf(
      "  %-8s %-10s %8s %8s %8s %8s\n", "receiver", "model", "visible", "tracked", "los", "nlos");
  for (const sim::ReceiverRun& run : result.receivers) {
    ASSERT_EQ(run.truth.size(), epochs);
    double visible = 0, tracked = 0, los = 0, nlos = 0;
    for (const sim::ReceiverTruth& t : run.truth) {
      EXPECT_GE(t.num_tracked, 1) << run.id << " tracks nothing at epoch " << t.epoch;
      visible += t.num_satellites;
      tracked += t.num_tracked;
      los += t.num_los;
      nlos += t.num_nlos;
    }
    std::size_t measurements = 0;
    for (const gnss::ObsEpoch& e : run.obs.epochs) measurements += e.sats.size();
    EXPECT_EQ(static_cast<double>(measurements), tracked) << run.id;
    const double n = static_cast<double>(epochs);
    std::printf("  %-8s %-10s %8.1f %8.1f %8.1f %8.1f\n",
                run.id.c_str(),
                run.model_name.c_str(),
                visible / n,
                tracked / n,
                los / n,
                nlos / n);
  }
}

// The test name of a file: its stem with '_' for what gtest does not take.
inline std::string TestName(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = std::filesystem::path(info.param).stem().string();
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

// True when the file names data of ../shared/data (the repository writes those paths
// `../../../shared/data/...`, relative to scenarios/files).
inline bool ReadsSharedData(const std::string& name) {
  std::ifstream in(canyon::testing::ScenarioFile(name));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str().find("../../../shared/data/") != std::string::npos;
}

// The scenario files that read ../shared/data (or those that do not).
inline std::vector<std::string> ScenarioFileNames(bool reading_shared_data) {
  std::vector<std::string> names = ScenarioFileNames();
  std::erase_if(names, [&](const std::string& n) { return ReadsSharedData(n) != reading_shared_data; });
  return names;
}

}  // namespace canyon::scenarios
