// canyon ephemeris synth: broadcast ephemerides of synthetic constellations as RINEX 3.04.
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "canyon/gnss/rinex_nav.h"
#include "canyon/sim/constellation.h"
#include "commands.h"

namespace canyon::tools {
namespace {

struct SynthArgs {
  std::string start = "2026-12-12 02:00:00";
  double duration_s = 7200.0;
  double hours = 0.0;  // --hours, the old spelling: its span in hours
  std::string systems = "GREC";
  std::string out;
  std::uint64_t seed = 1;
};

int RunSynth(const SynthArgs& a) {
  const auto start = gnss::ParseCivilTime(a.start);
  if (!start) {
    std::cerr << "canyon ephemeris synth: --start: expected \"yyyy-mm-dd hh:mm:ss\" (GPST), got '"
              << a.start << "'\n";
    return kExitUsage;
  }
  const auto systems = gnss::ParseConstellationSet(a.systems);
  if (!systems || (*systems)[gnss::Index(gnss::Constellation::kQzss)] ||
      (*systems)[gnss::Index(gnss::Constellation::kSbas)] ||
      (*systems)[gnss::Index(gnss::Constellation::kIrnss)]) {
    std::cerr << "canyon ephemeris synth: --systems: expected letters of GREC, got '"
              << a.systems << "'\n";
    return kExitUsage;
  }
  sim::SyntheticNavOptions options;
  options.toe = *start;
  options.end = *start + (a.hours > 0.0 ? a.hours * 3600.0 : a.duration_s);
  options.seed = a.seed;
  if (const std::string e = options.Validate(); !e.empty()) {
    std::cerr << "canyon ephemeris synth: " << e << '\n';
    return kExitUsage;
  }
  const gnss::NavData nav = sim::SynthesizeNavData(*systems, options);
  if (const std::string err = gnss::WriteRinexNavFile(nav, a.out); !err.empty()) {
    std::cerr << "error: " << err << '\n';
    return kExitCantCreate;
  }
  std::cerr << "canyon ephemeris synth: " << nav.NumEphemerides() << " ephemerides of "
            << nav.kepler.size() + nav.glonass.size() << " satellites written to " << a.out << '\n';
  return kExitOk;
}

}  // namespace

void RegisterEphemeris(CLI::App& app, CommandRegistry& registry) {
  CLI::App* eph = app.add_subcommand("ephemeris", "Broadcast ephemerides");
  eph->require_subcommand(1);
  auto args = std::make_shared<SynthArgs>();
  CLI::App* synth = eph->add_subcommand(
      "synth",
      "Synthesize nominal GPS, GLONASS, Galileo and BeiDou (MEO, IGSO, GEO) constellations as "
      "broadcast ephemerides in a RINEX 3.04 navigation file");
  synth->add_option("--start", args->start, "first reference time, GPST \"yyyy-mm-dd hh:mm:ss\"")
      ->capture_default_str();
  auto* duration = synth->add_option("--duration-s", args->duration_s, "span to cover (s)")
                       ->check(CLI::Range(0.0, 168.0 * 3600.0))
                       ->capture_default_str();
  AddDeprecatedOption(
      synth, "--hours", "--duration-s (in seconds)", args->hours, "canyon ephemeris synth")
      ->check(CLI::Range(0.0, 168.0))
      ->excludes(duration);
  synth->add_option("--systems", args->systems, "constellations, RINEX letters of GREC")
      ->capture_default_str();
  synth->add_option("--seed", args->seed, "seed of the satellite clock offsets")
      ->capture_default_str();
  synth->add_option("--out", args->out, "RINEX 3.04 navigation file to write")->required();
  synth->final_callback([&registry, args] { registry.Set([args] { return RunSynth(*args); }); });
}

}  // namespace canyon::tools
