#pragma once
/// A grugsim subcommand: `add_*_command` registers its options on the parent app and
/// returns the action to run once parsing succeeded (its result is the exit status).

#include <CLI/CLI.hpp>

#include <functional>

namespace cli {

using Action = std::function<int()>;

/// Registers a subcommand; `action` is set to its body when the subcommand is chosen.
using CommandFactory = void (*)(CLI::App& app, Action& action);

} // namespace cli
