#pragma once
/// A grugsim subcommand: `add_*_command` registers its options on the parent app and
/// returns the action to run once parsing succeeded (its result is the exit status).

#include "tlm/config.h"

#include <CLI/CLI.hpp>

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cli {

/// Exit statuses of every subcommand (docs/cli.md, "Exit status"). 128 + N: `run` stopped by
/// signal N (its outputs written).
/// 0: done, and every check passed.
constexpr int STATUS_OK = 0;
/// 1: the run completed but a check failed (a ray against the native reference tracer, Embree
/// agreement below run.agree_threshold, an `elf` program's non-zero exit code), or an output
/// could not be written.
constexpr int STATUS_CHECK_FAILED = 1;
/// 2: usage or configuration error, found before anything ran: a bad flag, config key or
/// value, an input file that cannot be read.
constexpr int STATUS_USAGE = 2;
/// 3: the simulation did not complete: a fault, the watchdog, an instruction limit, a frame
/// firmware that exits non-zero, a model error during the simulation.
constexpr int STATUS_INCOMPLETE = 3;

/// An output that could not be written after the run (exit status STATUS_CHECK_FAILED).
class OutputError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

using Action = std::function<int()>;

/// Registers a subcommand; `action` is set to its body when the subcommand is chosen.
using CommandFactory = void (*)(CLI::App& app, Action& action);

/// Fills `config` in the commands' order of precedence: the JSON files (--config) in order,
/// then the named flags' keys (--kernel, --grid, ...), then --set. A bad file, key or value
/// throws the vp::Config error naming it.
inline void apply_config(vp::Config& config, const std::vector<std::string>& files,
                         const std::vector<std::string>& flag_sets,
                         const std::vector<std::string>& sets) {
  for (const auto& file : files)
    config.load_json_file(file);
  for (const auto& set : flag_sets)
    config.set_from_string(set);
  for (const auto& set : sets)
    config.set_from_string(set);
}

/// --gdb PORT and --gdb-wait, the shorthands of gdb.port and gdb.wait=true (docs/gdb.md),
/// appended to `flag_sets` in command-line order.
inline void add_gdb_options(CLI::App& cmd, std::vector<std::string>& flag_sets) {
  cmd.add_option_function<std::string>(
      "--gdb", [&flag_sets](const std::string& v) { flag_sets.push_back("gdb.port=" + v); },
      "Serve a GDB remote stub of the host core on TCP PORT of gdb.address (127.0.0.1 unless "
      "set) (config key gdb.port)");
  cmd.add_flag_callback(
      "--gdb-wait", [&flag_sets] { flag_sets.push_back("gdb.wait=true"); },
      "With --gdb: wait for the debugger before the first instruction (config key gdb.wait)");
}

/// Declares every key of `grugsim run`'s own settings (run.*, kd.*) in `config` with its type,
/// default and description, as the run does before it builds the platform (cmd_run.cpp).
void declare_run_keys(vp::Config& config);

} // namespace cli
