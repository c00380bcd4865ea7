// `canyon live`: placeholder until the command lands.
#include <iostream>

#include "commands.h"

namespace canyon::tools {

void RegisterLive(CLI::App& app, CommandRegistry& registry) {
  CLI::App* sub = app.add_subcommand("live", "A scenario live (not yet implemented)");
  sub->callback([&registry] {
    registry.Set([] {
      std::cerr << "canyon live: not implemented yet\n";
      return kExitSoftware;
    });
  });
}

}  // namespace canyon::tools
