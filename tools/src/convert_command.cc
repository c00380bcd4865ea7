// canyon convert: a receiver log (u-blox UBX, RTCM 3, Android GnssLogger; or a RINEX file) to
// RINEX 3.04 observation and navigation files that RTKLIB reads (docs/formats.md).
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include "canyon/gnss/receiver_log.h"
#include "canyon/gnss/rinex_nav.h"
#include "canyon/gnss/rinex_obs.h"
#include "commands.h"
#include "obs_input.h"
#include "report.h"

namespace canyon::tools {
namespace {

constexpr const char* kCmd = "canyon convert";

struct ConvertArgs {
  std::string input;
  std::string to = "rinex";
  std::string out_dir;
  std::string format = "auto";
  std::string date;
  std::string name;  // output stem; the input's file name without its extension by default
  bool nav_out = false;
  bool strict = false;  // --strict (AddInputOptions)
  bool quiet = false;
};

// "G9 R10 E8 C4": satellites per system.
std::string SatelliteCounts(const gnss::ObsData& obs) {
  std::map<gnss::Constellation, std::set<int>> sats;
  for (const gnss::ObsEpoch& e : obs.epochs) {
    for (const gnss::SatObservation& s : e.sats) sats[s.sat.constellation].insert(s.sat.prn);
  }
  std::string out;
  for (const auto& [c, prns] : sats) {
    out += (out.empty() ? "" : " ") + std::string(1, gnss::ToRinexLetter(c)) +
           std::to_string(prns.size());
  }
  return out;
}

std::string EphemerisCounts(const gnss::NavData& nav) {
  std::map<gnss::Constellation, std::size_t> n;
  for (const auto& [sat, list] : nav.kepler) n[sat.constellation] += list.size();
  for (const auto& [sat, list] : nav.glonass) n[sat.constellation] += list.size();
  std::string out;
  for (const auto& [c, count] : n) {
    out += (out.empty() ? "" : " ") + std::string(1, gnss::ToRinexLetter(c)) +
           std::to_string(count);
  }
  return out;
}

std::string DefaultStem(const std::string& input) {
  std::filesystem::path p(input);
  if (p.extension() == ".gz") p = p.stem();
  return p.stem().string();
}

int RunConvert(const ConvertArgs& a) {
  if (a.to != "rinex") {
    std::cerr << kCmd << ": --to: expected rinex, got '" << a.to << "'\n";
    return kExitUsage;
  }
  const auto format = gnss::ReceiverFormatFromString(a.format);
  if (!format) {
    std::cerr << kCmd << ": --format: expected auto, rinex, ubx, rtcm3 or android, got '"
              << a.format << "'\n";
    return kExitUsage;
  }
  std::optional<gnss::GpsTime> date;
  if (const std::string usage = ParseDateOption(a.date, date); !usage.empty()) {
    std::cerr << kCmd << ": " << usage << '\n';
    return kExitUsage;
  }
  if (const int missing = CheckInputsExist({a.input}); missing != kExitOk) return missing;

  gnss::ReceiverReadOptions options;
  options.format = *format;
  options.date = date;
  options.strict = a.strict;
  options.keep_quality = false;
  auto log = gnss::ReadReceiverFile(a.input, options);
  PrintWarnings(log.warnings);
  if (!log.ok()) {
    PrintErrors(log.errors);
    std::cerr << kCmd << ": " << log.errors.size() << " input error(s) in " << a.input
              << "; nothing written\n";
    return kExitDataError;
  }
  const gnss::ReceiverLog& l = log.value;
  if (l.obs.epochs.empty()) {
    std::cerr << "error: " << a.input << ": no observation epochs ("
              << (l.format == gnss::ReceiverFormat::kRinex ? "RINEX" : l.stats.Summary())
              << "); nothing written\n";
    return kExitDataError;
  }

  std::error_code ec;
  std::filesystem::create_directories(a.out_dir, ec);
  if (ec || !std::filesystem::is_directory(a.out_dir)) {
    std::cerr << "error: " << a.out_dir << ": cannot create the folder\n";
    return kExitCantCreate;
  }
  const std::string stem = a.name.empty() ? DefaultStem(a.input) : a.name;
  const std::string obs_path = (std::filesystem::path(a.out_dir) / (stem + ".obs")).string();
  const std::string nav_path = (std::filesystem::path(a.out_dir) / (stem + ".nav")).string();

  gnss::ObsData obs = l.obs;
  if (obs.header.marker_name.empty()) obs.header.marker_name = stem;
  gnss::RinexObsWriteOptions obs_options;
  obs_options.program = std::string("canyon ") + CANYON_VERSION;
  if (const std::string error = gnss::WriteRinexObsFile(obs, obs_path, obs_options);
      !error.empty()) {
    std::cerr << "error: " << error << '\n';
    return kExitCantCreate;
  }
  std::string nav_note;
  if (a.nav_out) {
    if (l.nav.NumEphemerides() == 0) {
      nav_note = "; no ephemerides in the log: no navigation file";
    } else {
      gnss::RinexNavWriteOptions nav_options;
      nav_options.program = obs_options.program;
      if (const std::string error = gnss::WriteRinexNavFile(l.nav, nav_path, nav_options);
          !error.empty()) {
        std::cerr << "error: " << error << '\n';
        return kExitCantCreate;
      }
      nav_note = "; " + nav_path + " (" + std::to_string(l.nav.NumEphemerides()) +
                 " ephemerides: " + EphemerisCounts(l.nav) + ")";
    }
  }
  if (!a.quiet) {
    std::cerr << kCmd << ": " << a.input << " read as " << gnss::ToString(l.format);
    if (l.format != gnss::ReceiverFormat::kRinex) std::cerr << ": " << l.stats.Summary();
    std::cerr << '\n'
              << kCmd << ": wrote " << obs_path << " (" << obs.epochs.size()
              << " epochs, satellites " << SatelliteCounts(obs) << ")" << nav_note
              << (log.warnings.empty() ? "" : "; " + WarningCount(log.warnings.size())) << '\n';
  }
  return kExitOk;
}

}  // namespace

void RegisterConvert(CLI::App& app, CommandRegistry& registry) {
  auto args = std::make_shared<ConvertArgs>();
  CLI::App* sub = app.add_subcommand(
      "convert",
      "Convert a receiver log (u-blox UBX, RTCM 3, Android GnssLogger; the format found from the "
      "content) to RINEX 3.04 observation and navigation files");
  sub->add_option("FILE", args->input, "the log (or a RINEX observation file)")->required();
  sub->add_option("--to", args->to, "output format: rinex")->capture_default_str();
  sub->add_option("--out", args->out_dir, "output folder (created if needed)")->required();
  sub->add_flag("--nav-out",
                args->nav_out,
                "write the log's ephemerides too, as OUT/NAME.nav (RINEX 3.04 mixed)");
  sub->add_option("--format", args->format, "auto | rinex | ubx | rtcm3 | android")
      ->capture_default_str();
  sub->add_option("--date",
                  args->date,
                  "YYYY-MM-DD: the day of an RTCM 3 stream whose week nothing in it gives");
  sub->add_option("--name", args->name, "output file name without extension (default: FILE's)");
  sub->add_flag("-q,--quiet", args->quiet, "no summary on stderr");
  sub->final_callback([&registry, args] {
    args->strict = registry.input().strict;
    registry.Set([args] { return RunConvert(*args); });
  });
}

}  // namespace canyon::tools
