// The error map's folder (aiding/errormap_folder.h): the metadata written and read back the
// same, member by member and byte for byte, the whole city spec with it; the folders canyon
// wrote before issue 18 (metadata version 1) still read; bad metadata located by line.
#include "canyon/aiding/errormap_folder.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "canyon/gnss/constants.h"

namespace canyon::aiding {
namespace {

namespace fs = std::filesystem;
using gnss::kDegToRad;

gnss::Geodetic Deg(double lat, double lon, double h) {
  return {lat * kDegToRad, lon * kDegToRad, h};
}

// A map as ComputeErrorMap leaves it, 3 x 2 points, and its metadata with a generated city.
ErrorMap SmallMap() {
  ErrorMap m;
  m.origin = Deg(22.298344, 114.179160, 0.0);
  m.grid = {-6.0, -4.0, 6.0, 4.0, 4.0};
  m.row_begin = 0;
  m.row_end = m.grid.NumRows();
  m.height_m = 1.5;
  const ErrorMapPoint inside;
  ErrorMapPoint fix;
  fix.state = PointState::kFix;
  fix.error_m = 7.25;
  fix.error_class = ErrorClass::kMedium;
  fix.satellites = 14.5;
  fix.nlos = 3.25;
  fix.fixes = 3;
  fix.epochs = 3;
  ErrorMapPoint no_fix;
  no_fix.state = PointState::kNoFix;
  no_fix.satellites = 3.0;
  no_fix.epochs = 3;
  m.points = {fix, inside, no_fix, fix, fix, inside};
  return m;
}

ErrorMapMetadata SmallMetadata(const ErrorMap& map) {
  ErrorMapOptions o;
  o.origin = map.origin;
  o.grid = map.grid;
  o.start = gnss::GpsTime::FromWeekTow(2108, 270000.0);
  o.window_s = 20.0;
  o.step_s = 10.0;
  o.systems = *gnss::ParseConstellationSet("GR");
  ErrorMapMetadata meta = DescribeErrorMap(o);
  meta.canyon_version = "0.1.0";
  meta.city.source = citymodels::CitySpec::Source::kGenerated;
  meta.city.preset = "hongkong";
  meta.city.seed = 1735;
  meta.city.size_m = 600.0;
  meta.city.origin = map.origin;
  meta.city.open_areas = {{Deg(22.298073, 114.179403, 0.0), 50.0, 0.0},
                          {Deg(22.296990, 114.181586, 0.0), 300.0, 15.0}};
  meta.scenario_path = "scenarios/files/five-receivers.yaml";
  meta.bbox_deg = std::array<double, 4>{114.1, 22.2, 114.2, 22.3};
  meta.nav_files = {"a.nav", "b.nav"};
  return meta;
}

// The points as the CSV writes them (error_m is NaN without a fix: compared as text).
std::string Csv(const ErrorMap& map) {
  std::ostringstream out;
  WriteErrorMapCsv(out, map);
  return out.str();
}

TEST(ErrorMapFolder, MetadataReadsBackMemberByMemberAndWritesTheSameBytes) {
  const ErrorMap map = SmallMap();
  const ErrorMapMetadata meta = SmallMetadata(map);
  const std::string text = ErrorMapJson(meta, map);
  const auto back = ParseErrorMapJson(text, "m.json");
  ASSERT_TRUE(back.ok()) << back.errors[0].ToString();
  const ErrorMapMetadata& b = back.value;
  EXPECT_EQ(b.format, kErrorMapFormat);
  EXPECT_EQ(b.origin.lat_rad, meta.origin.lat_rad);  // exactly: radians in the file
  EXPECT_EQ(b.grid, meta.grid);
  EXPECT_EQ(b.start, meta.start);
  EXPECT_EQ(b.systems, meta.systems);
  EXPECT_EQ(b.receiver_model, "ublox-m8t");
  EXPECT_EQ(b.method, gnss::SppMethod::kLs);
  EXPECT_EQ(b.bbox_deg, meta.bbox_deg);
  EXPECT_EQ(b.nav_files, meta.nav_files);
  // The whole city spec.
  EXPECT_EQ(b.city.source, citymodels::CitySpec::Source::kGenerated);
  EXPECT_EQ(b.city.preset, "hongkong");
  EXPECT_EQ(b.city.seed, 1735u);
  EXPECT_EQ(b.city.size_m, 600.0);
  ASSERT_TRUE(b.city.origin);
  EXPECT_EQ(b.city.origin->lon_rad, meta.origin.lon_rad);
  ASSERT_EQ(b.city.open_areas.size(), 2u);
  EXPECT_EQ(b.city.open_areas[1].centre.lat_rad, meta.city.open_areas[1].centre.lat_rad);
  EXPECT_EQ(b.city.open_areas[1].radius_m, 300.0);
  EXPECT_EQ(b.city.open_areas[1].max_height_m, 15.0);
  EXPECT_TRUE(DifferingMembers(meta, b).empty());
  EXPECT_EQ(ErrorMapJson(b, map), text);

  // Another threshold is a member that differs (tiles of another command).
  ErrorMapMetadata other = b;
  other.thresholds.good_below_m = 4.0;
  other.tile = {2, 3};
  EXPECT_EQ(DifferingMembers(meta, other), (std::vector<std::string>{"thresholds_m"}));
}

// Exactly what canyon run wrote before issue 18 (five-receivers.yaml, canyon 0.1.0).
constexpr const char* kVersion1 = R"json({
  "format": "canyon errormap metadata 1",
  "canyon_version": "0.1.0",
  "city": {"source": "generated", "preset": "hongkong", "seed": 1735, "size_m": 600},
  "scenario": "scenarios/files/five-receivers.yaml",
  "origin": {"lat_deg": 22.298344, "lon_deg": 114.17916, "height_m": 0, "lat_rad": 0.38917952054232247, "lon_rad": 1.9928022791614086},
  "time_gpst": "2020/06/03 03:00:00.000",
  "window_s": 600,
  "step_s": 60,
  "epochs": 11,
  "area_enu_m": {"west": -101.21782518248722, "south": -103.62933144954877, "east": 101.11487366656247, "north": 103.74010381344151},
  "bbox_deg": null,
  "spacing_m": 4,
  "columns": 50,
  "rows": 51,
  "points": "cell centres: (west + (col + 1/2) spacing, south + (row + 1/2) spacing), rows south to north",
  "height_m": 1.5,
  "tile": {"index": 1, "count": 1, "row_begin": 0, "row_end": 51},
  "thresholds_m": {"good_below": 5, "bad_above": 15},
  "systems": "GR",
  "receiver_model": "ublox-m8t",
  "models": {"reflections": true, "double_reflections": false, "diffraction": true, "multipath": true, "noise": false, "atmosphere_residuals": false, "elevation_mask_deg": 5},
  "expected_noise": true,
  "positioning": {"method": "ls", "weighting": "elevation", "elevation_mask_deg": 15, "snr_mask_dbhz": 0},
  "nav": "synthesized by the scenario (seed 1)",
  "lookup": "bilinear in error_m between the four surrounding grid points when all four have a fix, else the nearest grid point (the cell containing the position)",
  "summary": {"points": 2550, "inside": 789, "fix": 1611, "no_fix": 150, "good": 296, "medium": 459, "bad": 856}
}
)json";

