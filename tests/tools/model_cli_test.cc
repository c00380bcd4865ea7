// canyon model info / generate as a user runs them: exit codes, messages and outputs.
#include <filesystem>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>

#include "rtklib_peer.h"
#include "run_command.h"
#include "test_paths.h"

namespace canyon {
namespace {

using testing::CanyonBinary;
using testing::Quoted;
using testing::RunCommand;
using testing::TestDataPath;
namespace fs = std::filesystem;

using testing::Canyon;

TEST(ModelCli, HelpOnEveryLevel) {
  for (const std::string args : {"model --help", "model info --help", "model generate --help"}) {
    const auto r = RunCommand(Canyon(args));
    EXPECT_EQ(r.exit_code, 0) << args;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << args;
  }
  EXPECT_NE(RunCommand(Canyon("model info --help")).out.find("--origin"), std::string::npos);
  EXPECT_NE(RunCommand(Canyon("model generate --help")).out.find("hongkong | manhattan | open"),
            std::string::npos);
}

TEST(ModelCli, UsageErrorsExit64) {
  const std::string cube = Quoted(TestDataPath("citymodels/cube.obj"));
  EXPECT_EQ(RunCommand(Canyon("model")).exit_code, 64);
  EXPECT_EQ(RunCommand(Canyon("model info")).exit_code, 64);
  EXPECT_EQ(RunCommand(Canyon("model info " + cube + " --origin 22.3 114.2")).exit_code, 64);
  const auto up = RunCommand(Canyon("model info " + cube + " --up x"));
  EXPECT_EQ(up.exit_code, 64);
  EXPECT_EQ(up.err, "canyon model info: --up: expected z or y, got 'x'\n");
  const auto lat = RunCommand(Canyon("model info " + cube + " --origin 95 0 0"));
  EXPECT_EQ(lat.exit_code, 64);
  EXPECT_EQ(lat.err,
            "canyon model info: --origin: expected a latitude in [-90, 90] and a longitude in "
            "[-180, 180] degrees, got 95 0\n");
  EXPECT_EQ(RunCommand(Canyon("model generate --out x.obj")).exit_code, 64);
  const auto preset = RunCommand(Canyon("model generate --preset tokyo --out x.obj"));
  EXPECT_EQ(preset.exit_code, 64);
  EXPECT_EQ(preset.err,
            "canyon model generate: --preset: expected hongkong, manhattan, open or lod1-stress, got 'tokyo'\n");
  const auto size = RunCommand(Canyon("model generate --preset open --size-m -5 --out x.obj"));
  EXPECT_EQ(size.exit_code, 64);
  EXPECT_EQ(size.err,
            "canyon model generate: GeneratorOptions::size_m = -5, must be in (0, 20000]\n");
}

TEST(ModelCli, MissingFileExits66) {
  const auto r = RunCommand(Canyon("model info /nonexistent/city.obj"));
  EXPECT_EQ(r.exit_code, 66);
  EXPECT_EQ(r.err, "error: /nonexistent/city.obj: no such file\n");
  EXPECT_EQ(r.out, "");
}

TEST(ModelCli, BadObjIndexExits65WithItsLine) {
  const std::string bad = TestDataPath("citymodels/bad/obj_index_out_of_range.obj");
  const auto r = RunCommand(Canyon("model info " + Quoted(bad) + " --origin 22.3 114.18 0"));
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_EQ(r.err,
            "error: " + bad + ":16: f: vertex index 12 out of range (8 vertices)\n" +
                "canyon model info: 1 error(s) in " + bad + "\n");
  EXPECT_EQ(r.out, "");
}

// Every file of the malformed corpus: exit 65, the first line located as file[:line]: field:
// message.
TEST(ModelCli, MalformedCorpusExits65) {
  const std::regex located(R"(^error: [^:]+(:\d+)?: [^:]+: .+$)");
  int files = 0;
  for (const auto& entry : fs::directory_iterator(TestDataPath("citymodels/bad"))) {
    if (entry.path().extension() == ".md") continue;
    ++files;
    const std::string bad = entry.path().string();
    const auto r = RunCommand(Canyon("model info " + Quoted(bad) + " --origin 22.3 114.18 0"));
    EXPECT_EQ(r.exit_code, 65) << bad << "\n" << r.err;
    std::istringstream err(r.err);
    std::string first;
    std::getline(err, first);
    EXPECT_TRUE(std::regex_match(first, located)) << first;
    EXPECT_NE(first.find(entry.path().filename().string()), std::string::npos) << first;
    EXPECT_EQ(r.out, "") << bad;
  }
  EXPECT_GE(files, 15);
}

TEST(ModelCli, InfoOfACube) {
  const std::string cube = TestDataPath("citymodels/cube.obj");
  const auto r = RunCommand(Canyon("model info " + Quoted(cube) + " --origin 22.3 114.18 4.5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const std::string expected_head =
      "file:      " + cube +
      "\n"
      "format:    mesh (Wavefront Object Importer (assimp))\n"
      "origin:    lat 22.30000000 deg, lon 114.18000000 deg, h 4.500 m (given)\n"
      "vertices:  8 (24 as read, before joining)\n"
      "triangles: 12 (from 6 faces as read)\n"
      "buildings: 1\n"
      "materials: glass 12\n"
      "bounds:    east 10.00 .. 11.00 m, north 20.00 .. 21.00 m, up 0.00 .. 1.00 m\n"
      "loaded:    mesh 1\n";
  EXPECT_EQ(r.out.substr(0, expected_head.size()), expected_head);
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(\nload time: \d+\.\d{3} s\n$)"))) << r.out;
}

TEST(ModelCli, InfoOfCityJsonAndKml) {
  const auto json =
      RunCommand(Canyon("model info " + Quoted(TestDataPath("citymodels/small.city.json"))));
  ASSERT_EQ(json.exit_code, 0) << json.err;
  EXPECT_NE(json.out.find("loaded:    Building 1, BuildingPart 1\n"), std::string::npos)
      << json.out;
  EXPECT_NE(
      json.out.find(
          "skipped:   Building (no geometry) 1, GenericCityObject (other) 1, Road (terrain) 1\n"),
      std::string::npos)
      << json.out;
  EXPECT_NE(json.out.find("crs:       EPSG:4979: "), std::string::npos) << json.out;
  const auto all = RunCommand(Canyon("model info --include-terrain --include-other " +
                                     Quoted(TestDataPath("citymodels/small.city.json"))));
  EXPECT_NE(all.out.find("materials: concrete 23, ground 2\n"), std::string::npos) << all.out;
  const auto kml = RunCommand(
      Canyon("model info --ground-height-m 2 " + Quoted(TestDataPath("citymodels/square.kml"))));
  ASSERT_EQ(kml.exit_code, 0) << kml.err;
  EXPECT_NE(
      kml.out.find(
          "origin:    lat 22.29905000 deg, lon 114.17805000 deg, h 0.000 m (model centroid)\n"),
      std::string::npos)
      << kml.out;
  EXPECT_NE(kml.out.find(", up 2.00 .. 30.00 m\n"), std::string::npos) << kml.out;
}

TEST(ModelCli, GenerateThenInfoReadsTheOriginFromTheHeader) {
  const fs::path dir = testing::MakeTempDir("model-cli");
  const fs::path out = dir / "hk.obj";
  const auto g =
      RunCommand(Canyon("model generate --preset hongkong --seed 3 --size-m 300 "
                        "--origin 22.2998 114.1782 0 --out " +
                        Quoted(out.string())));
  ASSERT_EQ(g.exit_code, 0) << g.err;
  const std::regex wrote(
      R"(^wrote .*hk\.obj: preset hongkong, seed 3, 300 m square at lat 22\.299800 lon 114\.178200: (\d+) buildings, (\d+) triangles, heights [\d.]+ \.\. [\d.]+ m, \d+ streets\n$)");
  std::smatch match;
  ASSERT_TRUE(std::regex_match(g.out, match, wrote)) << g.out;
  const int buildings = std::stoi(match[1]);
  EXPECT_EQ(std::stoi(match[2]), 12 * buildings);
  const auto info = RunCommand(Canyon("model info " + Quoted(out.string())));
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find(
                "origin:    lat 22.29980000 deg, lon 114.17820000 deg, h 0.000 m (file header)\n"),
            std::string::npos)
      << info.out;
  EXPECT_NE(info.out.find("buildings: " + std::to_string(buildings) + "\n"), std::string::npos)
      << info.out;
  // The same seed writes the same file.
  const fs::path again = dir / "again.obj";
  ASSERT_EQ(RunCommand(Canyon("model generate --preset hongkong --seed 3 --size-m 300 --origin "
                              "22.2998 114.1782 0 --out " +
                              Quoted(again.string())))
                .exit_code,
            0);
  EXPECT_EQ(testing::ReadWholeFile(out), testing::ReadWholeFile(again));
  const auto cannot =
      RunCommand(Canyon("model generate --preset open --out /nonexistent/dir/x.obj"));
  EXPECT_EQ(cannot.exit_code, 73);
  EXPECT_EQ(cannot.err, "error: /nonexistent/dir/x.obj: cannot create the file\n");
}

TEST(ModelCli, MeshWithoutOriginSaysHowToGiveOne) {
  const std::string cube = TestDataPath("citymodels/cube.stl");
  const auto r = RunCommand(Canyon("model info " + Quoted(cube)));
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find(cube + ": origin: a mesh file has no georeference"), std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace canyon
