// Registration of the canyon subcommands. Each Register* adds one subcommand to the CLI11 app
// and, when it is chosen, leaves its action in the registry for main() to run.
#pragma once

#include <functional>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

namespace canyon::tools {

// Exit codes (sysexits.h): 0 success, 64 usage error, 65 bad input data, 66 input missing,
// 73 cannot create output, 70 internal error.
inline constexpr int kExitOk = 0;
inline constexpr int kExitUsage = 64;
inline constexpr int kExitDataError = 65;
inline constexpr int kExitNoInput = 66;
inline constexpr int kExitSoftware = 70;
inline constexpr int kExitCantCreate = 73;

// How the subcommands read their input files (RINEX, city models, scenarios' files).
struct InputPolicy {
  // --strict: every deviation the readers would repair with a warning is an error (exit 65).
  bool strict = false;
};

class CommandRegistry {
 public:
  void Set(std::function<int()> action) { action_ = std::move(action); }
  int Run() const { return action_ ? action_() : kExitUsage; }
  // Set by the options AddInputOptions registers, once the command line is parsed.
  const InputPolicy& input() const { return input_; }
  InputPolicy& mutable_input() { return input_; }

 private:
  std::function<int()> action_;
  InputPolicy input_;
};

// The input options shared by every subcommand that reads RINEX or city-model files (solve,
// model info, skymask, errormap, simulate, run, agent, server, live, convert), registered here
// once:
// --strict. Call after the Register* functions.
void AddInputOptions(CLI::App& app, CommandRegistry& registry);

// An old spelling of an option (docs/cli.md, "Options across subcommands"), kept so that
// scripts keep working: hidden from --help, it sets `target` as the current spelling does and
// warns on stderr: "canyon demo: warning: --out-dir is deprecated: use --out".
template <typename T>
CLI::Option* AddDeprecatedOption(CLI::App* sub,
                                 const std::string& old_name,
                                 const std::string& current,
                                 T& target,
                                 const std::string& command) {
  return sub->add_option(old_name, target, "deprecated spelling of " + current)
      ->group("")
      ->each([command, old_name, current](const std::string&) {
        std::cerr << command << ": warning: " << old_name << " is deprecated: use " << current
                  << '\n';
      });
}

void RegisterSolve(CLI::App& app, CommandRegistry& registry);
void RegisterConvert(CLI::App& app, CommandRegistry& registry);  // receiver logs -> RINEX
void RegisterDemo(CLI::App& app, CommandRegistry& registry);
void RegisterModel(CLI::App& app, CommandRegistry& registry);    // model info | generate
void RegisterSkymask(CLI::App& app, CommandRegistry& registry);
void RegisterEphemeris(CLI::App& app, CommandRegistry& registry);  // ephemeris synth
void RegisterSimulate(CLI::App& app, CommandRegistry& registry);   // runs in canyon-city
void RegisterErrormap(CLI::App& app, CommandRegistry& registry);   // runs in canyon-city
void RegisterPlot(CLI::App& app, CommandRegistry& registry);       // plot errors; canyon-city
void RegisterRun(CLI::App& app, CommandRegistry& registry);        // runs in canyon-city
void RegisterAgent(CLI::App& app, CommandRegistry& registry);      // runs in canyon-city
void RegisterServer(CLI::App& app, CommandRegistry& registry);     // runs in canyon-city
void RegisterLive(CLI::App& app, CommandRegistry& registry);       // runs in canyon-city

}  // namespace canyon::tools
