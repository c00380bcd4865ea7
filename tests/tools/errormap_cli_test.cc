// `canyon errormap` and `canyon errormap merge` run as a user runs them: the outputs of the
// five-receivers scenario, four tiles merged equal to the map computed at once (byte for byte,
// the PNG's footprints of the city with its open areas included, on any thread count), a generated
// city given on the command line equal to the scenario's, an open sky all good, and exit codes with
// located messages on bad input.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_command.h"
#include "test_paths.h"

namespace canyon {
namespace {

using testing::CanyonBinary;
using testing::Quoted;
using testing::ReadWholeFile;
using testing::RunCommand;
namespace fs = std::filesystem;

using testing::Canyon;

std::string FiveReceivers() { return Quoted(testing::ScenarioFile("five-receivers.yaml")); }

using testing::CsvRows;

class ErrormapCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("canyon-errormap-cli-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return Quoted((dir_ / name).string()); }
  // GPS + GLONASS ephemerides as the five-receivers scenario synthesizes them (seed 1).
  std::string Nav() {
    const std::string nav = Path("gr.nav");
    const auto r =
        RunCommand(Canyon("ephemeris synth --start \"2020-06-03 03:00:00\" --duration-s 3600 "
                          "--systems GR --seed 1 --out " +
                          nav));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nav;
  }

  fs::path dir_;
};

constexpr const char* kArea = " --area -40 -30 40 30 --spacing-m 4";  // 20 x 15 points

TEST_F(ErrormapCli, WritesTheCsvPngAndMetadataAndTilesMergeToTheSameBytes) {
  const auto whole =
      RunCommand(Canyon("errormap --scenario " + FiveReceivers() + kArea +
                        " --window-s 20 --step-s 10 --threads 2 --out " + Path("whole")));
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  EXPECT_NE(whole.err.find("canyon errormap: 300 points (20 x 15, rows 0-14, tile 1/1), 3 "
                           "epoch(s) each"),
            std::string::npos)
      << whole.err;
  EXPECT_NE(whole.err.find("files in "), std::string::npos) << whole.err;
  ASSERT_TRUE(fs::exists(dir_ / "whole" / "errormap.png"));
  EXPECT_GT(fs::file_size(dir_ / "whole" / "errormap.png"), 1000u);
  const auto rows = CsvRows(dir_ / "whole" / "errormap.csv");
  ASSERT_EQ(rows.size(), 301u);
  EXPECT_EQ(rows[0],
            (std::vector<std::string>{"row",
                                      "col",
                                      "x_east_m",
                                      "y_north_m",
                                      "lat_deg",
                                      "lon_deg",
                                      "height_m",
                                      "error_m",
                                      "class",
                                      "satellites",
                                      "nlos",
                                      "fixes",
                                      "epochs"}));
  EXPECT_EQ(rows[1][2], "-38.000");
  EXPECT_EQ(rows[1][3], "-28.000");
  EXPECT_EQ(rows[1][6], "1.500");  // the scenario receivers' height
  int inside = 0, fixed = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 13u) << i;
    inside += rows[i][8] == "inside";
    fixed += rows[i][8] == "good" || rows[i][8] == "medium" || rows[i][8] == "bad";
  }
  EXPECT_GT(inside, 0);
  EXPECT_GT(fixed, 0);
  const nlohmann::json meta =
      nlohmann::json::parse(ReadWholeFile(dir_ / "whole" / "errormap.json"));
  EXPECT_EQ(meta["format"], "canyon errormap metadata 2");
  EXPECT_TRUE(meta["canyon_version"].is_string());
  // The whole city spec of the scenario, open areas included.
  const nlohmann::json& city = meta["city"];
  EXPECT_EQ(city["source"], "generated");
  EXPECT_EQ(city["preset"], "hongkong");
  EXPECT_EQ(city["seed"], 1735);
  EXPECT_EQ(city["size_m"], 600.0);
  ASSERT_EQ(city["open_areas"].size(), 3u);
  EXPECT_EQ(city["open_areas"][1]["radius_m"], 300.0);
  EXPECT_EQ(city["open_areas"][1]["max_height_m"], 15.0);
  EXPECT_NEAR(city["open_areas"][0]["centre"]["lat_deg"].get<double>(), 22.298073, 1e-12);
  EXPECT_NEAR(city["origin"]["lon_deg"].get<double>(), 114.179160, 1e-12);
  EXPECT_EQ(meta["time_gpst"], "2020/06/03 03:00:00.000");
  EXPECT_EQ(meta["window_s"], 20.0);
  EXPECT_EQ(meta["spacing_m"], 4.0);
  EXPECT_EQ(meta["tile"],
            (nlohmann::json{{"index", 1}, {"count", 1}, {"row_begin", 0}, {"row_end", 15}}));
  EXPECT_EQ(meta["thresholds_m"], (nlohmann::json{{"good_below", 5.0}, {"bad_above", 15.0}}));
  EXPECT_EQ(meta["systems"], "GR");
  EXPECT_EQ(meta["area_enu_m"],
            (nlohmann::json{{"west", -40.0}, {"south", -30.0}, {"east", 40.0}, {"north", 30.0}}));

