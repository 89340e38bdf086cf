/// grugsim: the GrUG virtual platform's command-line entry.

#include "models/cli/command.h"
#include "models/cli/png_writer.h"
#include "tlm/build_info.h"
#include "tlm/log.h"

#include <systemc>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

namespace cli {
void add_scene_command(CLI::App& app, Action& action);  // cmd_scene.cpp
void add_elf_command(CLI::App& app, Action& action);    // cmd_elf.cpp
void add_kernel_command(CLI::App& app, Action& action); // cmd_kernel.cpp
void add_run_command(CLI::App& app, Action& action);    // cmd_run.cpp
void add_config_command(CLI::App& app, Action& action); // cmd_config.cpp

namespace {
/// The status of an error that escaped a subcommand: STATUS_CHECK_FAILED for an OutputError,
/// STATUS_INCOMPLETE once the simulation has started, STATUS_USAGE before (inputs, flags and
/// config keys are all checked while the platform is built, before it runs).
int status_of_error(const std::exception& e) {
  if (dynamic_cast<const OutputError*>(&e))
    return STATUS_CHECK_FAILED;
  return sc_core::sc_start_of_simulation_invoked() ? STATUS_INCOMPLETE : STATUS_USAGE;
}
} // namespace
} // namespace cli

int sc_main(int argc, char* argv[]) {
  CLI::App app{"grugsim: virtual platform of the GrUG ray-traversal accelerator"};
  app.require_subcommand(1);
  app.set_version_flag("--version", vp::version_text());

  // Log lines of the models ("[level] component: message"): warnings and errors reach stderr
  // by default; -v adds info, -vv debug, -q leaves only errors; --log-file gets every line.
  int verbose = 0;
  bool quiet = false;
  std::string log_file;
  app.add_flag("-v,--verbose", verbose, "More log lines on stderr (-v info, -vv debug)");
  app.add_flag("-q,--quiet", quiet, "Only error log lines on stderr")->excludes("--verbose");
  app.add_option("--log-file", log_file, "Every log line (debug and up) to this file");
  app.fallthrough(); // the global options may also follow the subcommand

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
    // --help and --version are successes; CLI11's own codes (105, 106, ...) become usage errors.
    return app.exit(e) == 0 ? cli::STATUS_OK : cli::STATUS_USAGE;
  }
  vp::Log& log = vp::Log::get();
  log.set_console_level(quiet          ? vp::LogLevel::ERROR
                        : verbose >= 2 ? vp::LogLevel::DEBUG
                        : verbose == 1 ? vp::LogLevel::INFO
                                       : vp::LogLevel::WARNING);
  if (!log_file.empty() && !log.open_file(log_file, vp::LogLevel::DEBUG)) {
    fmt::print(stderr, "grugsim: error: --log-file {}: cannot open for writing: {}\n", log_file,
               std::strerror(errno));
    return cli::STATUS_USAGE;
  }
  int status;
  try {
    status = action ? action() : cli::STATUS_USAGE;
  } catch (const std::exception& e) {
    fmt::print(stderr, "grugsim: error: {}\n", e.what());
    status = cli::status_of_error(e);
  }
  cli::wait_for_image_writers();
  return status;
}

/// The banner of SystemC is printed before sc_main runs; hide it unless asked for.
int main(int argc, char* argv[]) {
  setenv("SYSTEMC_DISABLE_COPYRIGHT_MESSAGE", "1", 0);
  return sc_core::sc_elab_and_sim(argc, argv);
}
