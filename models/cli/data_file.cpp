#include "models/cli/data_file.h"

#include <system_error>

namespace cli {

std::string data_file(const std::filesystem::path& relative) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec)
    return {};
  const fs::path dir = exe.parent_path();
  for (const fs::path& candidate : {dir / relative, dir / ".." / "share" / "grugsim" / relative})
    if (fs::exists(candidate, ec))
      return candidate.lexically_normal().string();
  return {};
}

} // namespace cli
