// One spelling per option across subcommands (docs/cli.md, "Options across subcommands"): the
// old spellings still do what the current ones do, byte for byte, say on stderr that they are
// deprecated, and are not in --help; `canyon solve` without --out writes its .pos to stdout as
// `--out -` does, with a warning.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "box_obj.h"
#include "run_command.h"
#include "test_paths.h"

namespace canyon {
namespace {

namespace fs = std::filesystem;
using testing::Canyon;
using testing::Quoted;
using testing::ReadWholeFile;
using testing::RunCommand;

class DeprecatedOptions : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("canyon-deprecated-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return Quoted((dir_ / name).string()); }
  // A RINEX file without its PGM / RUN BY / DATE line (the time it was written).
  static std::string WithoutDate(const fs::path& path) {
    std::istringstream in(ReadWholeFile(path));
    std::string out;
    for (std::string line; std::getline(in, line);) {
      if (line.find("PGM / RUN BY / DATE") == std::string::npos) out += line + "\n";
    }
    return out;
  }
  static std::string Warning(const std::string& command,
                             const std::string& old_name,
                             const std::string& current) {
    return command + ": warning: " + old_name + " is deprecated: use " + current + "\n";
  }

  fs::path dir_;
};

TEST_F(DeprecatedOptions, EphemerisHoursIsDurationInSeconds) {
  const std::string base = "ephemeris synth --start \"2020-06-03 03:00:00\" --systems GR ";
  const auto now = RunCommand(Canyon(base + "--duration-s 3600 --out " + Path("now.nav")));
  const auto old = RunCommand(Canyon(base + "--hours 1 --out " + Path("old.nav")));
  ASSERT_EQ(now.exit_code, 0) << now.err;
  ASSERT_EQ(old.exit_code, 0) << old.err;
  EXPECT_EQ(now.err.find("warning"), std::string::npos) << now.err;
  EXPECT_EQ(
      old.err.rfind(Warning("canyon ephemeris synth", "--hours", "--duration-s (in seconds)"), 0),
      0u)
      << old.err;
  EXPECT_GT(WithoutDate(dir_ / "now.nav").size(), 10000u);
  EXPECT_TRUE(WithoutDate(dir_ / "now.nav") == WithoutDate(dir_ / "old.nav"));
  // Both at once is a usage error.
  EXPECT_EQ(RunCommand(Canyon(base + "--hours 1 --duration-s 10 --out " + Path("x.nav"))).exit_code,
            64);
}

TEST_F(DeprecatedOptions, DemoOutDirIsOut) {
  const auto old = RunCommand(Canyon("demo --open-sky --duration-s 5 --out-dir " + Path("old")));
  ASSERT_EQ(old.exit_code, 0) << old.err;
  EXPECT_NE(old.err.find(Warning("canyon demo", "--out-dir", "--out")), std::string::npos)
      << old.err;
  const auto now = RunCommand(Canyon("demo --open-sky --duration-s 5 --out " + Path("now")));
  ASSERT_EQ(now.exit_code, 0) << now.err;
  for (const char* f : {"RX1.obs", "RX5.obs", "demo.nav"}) {
    EXPECT_TRUE(WithoutDate(dir_ / "old" / f) == WithoutDate(dir_ / "now" / f)) << f;
  }
}

TEST_F(DeprecatedOptions, SolveWithoutOutWritesStdoutWithAWarning) {
  ASSERT_EQ(RunCommand(Canyon("demo --open-sky --duration-s 5 -q --out " + Path("d"))).exit_code,
            0);
  const std::string in = "solve -q --obs " + Path("d/RX1.obs") + " --nav " + Path("d/demo.nav");
  const auto file = RunCommand(Canyon(in + " --out " + Path("rx1.pos")));
  const auto dash = RunCommand(Canyon(in + " --out -"));
  const auto none = RunCommand(Canyon(in));
  ASSERT_EQ(file.exit_code, 0) << file.err;
  ASSERT_EQ(dash.exit_code, 0) << dash.err;
  ASSERT_EQ(none.exit_code, 0) << none.err;
  const std::string pos = ReadWholeFile(dir_ / "rx1.pos");
  EXPECT_GT(pos.size(), 500u);
  EXPECT_EQ(dash.out, pos);
  EXPECT_EQ(dash.err, "");
  EXPECT_EQ(none.out, pos);
  EXPECT_EQ(none.err,
            "canyon solve: warning: no --out: the .pos goes to stdout, as --out - says; writing "
            "it there without --out is deprecated\n");
}

TEST_F(DeprecatedOptions, SkymaskGridSpacingAndHeight) {
  testing::WriteBoxObj(dir_ / "box.obj");
  const std::string base = "skymask -q --model " + Path("box.obj") + " --enu-area -5 -5 5 5 ";
  const auto now = RunCommand(Canyon(base + "--spacing-m 5 --height-m 1.5 --out " + Path("n.csv")));
  const auto old =
      RunCommand(Canyon(base + "--grid-spacing 5 --height 1.5 --out " + Path("o.csv")));
  ASSERT_EQ(now.exit_code, 0) << now.err;
  ASSERT_EQ(old.exit_code, 0) << old.err;
  EXPECT_NE(old.err.find(Warning("canyon skymask", "--grid-spacing", "--spacing-m")),
            std::string::npos)
      << old.err;
  EXPECT_NE(old.err.find(Warning("canyon skymask", "--height", "--height-m")), std::string::npos)
      << old.err;
  EXPECT_TRUE(ReadWholeFile(dir_ / "n.csv") == ReadWholeFile(dir_ / "o.csv"));
  EXPECT_GT(fs::file_size(dir_ / "n.csv"), 100u);
}

TEST_F(DeprecatedOptions, ErrormapTimeAndReceiver) {
  const std::string nav = Path("gr.nav");
  ASSERT_EQ(RunCommand(Canyon("ephemeris synth --start \"2020-06-03 03:00:00\" --duration-s 3600 "
                              "--systems GR --out " +
                              nav))
                .exit_code,
            0);
  const std::string base = "errormap -q --origin 22.3 114.17 5 --nav " + nav +
                           " --bbox-deg 114.1695 22.2995 114.1705 22.3005 --spacing-m 50 ";
  const auto now = RunCommand(Canyon(base +
                                     "--start \"2020-06-03 03:10:00\" --receiver-model "
                                     "ublox-f9p --out " +
                                     Path("now")));
  const auto old = RunCommand(
      Canyon(base + "--time \"2020-06-03 03:10:00\" --receiver ublox-f9p --out " + Path("old")));
  ASSERT_EQ(now.exit_code, 0) << now.err;
  ASSERT_EQ(old.exit_code, 0) << old.err;
  EXPECT_NE(old.err.find(Warning("canyon errormap", "--time", "--start")), std::string::npos)
      << old.err;
  EXPECT_NE(old.err.find(Warning("canyon errormap", "--receiver", "--receiver-model")),
            std::string::npos)
      << old.err;
  for (const char* f : {"errormap.csv", "errormap.json", "errormap.png"}) {
    EXPECT_TRUE(ReadWholeFile(dir_ / "now" / f) == ReadWholeFile(dir_ / "old" / f)) << f;
  }
  EXPECT_NE(ReadWholeFile(dir_ / "now" / "errormap.json").find("\"ublox-f9p\""), std::string::npos);
}

TEST(DeprecatedOptionsHelp, OnlyTheCurrentSpellingsAreListed) {
  struct Case {
    std::string command, current, old;
  };
  for (const Case& c : {Case{"demo", "--out", "--out-dir"},
                        Case{"ephemeris synth", "--duration-s", "--hours"},
                        Case{"skymask", "--spacing-m", "--grid-spacing"},
                        Case{"skymask", "--height-m", "--height "},
                        Case{"errormap", "--start", "--time"},
                        Case{"errormap", "--receiver-model", "--receiver "}}) {
    const auto help = RunCommand(Canyon(c.command + " --help"));
    ASSERT_EQ(help.exit_code, 0) << c.command;
    EXPECT_NE(help.out.find(c.current), std::string::npos) << c.command << "\n" << help.out;
    EXPECT_EQ(help.out.find(c.old), std::string::npos) << c.command << "\n" << help.out;
  }
}

}  // namespace
}  // namespace canyon
