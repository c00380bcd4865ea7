// canyon demo: the bundled demonstration on embedded defaults: `canyon run` on the five
// receivers of the TST experiment (Zhang, Wen & Hsu, collaborative positioning paper;
// scenarios/files/five-receivers.yaml, compiled in) in the generated Hong Kong city: simulated,
// the predicted error map, every method (ls, wls-fde, sdm, sdm-ne-wls, cp-dd2cc, cp-3dma) and
// their errors, one row per receiver and method. `--open-sky` runs the same five positions on
// four constellations without the city, solved with SPP (the first demo, kept for quick checks).
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "canyon/pipeline/open_sky_demo.h"
#include "canyon/scenarios/scenario.h"
#include "commands.h"
#include "embedded_scenarios.h"
#include "report.h"
#include "run_command.h"

namespace canyon::tools {
namespace {

struct DemoArgs {
  std::string out_dir = "canyon-demo";
  double duration_s = 600.0;
  double interval_s = 1.0;
  std::uint64_t seed = 1;
  bool open_sky = false;
  int threads = 0;
  Cp3dmaArgs cp3dma;  // --cp-3dma-path, --cp-3dma-guard (canyon run's)
  bool quiet = false;
};

// The five receivers in the generated city: `canyon run` on the compiled-in
// five-receivers.yaml, into the demo's folder (docs/cli.md, "canyon demo").
int RunCityDemo(const DemoArgs& a) {
  auto scenario = scenarios::ParseScenario(kFiveReceiversYaml, "five-receivers.yaml (built in)", ".");
  if (!scenario.ok()) {  // the file is tested; this is a build problem
    PrintErrors(scenario.errors);
    return kExitSoftware;
  }
  scenario.value.seed = a.seed;
  RunArgs run;
  if (const std::string usage = ParseCp3dma(a.cp3dma, run.run.cp3dma); !usage.empty()) {
    std::cerr << "canyon demo: " << usage << '\n';
    return kExitUsage;
  }
  run.run.out_dir = a.out_dir;
  run.run.threads = a.threads;
  run.run.duration_s = a.duration_s;
  run.quiet = a.quiet;
  return RunLoadedScenario(scenario.value, run, "canyon demo");
}

int RunOpenSkyDemo(const DemoArgs& a) {
  pipeline::OpenSkyDemoOptions o;
  o.out_dir = a.out_dir;
  o.duration_s = a.duration_s;
  o.interval_s = a.interval_s;
  o.seed = a.seed;
  std::printf(
      "canyon demo: 5 receivers, open sky (no buildings yet), GPS + GLONASS + Galileo + "
      "BeiDou, %.0f s at "
      "%.0f Hz, wls-fde\n",
      a.duration_s,
      1.0 / a.interval_s);
  std::fflush(stdout);
  const pipeline::OpenSkyDemoResult r = pipeline::RunOpenSkyDemo(o);
  if (!r.errors.empty()) {
    PrintErrors(r.errors);
    return r.write_failed ? kExitCantCreate : kExitSoftware;
  }
  std::printf("%-4s %8s %8s %12s %12s %10s\n",
              "rx",
              "epochs",
              "solved",
              "h_median_m",
              "h_mean_m",
              "v_mean_m");
  for (const pipeline::OpenSkyDemoReceiver& rx : r.receivers) {
    if (rx.solved == 0) {  // fewer than four satellites (plus one per extra system)
      std::printf("%-4s %8zu %8d %12s %12s %10s\n", rx.id.c_str(), rx.epochs, 0, "-", "-", "-");
      continue;
    }
    std::printf("%-4s %8zu %8zu %12.2f %12.2f %10.2f\n",
                rx.id.c_str(),
                rx.epochs,
                rx.solved,
                rx.h_median_m,
                rx.h_mean_m,
                rx.v_mean_m);
  }
  std::printf(
      "files: %s (RINEX 3.04 observation per receiver, demo.nav); solve one with\n"
      "  canyon solve --obs %s/RX1.obs --nav %s --out RX1.pos\n",
      a.out_dir.c_str(),
      a.out_dir.c_str(),
      r.nav_path.c_str());
  return kExitOk;
}

}  // namespace

void RegisterDemo(CLI::App& app, CommandRegistry& registry) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* sub = app.add_subcommand(
      "demo",
      "canyon run on the five receivers of the TST experiment in the generated Hong Kong city "
      "(five-receivers.yaml, built in): simulate, predict the error map, position with every "
      "method (ls ... cp-3dma), report the errors");
  auto* out = sub->add_option("--out", args->out_dir, "folder for the outputs (created if needed)")
                  ->capture_default_str();
  AddDeprecatedOption(sub, "--out-dir", "--out", args->out_dir, "canyon demo")->excludes(out);
  sub->add_option("--duration-s", args->duration_s, "span (s; at most the scenario's 600)")
      ->check(CLI::Range(1.0, 86400.0))
      ->capture_default_str();
  sub->add_option("--interval-s", args->interval_s, "epoch interval (s), with --open-sky")
      ->check(CLI::Range(0.05, 3600.0))
      ->capture_default_str();
  sub->add_option("--seed", args->seed, "random seed")->capture_default_str();
  sub->add_option("--threads", args->threads, "threads, 0 = all hardware threads (same output)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_flag("--open-sky", args->open_sky,
                "no city: the five positions under an open sky, GPS + GLONASS + Galileo + BeiDou");
  AddCp3dmaOptions(*sub, args->cp3dma);
  sub->add_flag("-q,--quiet", args->quiet, "no progress and no summary on stderr");
  sub->final_callback([&registry, args] {
    registry.Set([args] { return args->open_sky ? RunOpenSkyDemo(*args) : RunCityDemo(*args); });
  });
}

}  // namespace canyon::tools