  std::string tiles;
  for (int i = 1; i <= 4; ++i) {
    const std::string out = Path("tile" + std::to_string(i));
    const auto t =
        RunCommand(Canyon("errormap --scenario " + FiveReceivers() + kArea +
                          " --window-s 20 --step-s 10 -q --threads " + std::to_string(i % 2 + 1) +
                          " --tile " + std::to_string(i) + "/4 --out " + out));
    ASSERT_EQ(t.exit_code, 0) << t.err;
    tiles = out + " " + tiles;  // merged in any order
  }
  const auto merged = RunCommand(Canyon("errormap merge " + tiles + "--out " + Path("merged")));
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  EXPECT_NE(merged.err.find("canyon errormap merge: 4 tiles, 300 points (20 x 15)"),
            std::string::npos)
      << merged.err;
  EXPECT_TRUE(ReadWholeFile(dir_ / "merged" / "errormap.csv") ==
              ReadWholeFile(dir_ / "whole" / "errormap.csv"))
      << "the merged CSV differs from the map computed at once";
  // The PNG too, footprints included: the merge rebuilds the city from the metadata's spec
  // (its open areas with it) and titles the map as the map computed at once.
  EXPECT_TRUE(ReadWholeFile(dir_ / "merged" / "errormap.png") ==
              ReadWholeFile(dir_ / "whole" / "errormap.png"))
      << "the merged PNG differs from the map computed at once";
  // And the metadata, but for the tiles it was merged from.
  nlohmann::json merged_meta =
      nlohmann::json::parse(ReadWholeFile(dir_ / "merged" / "errormap.json"));
  ASSERT_TRUE(merged_meta.contains("merged_from"));
  EXPECT_EQ(merged_meta["merged_from"].size(), 4u);
  merged_meta.erase("merged_from");
  EXPECT_EQ(merged_meta, meta);
}

// The scenario's generated city as `canyon simulate` writes it (city.obj, origin in its header)
// given as --model, with the navigation file and time on the command line: the same map.
TEST_F(ErrormapCli, TheSimulatedCityModelOnTheCommandLineGivesTheScenariosMap) {
  const auto scenario = RunCommand(
      Canyon("errormap -q --scenario " + FiveReceivers() + kArea + " --out " + Path("scenario")));
  ASSERT_EQ(scenario.exit_code, 0) << scenario.err;
  const auto simulated = RunCommand(Canyon("simulate -q " + FiveReceivers() +
                                           " --duration-s 1 --out " + Path("sim")));
  ASSERT_EQ(simulated.exit_code, 0) << simulated.err;
  ASSERT_TRUE(fs::exists(dir_ / "sim" / "city.obj"));
  const auto generated = RunCommand(
      Canyon("errormap -q --model " + Path("sim") + "/city.obj --systems GR --nav " + Nav() +
             " --start \"2020-06-03 03:00:00\"" + kArea + " --out " + Path("gen")));
  ASSERT_EQ(generated.exit_code, 0) << generated.err;
  const auto a = CsvRows(dir_ / "scenario" / "errormap.csv");
  const auto b = CsvRows(dir_ / "gen" / "errormap.csv");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 1; i < a.size(); ++i) {
    EXPECT_EQ(a[i][8], b[i][8]) << "class of line " << i;
    if (!a[i][7].empty()) {  // the RINEX round trip of the ephemerides: < 1 cm
      EXPECT_NEAR(std::stod(a[i][7]), std::stod(b[i][7]), 0.01) << "error of line " << i;
    }
  }
}

