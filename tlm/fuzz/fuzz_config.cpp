/// libFuzzer target for vp::Config: a JSON config file's text and --set strings, with keys of
/// every type declared before or after them. Any input must be accepted or refused with
/// ConfigError, never crash; an accepted config's effective() must load back to itself.
/// Input: one flags byte, the JSON text up to the first NUL, then one --set string per line.

#include "tlm/config.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

/// The keys the seeds and the fuzzer's dictionary use, one of each kind.
void declare(vp::Config& c) {
  (void)c.get<bool>("run.trace", false, "a bool");
  (void)c.get<int32_t>("grug.bias", -3, "an int32");
  (void)c.get<uint16_t>("grug.lanes", 4, "a uint16");
  (void)c.get<uint32_t>("memory.latency", 100, "a uint32");
  (void)c.get<uint64_t>("run.max_cycles", 1000000, "a uint64");
  (void)c.get<int64_t>("run.seed", 0, "an int64");
  (void)c.get<double>("camera.fov", 45.0, "a double");
  (void)c.get("scene.path", "bunny.glb", "a string");
  (void)c.get_enum("grug.kernel", "grug", {"grug", "kd", "wald"}, "an enum");
}

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> lines;
  size_t begin = 0;
  while (begin < s.size()) {
    size_t end = s.find('\n', begin);
    if (end == std::string::npos)
      end = s.size();
    lines.push_back(s.substr(begin, end - begin));
    begin = end + 1;
  }
  return lines;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0)
    return 0;
  const uint8_t flags = data[0];
  const std::string rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  const size_t nul = rest.find('\0');
  const std::string json_text = rest.substr(0, nul);
  const std::vector<std::string> sets =
      nul == std::string::npos ? std::vector<std::string>{} : split_lines(rest.substr(nul + 1));

  vp::Config config;
  try {
    if (flags & 1)
      declare(config); // declared first: values are checked as they come
    if (!json_text.empty() || (flags & 2))
      config.load_json_text(json_text, "fuzz.json");
    for (const std::string& s : sets)
      config.set_from_string(s);
    declare(config); // (again, if first: a redeclaration must agree)
    if (flags & 4)
      config.check_unused();
  } catch (const vp::ConfigError&) {
    return 0;
  }

  // What a run writes beside its results, and "config --list".
  const nlohmann::json effective = config.effective();
  const std::string written = effective.dump(2);
  (void)config.describe().dump();
  (void)config.help_text();

  // Loading the effective config back gives the same effective config.
  vp::Config again;
  try {
    again.load_json_text(written, "effective.json");
    declare(again);
    again.check_unused();
  } catch (const vp::ConfigError&) {
    std::abort();
  }
  if (again.effective() != effective)
    std::abort();
  return 0;
}
