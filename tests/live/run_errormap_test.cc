// `canyon run` leaves its predicted error map as the folder `canyon errormap` writes
// (errormap.json + errormap.csv), so that `--errormap RUN_DIR` (of canyon run, canyon server,
// canyon live) takes the very same map: a second run on the first one's map gives the same
// results, byte for byte.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "live_test_support.h"
#include "run_command.h"
#include "test_paths.h"

namespace canyon::testing {
namespace {

namespace fs = std::filesystem;

TEST(RunErrormapTest, ASecondRunOnTheFirstRunsMapGivesTheSameResults) {
  const fs::path dir = LiveTempDir("run-errormap");
  const std::string scenario = Quoted(ScenarioFile("five-receivers.yaml"));
  const std::string a = (dir / "A").string(), b = (dir / "B").string();
  const CommandResult first =
      RunCommand(Canyon("run " + scenario + " --duration-s 5 --threads 2 --out " + Quoted(a)));
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_NE(first.err.find("error map of"), std::string::npos) << first.err;  // computed
  ASSERT_TRUE(fs::exists(fs::path(a) / "errormap.json"));
  ASSERT_TRUE(fs::exists(fs::path(a) / "errormap.csv"));
  const std::string json = ReadWholeFile(fs::path(a) / "errormap.json");
  const nlohmann::json meta = nlohmann::json::parse(json);
  EXPECT_EQ(meta["format"], "canyon errormap metadata 2");
  EXPECT_EQ(meta["city"]["source"], "generated");
  EXPECT_EQ(meta["city"]["preset"], "hongkong");
  EXPECT_EQ(meta["city"]["open_areas"].size(), 3u);
  EXPECT_EQ(meta["window_s"], 5.0);

  const CommandResult second =
      RunCommand(Canyon("run " + scenario + " --duration-s 5 --threads 2 --errormap " + Quoted(a) +
                        " --out " + Quoted(b)));
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_EQ(second.err.find("error map of"), std::string::npos) << second.err;  // read
  EXPECT_NE(ReadWholeFile(fs::path(b) / "report.md").find("read from `" + a + "`"),
            std::string::npos);
  EXPECT_EQ(ReadWholeFile(fs::path(b) / "results.csv"), ReadWholeFile(fs::path(a) / "results.csv"));
  EXPECT_EQ(ReadWholeFile(fs::path(b) / "errormap.csv"),
            ReadWholeFile(fs::path(a) / "errormap.csv"));
  EXPECT_EQ(ReadWholeFile(fs::path(b) / "errormap.json"), json);
  int pos_files = 0;
  for (const auto& e : fs::directory_iterator(a)) {
    if (e.path().extension() != ".pos") continue;
    ++pos_files;
    EXPECT_EQ(ReadWholeFile(fs::path(b) / e.path().filename()), ReadWholeFile(e.path()))
        << e.path().filename();
  }
  EXPECT_EQ(pos_files, 5 * 6);
  // And the map folder is one canyon errormap merge and canyon run read: a third run on B's.
  const CommandResult third =
      RunCommand(Canyon("run " + scenario +
                        " --duration-s 5 --threads 2 -q --methods ls "
                        "--errormap " +
                        Quoted(b) + " --out " + Quoted((dir / "C").string())));
  EXPECT_EQ(third.exit_code, 0) << third.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace canyon::testing