TEST(ErrorMapFolder, VersionOneReads) {
  const auto v1 = ParseErrorMapJson(kVersion1, "old.json");
  ASSERT_TRUE(v1.ok()) << v1.errors[0].ToString();
  const ErrorMapMetadata& m = v1.value;
  EXPECT_EQ(m.format, kErrorMapFormatV1);
  EXPECT_EQ(m.origin.lat_rad, 0.38917952054232247);
  EXPECT_EQ(m.grid.NumCols(), 50);
  EXPECT_EQ(m.grid.NumRows(), 51);
  EXPECT_EQ(m.grid.spacing_m, 4.0);
  EXPECT_EQ(m.thresholds.bad_above_m, 15.0);
  EXPECT_EQ(m.window_s, 600.0);
  EXPECT_EQ(m.step_s, 60.0);
  EXPECT_EQ(EpochsOf(m), 11u);
  EXPECT_NEAR(m.elevation_mask_rad, 5.0 * kDegToRad, 1e-15);
  EXPECT_FALSE(m.models.noise);
  EXPECT_EQ(m.weighting, gnss::WeightingModel::kElevation);
  EXPECT_EQ(m.nav_note, "synthesized by the scenario (seed 1)");
  // Its city, without the origin and open areas version 1 did not keep.
  EXPECT_EQ(m.city.source, citymodels::CitySpec::Source::kGenerated);
  EXPECT_EQ(m.city.seed, 1735u);
  EXPECT_FALSE(m.city.origin);
  EXPECT_TRUE(m.city.open_areas.empty());
  EXPECT_EQ(ErrorMapTitle(m), "predicted LS error, 2020/06/03 03:00:00 GPST + 600 s, GR");
}

