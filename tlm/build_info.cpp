#include "tlm/build_info.h"

#include <filesystem>
#include <system_error>

namespace vp {

nlohmann::json provenance() {
  const BuildInfo& b = build_info();
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return {{"version", b.version},
          {"commit", b.commit},
          {"build_type", b.build_type},
          {"binary", ec ? std::string("unknown") : exe.string()}};
}

std::string version_text() {
  const BuildInfo& b = build_info();
  return std::string("grugsim ") + b.version + " (commit " + b.commit + ", " + b.build_type + ")";
}

} // namespace vp
