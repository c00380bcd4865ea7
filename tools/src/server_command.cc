// `canyon server`: placeholder until the command lands.
#include <iostream>

#include "commands.h"

namespace canyon::tools {

void RegisterServer(CLI::App& app, CommandRegistry& registry) {
  CLI::App* sub = app.add_subcommand("server", "The collaborative-positioning server on DDS (not yet implemented)");
  sub->callback([&registry] {
    registry.Set([] {
      std::cerr << "canyon server: not implemented yet\n";
      return kExitSoftware;
    });
  });
}

}  // namespace canyon::tools
