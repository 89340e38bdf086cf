/// grugsim: the GrUG virtual platform's command-line entry.

#include "models/cli/command.h"
#include "tlm/build_info.h"

#include <systemc>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdlib>
#include <exception>

namespace cli {
void add_scene_command(CLI::App& app, Action& action);  // cmd_scene.cpp
void add_elf_command(CLI::App& app, Action& action);    // cmd_elf.cpp
void add_kernel_command(CLI::App& app, Action& action); // cmd_kernel.cpp
void add_run_command(CLI::App& app, Action& action);    // cmd_run.cpp
void add_config_command(CLI::App& app, Action& action); // cmd_config.cpp
} // namespace cli

int sc_main(int argc, char* argv[]) {
  CLI::App app{"grugsim: virtual platform of the GrUG ray-traversal accelerator"};
  app.require_subcommand(1);
  app.set_version_flag("--version", vp::version_text());

  cli::Action action;
  const cli::CommandFactory commands[] = {
      cli::add_run_command,    cli::add_scene_command,  cli::add_elf_command,
      cli::add_kernel_command, cli::add_config_command,
  };
  for (auto factory : commands)
    factory(app, action);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return action ? action() : EXIT_FAILURE;
  } catch (const std::exception& e) {
    fmt::print(stderr, "grugsim: error: {}\n", e.what());
    return EXIT_FAILURE;
  }
}

/// The banner of SystemC is printed before sc_main runs; hide it unless asked for.
int main(int argc, char* argv[]) {
  setenv("SYSTEMC_DISABLE_COPYRIGHT_MESSAGE", "1", 0);
  return sc_core::sc_elab_and_sim(argc, argv);
}
