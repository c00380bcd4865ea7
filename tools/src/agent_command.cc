// `canyon agent`: placeholder until the command lands.
#include <iostream>

#include "commands.h"

namespace canyon::tools {

void RegisterAgent(CLI::App& app, CommandRegistry& registry) {
  CLI::App* sub = app.add_subcommand("agent", "A vehicle agent on DDS (not yet implemented)");
  sub->callback([&registry] {
    registry.Set([] {
      std::cerr << "canyon agent: not implemented yet\n";
      return kExitSoftware;
    });
  });
}

}  // namespace canyon::tools
