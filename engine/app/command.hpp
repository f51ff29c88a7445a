#pragma once
// Subcommands of `evtolsim` register themselves here, one file each (cmd_<name>.cpp), so that
// adding a subcommand touches no other file.
#include <CLI/CLI.hpp>

#include <functional>
#include <string>

namespace evtol::app {

/// Shared by every subcommand: global flags parsed by main() and the exit code to return.
struct CommandContext {
  int exit_code = 0;
  std::string log_level = "info";
};

/// Adds one subcommand to `root`; its callback sets ctx.exit_code.
using CommandSetup = std::function<void(CLI::App& root, CommandContext& ctx)>;

struct CommandRegistrar {
  CommandRegistrar(const char* name, int order, CommandSetup setup);
};

/// Called by main(): every registered subcommand, in `order`.
void setup_all_commands(CLI::App& root, CommandContext& ctx);

}  // namespace evtol::app

#define EVTOL_APP_CONCAT2(a, b) a##b
#define EVTOL_APP_CONCAT(a, b) EVTOL_APP_CONCAT2(a, b)
/// EVTOL_REGISTER_COMMAND("flow", 40, setup_flow_command);
#define EVTOL_REGISTER_COMMAND(name, order, setup)                                          \
  static const ::evtol::app::CommandRegistrar EVTOL_APP_CONCAT(evtol_command_registrar_, \
                                                               __LINE__){name, order, setup}