TEST_F(ErrormapCli, OpenSkyIsGoodEverywhere) {
  const auto r = RunCommand(Canyon("errormap --origin 22.3 114.17 5 --nav " + Nav() +
                                   " --start \"2020-06-03 03:10:00\" --bbox-deg 114.1695 22.2995 "
                                   "114.1705 22.3005 --spacing-m 25 --out " +
                                   Path("open")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = CsvRows(dir_ / "open" / "errormap.csv");
  ASSERT_GT(rows.size(), 9u);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i][8], "good") << i;
    EXPECT_EQ(rows[i][6], "6.500");  // the origin's height + 1.5 m
    // No city: the expected thermal noise alone (well under the good threshold).
    EXPECT_GT(std::stod(rows[i][7]), 0.05) << i;
    EXPECT_LT(std::stod(rows[i][7]), 5.0) << i;
    EXPECT_EQ(rows[i][10], "0.00");  // no NLOS
  }
  // Without the expected noise, the noise-free error of an open sky: the 1 mm rounding.
  const auto bias =
      RunCommand(Canyon("errormap -q --no-expected-noise --origin 22.3 114.17 5 "
                        "--nav " +
                        Nav() +
                        " --start \"2020-06-03 03:10:00\" --bbox-deg 114.1695 "
                        "22.2995 114.1705 22.3005 --spacing-m 25 --out " +
                        Path("open-bias")));
  ASSERT_EQ(bias.exit_code, 0) << bias.err;
  const auto bias_rows = CsvRows(dir_ / "open-bias" / "errormap.csv");
  ASSERT_EQ(bias_rows.size(), rows.size());
  for (std::size_t i = 1; i < bias_rows.size(); ++i) {
    EXPECT_LT(std::stod(bias_rows[i][7]), 0.01) << i;
  }
  EXPECT_EQ(
      nlohmann::json::parse(ReadWholeFile(dir_ / "open-bias" / "errormap.json"))["expected_noise"],
      false);
  EXPECT_NE(r.err.find("inside buildings 0, fix " + std::to_string(rows.size() - 1) + " (good " +
                       std::to_string(rows.size() - 1)),
            std::string::npos)
      << r.err;
}

TEST_F(ErrormapCli, BadInputIsLocatedAndExits65) {
  const std::string good_nav = Nav();
  // A scenario with a bad field.
  std::ofstream(dir_ / "bad.yaml") << "name: bad\n"
                                      "time: {start: \"2020-06-03 03:00:00\", duration_s: 60, "
                                      "interval_s: 0}\n"
                                      "receivers:\n"
                                      "  - {id: A, lat_deg: 22.3, lon_deg: 114.17, height_m: 1}\n";
  const auto scenario =
      RunCommand(Canyon("errormap --scenario " + Path("bad.yaml") + kArea + " --out " + Path("o")));
  EXPECT_EQ(scenario.exit_code, 65) << scenario.err;
  EXPECT_NE(scenario.err.find("bad.yaml:2: time.interval_s: must be in (0, 3600], got 0"),
            std::string::npos)
      << scenario.err;
  EXPECT_NE(scenario.err.find("canyon errormap: 1 error(s) in"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "o"));

  // A navigation file with a broken number.
  std::string nav = ReadWholeFile(dir_ / "gr.nav");
  const std::size_t header_end = nav.find("END OF HEADER");
  ASSERT_NE(header_end, std::string::npos);
  const std::size_t e = nav.find('E', nav.find('\n', header_end) + 30);
  nav[e - 3] = 'x';
  std::ofstream(dir_ / "broken.nav") << nav;
  const auto bad_nav =
      RunCommand(Canyon("errormap --origin 22.3 114.17 0 --nav " + Path("broken.nav") +
                        " --start \"2020-06-03 03:00:00\"" + kArea + " --out " + Path("o")));
  EXPECT_EQ(bad_nav.exit_code, 65) << bad_nav.err;
  EXPECT_NE(bad_nav.err.find("error: " + (dir_ / "broken.nav").string() + ":"), std::string::npos)
      << bad_nav.err;

  // Ephemerides of another day.
  const auto other_day =
      RunCommand(Canyon("errormap --origin 22.3 114.17 0 --nav " + good_nav +
                        " --start \"2020-06-05 03:00:00\"" + kArea + " --out " + Path("o")));
  EXPECT_EQ(other_day.exit_code, 65) << other_day.err;
  EXPECT_NE(other_day.err.find(": ephemeris: no broadcast ephemeris of GR is valid at the start "
                               "and the end of the window (2020/06/05 03:00:00 to 2020/06/05 "
                               "03:00:00 GPST)"),
            std::string::npos)
      << other_day.err;

  // A model that does not load.
  std::ofstream(dir_ / "bad.obj") << "# local ENU frame: origin lat0=22.3 lon0=114.17 h=0\n"
                                     "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n";
  const auto model =
      RunCommand(Canyon("errormap --model " + Path("bad.obj") + " --nav " + good_nav +
                        " --start \"2020-06-03 03:00:00\"" + kArea + " --out " + Path("o")));
  EXPECT_EQ(model.exit_code, 65) << model.err;
  EXPECT_NE(model.err.find("error: " + (dir_ / "bad.obj").string()), std::string::npos)
      << model.err;
}