TEST(ErrorMapFolder, BadMetadataIsLocatedByLine) {
  std::string wrong_format = kVersion1;
  wrong_format.replace(wrong_format.find("metadata 1"), 10, "metadata 9");
  const auto format = ParseErrorMapJson(wrong_format, "x.json");
  ASSERT_EQ(format.errors.size(), 1u);
  EXPECT_EQ(format.errors[0].ToString(),
            "x.json:2: format: expected \"canyon errormap metadata 2\" (or \"canyon errormap "
            "metadata 1\")");

  std::string missing = kVersion1;
  missing.replace(missing.find("\"good_below\": 5"), 15, "\"good_below\": \"5\"");
  const auto number = ParseErrorMapJson(missing, "x.json");
  ASSERT_EQ(number.errors.size(), 1u);
  EXPECT_EQ(number.errors[0].ToString(), "x.json:19: thresholds_m.good_below: expected a number");

  std::string bad_grid = kVersion1;
  bad_grid.replace(bad_grid.find("\"spacing_m\": 4"), 14, "\"spacing_m\": -4");
  const auto grid = ParseErrorMapJson(bad_grid, "x.json");
  ASSERT_EQ(grid.errors.size(), 1u);
  EXPECT_EQ(grid.errors[0].line, 11);
  EXPECT_EQ(grid.errors[0].field, "area_enu_m");

  std::string syntax = kVersion1;
  syntax.replace(syntax.find("\"epochs\": 11,"), 13, "\"epochs\": 11");
  const auto parse = ParseErrorMapJson(syntax, "x.json");
  ASSERT_EQ(parse.errors.size(), 1u);
  EXPECT_EQ(parse.errors[0].line, 11);  // where the parser found the missing comma
  EXPECT_EQ(parse.errors[0].field, "json");
}

TEST(ErrorMapFolder, AFolderWrittenReadsBackAndOnlyAWholeMapPositions) {
  const fs::path dir =
      fs::temp_directory_path() / ("canyon-errormap-folder-" + std::to_string(::getpid()));
  const ErrorMap map = SmallMap();
  const ErrorMapMetadata meta = SmallMetadata(map);
  ASSERT_FALSE(WriteErrorMapFolder(dir.string(), map, meta, nullptr));
  for (const char* f : {"errormap.csv", "errormap.json", "errormap.png"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  const auto back = ReadWholeErrorMapFolder(dir.string());
  ASSERT_TRUE(back.ok()) << back.errors[0].ToString();
  EXPECT_EQ(Csv(back.value.map), Csv(map));
  EXPECT_EQ(back.value.map.grid, map.grid);
  EXPECT_EQ(back.value.json_path, (dir / "errormap.json").string());

  // A tile is read as a tile, and refused as the map of a run.
  ErrorMap tile = map;
  tile.tile = {2, 2};
  std::tie(tile.row_begin, tile.row_end) = TileRows(map.grid.NumRows(), tile.tile);
  tile.points.assign(map.points.begin() + 3, map.points.end());
  ErrorMapMetadata tile_meta = meta;
  tile_meta.tile = tile.tile;
  ASSERT_FALSE(WriteErrorMapFolder(dir.string(), tile, tile_meta, nullptr));
  const auto as_tile = ReadErrorMapFolder(dir.string());
  ASSERT_TRUE(as_tile.ok());
  EXPECT_EQ(as_tile.value.map.row_begin, 1);
  EXPECT_EQ(Csv(as_tile.value.map), Csv(tile));
  const auto as_map = ReadWholeErrorMapFolder(dir.string());
  ASSERT_EQ(as_map.errors.size(), 1u);
  EXPECT_EQ(as_map.errors[0].ToString(),
            (dir / "errormap.json").string() +
                ": tile: tile 2/2 of a map: give the whole map (canyon errormap merge the tiles)");

  const auto none = ReadErrorMapFolder((dir / "nothing").string());
  ASSERT_EQ(none.errors.size(), 1u);
  EXPECT_EQ(none.errors[0].ToString(),
            (dir / "nothing" / "errormap.json").string() +
                ": file: cannot read (not the output folder of canyon errormap?)");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace canyon::aiding
