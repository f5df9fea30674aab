#include "command.hpp"

namespace clothsense::app {

std::vector<Command> register_commands(CLI::App& app) {
  std::vector<Command> commands;
  commands.push_back(register_convert(app));
  return commands;
}

}  // namespace clothsense::app
