#pragma once
/// A grugsim subcommand: `add_*_command` registers its options on the parent app and
/// returns the action to run once parsing succeeded (its result is the exit status).

#include "tlm/config.h"

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace cli {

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

/// Declares every key of `grugsim run`'s own settings (run.*, kd.*) in `config` with its type,
/// default and description, as the run does before it builds the platform (cmd_run.cpp).
void declare_run_keys(vp::Config& config);

} // namespace cli
