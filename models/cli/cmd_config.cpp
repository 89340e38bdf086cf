/// `grugsim config --list [PREFIX] [--json]`: every configuration key of the platform and of
/// `grugsim run` (the same platform serves `elf` and `kernel`), with its type, default, allowed
/// values and description, as a table or as JSON (Config::describe(): one record per key).
/// The keys are the ones the models declare while they are built, so the list cannot drift
/// from the code: the command builds the platform (no simulation runs) and reads them back.

#include "models/cli/command.h"
#include "models/platform/platform.h"
#include "tlm/config.h"
#include "tlm/stats.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <memory>
#include <string>
#include <vector>

namespace cli {

namespace {

struct ConfigOptions {
  bool list = false;
  bool json = false;
  std::string prefix;
  std::vector<std::string> config_files, sets;
};

/// `config` with every key of the platform and of `grugsim run` declared (the platform is
/// built, never simulated).
void declare_all(vp::Config& config, const ConfigOptions& o) {
  apply_config(config, o.config_files, {}, o.sets);
  declare_run_keys(config);
  vp::StatGroup stats("");
  platform::Platform soc("platform", config, stats);
  config.check_unused(); // a --set of an unknown key is the usual error
}

int run_config(const ConfigOptions& o) {
  vp::Config config;
  declare_all(config, o);
  const nlohmann::json all = config.describe();
  nlohmann::json keys = nlohmann::json::object();
  for (const auto& [key, d] : all.items())
    if (key.compare(0, o.prefix.size(), o.prefix) == 0)
      keys[key] = d;
  if (keys.empty()) {
    fmt::print(stderr, "grugsim config: no configuration key starts with '{}'\n", o.prefix);
    return STATUS_USAGE;
  }
  if (o.json)
    fmt::print("{}\n", keys.dump(2));
  else
    fmt::print("{}", config.help_text(o.prefix));
  return STATUS_OK;
}

} // namespace

void add_config_command(CLI::App& app, Action& action) {
  auto opts = std::make_shared<ConfigOptions>();
  CLI::App* cmd = app.add_subcommand(
      "config", "List the configuration keys (type, default, allowed values, description)");
  cmd->add_flag("--list", opts->list, "List every key, or those starting with PREFIX")->required();
  cmd->add_option("prefix", opts->prefix, "Only the keys that start with this (e.g. grug.cache)");
  cmd->add_flag("--json", opts->json,
                "JSON: one record per key (type, default, value, source, "
                "desc, allowed)");
  cmd->add_option("--config", opts->config_files,
                  "JSON configuration file (repeatable): its values show in --json's \"value\"")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", opts->sets, "Set a config key (shown in the JSON's value)");
  cmd->callback([opts, &action] { action = [opts] { return run_config(*opts); }; });
}

} // namespace cli
