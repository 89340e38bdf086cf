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

#include <algorithm>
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

/// Every key whose name starts with `prefix` (all when empty).
nlohmann::json described_keys(const ConfigOptions& o) {
  vp::Config config;
  apply_config(config, o.config_files, {}, o.sets);
  declare_run_keys(config);
  vp::StatGroup stats("");
  platform::Platform soc("platform", config, stats);
  config.check_unused(); // a --set of an unknown key is the usual error
  nlohmann::json all = config.describe();
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [key, d] : all.items())
    if (key.compare(0, o.prefix.size(), o.prefix) == 0)
      out[key] = d;
  return out;
}

std::string table(const nlohmann::json& keys) {
  struct Row {
    std::string key, type, def, desc;
  };
  std::vector<Row> rows;
  size_t w_key = 3, w_type = 4, w_def = 7;
  for (const auto& [key, d] : keys.items()) {
    std::string desc = d.value("desc", "");
    if (d.contains("allowed")) {
      std::vector<std::string> allowed = d["allowed"].get<std::vector<std::string>>();
      desc += fmt::format(" (one of: {})", fmt::join(allowed, ", "));
    }
    rows.push_back({key, d.value("type", ""), d["default"].dump(), std::move(desc)});
    w_key = std::max(w_key, key.size());
    w_type = std::max(w_type, rows.back().type.size());
    w_def = std::max(w_def, rows.back().def.size());
  }
  std::string text = fmt::format("{:<{}}  {:<{}}  {:<{}}  {}\n", "key", w_key, "type", w_type,
                                 "default", w_def, "description");
  for (const Row& r : rows)
    text += fmt::format("{:<{}}  {:<{}}  {:<{}}  {}\n", r.key, w_key, r.type, w_type, r.def, w_def,
                        r.desc);
  return text;
}

int run_config(const ConfigOptions& o) {
  const nlohmann::json keys = described_keys(o);
  if (keys.empty()) {
    fmt::print(stderr, "grugsim config: no configuration key starts with '{}'\n", o.prefix);
    return 1;
  }
  if (o.json)
    fmt::print("{}\n", keys.dump(2));
  else
    fmt::print("{}", table(keys));
  return 0;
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