TEST_F(ErrormapCli, UsageErrorsExit64AndMissingFiles66) {
  const std::string nav = Nav();
  const auto no_area = RunCommand(
      Canyon("errormap --scenario " + FiveReceivers() + " --spacing-m 4 --out " + Path("o")));
  EXPECT_EQ(no_area.exit_code, 64);
  EXPECT_NE(no_area.err.find("give the area as exactly one of --area"), std::string::npos)
      << no_area.err;
  const auto tile = RunCommand(
      Canyon("errormap --scenario " + FiveReceivers() + kArea + " --tile 5/4 --out " + Path("o")));
  EXPECT_EQ(tile.exit_code, 64);
  EXPECT_NE(tile.err.find("--tile: expected i/N with 1 <= i <= N (e.g. 2/4), got '5/4'"),
            std::string::npos)
      << tile.err;
  const auto time = RunCommand(Canyon("errormap --origin 22.3 114.17 0 --nav " + nav +
                                      " --start 2020-06-03" + kArea + " --out " + Path("o")));
  EXPECT_EQ(time.exit_code, 64);
  EXPECT_NE(time.err.find("--start: expected \"YYYY-MM-DD hh:mm:ss\" (GPST), got '2020-06-03'"),
            std::string::npos)
      << time.err;
  const auto generated =
      RunCommand(Canyon("errormap --model gen:paris --origin 22.3 114.17 0 "
                        "--nav " +
                        nav + " --start \"2020-06-03 03:00:00\"" + kArea + " --out " + Path("o")));
  EXPECT_EQ(generated.exit_code, 64);
  EXPECT_NE(generated.err.find("--model: expected gen:PRESET[:SEED[:SIZE_M]]"), std::string::npos)
      << generated.err;
  const auto missing =
      RunCommand(Canyon("errormap --model " + Path("absent.obj") + " --nav " + nav +
                        " --start \"2020-06-03 03:00:00\"" + kArea + " --out " + Path("o")));
  EXPECT_EQ(missing.exit_code, 66);
  EXPECT_NE(missing.err.find("absent.obj: no such file"), std::string::npos) << missing.err;
}

TEST_F(ErrormapCli, MergeRefusesIncompleteOrForeignTiles) {
  const std::string base = "errormap -q --scenario " + FiveReceivers() + kArea;
  ASSERT_EQ(RunCommand(Canyon(base + " --tile 1/3 --out " + Path("t1"))).exit_code, 0);
  ASSERT_EQ(RunCommand(Canyon(base + " --tile 2/3 --out " + Path("t2"))).exit_code, 0);
  ASSERT_EQ(RunCommand(Canyon(base + " --good-m 4 --tile 3/3 --out " + Path("t3"))).exit_code, 0);
  const auto incomplete =
      RunCommand(Canyon("errormap merge " + Path("t1") + " " + Path("t2") + " --out " + Path("m")));
  EXPECT_EQ(incomplete.exit_code, 65);
  EXPECT_NE(incomplete.err.find("tiles: missing tile(s) 3/3"), std::string::npos) << incomplete.err;
  const auto foreign = RunCommand(Canyon("errormap merge " + Path("t1") + " " + Path("t2") + " " +
                                         Path("t3") + " --out " + Path("m")));
  EXPECT_EQ(foreign.exit_code, 65);
  EXPECT_NE(foreign.err.find((dir_ / "t3" / "errormap.json").string() + ":"), std::string::npos)
      << foreign.err;
  EXPECT_NE(foreign.err.find("thresholds_m: differs from"), std::string::npos) << foreign.err;
  const auto not_a_map = RunCommand(
      Canyon("errormap merge " + Path("t1") + " " + Path("nothing") + " --out " + Path("m")));
  EXPECT_EQ(not_a_map.exit_code, 65);
  EXPECT_NE(not_a_map.err.find("nothing/errormap.json: file: cannot read"), std::string::npos)
      << not_a_map.err;
  // A tile whose CSV was edited.
  std::string csv = ReadWholeFile(dir_ / "t2" / "errormap.csv");
  for (const std::string cls : {",inside,", ",no-fix,", ",bad,", ",medium,", ",good,"}) {
    if (const std::size_t at = csv.find(cls); at != std::string::npos) {
      csv.replace(at, cls.size(), ",indoor,");
      break;
    }
  }
  std::ofstream(dir_ / "t2" / "errormap.csv", std::ios::binary) << csv;
  const auto edited =
      RunCommand(Canyon("errormap merge " + Path("t1") + " " + Path("t2") + " --out " + Path("m")));
  EXPECT_EQ(edited.exit_code, 65);
  EXPECT_NE(edited.err.find("class: expected good, medium, bad, no-fix or inside, got 'indoor'"),
            std::string::npos)
      << edited.err;
  EXPECT_FALSE(fs::exists(dir_ / "m"));
}

}  // namespace
}  // namespace canyon
