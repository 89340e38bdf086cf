#include "tlm/output_file.h"

#include "tlm/config.h"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>

namespace vp {

OutputFile open_output_file(const std::string& key, const std::string& path,
                            const std::string& owner, size_t buffer_bytes) {
  OutputFile f(std::fopen(path.c_str(), "wb"));
  if (!f)
    throw ConfigError(fmt::format("config key '{}': cannot create '{}' ({}): {}", key, path, owner,
                                  std::strerror(errno)));
  if (buffer_bytes)
    std::setvbuf(f.get(), nullptr, _IOFBF, buffer_bytes);
  return f;
}

} // namespace vp
